// Creating DomainParticipants the same way for the cell, the monitor, tests and benchmarks:
// domain, discovery server (client), DDS Security and the transport choice.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace eprosima::fastdds::dds {
class DomainParticipant;
class DomainParticipantListener;
class TypeSupport;
}  // namespace eprosima::fastdds::dds

namespace krcell::dds {

// Thrown at the edges (participant or entity creation) with the reason.
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ParticipantOptions {
  std::string name = "krcell";
  int domain_id = 0;
  // "host:port[;host:port...]" (ROS_DISCOVERY_SERVER syntax, servers numbered by position):
  // the participant becomes a client of these Fast DDS discovery servers. Empty: simple
  // discovery, unless the environment variable ROS_DISCOVERY_SERVER is set (Fast DDS honours it).
  std::string discovery_server;
  // With a discovery server: receive the discovery data of every endpoint (SUPER_CLIENT), as
  // tools that discover cells by topic name (the monitor) need; plain clients only learn about
  // endpoints on their own topics.
  bool super_client = false;
  // DDS Security: directory written by `krcell security init`. Empty: security off.
  std::string security_dir;
  // Identity inside security_dir: cell, operator or monitor (files <id>_cert.pem, <id>_key.pem,
  // permissions_<id>.p7s; ca_cert.pem and governance.p7s are shared).
  std::string identity = "cell";
  // UDPv4 on 127.0.0.1 only with unicast initial peers 127.0.0.1 (no multicast; for tests and
  // single-host setups where multicast on lo does not work).
  bool localhost_only = false;
  // Optional Fast DDS XML profile file to load (e.g. configs/dds/krcell-qos.xml).
  std::string qos_profile_file;
};

// Throws DdsError with the reason.
// A listener (optional) gets the discovery callbacks (on_publisher_discovery ...).
eprosima::fastdds::dds::DomainParticipant* create_participant(
    const ParticipantOptions& o,
    eprosima::fastdds::dds::DomainParticipantListener* listener = nullptr);
// Deletes all contained entities and the participant; null is fine.
void delete_participant(eprosima::fastdds::dds::DomainParticipant* p) noexcept;

// Registers a type without TypeObject/TypeInformation in discovery (fastddsgen runs without
// -typeobject; other vendors reject half-filled type information). Throws DdsError.
void register_type(eprosima::fastdds::dds::DomainParticipant* p,
                   eprosima::fastdds::dds::TypeSupport& type);

// Paths of the security files of an identity (exposed for `krcell security init` and tests).
struct SecurityFiles {
  std::string ca_cert, governance, cert, key, permissions;
};
SecurityFiles security_files(const std::string& dir, const std::string& identity);

// Topic names.
std::string topic_name(const std::string& cell, const std::string& robot, const std::string& leaf);
std::string ros_topic_name(const std::string& cell, const std::string& robot,
                           const std::string& leaf);

}  // namespace krcell::dds
