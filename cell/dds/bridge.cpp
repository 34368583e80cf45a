#include "bridge.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <pthread.h>
#include <sched.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <thread>

#include "convert.h"
#include "krcellPubSubTypes.h"
#include "qos.h"
#include "ros2_mirrorsPubSubTypes.h"
#include "spsc.h"

namespace krcell::dds {

namespace fdds = eprosima::fastdds::dds;
namespace m = krcell::msg;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;

namespace {

bool name_char(char ch) {
  return (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') ||
         ch == '_' || ch == '$';
}

// A KRL name: letter, '_' or '$' first, then letters, digits, '_' or '$'.
bool krl_name(std::string_view s) {
  if (s.empty() || s.size() > 24 || (s[0] >= '0' && s[0] <= '9')) return false;
  for (char ch : s)
    if (!name_char(ch)) return false;
  return true;
}

// A program reference: KRL name, optionally with a path below the robot root (a/b/NAME).
bool program_name(std::string_view s) {
  if (s.empty() || s.front() == '/' || s.back() == '/') return false;
  std::size_t start = 0;
  while (start <= s.size()) {
    std::size_t end = s.find('/', start);
    if (end == std::string_view::npos) end = s.size();
    const std::string_view part = s.substr(start, end - start);
    if (part.empty() || part == "." || part == "..") return false;
    for (char ch : part)
      if (!name_char(ch) && ch != '.' && ch != '-') return false;
    start = end + 1;
  }
  return true;
}

// A variable reference: NAME, NAME[1,2], NAME.MEMBER, $NAME ... (the controller resolves it).
bool variable_ref(std::string_view s) {
  if (s.empty() || (!name_char(s[0])) || (s[0] >= '0' && s[0] <= '9')) return false;
  int depth = 0;
  for (char ch : s) {
    if (ch == '[')
      ++depth;
    else if (ch == ']') {
      if (--depth < 0) return false;
    } else if (!name_char(ch) && ch != '.' && ch != ',' && ch != '-')
      return false;
  }
  return depth == 0;
}

bool printable(std::string_view s) {
  for (unsigned char ch : s)
    if (ch < 0x20 || ch == 0x7f) return false;
  return true;
}

CommandResult refuse(Result r, std::string_view text) {
  return {r, Text(text)};
}

bool blank(char ch) {
  return ch == ' ' || ch == '\t';
}

// A decimal number (strtod syntax, finite) filling the whole of s apart from blanks.
bool parse_number(std::string_view s, double& v) noexcept {
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  if (s.empty() || s.size() > 63) return false;
  char buf[64];
  std::memcpy(buf, s.data(), s.size());
  buf[s.size()] = '\0';
  char* end = nullptr;
  v = std::strtod(buf, &end);
  return end == buf + s.size() && std::isfinite(v);
}

// Soft key number "1".."7" of CMD_DIALOG_ANSWER; 0 if malformed.
int softkey_number(std::string_view s) noexcept {
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return s.size() == 1 && s[0] >= '1' && s[0] <= '7' ? s[0] - '0' : 0;
}

}  // namespace

bool parse_hotedit_value(std::string_view value, Name& system, Frame& offset) noexcept {
  while (!value.empty() && blank(value.front())) value.remove_prefix(1);
  std::size_t sp = 0;
  while (sp < value.size() && !blank(value[sp])) ++sp;
  const std::string_view sys = value.substr(0, sp);
  char up[8] = {};
  if (sys.empty() || sys.size() > 5) return false;
  for (std::size_t i = 0; i < sys.size(); ++i)
    up[i] = (sys[i] >= 'a' && sys[i] <= 'z') ? static_cast<char>(sys[i] - 'a' + 'A') : sys[i];
  const std::string_view u(up, sys.size());
  if (u != "BASE" && u != "TCP" && u != "WORLD" && u != "TTS") return false;
  std::string_view rest = value.substr(sp);
  double v[6] = {0, 0, 0, 0, 0, 0};
  for (int k = 0; k < 6; ++k) {
    const std::size_t comma = rest.find(',');
    if (!parse_number(rest.substr(0, comma), v[k])) return false;
    if (comma == std::string_view::npos) break;  // missing trailing values are 0
    if (k == 5) return false;                    // more than six values
    rest = rest.substr(comma + 1);
  }
  system = u;
  offset = Frame{v[0], v[1], v[2], v[3], v[4], v[5]};
  return true;
}

CommandResult CommandHandler::hotedit(std::string_view, std::string_view, const Frame&) {
  return {Result::NotSupported, Text("hotedit: not available in this cell")};
}
CommandResult CommandHandler::hotedit_undo(std::string_view) {
  return {Result::NotSupported, Text("hotedit_undo: not available in this cell")};
}
CommandResult CommandHandler::hotedit_save() {
  return {Result::NotSupported, Text("hotedit_save: not available in this cell")};
}
CommandResult CommandHandler::dialog_answer(std::uint32_t, int) {
  return {Result::NotSupported, Text("dialog_answer: not available in this cell")};
}

CommandResult check_command(const Command& c, Mode mode, bool ack_pending,
                            std::uint32_t input_count) noexcept {
  switch (c.kind) {
    case CommandKind::SelectProgram:
      if (!program_name(c.name.view()))
        return refuse(Result::InvalidArgument, "select_program: name must be a program name");
      break;
    case CommandKind::Start:
      if (mode != Mode::EX)
        return refuse(Result::RefusedMode, "start: remote start is only accepted in #EX");
      break;
    case CommandKind::Stop:
    case CommandKind::Reset:
    case CommandKind::Cancel:
      break;
    case CommandKind::SetOverride:
      if (!std::isfinite(c.real_value) || c.real_value < 0.0 || c.real_value > 100.0)
        return refuse(Result::InvalidArgument, "set_override: real_value must be 0..100");
      break;
    case CommandKind::Acknowledge:
      if (c.number < 0 || c.number > 0xffffffffLL)
        return refuse(Result::InvalidArgument, "acknowledge: number must be a message id >= 0");
      break;
    case CommandKind::BlockSelection:
      if (!krl_name(c.name.view()))
        return refuse(Result::InvalidArgument, "block_selection: name must be a module name");
      if (c.number < 1 || c.number > 0x7fffffffLL)
        return refuse(Result::InvalidArgument, "block_selection: number must be a line >= 1");
      break;
    case CommandKind::WriteVariable:
      if (!variable_ref(c.name.view()))
        return refuse(Result::InvalidArgument, "write_variable: name must be a variable");
      if (c.value.empty() || !printable(c.value.view()))
        return refuse(Result::InvalidArgument, "write_variable: value must be a KRL literal");
      break;
    case CommandKind::SetSimInput: {
      const std::int64_t limit = input_count == 0 ? 4096 : input_count;
      if (c.number < 1 || c.number > limit)
        return refuse(Result::InvalidArgument, "set_sim_input: number must be an $IN index");
      break;
    }
    case CommandKind::CalibrateBase:
      if (c.number < 1 || c.number > 32)
        return refuse(Result::InvalidArgument, "calibrate_base: number must be 1..32");
      break;
    case CommandKind::HotEdit: {
      Name system;
      Frame offset;
      if (!variable_ref(c.name.view()))
        return refuse(Result::InvalidArgument, "hotedit: name must be a point (variable)");
      if (!parse_hotedit_value(c.value.view(), system, offset))
        return refuse(Result::InvalidArgument,
                      "hotedit: value must be \"BASE|TCP|WORLD|TTS X,Y,Z,A,B,C\" (mm, deg)");
      break;
    }
    case CommandKind::HotEditUndo:
      if (!c.name.empty() && !variable_ref(c.name.view()))
        return refuse(Result::InvalidArgument, "hotedit_undo: name must be a point or empty");
      break;
    case CommandKind::HotEditSave:
      break;
    case CommandKind::DialogAnswer:
      if (c.number < 1 || c.number > 0x7fffffffLL)
        return refuse(Result::InvalidArgument, "dialog_answer: number must be a message id >= 1");
      if (softkey_number(c.value.view()) == 0)
        return refuse(Result::InvalidArgument, "dialog_answer: value must be a soft key 1..7");
      break;
    default:
      return refuse(Result::UnknownCommand, "unknown command kind");
  }
  if (is_moving(c.kind) && ack_pending)
    return refuse(Result::RefusedAckPending, "refused while an acknowledgement message is pending");
  return {Result::Ok, {}};
}

namespace {

using ClientId = FixedString<63>;

struct PendingCommand {
  ClientId client_id;
  std::uint64_t request_id = 0;
  std::uint32_t raw_kind = 0;
  bool malformed = false;  // a string did not fit: rejected without reaching the controller
  Command command;
};

struct PendingReply {
  ClientId client_id;
  std::uint64_t request_id = 0;
  std::uint32_t raw_kind = 0;
  Result code = Result::Ok;
  Text text;
};

struct StateSlot {
  CellSnapshot state;
  IoSnapshot io;
  bool ack_pending = false;
};

template <typename PubSub>
struct Channel {
  fdds::TypeSupport type{new PubSub()};
  fdds::Topic* topic = nullptr;
  fdds::DataWriter* writer = nullptr;
};

}  // namespace

struct Bridge::Impl : public fdds::DataReaderListener {
  BridgeConfig cfg;
  fdds::DomainParticipant* participant = nullptr;
  fdds::Publisher* publisher = nullptr;
  fdds::Subscriber* subscriber = nullptr;

