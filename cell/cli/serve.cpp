// krcell serve: the cell in one process — controller (robot interpreter, motion), I/O plugins and,
// when built with Fast DDS, the DDS bridge (state, I/O, messages, plugin health, commands).
//
// Cell config keys used here (configs/cells/*.yaml; docs/cli.md):
//   cell: NAME                 cell name on DDS (default: the config file's stem)
//   robot: {name: R1, model: kr6-2, program: DEMO, start_axes: [0,-90,90,0,0,0]}
//   robot_dir: DIR             the robot's root (like KRC:\R1), relative to the config file;
//                              its Program/ holds the programs, System/ the $CONFIG.DAT
//   plugins: [...]             docs/plugins.md
//   dds: {...}                 docs/dds.md
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "io/cell_config.h"
#include "io/host.h"
#include "io/image.h"
#include "motion/robot_model.h"
#include "usage.h"
#include "vm/program_run.h"

#ifdef KRCELL_WITH_DDS
#include "dds/bridge.h"
#include "dds/config.h"
#endif

namespace krcell::cli {

namespace {

namespace fs = std::filesystem;

std::atomic<bool> g_stop{false};
extern "C" void on_serve_signal(int) {
  g_stop.store(true, std::memory_order_relaxed);
}

/// DESIGN.md steps 1 and 6: the plugin host's image <-> the VM's $IN/$OUT/$ANIN/$ANOUT cells.
class HostIo final : public vm::IoLink {
 public:
  HostIo(io::PluginHost& host, const vm::Image& image) : host_(host) {
    in_ = image.find_static("$IN");
    out_ = image.find_static("$OUT");
    anin_ = image.find_static("$ANIN");
    anout_ = image.find_static("$ANOUT");
  }
  void inputs(vm::ProgramRun& run) override {
    host_.exchange_inputs(io::RobotTime(run.now()), image_);
    auto& cells = run.interpreter_mut().statics();
    auto& valid = run.interpreter_mut().statics_valid();
    const int n = std::min<int>(image_.in_count(), static_cast<int>(in_->count));
    for (int i = 1; i <= n; ++i) {
      cells[in_->first + static_cast<std::uint32_t>(i) - 1] = image_.in(i) ? 1 : 0;
      valid[in_->first + static_cast<std::uint32_t>(i) - 1] = image_.in_valid(i) ? 1 : 0;
    }
    for (int ch = 1; ch <= static_cast<int>(anin_->count); ++ch) {
      const float v = image_.anin(ch);
      cells[anin_->first + static_cast<std::uint32_t>(ch) - 1] = std::bit_cast<std::uint32_t>(v);
      valid[anin_->first + static_cast<std::uint32_t>(ch) - 1] = image_.anin_valid(ch) ? 1 : 0;
    }
  }
  void outputs(vm::ProgramRun& run) override {
    const auto& cells = run.interpreter().statics();
    const int n = std::min<int>(image_.out_count(), static_cast<int>(out_->count));
    for (int i = 1; i <= n; ++i) {
      image_.set_out(i, cells[out_->first + static_cast<std::uint32_t>(i) - 1] != 0);
    }
    for (int ch = 1; ch <= static_cast<int>(anout_->count); ++ch) {
      image_.set_anout(
          ch, std::bit_cast<float>(cells[anout_->first + static_cast<std::uint32_t>(ch) - 1]));
    }
    host_.exchange_outputs(io::RobotTime(run.now()), image_);
  }
  const io::IoImage& image() const { return image_; }

