#include "client.h"

#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <condition_variable>
#include <deque>
#include <mutex>
#include <vector>

#include "krcellPubSubTypes.h"
#include "qos.h"

namespace krcell::dds {

namespace fdds = eprosima::fastdds::dds;
namespace m = krcell::msg;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;

namespace {

// Finds the topic if another entity of this participant already created it.
fdds::Topic* topic_for(fdds::DomainParticipant* p, fdds::TypeSupport& type,
                       const std::string& name) {
  register_type(p, type);
  if (auto* d = p->lookup_topicdescription(name)) return static_cast<fdds::Topic*>(d);
  fdds::Topic* t = p->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) throw DdsError("cannot create topic " + name);
  return t;
}

}  // namespace

struct CellClient::Impl : public fdds::DataReaderListener {
  fdds::DomainParticipant* participant;
  std::string client_id;
  fdds::Publisher* publisher = nullptr;
  fdds::Subscriber* subscriber = nullptr;
  fdds::TypeSupport state_type{new m::CellStatePubSubType()};
  fdds::TypeSupport config_type{new m::CellConfigPubSubType()};
  fdds::TypeSupport messages_type{new m::MessageWindowPubSubType()};
  fdds::TypeSupport plugins_type{new m::PluginsStatePubSubType()};
  fdds::TypeSupport io_type{new m::IoStatePubSubType()};
  fdds::TypeSupport datalist_type{new m::DatalistChangePubSubType()};
  fdds::TypeSupport calib_type{new m::BaseCalibrationPubSubType()};
  fdds::TypeSupport program_type{new m::ProgramTextPubSubType()};
  fdds::TypeSupport request_type{new m::CommandRequestPubSubType()};
  fdds::TypeSupport reply_type{new m::CommandReplyPubSubType()};
  fdds::DataReader *state_reader = nullptr, *config_reader = nullptr, *messages_reader = nullptr,
                   *plugins_reader = nullptr, *io_reader = nullptr, *reply_reader = nullptr,
                   *datalist_reader = nullptr, *calib_reader = nullptr, *program_reader = nullptr;
  fdds::DataWriter* request_writer = nullptr;

  mutable std::mutex mutex;
  std::condition_variable cv;
  std::optional<m::CellState> state;
  std::optional<m::CellConfig> config;
  std::optional<m::MessageWindow> messages;
  std::optional<m::PluginsState> plugins;
  std::optional<m::IoState> io;
  std::optional<m::ProgramText> program;
  std::deque<m::CommandReply> replies;
  std::vector<m::DatalistChange> datalist_changes;
  std::vector<m::BaseCalibration> calibrations;
  std::uint64_t states_received = 0;
  std::uint64_t next_request = 1;

  template <typename T>
  void take_latest(fdds::DataReader* r, std::optional<T>& slot, std::uint64_t* counter) {
    T sample;
    fdds::SampleInfo info;
    while (r->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lock(mutex);
      slot = sample;
      if (counter != nullptr) ++*counter;
    }
  }

  template <typename T>
  void take_all(fdds::DataReader* r, std::vector<T>& out) {
    T sample;
    fdds::SampleInfo info;
    while (r->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lock(mutex);
      out.push_back(sample);
    }
  }

  void on_data_available(fdds::DataReader* r) override {
    if (r == state_reader)
      take_latest(r, state, &states_received);
    else if (r == config_reader)
      take_latest(r, config, nullptr);
    else if (r == messages_reader)
      take_latest(r, messages, nullptr);
    else if (r == plugins_reader)
      take_latest(r, plugins, nullptr);
    else if (r == io_reader)
      take_latest(r, io, nullptr);
    else if (r == program_reader)
      take_latest(r, program, nullptr);
    else if (r == datalist_reader)
      take_all(r, datalist_changes);
    else if (r == calib_reader)
      take_all(r, calibrations);
    else if (r == reply_reader) {
      m::CommandReply rep;
      fdds::SampleInfo info;
      while (r->take_next_sample(&rep, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data || rep.client_id() != client_id) continue;
        std::lock_guard<std::mutex> lock(mutex);
        replies.push_back(rep);
      }
    }
    cv.notify_all();
  }

