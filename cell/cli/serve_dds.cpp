#include "serve_dds.h"

#ifdef KRCELL_WITH_DDS

#include <algorithm>
#include <bit>
#include <iostream>
#include <sstream>
#include <tuple>

#include "dds/config.h"
#include "krl/frontend.h"

#ifdef KRCELL_WITH_EDIT
#include "edit/errors.h"
#include "edit/hotedit_online.h"
#endif
#ifdef KRCELL_WITH_VISION
#include "vision/calibration_service.h"
#include "vision/config.h"
#include "vision/config_dat.h"
#include "vision/error.h"
#endif

namespace krcell::cli::serve {

namespace {

dds::Frame to_dds(const motion::Frame& f) {
  return dds::Frame{f.x, f.y, f.z, f.a, f.b, f.c};
}

dds::CommandResult result(dds::Result code, std::string_view text) {
  dds::CommandResult r;
  r.code = code;
  r.text = text;
  return r;
}
dds::CommandResult ok(std::string_view t) {
  return result(dds::Result::Ok, t);
}
dds::CommandResult refused(std::string_view t) {
  return result(dds::Result::RefusedState, t);
}

dds::ProgramState to_dds(vm::ProgramState s) {
  return static_cast<dds::ProgramState>(static_cast<int>(s));
}

void fill_snapshot(const Cell& cell, dds::CellSnapshot& s, dds::IoSnapshot& ios,
                   std::uint64_t seq) {
  const vm::ProgramRun& run = cell.run();
  const motion::MotionState& st = run.motion()->state();
  s.seq = seq;
  s.robot_time_s = cell.robot_time_s();
  s.wall_ns = 0;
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
  s.program = cell.program();
  const vm::ProgramPointer mp = run.main_pointer(), ap = run.advance_pointer();
  s.main_run.module = mp.module;
  s.main_run.line = static_cast<std::int32_t>(mp.line);
  s.advance_run.module = ap.module;
  s.advance_run.line = static_cast<std::int32_t>(ap.line);
  const vm::Interpreter& vm = run.interpreter();
  s.call_depth = static_cast<std::uint8_t>(
      run.state() == vm::ProgramState::None ? 0 : std::min(vm.depth(), s.call_stack.size()));
  for (std::size_t k = 0; k < s.call_depth; ++k) {
    const vm::FrameView f = vm.frame(k);
    s.call_stack[k].routine = f.routine;
    s.call_stack[k].module = f.module;
    s.call_stack[k].line = static_cast<std::int32_t>(f.pos.line);
  }
  s.tool = to_dds(st.tool_c);
  s.base = to_dds(st.base_c);
  const io::IoImage& img = cell.io().image();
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
    e.softkey_count = static_cast<std::uint8_t>(std::min(m.softkeys.size(), e.softkeys.size()));
    for (std::size_t k = 0; k < e.softkey_count; ++k) e.softkeys[k] = m.softkeys[k];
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

// Contract B (vm::ProgramRun::set_datalist_listener): attached when the controller has it.
template <typename Run, typename F>
bool attach_datalist_listener(Run& run, F&& f) {
  if constexpr (requires { run.set_datalist_listener(f); }) {
    run.set_datalist_listener(std::forward<F>(f));
    return true;
  } else {
    return false;
  }
}

}  // namespace

/// The controller's side of the DDS commands, executed on the tick thread (Bridge::poll_commands).
class Handler final : public dds::CommandHandler {
 public:
  Handler(Cell& cell, bool sim, DdsFace& face) : cell_(cell), sim_(sim), face_(face) {}
  ~Handler() override { join_calibration(); }

  void set_bridge(dds::Bridge* b) { bridge_ = b; }

