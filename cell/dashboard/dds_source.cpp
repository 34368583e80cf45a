#include "dashboard/dds_source.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include "dashboard/json_value.h"
#include "krcell.h"
#include "krcellPubSubTypes.h"
#include "participant.h"
#include "qos.h"
#include "system/json.h"

namespace krcell::dashboard {

namespace fdds = eprosima::fastdds::dds;
namespace msg = krcell::msg;
using eprosima::fastrtps::types::ReturnCode_t;
using krcell::system::JsonWriter;

namespace {

const char* mode_name(msg::OperatingMode m) {
  switch (m) {
    case msg::MODE_T1:
      return "T1";
    case msg::MODE_T2:
      return "T2";
    case msg::MODE_AUT:
      return "AUT";
    case msg::MODE_EX:
      return "EX";
  }
  return "unknown";
}

const char* program_state_name(msg::ProgramState s) {
  switch (s) {
    case msg::PROGRAM_NONE:
      return "none";
    case msg::PROGRAM_SELECTED:
      return "selected";
    case msg::PROGRAM_RUNNING:
      return "running";
    case msg::PROGRAM_STOPPED:
      return "stopped";
    case msg::PROGRAM_ENDED:
      return "ended";
    case msg::PROGRAM_ERROR:
      return "error";
  }
  return "unknown";
}

const char* io_kind_name(msg::IoKind k) {
  switch (k) {
    case msg::IO_DIGITAL_IN:
      return "in";
    case msg::IO_DIGITAL_OUT:
      return "out";
    case msg::IO_ANALOG_IN:
      return "anin";
    case msg::IO_ANALOG_OUT:
      return "anout";
  }
  return "unknown";
}

const char* message_kind_name(msg::MessageKind k) {
  switch (k) {
    case msg::MESSAGE_NOTIFY:
      return "notify";
    case msg::MESSAGE_STATE:
      return "state";
    case msg::MESSAGE_ACK:
      return "ack";
    case msg::MESSAGE_DIALOG:
      return "dialog";
  }
  return "unknown";
}

const char* result_name(msg::ResultCode c) {
  switch (c) {
    case msg::RESULT_OK:
      return "ok";
    case msg::RESULT_INVALID_ARGUMENT:
      return "invalid argument";
    case msg::RESULT_UNKNOWN_COMMAND:
      return "unknown command";
    case msg::RESULT_REFUSED_MODE:
      return "refused in this operating mode";
    case msg::RESULT_REFUSED_ACK_PENDING:
      return "refused: acknowledgement pending";
    case msg::RESULT_REFUSED_STATE:
      return "refused in this state";
    case msg::RESULT_NOT_SUPPORTED:
      return "not supported";
    case msg::RESULT_BUSY:
      return "busy";
    case msg::RESULT_FAILED:
      return "failed";
  }
  return "unknown result";
}

double seconds(const msg::Time& t) {
  return t.sec() + t.nanosec() * 1e-9;
}

void frame(JsonWriter& w, std::string_view key, const msg::Frame& f) {
  w.key(key).begin_object();
  w.field("x", f.x()).field("y", f.y()).field("z", f.z());
  w.field("a", f.a()).field("b", f.b()).field("c", f.c());
  w.end_object();
}

void position(JsonWriter& w, std::string_view key, const msg::SourcePosition& p) {
  w.key(key).begin_object().field("module", p.module_name()).field("line", p.line()).end_object();
}

std::string state_json(const msg::CellState& s) {
  JsonWriter w;
  w.begin_object().field("seq", static_cast<unsigned long>(s.seq()));
  w.field("robot_time_s", s.robot_time_s()).field("stamp", seconds(s.stamp()));
  w.key("axes").numbers(std::vector<double>(s.axes().begin(), s.axes().end()));
  frame(w, "tcp_world", s.tcp_world());
  frame(w, "tcp_base", s.tcp_base());
  w.field("path_velocity_m_s", s.path_velocity_m_s());
  w.field("override_percent", s.override_percent());
  w.field("mode", mode_name(s.mode()))
      .field("program_state", program_state_name(s.program_state()));
  w.field("program", s.program());
  position(w, "main_run", s.main_run());
  position(w, "advance_run", s.advance_run());
  w.key("call_stack").begin_array();
  for (const msg::StackFrame& f : s.call_stack()) {
    w.begin_object().field("routine", f.routine()).field("module", f.module_name());
    w.field("line", f.line()).end_object();
  }
  w.end_array();
  w.field("tool_number", s.tool_number());
  frame(w, "tool", s.tool());
  w.field("base_number", s.base_number());
  frame(w, "base", s.base());
  w.field("ack_pending", s.ack_pending()).end_object();
  return w.str();
}

void true_bits(JsonWriter& w, std::string_view key, const std::vector<uint64_t>& words,
               uint32_t count) {
  w.key(key).begin_array();
  for (std::size_t k = 0; k < words.size(); ++k) {
    uint64_t word = words[k];
    while (word != 0) {
      const int b = __builtin_ctzll(word);
      word &= word - 1;
      const uint64_t index = k * 64 + static_cast<uint64_t>(b) + 1;
      if (count == 0 || index <= count) w.value(static_cast<unsigned long>(index));
    }
  }
  w.end_array();
}

std::string io_json(const msg::IoState& io) {
  JsonWriter w;
  w.begin_object().field("seq", static_cast<unsigned long>(io.seq()));
  w.field("robot_time_s", io.robot_time_s());
  w.field("input_count", io.input_count()).field("output_count", io.output_count());
  true_bits(w, "in_true", io.inputs(), io.input_count());
  true_bits(w, "out_true", io.outputs(), io.output_count());
  w.key("analog_inputs").numbers(io.analog_inputs());
  w.key("analog_outputs").numbers(io.analog_outputs());
  w.key("validity").begin_array();
  for (const msg::IoRange& r : io.validity()) {
    w.begin_object().field("kind", io_kind_name(r.kind())).field("first", r.first());
    w.field("last", r.last()).field("valid", r.valid()).field("owner", r.owner()).end_object();
  }
  w.end_array().end_object();
  return w.str();
}

std::string messages_json(const msg::MessageWindow& mw) {
  JsonWriter w;
  w.begin_object().field("seq", static_cast<unsigned long>(mw.seq())).key("messages");
  w.begin_array();
  for (const msg::Message& m : mw.messages()) {
    w.begin_object().field("id", m.id()).field("number", m.number()).field("source", m.source());
    w.field("stamp", seconds(m.stamp())).field("text", m.text());
    w.field("kind", message_kind_name(m.kind())).field("acknowledged", m.acknowledged());
    // Dialog soft keys, key 1 first; "" = that key is not shown (its number stays its place).
    w.key("softkeys").begin_array();
    for (const std::string& k : m.softkeys()) w.value(k);
    w.end_array().end_object();
  }
  w.end_array().end_object();
  return w.str();
}

std::string plugins_json(const msg::PluginsState& ps) {
  JsonWriter w;
  w.begin_object().field("seq", static_cast<unsigned long>(ps.seq())).key("plugins");
  w.begin_array();
  for (const msg::PluginHealth& p : ps.plugins()) {
    w.begin_object().field("name", p.name()).field("kind", p.kind()).field("state", p.state());
    w.field("error_count", p.error_count()).field("timeout_count", p.timeout_count());
    w.field("last_error", p.last_error()).key("devices").begin_array();
    for (const msg::DeviceHealth& d : p.devices()) {
      w.begin_object().field("name", d.name()).field("node_id", d.node_id());
      w.field("state", d.state()).field("error_count", d.error_count());
      w.field("last_error", d.last_error()).end_object();
    }
    w.end_array().end_object();
  }
  w.end_array().end_object();
  return w.str();
}

std::string calibration_entry_json(const msg::BaseCalibration& c, const std::string& image_url) {
  JsonWriter w;
  w.begin_object().field("base_number", c.base_number());
  frame(w, "base_in_world", c.base_in_world());
  w.field("residual_mm", c.residual_mm()).field("residual_deg", c.residual_deg());
  w.field("stamp", seconds(c.stamp())).field("image_path", c.image_path());
  w.field("image_url", image_url).end_object();
  return w.str();
}

std::string datalist_entry_json(const msg::DatalistChange& d) {
  JsonWriter w;
  w.begin_object().field("robot_time_s", d.robot_time_s()).field("module", d.module_name());
  w.field("variable", d.variable()).field("value", d.value()).end_object();
  return w.str();
}

std::string config_json(const msg::CellConfig& c) {
  JsonWriter w;
  const msg::OpwParameters& o = c.opw();
  w.begin_object().field("robot_model", c.robot_model()).key("opw").begin_object();
  w.field("a1", o.a1()).field("a2", o.a2()).field("b", o.b()).field("c1", o.c1());
  w.field("c2", o.c2()).field("c3", o.c3()).field("c4", o.c4());
  w.key("offsets").numbers(std::vector<double>(o.offsets().begin(), o.offsets().end()));
  w.key("signs").numbers(std::vector<double>(o.signs().begin(), o.signs().end()));
  w.end_object().key("axis_limits").begin_array();
  for (const msg::AxisLimit& l : c.axis_limits()) {
    w.begin_object().field("min_deg", l.min_deg()).field("max_deg", l.max_deg());
    w.field("max_speed_deg_s", l.max_speed_deg_s()).end_object();
  }
  w.end_array();
  const auto frames = [&](std::string_view key, const std::vector<msg::NumberedFrame>& v) {
    w.key(key).begin_array();
    for (const msg::NumberedFrame& f : v) {
      w.begin_object().field("number", f.number()).field("name", f.name());
      frame(w, "value", f.value());
      w.end_object();
    }
    w.end_array();
  };
  frames("tools", c.tools());
  frames("bases", c.bases());
  w.field("ipo_period_us", c.ipo_period_us()).field("io_size", c.io_size());
  w.field("version", c.version()).end_object();
  return w.str();
}

// The program text the cell publishes (contract D): the page's program document.
std::string program_json(const msg::ProgramText& p) {
  JsonWriter w;
  w.begin_object().field("seq", static_cast<unsigned long>(p.seq()));
  w.field("origin", "dds").field("selected_module", p.selected_module());
  w.key("modules").begin_array();
  for (const msg::ModuleText& m : p.modules()) {
    w.begin_object().field("name", m.name()).field("file", m.file());
    w.field("text", m.source()).end_object();
  }
  w.end_array().end_object();
  return w.str();
}

// "krcell/<cell>/<robot>/<leaf>" with leaf one of the dashboard topics or "command/reply".
bool parse_topic(const std::string& t, std::string& cell, std::string& robot) {
  static const std::string prefix = "krcell/";
  if (t.compare(0, prefix.size(), prefix) != 0) return false;
  const auto a = t.find('/', prefix.size());
  if (a == std::string::npos) return false;
  const auto b = t.find('/', a + 1);
  if (b == std::string::npos) return false;
  const std::string leaf = t.substr(b + 1);
  if (!is_known_topic(leaf)) return false;
  cell = t.substr(prefix.size(), a - prefix.size());
  robot = t.substr(a + 1, b - a - 1);
  return !cell.empty() && !robot.empty();
}

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

template <class T>
class Reader : public fdds::DataReaderListener {
 public:
  std::function<void(const T&)> on_sample;
  std::function<void(int)> on_matched;  // current number of matched writers

