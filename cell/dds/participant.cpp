#include "participant.h"

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <filesystem>

namespace krcell::dds {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;

SecurityFiles security_files(const std::string& dir, const std::string& identity) {
  const std::filesystem::path d(dir);
  return {(d / "ca_cert.pem").string(), (d / "governance.p7s").string(),
          (d / (identity + "_cert.pem")).string(), (d / (identity + "_key.pem")).string(),
          (d / ("permissions_" + identity + ".p7s")).string()};
}

std::string topic_name(const std::string& cell, const std::string& robot, const std::string& leaf) {
  return "krcell/" + cell + "/" + robot + "/" + leaf;
}

std::string ros_topic_name(const std::string& cell, const std::string& robot,
                           const std::string& leaf) {
  return "rt/" + cell + "/" + robot + "/" + leaf;
}

namespace {

void add_security(fdds::DomainParticipantQos& qos, const ParticipantOptions& o) {
  const SecurityFiles f = security_files(o.security_dir, o.identity);
  for (const std::string* p : {&f.ca_cert, &f.governance, &f.cert, &f.key, &f.permissions})
    if (!std::filesystem::exists(*p))
      throw DdsError("security: missing " + *p + " (create it with `krcell security init " +
                     o.security_dir + "`)");
  auto& props = qos.properties().properties();
  auto file = [](const std::string& p) {
    return "file://" + std::filesystem::absolute(p).string();
  };
  props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", file(f.ca_cert));
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", file(f.cert));
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", file(f.key));
  props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", file(f.ca_cert));
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", file(f.governance));
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", file(f.permissions));
  props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace

fdds::DomainParticipant* create_participant(const ParticipantOptions& o,
                                            fdds::DomainParticipantListener* listener) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  if (!o.qos_profile_file.empty() &&
      factory->load_XML_profiles_file(o.qos_profile_file) != ReturnCode_t::RETCODE_OK)
    throw DdsError("cannot load DDS XML profiles from " + o.qos_profile_file);
  fdds::DomainParticipantQos qos = factory->get_default_participant_qos();
  qos.name(o.name);
  auto& builtin = qos.wire_protocol().builtin;
  if (o.localhost_only) {
    qos.transport().use_builtin_transports = false;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.emplace_back("127.0.0.1");
    udp->maxInitialPeersRange = 12;
    qos.transport().user_transports.push_back(udp);
    frtps::Locator_t peer;
    frtps::IPLocator::setIPv4(peer, "127.0.0.1");
    builtin.initialPeersList.push_back(peer);
    builtin.metatrafficMulticastLocatorList.clear();
  }
  if (!o.discovery_server.empty()) {
    builtin.discovery_config.discoveryProtocol = o.super_client
                                                     ? frtps::DiscoveryProtocol_t::SUPER_CLIENT
                                                     : frtps::DiscoveryProtocol_t::CLIENT;
    builtin.discovery_config.m_DiscoveryServers.clear();
    if (!eprosima::fastdds::rtps::load_environment_server_info(
            o.discovery_server, builtin.discovery_config.m_DiscoveryServers))
      throw DdsError("bad discovery server list '" + o.discovery_server +
                     "' (expected host:port[;host:port])");
    builtin.initialPeersList.clear();
  }
  if (!o.security_dir.empty()) add_security(qos, o);
  fdds::DomainParticipant* p = factory->create_participant(
      o.domain_id, qos, listener,
      listener != nullptr ? fdds::StatusMask::none() : fdds::StatusMask::all());
  if (p == nullptr)
    throw DdsError(
        "cannot create DDS participant on domain " + std::to_string(o.domain_id) +
        (o.security_dir.empty() ? "" : " (check the security files in " + o.security_dir + ")"));
  return p;
}

void register_type(fdds::DomainParticipant* p, fdds::TypeSupport& type) {
  type->auto_fill_type_object(false);
  type->auto_fill_type_information(false);
  if (type.register_type(p) != ReturnCode_t::RETCODE_OK)
    throw DdsError("cannot register type " + type.get_type_name());
}

void delete_participant(fdds::DomainParticipant* p) noexcept {
  if (p == nullptr) return;
  p->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(p);
}

}  // namespace krcell::dds
