// A tiny cell for the DDS tests: the real Bridge, fed by a scripted snapshot source, with a
// CommandHandler stub that behaves like a small controller. Control lines on stdin:
//   mode T1|T2|AUT|EX     turn the key switch
//   ack                   raise an acknowledgement message
//   quit                  exit 0
// The cell stops on SIGTERM/SIGINT, on "quit", and when stdin closes (the parent died).
// Every command the stub executes adds a notify message "handled <n> <kind>", so tests can
// prove that refused commands never reached the controller.
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <string>
#include <thread>

#include "bridge.h"

using namespace krcell::dds;

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop.store(true);
}

struct Shared {  // stdin thread -> tick
  std::atomic<int> mode{-1};
  std::atomic<int> raise_ack{0};
};

class FakeController : public CommandHandler {
 public:
  CellSnapshot state;
  IoSnapshot io;
  MessageList messages;
  bool messages_changed = true;
  Bridge* bridge = nullptr;
  std::uint32_t handled = 0;
  std::uint32_t next_message_id = 1;

  void add_message(MessageKind kind, std::uint32_t number, std::string_view text) {
    if (messages.count == MessageList::kMax) {  // drop the oldest notify message
      for (std::size_t i = 0; i + 1 < messages.count; ++i)
        messages.entries[i] = messages.entries[i + 1];
      --messages.count;
    }
    MessageEntry& e = messages.entries[messages.count++];
    e = MessageEntry{};
    e.id = next_message_id++;
    e.number = number;
    e.source = "fake_cell";
    e.text = text;
    e.kind = kind;
    messages_changed = true;
  }

  CommandResult done(CommandKind k, std::string_view text = "ok") {
    ++handled;
    add_message(MessageKind::Notify, 1,
                "handled " + std::to_string(handled) + " " + std::string(to_string(k)));
    return {Result::Ok, Text(text)};
  }

  CommandResult select_program(std::string_view p) override {
    if (state.program_state == ProgramState::Running)
      return {Result::RefusedState, Text("program running")};
    if (p.rfind("missing", 0) == 0) return {Result::RefusedState, Text("program not found")};
    state.program = p;
    state.program_state = ProgramState::Selected;
    state.main_run = {Name(p), 1};
    state.advance_run = state.main_run;
    return done(CommandKind::SelectProgram);
  }
  CommandResult start() override {
    if (state.program_state == ProgramState::None)
      return {Result::RefusedState, Text("no program selected")};
    state.program_state = ProgramState::Running;
    return done(CommandKind::Start);
  }
  CommandResult stop() override {
    if (state.program_state == ProgramState::Running) state.program_state = ProgramState::Stopped;
    return done(CommandKind::Stop);
  }
  CommandResult reset() override {
    if (state.program_state == ProgramState::Running || state.program_state == ProgramState::None)
      return {Result::RefusedState, Text("nothing to reset")};
    state.program_state = ProgramState::Selected;
    state.main_run.line = 1;
    return done(CommandKind::Reset);
  }
  CommandResult cancel() override {
    if (state.program_state == ProgramState::Running)
      return {Result::RefusedState, Text("stop the program first")};
    state.program_state = ProgramState::None;
    state.program = "";
    state.main_run = {};
    state.advance_run = {};
    return done(CommandKind::Cancel);
  }
  CommandResult set_override(double p) override {
    state.override_percent = p;
    return done(CommandKind::SetOverride);
  }
  CommandResult acknowledge(std::uint32_t id) override {
    bool any = false;
    for (std::size_t i = 0; i < messages.count; ++i) {
      MessageEntry& e = messages.entries[i];
      if (e.kind == MessageKind::Ack && !e.acknowledged && (id == 0 || e.id == id)) {
        e.acknowledged = true;
        any = true;
      }
    }
    if (!any) return {Result::RefusedState, Text("no such acknowledgement message")};
    messages_changed = true;
    return done(CommandKind::Acknowledge);
  }
  CommandResult block_selection(std::string_view module, std::int32_t line) override {
    if (state.program_state == ProgramState::Running)
      return {Result::RefusedState, Text("program running")};
    if (module != state.program.view()) return {Result::RefusedState, Text("module not selected")};
    state.main_run = {Name(module), line};
    return done(CommandKind::BlockSelection);
  }
  CommandResult write_variable(std::string_view name, std::string_view value) override {
    DatalistChange c;
    c.seq = state.seq;
    c.robot_time_s = state.robot_time_s;
    c.module = "$CONFIG";
    c.variable = name;
    c.value = value;
    bridge->publish_datalist_change(c);
    return done(CommandKind::WriteVariable);
  }
  CommandResult set_sim_input(std::uint32_t index, bool value) override {
    io.set_input(index, value);
    return done(CommandKind::SetSimInput);
  }
  CommandResult calibrate_base(std::int32_t n) override {
    Calibration c;
    c.base_number = n;
    c.frame = {100.0 * n, 0, 0, 0, 0, 0};
    c.residual_mm = 0.2;
    c.residual_deg = 0.05;
    bridge->publish_calibration(c);
    return done(CommandKind::CalibrateBase);
  }
};