  Channel<m::CellStatePubSubType> state;
  Channel<m::IoStatePubSubType> io;
  Channel<m::MessageWindowPubSubType> messages;
  Channel<m::PluginsStatePubSubType> plugins;
  Channel<m::BaseCalibrationPubSubType> calibration;
  Channel<m::DatalistChangePubSubType> datalists;
  Channel<m::CellConfigPubSubType> config;
  Channel<m::ProgramTextPubSubType> program;
  std::uint64_t program_seq = 0;  // under config_mutex
  Channel<m::CommandReplyPubSubType> reply;
  Channel<sensor_msgs::msg::dds_::JointState_PubSubType> joints;
  Channel<geometry_msgs::msg::dds_::PoseStamped_PubSubType> pose;
  fdds::TypeSupport request_type{new m::CommandRequestPubSubType()};
  fdds::Topic* request_topic = nullptr;
  fdds::DataReader* request_reader = nullptr;

  // Tick -> publisher thread.
  TripleBuffer<StateSlot> state_buf;
  TripleBuffer<MessageList> messages_buf;
  TripleBuffer<PluginHealthList> plugins_buf;
  SpscRing<Calibration> calib_ring;
  SpscRing<DatalistChange> datalist_ring;
  SpscRing<PendingReply> reply_ring;
  Wakeup wake;
  // DDS threads -> tick (producers serialised by request_mutex; the tick never locks).
  SpscRing<PendingCommand> command_ring;
  std::mutex request_mutex;
  std::mutex config_mutex;  // publish_config callers

