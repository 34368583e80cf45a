#include "config.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <set>

namespace krcell::dds {

namespace {

[[noreturn]] void fail(const std::string& file, const YAML::Node& n, const std::string& what) {
  const YAML::Mark m = n.Mark();
  throw DdsError(file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1) +
                 ": dds: " + what);
}

template <typename T>
T get(const std::string& file, const YAML::Node& n, const std::string& key) {
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    fail(file, n, "bad value for '" + key + "'");
  }
}

bool valid_name(const std::string& s) {
  if (s.empty() || s.size() > 47) return false;
  for (char ch : s)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_' && ch != '-') return false;
  return true;
}

}  // namespace

BridgeConfig bridge_config_from_yaml(const YAML::Node& dds, const std::string& default_cell,
                                     const std::string& default_robot, const std::string& file,
                                     const std::string& base_dir) {
  BridgeConfig c;
  c.cell = default_cell;
  c.robot = default_robot;
  c.participant.name = "krcell-" + default_cell;
  // A cell's publisher thread asks for SCHED_FIFO 10 by default (below an IPO thread): on a
  // loaded machine the wake-up of a normally scheduled publisher dominates the latency
  // (bench/dds: p99 in milliseconds instead of tens of microseconds). Refused by the OS, the
  // bridge runs with normal scheduling; 0 turns it off.
  c.publisher_rt_priority = kDefaultPublisherRtPriority;
  if (dds && !dds.IsNull()) {
    if (!dds.IsMap()) fail(file, dds, "expected a mapping");
    static const std::set<std::string> known = {
        "domain",           "cell",           "robot",
        "discovery_server", "localhost_only", "qos_profile",
        "publish_rate_hz",  "ros2_mirrors",   "publisher_rt_priority",
        "security"};
    for (const auto& kv : dds) {
      const std::string key = kv.first.as<std::string>();
      const YAML::Node& v = kv.second;
      if (!known.count(key)) fail(file, kv.first, "unknown key '" + key + "'");
      if (key == "domain") {
        const int d = get<int>(file, v, key);
        if (d < 0 || d > 232) fail(file, v, "domain must be 0..232");
        c.participant.domain_id = d;
      } else if (key == "cell") {
        c.cell = get<std::string>(file, v, key);
      } else if (key == "robot") {
        c.robot = get<std::string>(file, v, key);
      } else if (key == "discovery_server") {
        c.participant.discovery_server = get<std::string>(file, v, key);
      } else if (key == "localhost_only") {
        c.participant.localhost_only = get<bool>(file, v, key);
      } else if (key == "qos_profile") {
        std::filesystem::path p = get<std::string>(file, v, key);
        if (p.is_relative()) p = std::filesystem::path(base_dir) / p;
        if (!std::filesystem::exists(p)) fail(file, v, "qos_profile " + p.string() + " not found");
        c.participant.qos_profile_file = p.string();
      } else if (key == "publish_rate_hz") {
        c.publish_rate_hz = get<double>(file, v, key);
        if (!(c.publish_rate_hz >= 0) || c.publish_rate_hz > 10000)
          fail(file, v, "publish_rate_hz must be 0 (every tick) .. 10000");
      } else if (key == "ros2_mirrors") {
        c.ros2_mirrors = get<bool>(file, v, key);
      } else if (key == "publisher_rt_priority") {
        c.publisher_rt_priority = get<int>(file, v, key);
        if (c.publisher_rt_priority < 0 || c.publisher_rt_priority > 99)
          fail(file, v, "publisher_rt_priority must be 0..99");
      } else if (key == "security") {
        if (!v.IsMap()) fail(file, v, "security: expected {dir, identity}");
        for (const auto& s : v) {
          const std::string k = s.first.as<std::string>();
          if (k == "dir") {
            std::filesystem::path p = get<std::string>(file, s.second, k);
            if (p.is_relative()) p = std::filesystem::path(base_dir) / p;
            c.participant.security_dir = p.string();
          } else if (k == "identity") {
            c.participant.identity = get<std::string>(file, s.second, k);
          } else {
            fail(file, s.first, "unknown key 'security." + k + "'");
          }
        }
        if (c.participant.security_dir.empty()) fail(file, v, "security: 'dir' is required");
      }
    }
  }
  if (!valid_name(c.cell)) fail(file, dds, "cell name '" + c.cell + "' must be [A-Za-z0-9_-]+");
  if (!valid_name(c.robot)) fail(file, dds, "robot name '" + c.robot + "' must be [A-Za-z0-9_-]+");
  return c;
}

}  // namespace krcell::dds
