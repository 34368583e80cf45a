#include "monitor.h"

#include <unistd.h>
#include <yaml-cpp/yaml.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include "client.h"
#include "config.h"
#include "convert.h"

namespace krcell::dds {

namespace fdds = eprosima::fastdds::dds;
namespace m = krcell::msg;

namespace {

constexpr const char* kUsage =
    "usage: krcell monitor [--config CELL.yaml] [--cell NAME] [--domain N]\n"
    "                      [--discovery-server HOST:PORT]\n"
    "                      [--security DIR] [--identity ID] [--localhost]\n"
    "                      [--period-ms MS] [--once | --count N] [--expect N] [--wait-ms MS]\n"
    "Shows every krcell cell on the DDS domain (or only NAME): axes, TCP, program and pointers,\n"
    "I/O, messages and plugin health, refreshed every MS ms (default 250).\n"
    "  --config F   take domain, discovery server and security dir from the dds: section of a\n"
    "               cell config (identity stays 'monitor' unless --identity is given)\n"
    "  --once       print one screen after the cells have state, then exit\n"
    "  --count N    print N screens, then exit\n"
    "  --expect N   with --once/--count: first wait for N cells (at most --wait-ms, default 5000)\n"
    "Exit codes: 0 ok, 1 no cell seen, 2 usage, 3 DDS error.\n";

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop.store(true);
}

// Collects krcell/<cell>/<robot>/state topics seen in discovery.
class Discovery : public fdds::DomainParticipantListener {
 public:
  void on_publisher_discovery(fdds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    const std::string t = info.info.topicName().to_string();
    const std::string prefix = "krcell/", suffix = "/state";
    if (t.rfind(prefix, 0) != 0 || t.size() <= prefix.size() + suffix.size() ||
        t.compare(t.size() - suffix.size(), suffix.size(), suffix) != 0)
      return;
    const std::string mid = t.substr(prefix.size(), t.size() - prefix.size() - suffix.size());
    const auto slash = mid.find('/');
    if (slash == std::string::npos || mid.find('/', slash + 1) != std::string::npos) return;
    std::lock_guard<std::mutex> lock(mutex_);
    found_.emplace(mid.substr(0, slash), mid.substr(slash + 1));
  }
  std::set<std::pair<std::string, std::string>> found() {
    std::lock_guard<std::mutex> lock(mutex_);
    return found_;
  }

 private:
  std::mutex mutex_;
  std::set<std::pair<std::string, std::string>> found_;
};

std::string fmt(double v, int prec = 2) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

std::string bits(const std::vector<std::uint64_t>& w, std::uint32_t count, std::size_t show) {
  std::string s;
  for (std::size_t i = 0; i < show && i < count; ++i)
    s += (i / 64 < w.size() && ((w[i / 64] >> (i % 64)) & 1U)) ? '1' : '0';
  return s;
}

void render_cell(std::ostream& o, const std::string& cell, const std::string& robot,
                 CellClient& c) {
  o << "== " << cell << "/" << robot;
  const auto st =
      c.wait_state([](const m::CellState&) { return true; }, std::chrono::milliseconds(0));
  if (!st) {
    o << "  (no state yet)\n";
    return;
  }
  const m::CellState& s = *st;
  o << "  mode " << to_string(s.mode()) << "  program " << (s.program().empty() ? "-" : s.program())
    << " [" << to_string(s.program_state()) << "]  override " << fmt(s.override_percent(), 0)
    << "%  t=" << fmt(s.robot_time_s(), 3) << "s  seq " << s.seq()
    << (s.ack_pending() ? "  ACK PENDING" : "") << "\n";
  o << "   axes  ";
  for (std::size_t i = 0; i < 6; ++i) o << " A" << i + 1 << " " << fmt(s.axes()[i]);
  o << "\n   tcp   X " << fmt(s.tcp_world().x()) << " Y " << fmt(s.tcp_world().y()) << " Z "
    << fmt(s.tcp_world().z()) << " A " << fmt(s.tcp_world().a()) << " B " << fmt(s.tcp_world().b())
    << " C " << fmt(s.tcp_world().c()) << "  ($WORLD)  v " << fmt(s.path_velocity_m_s(), 3)
    << " m/s\n";
  o << "   tool " << s.tool_number() << "  base " << s.base_number() << "   main run "
    << s.main_run().module_name() << ":" << s.main_run().line() << "  advance run "
    << s.advance_run().module_name() << ":" << s.advance_run().line() << "\n";
  if (!s.call_stack().empty()) {
    o << "   stack";
    for (const auto& f : s.call_stack())
      o << "  " << f.routine() << "@" << f.module_name() << ":" << f.line();
    o << "\n";
  }
  if (const auto io = c.latest_io()) {
    o << "   $IN[1..16]  " << bits(io->inputs(), io->input_count(), 16) << "  $OUT[1..16] "
      << bits(io->outputs(), io->output_count(), 16);
    std::size_t invalid = 0;
    for (const auto& r : io->validity()) invalid += r.valid() ? 0 : 1;
    if (invalid) o << "  " << invalid << " range(s) INVALID";
    o << "\n";
  }
  const auto msgs =
      c.wait_messages([](const m::MessageWindow&) { return true; }, std::chrono::milliseconds(0));
  if (msgs && !msgs->messages().empty()) {
    static constexpr const char* kinds[] = {"notify", "state", "ack", "dialog"};
    for (const auto& mm : msgs->messages())
      o << "   msg " << mm.id() << " [" << (mm.kind() <= 3 ? kinds[mm.kind()] : "?")
        << (mm.kind() == m::MESSAGE_ACK && !mm.acknowledged() ? ", unacknowledged" : "") << "] "
        << mm.number() << " " << mm.source() << ": " << mm.text() << "\n";
  }
  if (const auto pl = c.latest_plugins()) {
    for (const auto& p : pl->plugins()) {
      o << "   plugin " << p.name() << " (" << p.kind() << ") " << p.state() << "  errors "
        << p.error_count() << (p.last_error().empty() ? "" : "  last: " + p.last_error()) << "\n";
      for (const auto& d : p.devices())
        o << "     " << d.name()
          << (d.node_id() ? " (node " + std::to_string(d.node_id()) + ")" : std::string()) << " "
          << d.state() << "  errors " << d.error_count() << "\n";
    }
  }
}

}  // namespace

