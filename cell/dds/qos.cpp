#include "qos.h"

namespace krcell::dds {

namespace fdds = eprosima::fastdds::dds;

const char* profile_name(TopicKind k) noexcept {
  switch (k) {
    case TopicKind::State:
      return "state";
    case TopicKind::Io:
      return "io";
    case TopicKind::Messages:
      return "messages";
    case TopicKind::Plugins:
      return "plugins";
    case TopicKind::Calibration:
      return "calibration";
    case TopicKind::Datalists:
      return "datalists";
    case TopicKind::Config:
      return "config";
    case TopicKind::Program:
      return "program";
    case TopicKind::CommandRequest:
      return "command_request";
    case TopicKind::CommandReply:
      return "command_reply";
    case TopicKind::Ros2:
      return "ros2";
  }
  return "?";
}

namespace {

struct Choice {
  bool transient_local;
  int depth;
};

// Every writer is RELIABLE (a reliable writer also serves best-effort readers such as ROS 2
// sensor-data subscriptions) with KEEP_LAST history, so a slow or dead reader never blocks it.
Choice choice(TopicKind k) {
  switch (k) {
    case TopicKind::State:
    case TopicKind::Io:
    case TopicKind::Ros2:
      return {false, 1};
    case TopicKind::Messages:
    case TopicKind::Plugins:
    case TopicKind::Calibration:  // keyed: the last calibration of every base
    case TopicKind::Config:
    case TopicKind::Program:
      return {true, 1};
    case TopicKind::Datalists:
      return {false, 64};
    // Requests are VOLATILE (a restarted cell must not execute old requests); replies are
    // TRANSIENT_LOCAL so a client whose reader matched late still gets its reply.
    case TopicKind::CommandRequest:
      return {false, 32};
    case TopicKind::CommandReply:
      return {true, 32};
  }
  return {false, 1};
}

}  // namespace

fdds::DataWriterQos writer_qos(TopicKind k) {
  const Choice c = choice(k);
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind =
      c.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = c.depth;
  q.endpoint().history_memory_policy =
      eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  q.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
  return q;
}

fdds::DataReaderQos reader_qos(TopicKind k) {
  const Choice c = choice(k);
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind =
      c.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = c.depth;
  q.endpoint().history_memory_policy =
      eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  return q;
}

}  // namespace krcell::dds