  dds::CommandResult select_program(std::string_view program) override {
    if (cell_.run().state() == vm::ProgramState::Running)
      return refused("select_program: refused while the program runs (stop it first)");
    const auto file = find_program(cell_.robot_dir(), std::string(program));
    if (!file)
      return result(dds::Result::InvalidArgument, "select_program: no program " +
                                                      std::string(program) + ".SRC in " +
                                                      (cell_.robot_dir() / "Program").string());
    std::string error;
    std::ostringstream diag;
    if (!cell_.select(*file, error, &diag)) {
      std::cerr << "krcell serve: select " << program << ":\n" << diag.str();
      return result(dds::Result::Failed, error);
    }
    std::cout << "[" << cell_.robot_time_s() << " s] selected " << file->filename().string()
              << "\n";
    face_.program_changed();
    return ok("selected " + cell_.program());
  }
  dds::CommandResult start() override {
    return cell_.run().start() ? ok("started") : refused("start: no program selected or stopped");
  }
  dds::CommandResult stop() override {
    return cell_.run().stop() ? ok("stopped") : refused("stop: the program is not running");
  }
  dds::CommandResult reset() override {
    return cell_.run().reset() ? ok("reset") : refused("reset: no program selected");
  }
  dds::CommandResult cancel() override {
    if (!cell_.run().cancel()) return refused("cancel: no program selected");
    cell_.deselect();
    face_.program_changed();
    return ok("deselected");
  }
  dds::CommandResult set_override(double percent) override {
    return cell_.run().set_override(percent) ? ok("override set")
                                             : refused("set_override: $OV_PRO not available");
  }
  dds::CommandResult acknowledge(std::uint32_t id) override {
    auto& w = cell_.run().message_window_mut();
    if (id == 0)
      return w.confirm_all() > 0 ? ok("acknowledged")
                                 : refused("acknowledge: nothing to acknowledge");
    return w.confirm(static_cast<std::int32_t>(id))
               ? ok("acknowledged")
               : refused("acknowledge: no acknowledgement message " + std::to_string(id));
  }
  dds::CommandResult block_selection(std::string_view module, std::int32_t line) override {
    if (!krl::iequals(std::string(module), cell_.program()))
      return result(dds::Result::InvalidArgument,
                    "block_selection: module must be the selected program " +
                        (cell_.program().empty() ? std::string("(none)") : cell_.program()));
    return cell_.run().select_line(static_cast<std::uint32_t>(line))
               ? ok("block selected")
               : refused("block_selection: no statement at or after line " + std::to_string(line) +
                         " (or the program runs)");
  }
  dds::CommandResult write_variable(std::string_view name, std::string_view value) override {
    std::string error;
    return cell_.run().write_variable(std::string(name), std::string(value), error)
               ? ok("written")
               : result(dds::Result::InvalidArgument, "write_variable: " + error);
  }
  dds::CommandResult set_sim_input(std::uint32_t index, bool value) override {
    if (!sim_)
      return result(dds::Result::NotSupported, "set_sim_input: no sim plugin in this cell");
    if (!cell_.sim_owns_input(index))
      return result(dds::Result::InvalidArgument, "set_sim_input: $IN[" + std::to_string(index) +
                                                      "] is not an input of a sim plugin");
    cell_.force_input(index, value);
    return ok("input set");
  }
  dds::CommandResult dialog_answer(std::uint32_t id, int key) override {
    return cell_.run().message_window_mut().answer_dialog(static_cast<std::int32_t>(id), key)
               ? ok("answered")
               : refused("dialog_answer: no open dialog " + std::to_string(id) + " with soft key " +
                         std::to_string(key));
  }

  // ---- HotEdit online (cell/edit/hotedit_online.h), one session per selected program ----
#ifdef KRCELL_WITH_EDIT
  void set_hotedit_limits(const edit::HotEditLimits& l) {
    limits_ = l;
  }
  dds::CommandResult hotedit(std::string_view point, std::string_view system,
                             const dds::Frame& o) override {
    const edit::ShiftSystem sys = system == "BASE"    ? edit::ShiftSystem::Base
                                  : system == "TCP"   ? edit::ShiftSystem::Tcp
                                  : system == "WORLD" ? edit::ShiftSystem::World
                                                      : edit::ShiftSystem::Tts;
    return edit_call([&](edit::HotEditSession& s) {
      return s.apply(std::string(point), sys, motion::Frame{o.x, o.y, o.z, o.a, o.b, o.c});
    });
  }
  dds::CommandResult hotedit_undo(std::string_view point) override {
    return edit_call([&](edit::HotEditSession& s) { return s.undo(std::string(point)); });
  }
  dds::CommandResult hotedit_save() override {
    return edit_call([&](edit::HotEditSession& s) { return s.save(); });
  }
#endif

  // ---- base calibration on a worker thread ----
  dds::CommandResult calibrate_base(std::int32_t n) override {
#ifdef KRCELL_WITH_VISION
    if (!vision_)
      return result(dds::Result::NotSupported,
                    "calibrate_base: this cell has no vision: section in its config");
    if (job_)
      return result(dds::Result::Busy, "calibrate_base: base " + std::to_string(job_->base) +
                                           " is still being calibrated");
    if (vision_->config().find_base(n) == nullptr)
      return result(dds::Result::InvalidArgument,
                    "calibrate_base: status 9605: no `bases` entry for base " + std::to_string(n) +
                        " in " + vision_->config().file);
    job_ = std::make_unique<Job>();
    job_->base = n;
    Job* j = job_.get();
    vision::CalibrationService* svc = vision_.get();
    j->thread = std::thread([j, svc] {
      j->outcome = svc->calibrate_base(j->base);
      j->done.store(true, std::memory_order_release);
    });
    return dds::CommandResult::later();
#else
    (void)n;
    return result(dds::Result::NotSupported, "calibrate_base: krcell built without vision");
#endif
  }

#ifdef KRCELL_WITH_VISION
  void set_vision(std::unique_ptr<vision::CalibrationService> svc) {
    vision_ = std::move(svc);
  }
#endif