  // Deferred commands waiting for Bridge::complete (tick thread only).
  std::array<PendingReply, kCommandKindCount> deferred{};
  std::array<bool, kCommandKindCount> deferred_waiting{};

  // Tick-side view of the last published state (read by poll_commands on the same thread).
  Mode last_mode = Mode::T1;
  bool last_ack_pending = false;
  std::uint32_t last_input_count = 0;

  std::atomic<bool> running{true};
  bool realtime = false;
  std::thread thread;

  struct Counters {
    std::atomic<std::uint64_t> states{0}, received{0}, executed{0}, refused{0}, busy{0},
        events_dropped{0}, replies_dropped{0}, write_errors{0};
  } counters;

  explicit Impl(const BridgeConfig& c)
      : cfg(c),
        calib_ring(32),
        datalist_ring(c.event_queue),
        reply_ring(c.command_queue * 2),
        command_ring(c.command_queue) {}

  template <typename PubSub>
  void make_writer(Channel<PubSub>& ch, const std::string& name, TopicKind kind) {
    fdds::DataWriterQos qos = writer_qos(kind);
    const std::string profile = std::string("krcell_") + profile_name(kind) + "_writer";
    if (!cfg.participant.qos_profile_file.empty() &&  // the XML profile file replaces the built-in
        publisher->get_datawriter_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK)
      throw DdsError("profile " + profile + " missing in " + cfg.participant.qos_profile_file);
    register_type(participant, ch.type);
    ch.topic = participant->create_topic(name, ch.type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (ch.topic == nullptr) throw DdsError("cannot create topic " + name);
    ch.writer = publisher->create_datawriter(ch.topic, qos);
    if (ch.writer == nullptr)
      throw DdsError("cannot create writer on " + name +
                     (cfg.participant.security_dir.empty() ? "" : " (not permitted?)"));
  }

  fdds::DataReaderQos request_qos() {
    fdds::DataReaderQos qos = reader_qos(TopicKind::CommandRequest);
    const char* profile = "krcell_command_request_reader";
    if (!cfg.participant.qos_profile_file.empty() &&
        subscriber->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK)
      throw DdsError(std::string("profile ") + profile + " missing in " +
                     cfg.participant.qos_profile_file);
    return qos;
  }

  void create() {
    participant = create_participant(cfg.participant);
    publisher = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (publisher == nullptr || subscriber == nullptr)
      throw DdsError("cannot create publisher/subscriber");
    const std::string& c = cfg.cell;
    const std::string& r = cfg.robot;
    make_writer(state, topic_name(c, r, "state"), TopicKind::State);
    make_writer(io, topic_name(c, r, "io"), TopicKind::Io);
    make_writer(messages, topic_name(c, r, "messages"), TopicKind::Messages);
    make_writer(plugins, topic_name(c, r, "plugins"), TopicKind::Plugins);
    make_writer(calibration, topic_name(c, r, "calibration"), TopicKind::Calibration);
    make_writer(datalists, topic_name(c, r, "datalists"), TopicKind::Datalists);
    make_writer(config, topic_name(c, r, "config"), TopicKind::Config);
    make_writer(program, topic_name(c, r, "program"), TopicKind::Program);
    make_writer(reply, topic_name(c, r, "command/reply"), TopicKind::CommandReply);
    if (cfg.ros2_mirrors) {
      make_writer(joints, ros_topic_name(c, r, "joint_states"), TopicKind::Ros2);
      make_writer(pose, ros_topic_name(c, r, "tcp_pose"), TopicKind::Ros2);
    }
    register_type(participant, request_type);
    const std::string req = topic_name(c, r, "command/request");
    request_topic =
        participant->create_topic(req, request_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (request_topic == nullptr) throw DdsError("cannot create topic " + req);
    request_reader = subscriber->create_datareader(request_topic, request_qos(), this,
                                                   fdds::StatusMask::data_available());
    if (request_reader == nullptr) throw DdsError("cannot create reader on " + req);
  }

  template <typename PubSub, typename Sample>
  void write(Channel<PubSub>& ch, Sample& s) {
    if (ch.writer == nullptr) return;
    if (!ch.writer->write(&s)) counters.write_errors.fetch_add(1);
  }

  // Fast DDS thread: queue requests for the tick.
  void on_data_available(fdds::DataReader* reader) override {
    m::CommandRequest req;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&req, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      counters.received.fetch_add(1);
      PendingCommand p;
      p.client_id = req.client_id();
      p.request_id = req.request_id();
      p.raw_kind = static_cast<std::uint32_t>(req.kind());
      p.malformed = req.client_id().size() > ClientId::capacity() ||
                    req.name().size() > Name::capacity() || req.value().size() > Text::capacity();
      p.command.kind = static_cast<CommandKind>(p.raw_kind < kCommandKindCount ? p.raw_kind : 0);
      p.command.name = req.name();
      p.command.value = req.value();
      p.command.number = req.number();
      p.command.real_value = req.real_value();
      p.command.flag = req.flag();
      bool queued;
      {
        std::lock_guard<std::mutex> lock(request_mutex);
        queued = command_ring.push(p);
      }
      if (!queued) {
        counters.busy.fetch_add(1);
        m::CommandReply rep;
        rep.client_id(req.client_id());
        rep.request_id(req.request_id());
        rep.kind(req.kind());
        rep.code(m::RESULT_BUSY);
        rep.text("command queue full");
        write(reply, rep);
      }
    }
  }

  void run() {
    m::CellState state_msg;
    m::IoState io_msg;
    m::MessageWindow messages_msg;
    m::PluginsState plugins_msg;
    m::BaseCalibration calib_msg;
    m::DatalistChange datalist_msg;
    m::CommandReply reply_msg;
    sensor_msgs::msg::dds_::JointState_ joints_msg;
    geometry_msgs::msg::dds_::PoseStamped_ pose_msg;
    for (auto* s : {&state_msg.cell(), &io_msg.cell(), &messages_msg.cell(), &plugins_msg.cell(),
                    &calib_msg.cell(), &datalist_msg.cell()})
      *s = cfg.cell;
    for (auto* s : {&state_msg.robot(), &io_msg.robot(), &messages_msg.robot(),
                    &plugins_msg.robot(), &calib_msg.robot(), &datalist_msg.robot()})
      *s = cfg.robot;
    std::uint64_t messages_seq = 0, plugins_seq = 0, datalist_seq = 0;
    const auto period =
        cfg.publish_rate_hz > 0
            ? std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / cfg.publish_rate_hz))
            : std::chrono::nanoseconds(0);
    auto next_due = std::chrono::steady_clock::now();
    Calibration calib;
    DatalistChange change;
    PendingReply rep;
    while (running.load(std::memory_order_acquire)) {
      const std::uint32_t seen = wake.value();
      auto now = std::chrono::steady_clock::now();
      if (now >= next_due) {
        if (const StateSlot* s = state_buf.read()) {
          // The state first (the latency-critical sample), then the rest of the tick.
          to_msg(s->state, s->ack_pending, state_msg);
          write(state, state_msg);
          to_msg(s->io, io_msg);
          io_msg.seq(s->state.seq);
          io_msg.robot_time_s(s->state.robot_time_s);
          write(io, io_msg);
          if (cfg.ros2_mirrors) {
            to_joint_state(s->state, joints_msg);
            to_tcp_pose(s->state, pose_msg);
            write(joints, joints_msg);
            write(pose, pose_msg);
          }
          counters.states.fetch_add(1);
          next_due = now + period;
        }
      }
      if (const MessageList* l = messages_buf.read()) {
        to_msg(*l, messages_msg);
        messages_msg.seq(++messages_seq);
        write(messages, messages_msg);
      }
      if (const PluginHealthList* l = plugins_buf.read()) {
        to_msg(*l, plugins_msg);
        plugins_msg.seq(++plugins_seq);
        write(plugins, plugins_msg);
      }
      while (calib_ring.pop(calib)) {
        to_msg(calib, calib_msg);
        write(calibration, calib_msg);
      }
      while (datalist_ring.pop(change)) {
        to_msg(change, datalist_msg);
        if (change.seq == 0) datalist_msg.seq(++datalist_seq);
        write(datalists, datalist_msg);
      }
      while (reply_ring.pop(rep)) {
        reply_msg.client_id(rep.client_id.str());
        reply_msg.request_id(rep.request_id);
        reply_msg.kind(static_cast<m::CommandKind>(rep.raw_kind));
        reply_msg.code(static_cast<m::ResultCode>(rep.code));
        reply_msg.text(rep.text.str());
        write(reply, reply_msg);
      }
      now = std::chrono::steady_clock::now();
      auto timeout = std::chrono::nanoseconds(std::chrono::milliseconds(200));
      if (period.count() > 0 && next_due > now)
        timeout = std::min<std::chrono::nanoseconds>(timeout, next_due - now);
      if (wake.value() == seen) wake.wait(seen, timeout);
    }
  }