bool parse_mode(const std::string& s, Mode& m) {
  if (s == "T1")
    m = Mode::T1;
  else if (s == "T2")
    m = Mode::T2;
  else if (s == "AUT")
    m = Mode::AUT;
  else if (s == "EX")
    m = Mode::EX;
  else
    return false;
  return true;
}

void handle_line(Shared& sh, const std::string& line) {
  Mode m;
  if (line.rfind("mode ", 0) == 0 && parse_mode(line.substr(5), m))
    sh.mode.store(static_cast<int>(m));
  else if (line == "ack")
    sh.raise_ack.fetch_add(1);
  else if (line == "quit")
    g_stop.store(true);
  else
    std::cerr << "fake_cell: unknown control line '" << line << "'\n";
}

// Reads control lines from fd 0 (raw read(), no stdio buffering, so poll() sees every byte).
void stdin_thread(Shared& sh) {
  std::string pending;
  char buf[256];
  while (!g_stop.load()) {
    pollfd p{0, POLLIN, 0};
    if (poll(&p, 1, 100) <= 0) continue;  // bounded wait so the thread notices g_stop
    const ssize_t n = read(0, buf, sizeof buf);
    if (n <= 0) {  // stdin closed: the test (our parent) is gone, so stop too
      g_stop.store(true);
      return;
    }
    pending.append(buf, static_cast<std::size_t>(n));
    for (std::size_t nl; (nl = pending.find('\n')) != std::string::npos;) {
      handle_line(sh, pending.substr(0, nl));
      pending.erase(0, nl + 1);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  BridgeConfig cfg;
  cfg.cell = "cell";
  cfg.robot = "robot";
  Mode mode = Mode::EX;
  int tick_ms = 12;
  bool ack = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool v = i + 1 < argc;
    if (a == "--cell" && v)
      cfg.cell = argv[++i];
    else if (a == "--robot" && v)
      cfg.robot = argv[++i];
    else if (a == "--domain" && v)
      cfg.participant.domain_id = std::stoi(argv[++i]);
    else if (a == "--localhost")
      cfg.participant.localhost_only = true;
    else if (a == "--discovery-server" && v)
      cfg.participant.discovery_server = argv[++i];
    else if (a == "--security" && v)
      cfg.participant.security_dir = argv[++i];
    else if (a == "--identity" && v)
      cfg.participant.identity = argv[++i];
    else if (a == "--qos" && v)
      cfg.participant.qos_profile_file = argv[++i];
    else if (a == "--rate-hz" && v)
      cfg.publish_rate_hz = std::stod(argv[++i]);
    else if (a == "--tick-ms" && v)
      tick_ms = std::stoi(argv[++i]);
    else if (a == "--ack-pending")
      ack = true;
    else if (a == "--mode" && v && parse_mode(argv[i + 1], mode))
      ++i;
    else {
      std::cerr << "fake_cell: bad argument '" << a << "'\n";
      return 2;
    }
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  try {
    Bridge bridge(cfg);
    FakeController ctl;
    ctl.bridge = &bridge;
    ctl.state.mode = mode;
    ctl.state.tool_number = 1;
    ctl.state.tool = {0, 0, 100, 0, 0, 0};
    ctl.io.input_count = 4096;
    ctl.io.output_count = 4096;
    ctl.io.analog_in_count = 2;
    ctl.io.analog_out_count = 2;
    ctl.io.range_count = 1;
    ctl.io.ranges[0] = {IoKind::DigitalIn, 1, 64, true, Name("sim")};
    if (ack) ctl.add_message(MessageKind::Ack, 1103, "EMERGENCY STOP released: acknowledge");

    CellConfig config;
    config.robot_model = "kr6-2";
    config.a1 = 260;
    config.a2 = -125;
    config.c1 = 675;
    config.c2 = 680;
    config.c3 = 670;
    config.c4 = 95;
    config.tools.push_back({1, "GRIPPER", {0, 0, 100, 0, 0, 0}});
    config.bases.push_back({1, "TABLE", {1000, 0, 500, 0, 0, 0}});
    bridge.publish_config(config);

    PluginHealthList plugins;
    plugins.plugin_count = 2;
    plugins.plugins[0] = {Name("sim"), Name("sim"), Name("active"), 0, 0, {}};
    plugins.plugins[1] = {
        Name("can0"), Name("canopen"), Name("active"), 1, 0, Text("node 5 heartbeat late")};
    plugins.device_count = 1;
    plugins.devices[0] = {1, Name("node 5"), 5, Name("operational"), 1, {}};
    bridge.publish_plugins(plugins);

    Shared sh;
    std::thread input([&] { stdin_thread(sh); });
    std::cout << "fake_cell " << cfg.cell << "/" << cfg.robot << " ready" << std::endl;
    const auto period = std::chrono::milliseconds(tick_ms);
    auto next = std::chrono::steady_clock::now();
    while (!g_stop.load()) {
      if (const int m = sh.mode.exchange(-1); m >= 0) ctl.state.mode = static_cast<Mode>(m);
      for (int n = sh.raise_ack.exchange(0); n > 0; --n)
        ctl.add_message(MessageKind::Ack, 1103, "acknowledgement required");
      bridge.poll_commands(ctl);
      CellSnapshot& s = ctl.state;
      ++s.seq;
      s.robot_time_s = static_cast<double>(s.seq) * tick_ms / 1000.0;
      s.wall_ns = 0;  // stamped by the bridge
      const double t = s.robot_time_s;
      const bool moving = s.program_state == ProgramState::Running;
      if (moving) {
        for (std::size_t i = 0; i < 6; ++i)
          s.axes_deg[i] = 10.0 * std::sin(t + static_cast<double>(i));
        if (s.seq % 10 == 0) s.main_run.line = s.main_run.line % 40 + 1;
        s.advance_run = {s.main_run.module, s.main_run.line + 1};
      }
      s.path_velocity_m_s = moving ? 0.25 : 0.0;
      s.tcp_world = {1025 + s.axes_deg[0], s.axes_deg[1], 1480, 0, 90, 0};
      s.tcp_base = s.tcp_world;
      s.call_depth = s.program.empty() ? 0 : 1;
      s.call_stack[0] = {s.program, s.program, s.main_run.line};
      ctl.io.analog_in[0] = std::sin(t);
      bridge.publish(s, ctl.io);
      if (ctl.messages_changed) {
        bridge.publish_messages(ctl.messages);
        ctl.messages_changed = false;
      }
      next += period;
      std::this_thread::sleep_until(next);  // the fake IPO clock
    }
    g_stop.store(true);
    input.join();
    const BridgeStats st = bridge.stats();
    std::cerr << "fake_cell: published " << st.states_published << " states, commands "
              << st.commands_received << " received " << st.commands_executed << " executed "
              << st.commands_refused << " refused, write errors " << st.write_errors << "\n";
  } catch (const DdsError& e) {
    std::cerr << "fake_cell: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