int monitor_main(int argc, char** argv) {
  ParticipantOptions po;
  po.name = "krcell-monitor";
  po.identity = "monitor";
  std::string only_cell;
  int period_ms = 250, count = -1, expect = 1, wait_ms = 5000;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool v = i + 1 < argc;
    try {
      if (a == "--help" || a == "-h") {
        std::cout << kUsage;
        return 0;
      } else if (a == "--config" && v) {
        const std::string file = argv[++i];
        const YAML::Node doc = YAML::LoadFile(file);
        const BridgeConfig bc = bridge_config_from_yaml(
            doc["dds"], "cell", "robot", file, std::filesystem::path(file).parent_path().string());
        po.domain_id = bc.participant.domain_id;
        po.discovery_server = bc.participant.discovery_server;
        po.security_dir = bc.participant.security_dir;
        po.localhost_only = bc.participant.localhost_only;
      } else if (a == "--cell" && v)
        only_cell = argv[++i];
      else if (a == "--domain" && v)
        po.domain_id = std::stoi(argv[++i]);
      else if (a == "--discovery-server" && v)
        po.discovery_server = argv[++i];
      else if (a == "--security" && v)
        po.security_dir = argv[++i];
      else if (a == "--identity" && v)
        po.identity = argv[++i];
      else if (a == "--localhost")
        po.localhost_only = true;
      else if (a == "--period-ms" && v)
        period_ms = std::stoi(argv[++i]);
      else if (a == "--once")
        count = 1;
      else if (a == "--count" && v)
        count = std::stoi(argv[++i]);
      else if (a == "--expect" && v)
        expect = std::stoi(argv[++i]);
      else if (a == "--wait-ms" && v)
        wait_ms = std::stoi(argv[++i]);
      else {
        std::cerr << "krcell monitor: unknown argument '" << a << "'\n" << kUsage;
        return 2;
      }
    } catch (const std::logic_error&) {
      std::cerr << "krcell monitor: bad value for " << a << "\n" << kUsage;
      return 2;
    } catch (const YAML::Exception& e) {
      std::cerr << "krcell monitor: " << e.what() << "\n";
      return 2;
    } catch (const DdsError& e) {
      std::cerr << "krcell monitor: " << e.what() << "\n";
      return 2;
    }
  }
  if (po.domain_id < 0 || po.domain_id > 232 || period_ms < 1 || count == 0 || count < -1) {
    std::cerr << "krcell monitor: --domain 0..232, --period-ms >= 1, --count >= 1\n";
    return 2;
  }
  po.super_client = true;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  Discovery discovery;
  fdds::DomainParticipant* participant = nullptr;
  std::map<std::pair<std::string, std::string>, std::unique_ptr<CellClient>> cells;
  int rc = 0;
  try {
    participant = create_participant(po, &discovery);
    const bool tty = count < 0 && isatty(1);
    const auto start = std::chrono::steady_clock::now();
    int printed = 0;
    std::optional<std::chrono::steady_clock::time_point> ready_since;
    while (!g_stop.load()) {
      for (const auto& key : discovery.found()) {
        if (!only_cell.empty() && key.first != only_cell) continue;
        if (!cells.count(key))
          cells[key] = std::make_unique<CellClient>(participant, key.first, key.second,
                                                    "monitor-" + std::to_string(getpid()), false);
      }
      if (count > 0 && printed == 0) {
        // Before the first screen of a bounded run: wait for `expect` cells with state and I/O,
        // then up to 500 ms more for their message windows and plugin health.
        const auto now = std::chrono::steady_clock::now();
        int ready = 0, complete = 0;
        for (auto& [key, c] : cells) {
          const bool r = c->states_received() > 0 && c->latest_io().has_value();
          ready += r ? 1 : 0;
          complete += (r && c->latest_plugins().has_value() &&
                       c->wait_messages([](const m::MessageWindow&) { return true; },
                                        std::chrono::milliseconds(0)))
                          ? 1
                          : 0;
        }
        const bool waited_out = now - start > std::chrono::milliseconds(wait_ms);
        if (ready >= expect && !ready_since) ready_since = now;
        const bool grace_over = ready_since && now - *ready_since > std::chrono::milliseconds(500);
        if (!waited_out && (ready < expect || (complete < ready && !grace_over))) {
          std::this_thread::sleep_for(std::chrono::milliseconds(20));  // poll discovery
          continue;
        }
      }
      std::ostringstream screen;
      if (tty) screen << "\x1b[H\x1b[2J";
      screen << "krcell monitor  domain " << po.domain_id << "  cells " << cells.size() << "\n";
      for (auto& [key, c] : cells) render_cell(screen, key.first, key.second, *c);
      if (cells.empty()) screen << "(no cell found yet)\n";
      std::cout << screen.str() << std::flush;
      ++printed;
      if (count > 0 && printed >= count) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(period_ms));  // refresh period
    }
    rc = cells.empty() ? 1 : 0;
  } catch (const DdsError& e) {
    std::cerr << "krcell monitor: " << e.what() << "\n";
    rc = 3;
  }
  cells.clear();
  delete_participant(participant);
  return rc;
}

}  // namespace krcell::dds