  void on_data_available(fdds::DataReader* r) override {
    fdds::SampleInfo info;
    while (r->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data && on_sample) on_sample(sample_);
    }
  }
  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& s) override {
    if (on_matched) on_matched(s.current_count);
  }

 private:
  T sample_;  // reused: no allocation per sample once its sequences have grown
};

}  // namespace

struct DdsSource::Impl : public fdds::DomainParticipantListener {
  struct Robot {
    std::string cell, name;
    Reader<msg::CellState> state;
    Reader<msg::IoState> io;
    Reader<msg::MessageWindow> messages;
    Reader<msg::PluginsState> plugins;
    Reader<msg::BaseCalibration> calibration;
    Reader<msg::DatalistChange> datalists;
    Reader<msg::CellConfig> config;
    Reader<msg::ProgramText> program;
    Reader<msg::CommandReply> reply;
    fdds::DataWriter* request = nullptr;
    std::mutex mutex;  // guards the accumulated documents below (listener threads)
    std::map<int, std::string> calibrations;  // per base number, JSON object
    std::deque<std::string> datalist_changes;
    std::string program_key;
    std::atomic<bool> program_from_cell{false};  // the cell publishes its program text
    // Presence: writers of the state topic matched, and state samples keep coming (a killed
    // cell stays matched until its participant lease expires; its silence shows it at once).
    std::atomic<int> state_writers{0};
    std::atomic<bool> state_matched_once{false};  // before that, presence follows the samples
    std::atomic<std::int64_t> last_state_ns{0};   // steady clock; 0 = no sample since matching
    bool shown_online = false;                    // worker thread only
    bool shown_known = false;                     // worker thread only
  };

