// A simulated cell on DDS for the dashboard's browser test: publishes through the real cell
// bridge (krcell::dds::Bridge, cell/dds) as cell "demo", robot "R1", and answers commands.
//
//   krcell_dashboard_dds_feeder [--domain N] [--localhost-only] [--rate HZ] [--program-file F]
//
// Prints "publishing" once the bridge is up, then reads the same stdin commands as the direct
// feeder (feeder.cpp): line N, out N 0|1, msg ID TEXT, mode T1|T2|AUT|EX, offline, online,
// quit; and `dlg ID TEXT|KEY1|KEY2...` (a dialog with soft keys, "" leaves a key out).
// "offline" deletes the bridge (all DDS entities: the cell is gone), "online" creates it
// again. Prints "command <name>" for every command that reaches the handler, "acked <id>"
// when an acknowledgement cleared a message and "answered <id> <key>" for a dialog answer.
// With --program-file the file is published as the text of module DEMO on the program topic
// (contract D), as `krcell serve` does.
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bridge.h"

namespace {

namespace kd = krcell::dds;

kd::CommandResult result(kd::Result code, std::string_view text) {
  kd::CommandResult r;
  r.code = code;
  r.text = text;
  return r;
}

kd::SourcePos pos(std::string_view module, int line) {
  kd::SourcePos p;
  p.module = module;
  p.line = line;
  return p;
}

struct Inputs {
  std::mutex mutex;
  int line = 11;
  bool outputs[65] = {};
  kd::Mode mode = kd::Mode::EX;
  std::vector<std::pair<unsigned, std::string>> new_messages;
  std::vector<std::pair<unsigned, std::vector<std::string>>> new_dialogs;  // text, keys
  std::optional<bool> online;  // requested presence change
  bool quit = false;
};

class Handler : public kd::CommandHandler {
 public:
  explicit Handler(kd::MessageList& messages) : messages_(messages) {}
  bool messages_changed = false;
  double override_percent = 100;

  kd::CommandResult select_program(std::string_view) override { return ok("select"); }
  kd::CommandResult start() override { return ok("start"); }
  kd::CommandResult stop() override { return ok("stop"); }
  kd::CommandResult reset() override { return ok("reset"); }
  kd::CommandResult cancel() override { return ok("cancel"); }
  kd::CommandResult set_override(double percent) override {
    override_percent = percent;
    return ok("override");
  }
  kd::CommandResult acknowledge(std::uint32_t id) override {
    std::cout << "command ack " << id << std::endl;
    for (std::size_t i = 0; i < messages_.count; ++i) {
      if (messages_.entries[i].id == id) {
        for (std::size_t k = i + 1; k < messages_.count; ++k) {
          messages_.entries[k - 1] = messages_.entries[k];
        }
        --messages_.count;
        messages_changed = true;
        std::cout << "acked " << id << std::endl;
        return result(kd::Result::Ok, "acknowledged");
      }
    }
    return result(kd::Result::InvalidArgument, "no such message");
  }
  kd::CommandResult dialog_answer(std::uint32_t id, int key) override {
    std::cout << "command answer " << id << " " << key << std::endl;
    for (std::size_t i = 0; i < messages_.count; ++i) {
      if (messages_.entries[i].id == id && messages_.entries[i].kind == kd::MessageKind::Dialog) {
        for (std::size_t k = i + 1; k < messages_.count; ++k) {
          messages_.entries[k - 1] = messages_.entries[k];
        }
        --messages_.count;
        messages_changed = true;
        std::cout << "answered " << id << " " << key << std::endl;
        return result(kd::Result::Ok, "answered");
      }
    }
    return result(kd::Result::InvalidArgument, "no such dialog");
  }
  kd::CommandResult block_selection(std::string_view, std::int32_t) override {
    return result(kd::Result::NotSupported, "feeder");
  }
  kd::CommandResult write_variable(std::string_view, std::string_view) override {
    return result(kd::Result::NotSupported, "feeder");
  }
  kd::CommandResult set_sim_input(std::uint32_t, bool) override {
    return result(kd::Result::NotSupported, "feeder");
  }
  kd::CommandResult calibrate_base(std::int32_t) override {
    return result(kd::Result::NotSupported, "feeder");
  }