 private:
  io::PluginHost& host_;
  io::IoImage image_;
  const vm::StaticVar* in_ = nullptr;
  const vm::StaticVar* out_ = nullptr;
  const vm::StaticVar* anin_ = nullptr;
  const vm::StaticVar* anout_ = nullptr;
};

/// The program file NAME.SRC (any case) in DIR/Program or DIR.
std::optional<fs::path> find_program(const fs::path& robot_dir, const std::string& name) {
  for (const fs::path& d : {robot_dir / "Program", robot_dir}) {
    std::error_code ec;
    if (!fs::is_directory(d, ec)) continue;
    for (const auto& e : fs::recursive_directory_iterator(d, ec)) {
      const fs::path& p = e.path();
      if (krl::iequals(p.stem().string(), name) && krl::iequals(p.extension().string(), ".SRC")) {
        return p;
      }
    }
  }
  return std::nullopt;
}

#ifdef KRCELL_WITH_DDS
dds::Frame to_dds(const motion::Frame& f) {
  return dds::Frame{f.x, f.y, f.z, f.a, f.b, f.c};
}

dds::CommandResult result(dds::Result code, std::string_view text) {
  dds::CommandResult r;
  r.code = code;
  r.text = text;
  return r;
}

/// The controller's side of the DDS commands, executed on the tick thread.
class Handler final : public dds::CommandHandler {
 public:
  Handler(vm::ProgramRun& run, bool sim) : run_(run), sim_(sim) {}
  dds::CommandResult select_program(std::string_view program) override {
    return result(dds::Result::NotSupported,
                  "selecting another program needs a restart of the cell (asked for " +
                      std::string(program) + ")");
  }
  dds::CommandResult start() override {
    return run_.start() ? ok("started") : refused("not selected or stopped");
  }
  dds::CommandResult stop() override {
    return run_.stop() ? ok("stopped") : refused("not running");
  }
  dds::CommandResult reset() override { return run_.reset() ? ok("reset") : refused("no program"); }
  dds::CommandResult cancel() override {
    return run_.cancel() ? ok("deselected") : refused("no program");
  }
  dds::CommandResult set_override(double percent) override {
    return run_.set_override(percent) ? ok("override set") : refused("$OV_PRO not available");
  }
  dds::CommandResult acknowledge(std::uint32_t id) override {
    auto& w = run_.message_window_mut();
    if (id == 0)
      return w.confirm_all() > 0 ? ok("acknowledged") : refused("nothing to acknowledge");
    return w.confirm(static_cast<std::int32_t>(id)) ? ok("acknowledged")
                                                    : refused("no such acknowledgeable message");
  }
  dds::CommandResult block_selection(std::string_view module, std::int32_t line) override {
    (void)module;
    return run_.select_line(static_cast<std::uint32_t>(line)) ? ok("block selected")
                                                              : refused("no statement there");
  }
  dds::CommandResult write_variable(std::string_view name, std::string_view value) override {
    std::string error;
    return run_.write_variable(std::string(name), std::string(value), error)
               ? ok("written")
               : result(dds::Result::InvalidArgument, error);
  }
  dds::CommandResult set_sim_input(std::uint32_t index, bool value) override {
    if (!sim_) return result(dds::Result::NotSupported, "no sim plugin in this cell");
    vm::InputEvent ev;
    ev.index = index;
    ev.value = value ? 1.0f : 0.0f;
    run_.inject_input(ev);
    return ok("input set");
  }
  dds::CommandResult calibrate_base(std::int32_t) override {
    return result(dds::Result::NotSupported, "base calibration runs with `krcell calibrate`");
  }