  struct Pending {
    std::function<void(CommandReply)> done;
    std::chrono::steady_clock::time_point deadline;
  };

  DashboardModel& model;
  DdsSourceOptions opt;
  fdds::DomainParticipant* participant = nullptr;
  fdds::Subscriber* subscriber = nullptr;
  fdds::Publisher* publisher = nullptr;
  std::string client_id;

  fdds::TypeSupport t_state{new msg::CellStatePubSubType()};
  fdds::TypeSupport t_io{new msg::IoStatePubSubType()};
  fdds::TypeSupport t_messages{new msg::MessageWindowPubSubType()};
  fdds::TypeSupport t_plugins{new msg::PluginsStatePubSubType()};
  fdds::TypeSupport t_calibration{new msg::BaseCalibrationPubSubType()};
  fdds::TypeSupport t_datalists{new msg::DatalistChangePubSubType()};
  fdds::TypeSupport t_config{new msg::CellConfigPubSubType()};
  fdds::TypeSupport t_program{new msg::ProgramTextPubSubType()};
  fdds::TypeSupport t_request{new msg::CommandRequestPubSubType()};
  fdds::TypeSupport t_reply{new msg::CommandReplyPubSubType()};

  std::mutex mutex;  // robots, to_create, quit
  std::condition_variable cv;
  std::map<std::pair<std::string, std::string>, std::unique_ptr<Robot>> robots;
  std::deque<std::pair<std::string, std::string>> to_create;
  std::set<std::pair<std::string, std::string>> known;  // queued or created
  bool quit = false;
  std::thread worker;

