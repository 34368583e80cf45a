// A probe subscriber for the dashboard's browser test against the real cell: reads the cell's
// message window (krcell/<cell>/<robot>/messages) over DDS, independently of the dashboard, and
// prints one line per sample, so the test can verify on the cell side what the page did:
//
//   messages seq=<n> [<id>:<kind>[:acked][:keys=K1/K2/..]] ...
//
//   krcell_dashboard_probe --cell NAME --robot NAME [--domain N] [--localhost-only]
//
// Prints "probing krcell/<cell>/<robot>/messages" once the reader exists. Ends on EOF of stdin
// (or "quit"). Exit codes: 0 done, 1 DDS error, 2 usage.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <iostream>
#include <mutex>
#include <sstream>
#include <string>

#include "krcell.h"
#include "krcellPubSubTypes.h"
#include "participant.h"
#include "qos.h"

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace msg = krcell::msg;
using eprosima::fastrtps::types::ReturnCode_t;

const char* kind_name(msg::MessageKind k) {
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

class Printer : public fdds::DataReaderListener {
 public:
  void on_data_available(fdds::DataReader* r) override {
    fdds::SampleInfo info;
    while (r->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::ostringstream line;
      line << "messages seq=" << sample_.seq();
      for (const msg::Message& m : sample_.messages()) {
        line << " " << m.id() << ":" << kind_name(m.kind());
        if (m.acknowledged()) line << ":acked";
        if (!m.softkeys().empty()) {
          line << ":keys=";
          for (std::size_t k = 0; k < m.softkeys().size(); ++k) {
            line << (k ? "/" : "") << m.softkeys()[k];
          }
        }
      }
      std::lock_guard lock(out_mutex_);
      std::cout << line.str() << std::endl;
    }
  }

 private:
  msg::MessageWindow sample_;
  std::mutex out_mutex_;
};

}  // namespace

int main(int argc, char** argv) {
  krcell::dds::ParticipantOptions po;
  po.name = "krcell-dashboard-probe";
  std::string cell, robot;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--cell" && i + 1 < argc) {
      cell = argv[++i];
    } else if (a == "--robot" && i + 1 < argc) {
      robot = argv[++i];
    } else if (a == "--domain" && i + 1 < argc) {
      po.domain_id = std::stoi(argv[++i]);
    } else if (a == "--localhost-only") {
      po.localhost_only = true;
    } else {
      std::cerr << "probe: unknown option " << a << "\n";
      return 2;
    }
  }
  if (cell.empty() || robot.empty()) {
    std::cerr << "probe: --cell and --robot are required\n";
    return 2;
  }
  Printer printer;
  fdds::DomainParticipant* participant = nullptr;
  try {
    participant = krcell::dds::create_participant(po);
    fdds::TypeSupport type(new msg::MessageWindowPubSubType());
    krcell::dds::register_type(participant, type);
    const std::string name = krcell::dds::topic_name(cell, robot, "messages");
    fdds::Topic* topic =
        participant->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::Subscriber* sub = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (topic == nullptr || sub == nullptr) throw krcell::dds::DdsError("cannot subscribe " + name);
    if (sub->create_datareader(topic, krcell::dds::reader_qos(krcell::dds::TopicKind::Messages),
                               &printer, fdds::StatusMask::data_available()) == nullptr) {
      throw krcell::dds::DdsError("cannot create the reader of " + name);
    }
    std::cout << "probing " << name << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "probe: " << e.what() << "\n";
    krcell::dds::delete_participant(participant);
    return 1;
  }
  for (std::string line; std::getline(std::cin, line);) {
    if (line == "quit") break;
  }
  krcell::dds::delete_participant(participant);
  return 0;
}