  /// Tick thread: finishes a calibration whose worker is done. Assigns BASE_DATA[n] through
  /// the controller (its persistence writes $CONFIG.DAT), publishes it, replies.
  void poll() {
#ifdef KRCELL_WITH_VISION
    if (!job_ || !job_->done.load(std::memory_order_acquire)) return;
    job_->thread.join();
    const vision::CalibrationOutcome& o = job_->outcome;
    const int n = job_->base;
    dds::CommandResult r;
    if (o.status != 0) {
      r = result(dds::Result::Failed,
                 "calibrate_base: status " + std::to_string(o.status) + ": " + o.message);
    } else {
      const std::string path = "BASE_DATA[" + std::to_string(n) + "]";
      const std::string literal = vision::krl_frame_text(o.result.frame);
      std::string error;
      if (!cell_.run().write_variable(path, literal, error)) {
        r = result(dds::Result::Failed,
                   "calibrate_base: status 0 but " + path + " not assigned: " + error);
      } else {
        dds::Calibration c;
        c.base_number = n;
        c.frame = to_dds(o.result.frame);
        c.residual_mm = o.result.sigma_position_norm_mm;
        c.residual_deg = o.result.sigma_rotation_norm_deg;
        c.rms_px = o.result.rms_px;
        c.image_path = vision_->config().source.path;
        bridge_->publish_calibration(c);
        char rms[32];
        std::snprintf(rms, sizeof rms, "%.3f", o.result.rms_px);
        r = ok("status 0: " + path + "=" + literal + " (rms " + rms + " px)");
      }
    }
    std::cout << "[" << cell_.robot_time_s() << " s] calibrate_base " << n << ": " << r.text.view()
              << "\n";
    bridge_->complete(dds::CommandKind::CalibrateBase, r);
    job_.reset();
#endif
  }

  void join_calibration() {
#ifdef KRCELL_WITH_VISION
    if (job_ && job_->thread.joinable()) job_->thread.join();
    job_.reset();
#endif
  }