  std::mutex pending_mutex;
  std::map<uint64_t, Pending> pending;
  std::atomic<uint64_t> next_request{1};
  std::atomic<bool> commands_possible{true};

  std::map<std::string, std::filesystem::path> sources;  // upper-case module name -> file

  Impl(DashboardModel& m, DdsSourceOptions o) : model(m), opt(std::move(o)) {
    std::random_device rd;
    std::ostringstream id;
    id << "dashboard-" << ::getpid() << "-" << std::hex << rd();
    client_id = id.str();
  }

  // Discovery (Fast DDS thread): remember robots to subscribe to; entities are created by the
  // worker, never inside the callback.
  void on_publisher_discovery(fdds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) return;
    std::string cell, robot;
    if (!parse_topic(info.info.topicName().to_string(), cell, robot)) return;
    if (!opt.cell_filter.empty() && cell != opt.cell_filter) return;
    std::lock_guard lock(mutex);
    // Every writer of the robot (state, io, ... and writers that come back) is announced: the
    // robot is queued once, ever; its readers then follow the writers by matching.
    if (!known.insert(std::make_pair(cell, robot)).second) return;
    to_create.emplace_back(cell, robot);
    cv.notify_all();
  }

  void index_sources() {
    if (opt.programs_dir.empty()) return;
    std::error_code ec;
    for (auto it = std::filesystem::recursive_directory_iterator(opt.programs_dir, ec);
         !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
      if (!it->is_regular_file()) continue;
      if (upper(it->path().extension().string()) != ".SRC") continue;
      sources.emplace(upper(it->path().stem().string()), it->path());
    }
    if (ec) {
      std::cerr << "krcell dashboard: cannot read --programs " << opt.programs_dir << ": "
                << ec.message() << "\n";
    }
  }

  // --programs fallback for cells that do not publish their program text.
  void publish_program(Robot& r, const msg::CellState& s) {
    if (sources.empty() || r.program_from_cell.load(std::memory_order_relaxed)) return;
    std::vector<std::string> modules{s.main_run().module_name()};
    for (const msg::StackFrame& f : s.call_stack()) modules.push_back(f.module_name());
    std::sort(modules.begin(), modules.end());
    modules.erase(std::unique(modules.begin(), modules.end()), modules.end());
    std::string key;
    for (const std::string& m : modules) key += m + ";";
    {
      std::lock_guard lock(r.mutex);
      if (key == r.program_key) return;
      r.program_key = key;
    }
    JsonWriter w;
    w.begin_object().key("modules").begin_array();
    for (const std::string& m : modules) {
      auto it = sources.find(upper(m));
      if (it == sources.end()) continue;
      std::ifstream in(it->second, std::ios::binary);
      std::ostringstream text;
      text << in.rdbuf();
      w.begin_object().field("name", m).field("file", it->second.string());
      w.field("text", text.str()).end_object();
    }
    w.end_array().end_object();
    model.publish(r.cell, r.name, "program", w.str());
  }

  template <class T>
  bool add_reader(Robot& r, fdds::TypeSupport& type, const std::string& leaf,
                  krcell::dds::TopicKind kind, Reader<T>& listener) {
    const std::string name = krcell::dds::topic_name(r.cell, r.name, leaf);
    fdds::Topic* topic =
        participant->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (topic == nullptr) {
      std::cerr << "krcell dashboard: cannot create topic " << name << "\n";
      return false;
    }
    fdds::DataReader* reader = subscriber->create_datareader(
        topic, krcell::dds::reader_qos(kind), &listener,
        fdds::StatusMask::data_available() << fdds::StatusMask::subscription_matched());
    if (reader == nullptr) {
      std::cerr << "krcell dashboard: cannot subscribe to " << name << "\n";
      return false;
    }
    return true;
  }

  void create_robot(const std::string& cell, const std::string& name) {
    auto owned = std::make_unique<Robot>();
    Robot& r = *owned;
    r.cell = cell;
    r.name = name;
    r.state.on_sample = [this, &r](const msg::CellState& s) {
      r.last_state_ns.store(steady_ns(), std::memory_order_relaxed);
      model.publish(r.cell, r.name, "state", state_json(s));
      publish_program(r, s);
    };
    r.state.on_matched = [this, &r](int count) {
      const int before = r.state_writers.exchange(count);
      if (count > 0) r.state_matched_once.store(true);
      // A new writer (a cell back, or a second one): its first sample is awaited afresh.
      if (count > before) r.last_state_ns.store(0, std::memory_order_relaxed);
      cv.notify_all();  // the worker updates the presence
    };
    r.io.on_sample = [this, &r](const msg::IoState& s) {
      model.publish(r.cell, r.name, "io", io_json(s));
    };
    r.messages.on_sample = [this, &r](const msg::MessageWindow& s) {
      model.publish(r.cell, r.name, "messages", messages_json(s));
    };
    r.plugins.on_sample = [this, &r](const msg::PluginsState& s) {
      model.publish(r.cell, r.name, "plugins", plugins_json(s));
    };
    r.calibration.on_sample = [this, &r](const msg::BaseCalibration& s) {
      // The annotated image is served when the dashboard can read it (same host or shared
      // folder); only the paths the cell published are served.
      std::string url;
      std::error_code ec;
      if (!s.image_path().empty() && std::filesystem::is_regular_file(s.image_path(), ec)) {
        url = "/files/calibration/" + r.cell + "/" + r.name + "/" +
              std::to_string(s.base_number()) +
              std::filesystem::path(s.image_path()).extension().string();
        model.set_file(url, s.image_path());
      }
      std::string doc = R"({"bases":[)";
      {
        std::lock_guard lock(r.mutex);
        r.calibrations[s.base_number()] = calibration_entry_json(s, url);
        bool first = true;
        for (const auto& [n, text] : r.calibrations) {
          if (!first) doc += ',';
          first = false;
          doc += text;
        }
      }
      doc += "]}";
      model.publish(r.cell, r.name, "calibration", doc);
    };
    r.datalists.on_sample = [this, &r](const msg::DatalistChange& s) {
      std::string doc = R"({"changes":[)";
      {
        std::lock_guard lock(r.mutex);
        r.datalist_changes.push_back(datalist_entry_json(s));
        while (r.datalist_changes.size() > 50) r.datalist_changes.pop_front();
        for (std::size_t i = 0; i < r.datalist_changes.size(); ++i) {
          if (i) doc += ',';
          doc += r.datalist_changes[i];
        }
      }
      doc += "]}";
      model.publish(r.cell, r.name, "datalists", doc);
    };
    r.config.on_sample = [this, &r](const msg::CellConfig& s) {
      model.publish(r.cell, r.name, "config", config_json(s));
    };
    r.program.on_sample = [this, &r](const msg::ProgramText& s) {
      r.program_from_cell.store(true, std::memory_order_relaxed);
      model.publish(r.cell, r.name, "program", program_json(s));
    };
    r.reply.on_sample = [this](const msg::CommandReply& s) { on_reply(s); };

    using krcell::dds::TopicKind;
    // The command writer and the robot's entry first: the readers' first sample makes the
    // robot known to the dashboard, and a command sent then must find it (submit()). The
    // entry is only removed by stop() after this worker thread has ended.
    const std::string req_name = krcell::dds::topic_name(cell, name, "command/request");
    fdds::Topic* req_topic =
        participant->create_topic(req_name, t_request.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (req_topic != nullptr) {
      r.request = publisher->create_datawriter(req_topic,
                                               krcell::dds::writer_qos(TopicKind::CommandRequest),
                                               nullptr, fdds::StatusMask::none());
    }
    if (r.request == nullptr) {
      std::cerr << "krcell dashboard: cannot write " << req_name
                << " (no operator permission?): commands disabled\n";
      if (commands_possible.exchange(false)) {
        model.set_operator(false, model.identity() + " (no command permission on DDS)");
      }
    }
    {
      std::lock_guard lock(mutex);
      robots[{cell, name}] = std::move(owned);
    }
    // The replies before the state: the state's first sample may bring the first command.
    bool ok = add_reader(r, t_reply, "command/reply", TopicKind::CommandReply, r.reply);
    ok = add_reader(r, t_state, "state", TopicKind::State, r.state) && ok;
    ok = add_reader(r, t_io, "io", TopicKind::Io, r.io) && ok;
    ok = add_reader(r, t_messages, "messages", TopicKind::Messages, r.messages) && ok;
    ok = add_reader(r, t_plugins, "plugins", TopicKind::Plugins, r.plugins) && ok;
    ok = add_reader(r, t_calibration, "calibration", TopicKind::Calibration, r.calibration) && ok;
    ok = add_reader(r, t_datalists, "datalists", TopicKind::Datalists, r.datalists) && ok;
    ok = add_reader(r, t_config, "config", TopicKind::Config, r.config) && ok;
    ok = add_reader(r, t_program, "program", TopicKind::Program, r.program) && ok;
    if (!ok) std::cerr << "krcell dashboard: " << cell << "/" << name << " partly subscribed\n";
  }

  void on_reply(const msg::CommandReply& s) {
    if (s.client_id() != client_id) return;  // another client's reply
    std::function<void(CommandReply)> done;
    {
      std::lock_guard lock(pending_mutex);
      auto it = pending.find(s.request_id());
      if (it == pending.end()) return;  // timed out already, or an old reply
      done = std::move(it->second.done);
      pending.erase(it);
    }
    std::string text = result_name(s.code());
    if (!s.text().empty()) text = s.code() == msg::RESULT_OK ? s.text() : text + ": " + s.text();
    done(CommandReply{static_cast<int>(s.code()), text});
  }

  void expire_pending() {
    const auto now = std::chrono::steady_clock::now();
    std::vector<std::function<void(CommandReply)>> expired;
    {
      std::lock_guard lock(pending_mutex);
      for (auto it = pending.begin(); it != pending.end();) {
        if (it->second.deadline <= now) {
          expired.push_back(std::move(it->second.done));
          it = pending.erase(it);
        } else {
          ++it;
        }
      }
    }
    for (auto& d : expired) d({CommandReply::kTimeout, "no reply from the cell in time"});
  }

  static std::int64_t steady_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }

  // Worker thread: a robot is online while a writer of its state topic is matched and, once a
  // sample came, samples keep coming at least every stale_after_s. Only changes are published.
  void update_presence() {
    std::vector<Robot*> all;
    {
      std::lock_guard lock(mutex);
      for (auto& [key, r] : robots) all.push_back(r.get());
    }
    const std::int64_t now = steady_ns();
    const auto stale_ns = static_cast<std::int64_t>(opt.stale_after_s * 1e9);
    for (Robot* r : all) {
      if (!r->state_matched_once.load()) continue;
      const std::int64_t last = r->last_state_ns.load(std::memory_order_relaxed);
      const bool silent = last != 0 && now - last > stale_ns;
      const bool online = r->state_writers.load() > 0 && !silent;
      if (r->shown_known && online == r->shown_online) continue;
      // A sample published the robot online by itself (DashboardModel::publish); set_online
      // below repeats that harmlessly.
      r->shown_known = true;
      r->shown_online = online;
      model.set_online(r->cell, r->name, online);
    }
  }

  void run_worker() {
    std::unique_lock lock(mutex);
    while (!quit) {
      cv.wait_for(lock, std::chrono::milliseconds(50),
                  [this] { return quit || !to_create.empty(); });
      while (!quit && !to_create.empty()) {
        const auto key = to_create.front();
        to_create.pop_front();
        lock.unlock();
        create_robot(key.first, key.second);
        lock.lock();
      }
      lock.unlock();
      expire_pending();
      update_presence();
      lock.lock();
    }
  }
};