 private:
  static dds::CommandResult ok(const char* t) { return result(dds::Result::Ok, t); }
  static dds::CommandResult refused(const char* t) { return result(dds::Result::RefusedState, t); }
  vm::ProgramRun& run_;
  bool sim_;
};

dds::ProgramState to_dds(vm::ProgramState s) {
  return static_cast<dds::ProgramState>(static_cast<int>(s));
}

void fill_snapshot(const vm::ProgramRun& run, const std::string& program, const HostIo& io,
                   dds::CellSnapshot& s, dds::IoSnapshot& ios, std::uint64_t seq) {
  const motion::MotionState& st = run.motion()->state();
  s.seq = seq;
  s.robot_time_s = run.robot_time_s();
  for (int k = 0; k < 6; ++k)
    s.axes_deg[static_cast<std::size_t>(k)] = st.axes[static_cast<std::size_t>(k)];
  s.tcp_world = to_dds(st.tcp_world);
  s.tcp_base = to_dds(st.tcp_base);
  s.path_velocity_m_s = run.motion()->idle() ? 0.0 : st.path_velocity_m_s;
  s.override_percent = run.override_percent();
  const std::string mode = run.mode_op();
  s.mode = mode == "EX"    ? dds::Mode::EX
           : mode == "AUT" ? dds::Mode::AUT
           : mode == "T2"  ? dds::Mode::T2
                           : dds::Mode::T1;
  s.program_state = to_dds(run.state());
  s.program = program;
  const vm::ProgramPointer mp = run.main_pointer(), ap = run.advance_pointer();
  s.main_run.module = mp.module;
  s.main_run.line = static_cast<std::int32_t>(mp.line);
  s.advance_run.module = ap.module;
  s.advance_run.line = static_cast<std::int32_t>(ap.line);
  const vm::Interpreter& vm = run.interpreter();
  s.call_depth = static_cast<std::uint8_t>(std::min(vm.depth(), s.call_stack.size()));
  for (std::size_t k = 0; k < s.call_depth; ++k) {
    const vm::FrameView f = vm.frame(k);
    s.call_stack[k].routine = f.routine;
    s.call_stack[k].module = f.module;
    s.call_stack[k].line = static_cast<std::int32_t>(f.pos.line);
  }
  s.tool = to_dds(st.tool_c);
  s.base = to_dds(st.base_c);
  const io::IoImage& img = io.image();
  ios.input_count = static_cast<std::uint32_t>(img.in_count());
  ios.output_count = static_cast<std::uint32_t>(img.out_count());
  const auto& cells = run.interpreter().statics();
  const vm::StaticVar* in = run.image().find_static("$IN");
  const vm::StaticVar* out = run.image().find_static("$OUT");
  for (std::uint32_t i = 1; i <= std::min<std::uint32_t>(ios.input_count, in->count); ++i) {
    ios.set_input(i, cells[in->first + i - 1] != 0);
  }
  for (std::uint32_t i = 1; i <= std::min<std::uint32_t>(ios.output_count, out->count); ++i) {
    ios.set_output(i, cells[out->first + i - 1] != 0);
  }
  ios.analog_in_count = ios.analog_out_count = 32;
  for (int ch = 1; ch <= 32; ++ch) {
    ios.analog_in[static_cast<std::size_t>(ch - 1)] = img.anin(ch);
    ios.analog_out[static_cast<std::size_t>(ch - 1)] = img.anout(ch);
  }
}

void fill_messages(const system::MessageWindow& w, dds::MessageList& list) {
  list.count = 0;
  for (const system::Message& m : w.messages()) {
    if (list.count >= list.entries.size()) break;
    dds::MessageEntry& e = list.entries[list.count++];
    e.id = static_cast<std::uint32_t>(m.handle);
    e.number = static_cast<std::uint32_t>(m.number);
    e.source = m.source;
    e.text = m.text;
    e.kind = static_cast<dds::MessageKind>(static_cast<int>(m.kind));
    e.acknowledged = m.acknowledged;
  }
}

void fill_plugins(const io::PluginHost& host, dds::PluginHealthList& list) {
  list.plugin_count = 0;
  list.device_count = 0;
  for (std::size_t i = 0; i < host.size() && list.plugin_count < list.plugins.size(); ++i) {
    const io::InstanceInfo info = host.info(i);
    const io::PluginHealth h = host.health(i);
    dds::PluginHealth& p = list.plugins[list.plugin_count];
    p.name = info.name;
    p.kind = info.type;
    p.state = io::lifecycle_state_name(h.state);
    p.error_count = static_cast<std::uint32_t>(h.error_count);
    p.last_error = h.last_error;
    for (const io::DeviceHealth& d : h.devices) {
      if (list.device_count >= list.devices.size()) break;
      dds::DeviceHealth& dh = list.devices[list.device_count++];
      dh.plugin_index = list.plugin_count;
      dh.name = d.name;
      dh.state = io::device_state_name(d.state);
      dh.error_count = static_cast<std::uint32_t>(d.error_count);
    }
    ++list.plugin_count;
  }
}

dds::CellConfig cell_config(const motion::RobotModel& m) {
  dds::CellConfig c;
  c.robot_model = m.name;
  c.a1 = m.opw.a1;
  c.a2 = m.opw.a2;
  c.b = m.opw.b;
  c.c1 = m.opw.c1;
  c.c2 = m.opw.c2;
  c.c3 = m.opw.c3;
  c.c4 = m.opw.c4;
  for (std::size_t k = 0; k < 6; ++k) {
    c.offsets_deg[k] = m.axes[k].offset_deg;
    c.signs[k] = m.axes[k].sign;
    c.limits[k] = dds::AxisLimit{m.axes[k].soft_min_deg, m.axes[k].soft_max_deg,
                                 m.axes[k].max_velocity_deg_s};
  }
  return c;
}
#endif

}  // namespace

int serve_main(int argc, char** argv) {
  CLI::App app{
      "Runs a cell: the robot program of the cell config on the controller with its I/O plugins,\n"
      "and (when built with Fast DDS) its state and commands on DDS. SIGINT/SIGTERM stop the\n"
      "robot on the path, flush the data lists and shut the plugins and DDS down.",
      "krcell serve"};
  std::string config_file, program, mode = "T1";
  bool fast = false, start = false, no_dds = false, repeat = false;
  double max_time = 0;
  app.add_option("--config", config_file, "cell config (configs/cells/*.yaml)")->required();
  app.add_option("--program", program, "program to select (default: robot.program)");
  app.add_flag("--fast", fast, "virtual clock, as fast as possible (default: real time)");
  app.add_flag("--start", start, "start the program at once (as the Start key)");
  app.add_option("--max-time", max_time, "stop after S seconds of robot time")
      ->check(CLI::PositiveNumber);
  app.add_option("--mode", mode, "operating mode: T1, T2, AUT, EX")
      ->check(CLI::IsMember({"T1", "T2", "AUT", "EX"}));
  app.add_flag("--no-dds", no_dds, "do not join DDS");
  app.add_flag("--repeat", repeat, "when the program has ended, reset and start it again");
  if (int rc = parse_or_exit(app, argc, argv); rc >= 0) return rc;

  YAML::Node root;
  try {
    root = YAML::LoadFile(config_file);
  } catch (const YAML::Exception& e) {
    std::cerr << config_file << ": " << e.what() << "\n";
    return 1;
  }
  const fs::path cfg_dir = fs::path(config_file).parent_path();
  const std::string cell_name =
      root["cell"] ? root["cell"].as<std::string>() : fs::path(config_file).stem().string();
  std::string robot_name = "R1", model_name(motion::kDefaultRobotModel);
  vm::RunOptions options;
  options.fast = fast;
  options.persist = true;
  options.mode_op = mode;
  options.shutdown = &g_stop;
  if (max_time > 0)
    options.max_time = static_cast<system::RobotTimeNs>(std::llround(max_time * 1e9));
  try {
    if (const YAML::Node r = root["robot"]) {
      if (r["name"]) robot_name = r["name"].as<std::string>();
      if (r["model"]) model_name = r["model"].as<std::string>();
      if (program.empty() && r["program"]) program = r["program"].as<std::string>();
      if (const YAML::Node a = r["start_axes"]) {
        if (!a.IsSequence() || a.size() != 6)
          throw YAML::Exception(a.Mark(), "start_axes: six axis values");
        for (std::size_t k = 0; k < 6; ++k) options.start_axes[k] = a[k].as<double>();
      }
    }
  } catch (const YAML::Exception& e) {
    std::cerr << config_file << ":" << e.mark.line + 1 << ":" << e.mark.column + 1
              << ": robot: " << e.msg << "\n";
    return 1;
  }
  if (!root["robot_dir"]) {
    std::cerr << config_file << ": robot_dir: missing (the robot's root directory)\n";
    return 1;
  }
  const fs::path robot_dir = cfg_dir / root["robot_dir"].as<std::string>();
  if (program.empty()) {
    std::cerr << config_file << ": robot.program: missing (or give --program)\n";
    return 1;
  }
  const auto main_file = find_program(robot_dir, program);
  if (!main_file) {
    std::cerr << "krcell serve: no program " << program << ".SRC in " << robot_dir.string() << "\n";
    return 1;
  }
  try {
    options.robot = motion::find_robot_model(vm::default_robots_dir(), model_name);
  } catch (const motion::RobotModelError& e) {
    std::cerr << config_file << ": robot.model: " << e.what() << "\n";
    return 1;
  }

  // I/O plugins.
  io::HostOptions hopt;
  hopt.plugin_dirs = io::default_plugin_dirs();
  io::PluginHost host(hopt);
  bool sim = false;
  try {
    const io::CellPluginConfig pcfg = io::load_cell_plugins(config_file, io::IoSize::k1024);
    for (const auto& p : pcfg.plugins) sim = sim || p.type == "sim";
    host.load_or_throw(pcfg);
    host.activate_or_throw();
  } catch (const io::ConfigError& e) {
    for (const auto& d : e.diagnostics()) std::cerr << d.format() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << config_file << ": plugins: " << e.what() << "\n";
    return 1;
  }

  std::signal(SIGTERM, on_serve_signal);
  std::signal(SIGINT, on_serve_signal);
  std::unique_ptr<krl::CheckResult> checked;
  krl::DiagnosticSink compile_diags;
  // Every KRL file of the robot directory is loaded with the program (the controller links all
  // modules of R1), except the program and its data list, which load() adds itself.
  std::vector<std::string> modules;
  {
    std::error_code ec;
    for (const auto& e : fs::recursive_directory_iterator(robot_dir, ec)) {
      const fs::path& p = e.path();
      const std::string ext = p.extension().string();
      if (!e.is_regular_file() ||
          !(krl::iequals(ext, ".SRC") || krl::iequals(ext, ".DAT") || krl::iequals(ext, ".SUB"))) {
        continue;
      }
      if (krl::iequals(p.stem().string(), main_file->stem().string()) &&
          p.parent_path() == main_file->parent_path()) {
        continue;
      }
      modules.push_back(p.string());
    }
    std::sort(modules.begin(), modules.end());
  }
  auto run = vm::ProgramRun::load(main_file->string(), modules, checked, compile_diags);
  for (const krl::Diagnostic& d : checked->user_diagnostics()) {
    std::cerr << krl::format_diagnostic(checked->sources, d) << "\n";
  }
  if (!run) {
    host.shutdown();
    return 1;
  }
  HostIo io_link(host, run->image());
  options.io = &io_link;
  if (!run->begin(options)) {
    std::cerr << "krcell serve: " << run->error().message() << "\n";
    host.shutdown();
    return 3;
  }
  std::cout << "krcell serve: cell " << cell_name << ", robot " << robot_name << " (" << model_name
            << "), program " << main_file->filename().string() << ", mode " << mode << "\n";

#ifdef KRCELL_WITH_DDS
  std::unique_ptr<dds::Bridge> bridge;
  Handler handler(*run, sim);
  if (!no_dds) {
    try {
      bridge = std::make_unique<dds::Bridge>(dds::bridge_config_from_yaml(
          root["dds"], cell_name, robot_name, config_file, cfg_dir.string()));
      bridge->publish_config(cell_config(*options.robot));
      std::cout << "krcell serve: on DDS as krcell/" << cell_name << "/" << robot_name << "/...\n";
    } catch (const std::exception& e) {
      std::cerr << config_file << ": dds: " << e.what() << "\n";
      host.shutdown();
      return 1;
    }
  }
  auto snapshot = std::make_unique<dds::CellSnapshot>();
  auto io_snapshot = std::make_unique<dds::IoSnapshot>();
  auto messages = std::make_unique<dds::MessageList>();
  auto plugins = std::make_unique<dds::PluginHealthList>();
  std::uint64_t message_rev = ~0ull;
#else
  (void)sim;
  (void)no_dds;
#endif
  if (start) run->start();
  vm::ProgramState last_state = vm::ProgramState::None;
  std::uint64_t seq = 0;
  io::IoMessage io_msg;
  for (;;) {
    run->tick();
    // Device faults and recoveries of the plugins into the message window (allocates only when
    // a message arrives).
    while (host.messages().try_pop(io_msg)) {
      using K = io::MessageKind;
      const system::MessageKind kind =
          io_msg.kind == K::kError || io_msg.kind == K::kDeviceLost || io_msg.kind == K::kEmergency
              ? system::MessageKind::Ack
              : system::MessageKind::Notify;
      std::string text(io_msg.text_view());
      if (!io_msg.device_view().empty()) text = std::string(io_msg.device_view()) + ": " + text;
      run->message_window_mut().add(kind, io_msg.number, std::string(io_msg.source_view()),
                                    run->now(), text);
      std::cout << "[" << run->robot_time_s() << " s] " << io_msg.source_view() << " "
                << io_msg.number << ": " << text << "\n";
    }
    if (run->state() != last_state) {
      last_state = run->state();
      std::cout << "[" << run->robot_time_s() << " s] program "
                << vm::program_state_name(last_state);
      if (last_state == vm::ProgramState::Error) {
        std::cout << ": " << run->error_place() << ": " << static_cast<int>(run->error().code)
                  << " " << run->error().message();
      }
      std::cout << "\n" << std::flush;
    }
#ifdef KRCELL_WITH_DDS
    if (bridge) {
      fill_snapshot(*run, program, io_link, *snapshot, *io_snapshot, ++seq);
      bridge->publish(*snapshot, *io_snapshot);
      if (run->message_window().revision() != message_rev) {
        message_rev = run->message_window().revision();
        fill_messages(run->message_window(), *messages);
        bridge->publish_messages(*messages);
      }
      if (seq % 83 == 1) {  // about once a second: health() allocates
        fill_plugins(host, *plugins);
        bridge->publish_plugins(*plugins);
      }
      bridge->poll_commands(handler);
    }
#else
    ++seq;
#endif
    if (repeat && run->state() == vm::ProgramState::Ended) {
      run->reset();
      run->start();
    }
    if (g_stop.load(std::memory_order_relaxed)) break;
    if (options.max_time >= 0 && run->now() >= options.max_time) break;
    run->wait_next();
  }
  // Clean shutdown: robot stopped on the path, data lists flushed, plugins and DDS down.
  run->stop();
  run->flush();
  host.deactivate();
  host.shutdown();
  std::cout << "krcell serve: stopped at " << run->robot_time_s() << " s robot time\n";
  return 0;
}

}  // namespace krcell::cli