 private:
  Cell& cell_;
  bool sim_;
  DdsFace& face_;
  dds::Bridge* bridge_ = nullptr;
#ifdef KRCELL_WITH_EDIT
  edit::HotEditLimits limits_;
  std::unique_ptr<edit::HotEditSession> session_;
  std::uint64_t session_generation_ = 0;
  // The session belongs to the selected program; a new selection starts a new one.
  template <typename F>
  dds::CommandResult edit_call(F&& f) {
    try {
      if (!session_ || session_generation_ != cell_.generation()) {
        session_.reset();
        session_ = std::make_unique<edit::HotEditSession>(cell_.run(), limits_);
        session_generation_ = cell_.generation();
      }
      const edit::HotEditResult r = f(*session_);
      if (r.ok) return ok(r.text);
      // 9724: the advance run or the main run has reached the point already.
      return result(r.number == 9724 ? dds::Result::RefusedState : dds::Result::InvalidArgument,
                    r.text);
    } catch (const std::exception& e) {
      return result(dds::Result::Failed, std::string("hotedit: ") + e.what());
    }
  }
#endif
#ifdef KRCELL_WITH_VISION
  struct Job {
    std::thread thread;
    std::atomic<bool> done{false};
    int base = 0;
    vision::CalibrationOutcome outcome;
  };
  std::unique_ptr<vision::CalibrationService> vision_;
  std::unique_ptr<Job> job_;
#endif
};

DdsFace::DdsFace(Cell& cell, io::PluginHost& host, bool sim, const YAML::Node& root,
                 const std::string& config_file, const std::string& cell_name,
                 const std::string& robot_name, const motion::RobotModel& model)
    : cell_(cell),
      host_(host),
      snapshot_(std::make_unique<dds::CellSnapshot>()),
      io_(std::make_unique<dds::IoSnapshot>()),
      messages_(std::make_unique<dds::MessageList>()),
      plugins_(std::make_unique<dds::PluginHealthList>()) {
  const std::string dir = fs::path(config_file).parent_path().string();
  handler_ = std::make_unique<Handler>(cell, sim, *this);
#ifdef KRCELL_WITH_EDIT
  if (root["hotedit"])
    handler_->set_hotedit_limits(edit::hotedit_limits_from_yaml(root["hotedit"], config_file));
#endif
#ifdef KRCELL_WITH_VISION
  if (root["vision"]) {
    auto svc = std::make_unique<vision::CalibrationService>(
        vision::VisionConfig::from_yaml(root, config_file, dir.empty() ? "." : dir));
    // BASE_DATA[n] is assigned through the running controller (its persistence writes
    // $CONFIG.DAT); the service never writes the file behind its back.
    svc->set_persist(false);
    handler_->set_vision(std::move(svc));
  }
#endif
  bridge_ = std::make_unique<dds::Bridge>(dds::bridge_config_from_yaml(
      root["dds"], cell_name, robot_name, config_file, dir.empty() ? "." : dir));
  handler_->set_bridge(bridge_.get());
  config_ = std::make_unique<dds::CellConfig>(cell_config(model));
  publish_config();
}

DdsFace::~DdsFace() {
  handler_->join_calibration();
  bridge_.reset();
}

/// TOOL_DATA[n] / BASE_DATA[n] of the running controller (valid entries only) into the config:
/// the six REAL cells X, Y, Z, A, B, C of each FRAME.
void fill_frames(const vm::ProgramRun& run, dds::CellConfig& c) {
  const vm::Interpreter& vm = run.interpreter();
  for (const auto& [name, count, out] :
       {std::tuple<const char*, int, std::vector<dds::NumberedFrame>*>{"TOOL_DATA", 16, &c.tools},
        {"BASE_DATA", 32, &c.bases}}) {
    out->clear();
    for (int n = 1; n <= count; ++n) {
      const std::string path = std::string(name) + "[" + std::to_string(n) + "]";
      const vm::Interpreter::Resolved r = vm.resolve(path);
      if (!r.found || r.addr >= 0 || r.count != 6) continue;  // data-list statics only
      const auto first = static_cast<std::size_t>(~r.addr);
      double v[6];
      bool valid = true;
      for (std::size_t k = 0; k < 6; ++k) {
        valid = valid && vm.statics_valid()[first + k] != 0;
        v[k] = std::bit_cast<float>(vm.statics()[first + k]);
      }
      if (valid) out->push_back({n, path, dds::Frame{v[0], v[1], v[2], v[3], v[4], v[5]}});
    }
  }
}

void DdsFace::publish_config() {
  if (cell_.has_program()) fill_frames(cell_.run(), *config_);
  bridge_->publish_config(*config_);
  config_dirty_ = false;
}

bool DdsFace::program_changed() {
  vm::ProgramRun& run = cell_.run();
  dds::Bridge* b = bridge_.get();
  const double offset_s = static_cast<double>(cell_.time_offset()) / 1e9;
  publish_config();
  bool* dirty = &config_dirty_;
  const bool events = attach_datalist_listener(run, [b, offset_s, dirty](const auto& ev) {
    // A new tool or base (a calibration, a program's assignment): the config follows.
    if (ev.variable == "TOOL_DATA" || ev.variable == "BASE_DATA") *dirty = true;
    dds::DatalistChange c;
    c.robot_time_s = offset_s + ev.robot_time_s;
    c.module = ev.module;
    c.variable = ev.variable;
    c.value = ev.value;
    b->publish_datalist_change(c);  // non-blocking: a bounded queue to the publisher thread
  });
  dds::ProgramSource p;
  p.selected_module = cell_.program();
  for (ModuleFile& m : cell_.program_text())
    p.modules.push_back({std::move(m.name), std::move(m.file), std::move(m.source)});
  bridge_->publish_program(p);
  return events;
}

void DdsFace::tick() {
  const vm::ProgramRun& run = cell_.run();
  fill_snapshot(cell_, *snapshot_, *io_, ++seq_);
  bridge_->publish(*snapshot_, *io_);
  if (run.message_window().revision() != message_rev_ ||
      message_generation_ != cell_.generation()) {
    message_rev_ = run.message_window().revision();
    message_generation_ = cell_.generation();
    fill_messages(run.message_window(), *messages_);
    bridge_->publish_messages(*messages_);
  }
  if (seq_ % 83 == 1) {  // about once a second: health() allocates
    fill_plugins(host_, *plugins_);
    bridge_->publish_plugins(*plugins_);
  }
  bridge_->poll_commands(*handler_);
  handler_->poll();
  if (config_dirty_) publish_config();  // rare: a TOOL_DATA/BASE_DATA change
}

}  // namespace krcell::cli::serve

#endif
