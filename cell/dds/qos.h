// QoS of every krcell topic (the same choices as configs/dds/krcell-qos.xml; see docs/dds.md).
#pragma once

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <string>

namespace krcell::dds {

enum class TopicKind {
  State,
  Io,
  Messages,
  Plugins,
  Calibration,
  Datalists,
  Config,
  Program,
  CommandRequest,
  CommandReply,
  Ros2,
};

// Profile names in the XML file: krcell_<name>_writer / krcell_<name>_reader.
const char* profile_name(TopicKind k) noexcept;
eprosima::fastdds::dds::DataWriterQos writer_qos(TopicKind k);
eprosima::fastdds::dds::DataReaderQos reader_qos(TopicKind k);

}  // namespace krcell::dds