DdsSource::DdsSource(DashboardModel& model, DdsSourceOptions options)
    : impl_(std::make_unique<Impl>(model, std::move(options))) {}

DdsSource::~DdsSource() {
  stop();
}

void DdsSource::start() {
  Impl& d = *impl_;
  krcell::dds::ParticipantOptions po;
  po.name = "krcell-dashboard";
  po.domain_id = d.opt.domain;
  po.discovery_server = d.opt.discovery_server;
  po.super_client = !d.opt.discovery_server.empty();  // discovers cells by topic name
  po.security_dir = d.opt.security_dir;
  po.identity = d.opt.security_identity;
  po.localhost_only = d.opt.localhost_only;
  po.qos_profile_file = d.opt.profile_xml;
  d.index_sources();
  d.participant = krcell::dds::create_participant(po, &d);  // throws DdsError
  for (fdds::TypeSupport* t :
       {&d.t_state, &d.t_io, &d.t_messages, &d.t_plugins, &d.t_calibration, &d.t_datalists,
        &d.t_config, &d.t_program, &d.t_request, &d.t_reply}) {
    if (t->register_type(d.participant) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("dashboard: cannot register DDS type " + t->get_type_name());
    }
  }
  d.subscriber = d.participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  d.publisher = d.participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  if (d.subscriber == nullptr || d.publisher == nullptr) {
    throw std::runtime_error("dashboard: cannot create the DDS subscriber/publisher");
  }
  d.worker = std::thread([&d] { d.run_worker(); });
}