  fdds::DataReader* reader(fdds::TypeSupport& type, const std::string& name, TopicKind kind) {
    fdds::DataReader* r =
        subscriber->create_datareader(topic_for(participant, type, name), reader_qos(kind), this,
                                      fdds::StatusMask::data_available());
    if (r == nullptr) throw DdsError("cannot create reader on " + name);
    return r;
  }

  void cleanup() noexcept {
    for (fdds::DataReader* r :
         {state_reader, config_reader, messages_reader, plugins_reader, io_reader, reply_reader,
          datalist_reader, calib_reader, program_reader})
      if (r != nullptr) r->set_listener(nullptr);
    if (subscriber != nullptr) {
      subscriber->delete_contained_entities();
      participant->delete_subscriber(subscriber);
    }
    if (publisher != nullptr) {
      publisher->delete_contained_entities();
      participant->delete_publisher(publisher);
    }
    // Topics stay (they may be shared with other clients of the same participant) and are
    // deleted with the participant.
  }
};

CellClient::CellClient(fdds::DomainParticipant* participant, const std::string& cell,
                       const std::string& robot, const std::string& client_id, bool with_commands)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.participant = participant;
  d.client_id = client_id;
  try {
    d.subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    d.publisher = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    if (d.subscriber == nullptr || d.publisher == nullptr)
      throw DdsError("cannot create publisher/subscriber");
    d.state_reader = d.reader(d.state_type, topic_name(cell, robot, "state"), TopicKind::State);
    d.config_reader = d.reader(d.config_type, topic_name(cell, robot, "config"), TopicKind::Config);
    d.messages_reader =
        d.reader(d.messages_type, topic_name(cell, robot, "messages"), TopicKind::Messages);
    d.plugins_reader =
        d.reader(d.plugins_type, topic_name(cell, robot, "plugins"), TopicKind::Plugins);
    d.io_reader = d.reader(d.io_type, topic_name(cell, robot, "io"), TopicKind::Io);
    d.datalist_reader =
        d.reader(d.datalist_type, topic_name(cell, robot, "datalists"), TopicKind::Datalists);
    d.calib_reader =
        d.reader(d.calib_type, topic_name(cell, robot, "calibration"), TopicKind::Calibration);
    d.program_reader =
        d.reader(d.program_type, topic_name(cell, robot, "program"), TopicKind::Program);
    if (with_commands) {
      d.reply_reader =
          d.reader(d.reply_type, topic_name(cell, robot, "command/reply"), TopicKind::CommandReply);
      const std::string req = topic_name(cell, robot, "command/request");
      d.request_writer = d.publisher->create_datawriter(topic_for(participant, d.request_type, req),
                                                        writer_qos(TopicKind::CommandRequest));
      if (d.request_writer == nullptr)
        throw DdsError("cannot create the command writer on " + req + " (not permitted?)");
    }
  } catch (...) {
    d.cleanup();
    throw;
  }
}

CellClient::~CellClient() {
  impl_->cleanup();
}

std::optional<m::CellState> CellClient::wait_state(const StatePred& pred,
                                                   std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(impl_->mutex);
  std::optional<m::CellState> out;
  impl_->cv.wait_for(lock, timeout, [&] {
    if (impl_->state && pred(*impl_->state)) out = impl_->state;
    return out.has_value();
  });
  return out;
}

std::optional<m::CellConfig> CellClient::wait_config(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(impl_->mutex);
  impl_->cv.wait_for(lock, timeout, [&] { return impl_->config.has_value(); });
  return impl_->config;
}

std::optional<m::MessageWindow> CellClient::wait_messages(
    const std::function<bool(const m::MessageWindow&)>& pred, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(impl_->mutex);
  std::optional<m::MessageWindow> out;
  impl_->cv.wait_for(lock, timeout, [&] {
    if (impl_->messages && pred(*impl_->messages)) out = impl_->messages;
    return out.has_value();
  });
  return out;
}

namespace {
template <typename T>
std::optional<T> wait_in(std::mutex& mutex, std::condition_variable& cv, const std::vector<T>& v,
                         const std::function<bool(const T&)>& pred,
                         std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex);
  std::optional<T> out;
  cv.wait_for(lock, timeout, [&] {
    for (const T& x : v)
      if (pred(x)) {
        out = x;
        return true;
      }
    return false;
  });
  return out;
}
}  // namespace