 private:
  static kd::CommandResult ok(const char* what) {
    std::cout << "command " << what << std::endl;
    return result(kd::Result::Ok, "done");
  }
  kd::MessageList& messages_;
};

kd::CellConfig demo_config() {
  kd::CellConfig c;
  c.robot_model = "kr6-2";
  c.a1 = 260;
  c.a2 = -125;
  c.c1 = 675;
  c.c2 = 680;
  c.c3 = 670;
  c.c4 = 95;
  c.offsets_deg = {0, 90, 0, 0, 0, 0};
  c.signs = {-1, 1, 1, -1, 1, -1};
  c.tools.push_back({1, "gripper", {0, 0, 150, 0, 0, 0}});
  c.bases.push_back({1, "table", {800, -300, 400, 0, 0, 0}});
  c.io_size = 4096;
  return c;
}

kd::PluginHealthList demo_plugins() {
  kd::PluginHealthList p;
  p.plugin_count = 2;
  p.plugins[0].name = "sim";
  p.plugins[0].kind = "sim";
  p.plugins[0].state = "active";
  p.plugins[1].name = "can0";
  p.plugins[1].kind = "canopen";
  p.plugins[1].state = "active";
  p.device_count = 2;
  p.devices[0].plugin_index = 1;
  p.devices[0].name = "io-coupler";
  p.devices[0].node_id = 5;
  p.devices[0].state = "operational";
  p.devices[1].plugin_index = 1;
  p.devices[1].name = "valve-island";
  p.devices[1].node_id = 6;
  p.devices[1].state = "lost";
  p.devices[1].error_count = 1;
  p.devices[1].last_error = "heartbeat timeout";
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  kd::BridgeConfig cfg;
  cfg.cell = "demo";
  cfg.robot = "R1";
  cfg.participant.name = "krcell-dds-feeder";
  double rate = 83.3;
  std::optional<kd::ProgramSource> program;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--domain" && i + 1 < argc) {
      cfg.participant.domain_id = std::stoi(argv[++i]);
    } else if (a == "--localhost-only") {
      cfg.participant.localhost_only = true;
    } else if (a == "--rate" && i + 1 < argc) {
      rate = std::stod(argv[++i]);
    } else if (a == "--program-file" && i + 1 < argc) {
      const std::string file = argv[++i];
      std::ifstream in(file, std::ios::binary);
      if (!in) {
        std::cerr << "dds feeder: cannot read --program-file " << file << "\n";
        return 2;
      }
      std::ostringstream text;
      text << in.rdbuf();
      program = kd::ProgramSource{"DEMO", {{"DEMO", file, text.str()}}};
    } else {
      std::cerr << "dds feeder: unknown option " << a << "\n";
      return 2;
    }
  }

  Inputs inputs;
  std::atomic<bool> up{false};
  std::thread tick([&] {
    std::unique_ptr<kd::Bridge> bridge;
    kd::MessageList messages;
    Handler handler(messages);
    const auto make = [&] {
      bridge = std::make_unique<kd::Bridge>(cfg);
      bridge->publish_config(demo_config());
      bridge->publish_plugins(demo_plugins());
      bridge->publish_messages(messages);
      if (program) bridge->publish_program(*program);
      kd::Calibration cal;
      cal.base_number = 1;
      cal.frame = {801.2, -299.4, 400.3, 0.4, -0.1, 0.05};
      cal.residual_mm = 0.21;
      cal.residual_deg = 0.03;
      bridge->publish_calibration(cal);
    };
    try {
      make();
    } catch (const std::exception& e) {
      std::cerr << "dds feeder: " << e.what() << std::endl;
      std::exit(1);
    }
    std::cout << "publishing demo/R1 on domain " << cfg.participant.domain_id << std::endl;
    up = true;
    const auto t0 = std::chrono::steady_clock::now();
    const auto period = std::chrono::nanoseconds(static_cast<long long>(1e9 / rate));
    auto next = t0;
    std::uint64_t seq = 0;
    while (true) {
      next += period;
      kd::CellSnapshot s;
      kd::IoSnapshot io;
      {
        std::lock_guard lock(inputs.mutex);
        if (inputs.quit) break;
        if (inputs.online) {
          if (*inputs.online && !bridge) {
            make();
          } else if (!*inputs.online) {
            bridge.reset();
          }
          std::cout << "presence " << (bridge ? "online" : "offline") << std::endl;
          inputs.online.reset();
        }
        for (auto& [id, text] : inputs.new_messages) {
          if (messages.count < kd::MessageList::kMax) {
            kd::MessageEntry& m = messages.entries[messages.count++];
            m.id = id;
            m.number = 1376;
            m.source = std::string_view("feeder");
            m.text = std::string_view(text);
            m.kind = kd::MessageKind::Ack;
          }
          handler.messages_changed = true;
        }
        inputs.new_messages.clear();
        for (auto& [id, parts] : inputs.new_dialogs) {
          if (messages.count < kd::MessageList::kMax && !parts.empty()) {
            kd::MessageEntry& m = messages.entries[messages.count++];
            m = kd::MessageEntry{};
            m.id = id;
            m.number = 0;
            m.source = std::string_view("feeder");
            m.text = std::string_view(parts[0]);
            m.kind = kd::MessageKind::Dialog;
            for (std::size_t k = 1; k < parts.size() && k <= m.softkeys.size(); ++k) {
              m.softkeys[k - 1] = std::string_view(parts[k]);
              m.softkey_count = static_cast<std::uint8_t>(k);
            }
          }
          handler.messages_changed = true;
        }
        inputs.new_dialogs.clear();
        s.mode = inputs.mode;
        s.main_run = pos("DEMO", inputs.line);
        s.advance_run = pos("DEMO", inputs.line + 2);
        for (std::uint32_t i = 1; i <= 64; ++i) io.set_output(i, inputs.outputs[i]);
      }
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      s.seq = ++seq;
      s.robot_time_s = t;
      const double base[6] = {0, -90, 90, 0, 30, 0};
      for (int i = 0; i < 6; ++i)
        s.axes_deg[i] = base[i] + (i == 1 ? 10 : 25) * std::sin(0.6 * t + i);
      s.tcp_world = {900 + 100 * std::sin(0.6 * t), 200 * std::cos(0.6 * t), 1300, 0, 90, 0};
      s.path_velocity_m_s = 0.06 * std::abs(std::cos(0.6 * t));
      s.override_percent = handler.override_percent;
      s.program_state = kd::ProgramState::Running;
      s.program = "DEMO";
      s.call_depth = 1;
      s.call_stack[0].routine = std::string_view("DEMO");
      s.call_stack[0].module = std::string_view("DEMO");
      s.call_stack[0].line = s.main_run.line;
      s.tool_number = 1;
      s.tool = {0, 0, 150, 0, 0, 0};
      s.base_number = 1;
      s.base = {800, -300, 400, 0, 0, 0};
      io.input_count = 4096;
      io.output_count = 4096;
      io.analog_in_count = 8;
      io.analog_in[0] = 0.5 * std::sin(M_PI * t);
      io.range_count = 1;
      io.ranges[0].kind = kd::IoKind::DigitalOut;
      io.ranges[0].first = 33;
      io.ranges[0].last = 48;
      io.ranges[0].valid = false;
      io.ranges[0].owner = std::string_view("can0");
      if (bridge) {
        bridge->publish(s, io);
        bridge->poll_commands(handler);
        if (handler.messages_changed) {
          bridge->publish_messages(messages);
          handler.messages_changed = false;
        }
      }
      std::this_thread::sleep_until(next);
    }
    bridge.reset();
  });

  for (std::string line; std::getline(std::cin, line);) {
    std::istringstream in(line);
    std::string cmd;
    in >> cmd;
    std::lock_guard lock(inputs.mutex);
    if (cmd == "line") {
      in >> inputs.line;
    } else if (cmd == "out") {
      int n = 0, v = 0;
      in >> n >> v;
      if (n >= 1 && n <= 64) inputs.outputs[n] = v != 0;
    } else if (cmd == "msg") {
      unsigned id = 0;
      in >> id;
      std::string text;
      std::getline(in >> std::ws, text);
      inputs.new_messages.emplace_back(id, text);
    } else if (cmd == "dlg") {
      unsigned id = 0;
      in >> id;
      std::string rest;
      std::getline(in >> std::ws, rest);
      std::vector<std::string> parts;
      std::istringstream split(rest);
      for (std::string part; std::getline(split, part, '|');) parts.push_back(part);
      inputs.new_dialogs.emplace_back(id, parts);
    } else if (cmd == "mode") {
      std::string m;
      in >> m;
      inputs.mode = m == "T1"    ? kd::Mode::T1
                    : m == "T2"  ? kd::Mode::T2
                    : m == "AUT" ? kd::Mode::AUT
                                 : kd::Mode::EX;
    } else if (cmd == "offline") {
      inputs.online = false;
    } else if (cmd == "online") {
      inputs.online = true;
    } else if (cmd == "quit") {
      break;
    }
  }
  {
    std::lock_guard lock(inputs.mutex);
    inputs.quit = true;
  }
  tick.join();
  return 0;
}