void DdsSource::stop() {
  Impl& d = *impl_;
  {
    std::lock_guard lock(d.mutex);
    if (d.quit && !d.worker.joinable() && d.participant == nullptr) return;
    d.quit = true;
  }
  d.cv.notify_all();
  if (d.worker.joinable()) d.worker.join();
  if (d.participant != nullptr) {
    krcell::dds::delete_participant(d.participant);  // deletes readers: no more callbacks
    d.participant = nullptr;
  }
  std::map<uint64_t, Impl::Pending> left;
  {
    std::lock_guard lock(d.pending_mutex);
    left.swap(d.pending);
  }
  for (auto& [id, p] : left) p.done({CommandReply::kTimeout, "dashboard shutting down"});
  std::lock_guard lock(d.mutex);
  d.robots.clear();
}

bool DdsSource::commands_possible() const {
  return impl_->commands_possible.load();
}

void DdsSource::submit(const Command& command, std::function<void(CommandReply)> done) {
  Impl& d = *impl_;
  fdds::DataWriter* writer = nullptr;
  {
    std::lock_guard lock(d.mutex);
    auto it = d.robots.find({command.cell, command.robot});
    if (it == d.robots.end()) {
      return done({CommandReply::kRefusedUnknown,
                   "no robot " + command.cell + "/" + command.robot + " on the DDS domain"});
    }
    writer = it->second->request;
  }
  if (writer == nullptr) {
    return done({CommandReply::kRefusedPermission, "no command writer (DDS permissions)"});
  }
  fdds::PublicationMatchedStatus matched;
  writer->get_publication_matched_status(matched);
  if (matched.current_count == 0) {
    return done({CommandReply::kRefusedUnknown, "the cell does not take commands (offline?)"});
  }
  std::string error;
  const auto args = JsonValue::parse(command.args_json, error);
  if (!args) return done({CommandReply::kRefusedBadArgs, "bad arguments: " + error});
  msg::CommandRequest req;
  req.client_id(d.client_id);
  const uint64_t id = d.next_request.fetch_add(1);
  req.request_id(id);
  if (command.name == "start") {
    req.kind(msg::CMD_START);
  } else if (command.name == "stop") {
    req.kind(msg::CMD_STOP);
  } else if (command.name == "reset") {
    req.kind(msg::CMD_RESET);
  } else if (command.name == "override") {
    req.kind(msg::CMD_SET_OVERRIDE);
    req.real_value(args->find("percent")->as_number());
  } else if (command.name == "ack") {
    req.kind(msg::CMD_ACKNOWLEDGE);
    req.number(static_cast<int64_t>(args->find("message")->as_number()));
  } else if (command.name == "answer") {
    req.kind(msg::CMD_DIALOG_ANSWER);
    req.number(static_cast<int64_t>(args->find("message")->as_number()));
    req.value(std::to_string(static_cast<int>(args->find("key")->as_number())));
  } else {
    return done({CommandReply::kRefusedUnknown, "unknown command '" + command.name + "'"});
  }
  {
    std::lock_guard lock(d.pending_mutex);
    d.pending[id] = {std::move(done),
                     std::chrono::steady_clock::now() +
                         std::chrono::milliseconds(static_cast<long>(d.opt.reply_timeout_s * 1e3))};
  }
  if (!writer->write(&req)) {
    std::function<void(CommandReply)> failed;
    {
      std::lock_guard lock(d.pending_mutex);
      auto it = d.pending.find(id);
      if (it != d.pending.end()) {
        failed = std::move(it->second.done);
        d.pending.erase(it);
      }
    }
    if (failed) failed({CommandReply::kFailed, "DDS write of the command request failed"});
  }
}

}  // namespace krcell::dashboard