std::optional<m::DatalistChange> CellClient::wait_datalist(
    const std::function<bool(const m::DatalistChange&)>& pred, std::chrono::milliseconds timeout) {
  return wait_in(impl_->mutex, impl_->cv, impl_->datalist_changes, pred, timeout);
}

std::optional<m::BaseCalibration> CellClient::wait_calibration(
    const std::function<bool(const m::BaseCalibration&)>& pred, std::chrono::milliseconds timeout) {
  return wait_in(impl_->mutex, impl_->cv, impl_->calibrations, pred, timeout);
}

std::optional<m::IoState> CellClient::wait_io(const std::function<bool(const m::IoState&)>& pred,
                                              std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(impl_->mutex);
  std::optional<m::IoState> out;
  impl_->cv.wait_for(lock, timeout, [&] {
    if (impl_->io && pred(*impl_->io)) out = impl_->io;
    return out.has_value();
  });
  return out;
}

std::optional<m::PluginsState> CellClient::wait_plugins(
    const std::function<bool(const m::PluginsState&)>& pred, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(impl_->mutex);
  std::optional<m::PluginsState> out;
  impl_->cv.wait_for(lock, timeout, [&] {
    if (impl_->plugins && pred(*impl_->plugins)) out = impl_->plugins;
    return out.has_value();
  });
  return out;
}

std::optional<m::ProgramText> CellClient::wait_program(
    const std::function<bool(const m::ProgramText&)>& pred, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(impl_->mutex);
  std::optional<m::ProgramText> out;
  impl_->cv.wait_for(lock, timeout, [&] {
    if (impl_->program && pred(*impl_->program)) out = impl_->program;
    return out.has_value();
  });
  return out;
}

std::optional<m::PluginsState> CellClient::latest_plugins() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->plugins;
}

std::optional<m::IoState> CellClient::latest_io() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->io;
}

std::uint64_t CellClient::states_received() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->states_received;
}

bool CellClient::wait_states_received(std::uint64_t n, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(impl_->mutex);
  return impl_->cv.wait_for(lock, timeout, [&] { return impl_->states_received >= n; });
}

int CellClient::request_matches() const {
  if (impl_->request_writer == nullptr) return 0;
  fdds::PublicationMatchedStatus st;
  if (impl_->request_writer->get_publication_matched_status(st) != ReturnCode_t::RETCODE_OK)
    return 0;
  return st.current_count;
}

std::optional<m::CommandReply> CellClient::command(m::CommandRequest request,
                                                   std::chrono::milliseconds timeout) {
  Impl& d = *impl_;
  if (d.request_writer == nullptr) throw DdsError("this client was created without commands");
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  // Wait for the cell's request reader; poll the matched status (Fast DDS has no blocking
  // wait for matching), bounded by the deadline.
  while (request_matches() == 0) {
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    std::unique_lock<std::mutex> lock(d.mutex);
    d.cv.wait_for(lock, std::chrono::milliseconds(10));
  }
  std::uint64_t id;
  {
    std::lock_guard<std::mutex> lock(d.mutex);
    id = d.next_request++;
  }
  request.client_id(d.client_id);
  request.request_id(id);
  if (!d.request_writer->write(&request)) throw DdsError("cannot write command request");
  std::unique_lock<std::mutex> lock(d.mutex);
  std::optional<m::CommandReply> out;
  d.cv.wait_until(lock, deadline, [&] {
    for (auto it = d.replies.begin(); it != d.replies.end(); ++it)
      if (it->request_id() == id) {
        out = *it;
        d.replies.erase(it);
        return true;
      }
    return false;
  });
  return out;
}

m::CommandRequest make_request(m::CommandKind kind, const std::string& name, double real_value,
                               std::int64_t number, const std::string& value, bool flag) {
  m::CommandRequest r;
  r.kind(kind);
  r.name(name);
  r.real_value(real_value);
  r.number(number);
  r.value(value);
  r.flag(flag);
  return r;
}

}  // namespace krcell::dds
