// The `dds:` section of a cell config (configs/cells/*.yaml) -> BridgeConfig.
#pragma once

#include <string>

#include "bridge.h"

namespace YAML {
class Node;
}

namespace krcell::dds {

constexpr int kDefaultPublisherRtPriority = 10;

// Keys (all optional): domain (0..232, default 0), cell, robot, discovery_server
// ("host:port[;host:port]"), localhost_only, qos_profile (XML file; relative paths resolve
// against base_dir), publish_rate_hz (0 = every IPO tick), ros2_mirrors, publisher_rt_priority
// (0..99, default kDefaultPublisherRtPriority; 0 = normal scheduling), security: {dir, identity}.
// Unknown keys and bad values throw DdsError with "file:line:col: " and the key. A null/absent node
// gives the defaults.
BridgeConfig bridge_config_from_yaml(const YAML::Node& dds, const std::string& default_cell,
                                     const std::string& default_robot,
                                     const std::string& file = "<config>",
                                     const std::string& base_dir = ".");

}  // namespace krcell::dds