  void destroy() noexcept {
    running.store(false, std::memory_order_release);
    wake.signal();
    if (thread.joinable()) thread.join();
    if (request_reader != nullptr) request_reader->set_listener(nullptr);
    delete_participant(participant);
    participant = nullptr;
  }
};

Bridge::Bridge(const BridgeConfig& config) : impl_(std::make_unique<Impl>(config)) {
  try {
    impl_->create();
  } catch (...) {
    impl_->destroy();
    throw;
  }
  impl_->thread = std::thread([this] { impl_->run(); });
  if (config.publisher_rt_priority > 0) {
    sched_param sp{};
    sp.sched_priority = config.publisher_rt_priority;
    impl_->realtime = pthread_setschedparam(impl_->thread.native_handle(), SCHED_FIFO, &sp) == 0;
  }
}

Bridge::~Bridge() {
  impl_->destroy();
}

void Bridge::publish(const CellSnapshot& s, const IoSnapshot& io) noexcept {
  Impl& d = *impl_;
  StateSlot& slot = d.state_buf.back();
  slot.state = s;
  if (slot.state.wall_ns == 0) slot.state.wall_ns = wall_now_ns();
  slot.io = io;
  slot.ack_pending = d.last_ack_pending;
  d.state_buf.commit();
  d.last_mode = s.mode;
  d.last_input_count = io.input_count;
  d.wake.signal();
}

void Bridge::publish_messages(const MessageList& l) noexcept {
  impl_->last_ack_pending = l.ack_pending();
  impl_->messages_buf.write(l);
  impl_->wake.signal();
}

void Bridge::publish_plugins(const PluginHealthList& l) noexcept {
  impl_->plugins_buf.write(l);
  impl_->wake.signal();
}

bool Bridge::publish_calibration(const Calibration& c) noexcept {
  if (!impl_->calib_ring.push(c)) {
    impl_->counters.events_dropped.fetch_add(1);
    return false;
  }
  impl_->wake.signal();
  return true;
}

bool Bridge::publish_datalist_change(const DatalistChange& c) noexcept {
  if (!impl_->datalist_ring.push(c)) {
    impl_->counters.events_dropped.fetch_add(1);
    return false;
  }
  impl_->wake.signal();
  return true;
}

int Bridge::poll_commands(CommandHandler& h, int max_commands) noexcept {
  Impl& d = *impl_;
  int n = 0;
  PendingCommand p;
  while (n < max_commands && d.command_ring.pop(p)) {
    ++n;
    CommandResult r;
    if (p.malformed)
      r = {Result::InvalidArgument, Text("argument string too long")};
    else if (p.raw_kind >= kCommandKindCount)
      r = {Result::UnknownCommand, Text("unknown command kind")};
    else
      r = check_command(p.command, d.last_mode, d.last_ack_pending, d.last_input_count);
    if (r.code != Result::Ok) {
      d.counters.refused.fetch_add(1);
    } else {
      d.counters.executed.fetch_add(1);
      const Command& c = p.command;
      switch (c.kind) {
        case CommandKind::SelectProgram:
          r = h.select_program(c.name.view());
          break;
        case CommandKind::Start:
          r = h.start();
          break;
        case CommandKind::Stop:
          r = h.stop();
          break;
        case CommandKind::Reset:
          r = h.reset();
          break;
        case CommandKind::Cancel:
          r = h.cancel();
          break;
        case CommandKind::SetOverride:
          r = h.set_override(c.real_value);
          break;
        case CommandKind::Acknowledge:
          r = h.acknowledge(static_cast<std::uint32_t>(c.number));
          break;
        case CommandKind::BlockSelection:
          r = h.block_selection(c.name.view(), static_cast<std::int32_t>(c.number));
          break;
        case CommandKind::WriteVariable:
          r = h.write_variable(c.name.view(), c.value.view());
          break;
        case CommandKind::SetSimInput:
          r = h.set_sim_input(static_cast<std::uint32_t>(c.number), c.flag);
          break;
        case CommandKind::CalibrateBase:
          r = h.calibrate_base(static_cast<std::int32_t>(c.number));
          break;
        case CommandKind::HotEdit: {
          Name system;
          Frame offset;
          parse_hotedit_value(c.value.view(), system, offset);  // checked above
          r = h.hotedit(c.name.view(), system.view(), offset);
          break;
        }
        case CommandKind::HotEditUndo:
          r = h.hotedit_undo(c.name.view());
          break;
        case CommandKind::HotEditSave:
          r = h.hotedit_save();
          break;
        case CommandKind::DialogAnswer:
          r = h.dialog_answer(static_cast<std::uint32_t>(c.number), softkey_number(c.value.view()));
          break;
      }
    }
    PendingReply rep;
    rep.client_id = p.client_id;
    rep.request_id = p.request_id;
    rep.raw_kind = p.raw_kind;
    rep.code = r.code;
    rep.text = r.text;
    if (r.deferred && p.raw_kind < kCommandKindCount) {
      if (!d.deferred_waiting[p.raw_kind]) {
        d.deferred[p.raw_kind] = rep;
        d.deferred_waiting[p.raw_kind] = true;
        continue;
      }
      rep.code = Result::Busy;  // the handler broke the one-at-a-time rule
      rep.text = "another command of this kind is still running";
    }
    if (!d.reply_ring.push(rep)) d.counters.replies_dropped.fetch_add(1);
  }
  if (n > 0) d.wake.signal();
  return n;
}

bool Bridge::complete(CommandKind kind, const CommandResult& r) noexcept {
  Impl& d = *impl_;
  const auto k = static_cast<std::size_t>(kind);
  if (k >= kCommandKindCount || !d.deferred_waiting[k]) return false;
  d.deferred_waiting[k] = false;
  PendingReply rep = d.deferred[k];
  rep.code = r.code;
  rep.text = r.text;
  if (!d.reply_ring.push(rep)) d.counters.replies_dropped.fetch_add(1);
  d.wake.signal();
  return true;
}

void Bridge::publish_config(const CellConfig& c) {
  Impl& d = *impl_;
  std::lock_guard<std::mutex> lock(d.config_mutex);
  m::CellConfig msg;
  msg.cell(d.cfg.cell);
  msg.robot(d.cfg.robot);
  to_msg(c, msg);
  if (!d.config.writer->write(&msg)) {
    d.counters.write_errors.fetch_add(1);
    throw DdsError("cannot write " + topic_name(d.cfg.cell, d.cfg.robot, "config"));
  }
}

void Bridge::publish_program(const ProgramSource& p) {
  Impl& d = *impl_;
  std::lock_guard<std::mutex> lock(d.config_mutex);
  m::ProgramText msg;
  msg.cell(d.cfg.cell);
  msg.robot(d.cfg.robot);
  msg.seq(++d.program_seq);
  msg.selected_module(p.selected_module);
  msg.modules().resize(p.modules.size());
  for (std::size_t i = 0; i < p.modules.size(); ++i) {
    msg.modules()[i].name(p.modules[i].name);
    msg.modules()[i].file(p.modules[i].file);
    msg.modules()[i].source(p.modules[i].source);
  }
  if (!d.program.writer->write(&msg)) {
    d.counters.write_errors.fetch_add(1);
    throw DdsError("cannot write " + topic_name(d.cfg.cell, d.cfg.robot, "program"));
  }
}

BridgeStats Bridge::stats() const noexcept {
  const auto& c = impl_->counters;
  return {c.states.load(),          c.received.load(),     c.executed.load(),
          c.refused.load(),         c.busy.load(),         c.events_dropped.load(),
          c.replies_dropped.load(), c.write_errors.load(), impl_->realtime};
}

const BridgeConfig& Bridge::config() const noexcept {
  return impl_->cfg;
}

}  // namespace krcell::dds
