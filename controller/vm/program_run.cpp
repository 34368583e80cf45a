#include "vm/program_run.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "krl/ast.h"
#include "krl/program.h"
#include "vm/values.h"

namespace krcell::vm {

std::optional<InputEvent> parse_input_event(const std::string& text, std::string& error) {
  InputEvent ev;
  char* end = nullptr;
  const double t = std::strtod(text.c_str(), &end);
  if (end == text.c_str()) {
    error = "expected a time in seconds";
    return std::nullopt;
  }
  if (!(t >= 0)) {
    error = "negative time";
    return std::nullopt;
  }
  ev.t = static_cast<system::RobotTimeNs>(std::llround(t * 1e9));
  std::string rest;
  for (const char* c = end; *c; ++c) {
    if (*c != ' ' && *c != '\t')
      rest += static_cast<char>(std::toupper(static_cast<unsigned char>(*c)));
  }
  std::string head;
  if (rest.rfind("$IN[", 0) == 0) {
    head = "$IN[";
  } else if (rest.rfind("$ANIN[", 0) == 0) {
    head = "$ANIN[";
    ev.analog = true;
  } else {
    error = "expected $IN[n]=TRUE|FALSE or $ANIN[n]=value";
    return std::nullopt;
  }
  const std::size_t close = rest.find("]=");
  if (close == std::string::npos) {
    error = "expected ]=";
    return std::nullopt;
  }
  char* iend = nullptr;
  const long n = std::strtol(rest.c_str() + head.size(), &iend, 10);
  if (iend != rest.c_str() + close || n < 1 || n > (ev.analog ? 32 : 4096)) {
    error = ev.analog ? "index must be 1..32" : "index must be 1..4096";
    return std::nullopt;
  }
  ev.index = static_cast<std::uint32_t>(n);
  const std::string value = rest.substr(close + 2);
  if (ev.analog) {
    char* vend = nullptr;
    ev.value = std::strtof(value.c_str(), &vend);
    if (value.empty() || *vend != '\0' || !(ev.value >= -1.0f && ev.value <= 1.0f)) {
      error = "analog value must be in -1.0..+1.0";
      return std::nullopt;
    }
  } else if (value == "TRUE" || value == "FALSE") {
    ev.value = value == "TRUE" ? 1.0f : 0.0f;
  } else {
    error = "expected TRUE or FALSE";
    return std::nullopt;
  }
  return ev;
}

const char* program_state_name(ProgramState s) {
  switch (s) {
    case ProgramState::None:
      return "none";
    case ProgramState::Selected:
      return "selected";
    case ProgramState::Running:
      return "running";
    case ProgramState::Stopped:
      return "stopped";
    case ProgramState::Ended:
      return "ended";
    case ProgramState::Error:
      return "error";
  }
  return "?";
}

const char* run_end_name(RunEnd e) {
  switch (e) {
    case RunEnd::Ended:
      return "ended";
    case RunEnd::Error:
      return "error";
    case RunEnd::Stopped:
      return "stopped";
    case RunEnd::Timeout:
      return "timeout";
  }
  return "?";
}

std::unique_ptr<ProgramRun> ProgramRun::load(const std::string& main,
                                             const std::vector<std::string>& more,
                                             std::unique_ptr<krl::CheckResult>& checked,
                                             krl::DiagnosticSink& compile_diags,
                                             const HostFunctions& host) {
  namespace fs = std::filesystem;
  std::vector<std::string> paths{main};
  // The main program's data list beside it (any case of the extension).
  const fs::path mp(main);
  std::error_code ec;
  if (fs::is_directory(mp.parent_path().empty() ? fs::path(".") : mp.parent_path(), ec)) {
    for (const auto& entry :
         fs::directory_iterator(mp.parent_path().empty() ? fs::path(".") : mp.parent_path(), ec)) {
      const fs::path& p = entry.path();
      if (p.stem() == mp.stem() && krl::iequals(p.extension().string(), ".DAT")) {
        paths.push_back(p.string());
      }
    }
  }
  // A module named twice (the data list beside the main program also given explicitly) is
  // loaded once.
  for (const std::string& m : more) {
    bool dup = false;
    for (const std::string& p : paths) {
      std::error_code eq_ec;
      if (fs::equivalent(p, m, eq_ec)) dup = true;
    }
    if (!dup) paths.push_back(m);
  }
  krl::CheckOptions check_options;
  check_options.host_prototypes = host_prototypes(host);
  checked = krl::check_paths(paths, check_options);
  if (checked->user_error_count() > 0 || !checked->program || checked->modules.empty() ||
      checked->modules[0]->routines.empty()) {
    return nullptr;
  }
  std::unique_ptr<ProgramRun> run(new ProgramRun);
  run->checked_ = checked.get();
  run->host_ = host;
  run->image_ = compile(*checked->program, compile_diags);
  if (compile_diags.error_count() > 0) return nullptr;
  const std::string main_name(checked->modules[0]->routines[0]->name.upper);
  run->main_module_ = std::string(checked->modules[0]->name);
  for (std::size_t i = 0; i < run->image_->codes.size(); ++i) {
    const Code& c = run->image_->codes[i];
    if (c.name == main_name && c.module == run->main_module_) {
      run->main_code_ = static_cast<std::int32_t>(i);
    }
  }
  if (run->main_code_ < 0) return nullptr;
  return run;
}

bool ProgramRun::begin(const RunOptions& options) {
  // What refers to the interpreter goes before it (a second begin() replaces both).
  stop_hooks_.reset();
  motion_.reset();
  options_ = options;
  vclock_ = std::make_unique<system::VirtualClock>();
  rclock_ = std::make_unique<system::RealClock>();
  clock_ = options.fast ? static_cast<system::Clock*>(vclock_.get()) : rclock_.get();
  vm_ = std::make_unique<Interpreter>(*image_, *clock_);
  vm_->bind_host_functions(host_);
  digin_ = std::make_unique<CoreDigin>();
  vm_->set_digin_source(digin_.get());
  persistence_.reset();
  error_stop_ = stop_seen_ = stop_request_ = false;
  stop_msg_ = 0;
  stop_error_ = {};
  in_var_ = image_->find_static("$IN");
  anin_var_ = image_->find_static("$ANIN");
  state_ = ProgramState::Error;
  if (!vm_->load_statics()) return false;
  set_system_defaults(options);
  stopmess_ = image_->find_static("$STOPMESS");
  motion::RobotModel model;
  if (options.robot) {
    model = *options.robot;
  } else {
    try {
      model = motion::find_robot_model(default_robots_dir(), motion::kDefaultRobotModel);
    } catch (const motion::RobotModelError& e) {
      messages_.push_back(std::string("robot model: ") + e.what());
      vm_->fail_at(krl::Err::NotExecutedYet, std::string("no robot model: ") + e.what(), {},
                   main_module_);
      return false;
    }
  }
  {
    // Machine data of $DIGIN1..6 (the core serves those no plugin serves): the options', or
    // the robot model's `digin:` when the options configure no channel.
    DiginMachineData md = options.digin;
    if (std::all_of(md.begin(), md.end(), [](const DiginConfig& c) { return c.bits == 0; })) {
      md = model.digin;
    }
    const StaticVar* in = image_->find_static("$IN");
    const StaticVar* out = image_->find_static("$OUT");
    const std::string bad = CoreDigin::validate(md, in ? in->count : 0, out ? out->count : 0);
    if (!bad.empty()) {
      messages_.push_back("machine data: " + bad);
      vm_->fail_at(krl::Err::DiginNotConfigured, "machine data: " + bad, {}, main_module_);
      return false;
    }
    digin_->configure(*vm_, md, options.io);
  }
  motion_ = std::make_unique<MotionLink>(*image_, *vm_, model,
                                         static_cast<double>(options.ipo_cycle) / 1e9);
  motion_->set_defaults(options.start_axes);
  motion_->on_note = [this](krl::Err code, const std::string& module, std::uint32_t line,
                            const std::string& text) { note(code, module, line, text); };
  stop_hooks_ = std::make_unique<StopHooks>(*this, *motion_);
  vm_->set_hooks(stop_hooks_.get());
  vm_->set_message_window(&window_);
  if (options.persist) persistence_ = Persistence::build(*image_, messages_);
  script_ = options.inputs;
  std::stable_sort(script_.begin(), script_.end(),
                   [](const InputEvent& a, const InputEvent& b) { return a.t < b.t; });
  next_input_ = 0;
  vm_->start(main_code_);
  sub_.reset();
  sub_error_reported_ = false;
  if (!options.submit.empty()) {
    const std::string name = krl::to_upper_ascii(options.submit);
    const std::int32_t code = image_->find_code(name);
    const krl::Program& prog = *image_->program;
    bool is_sub = false;
    for (const auto& m : prog.modules) {
      if (krl::iequals(m.name, name) && m.submit) is_sub = true;
    }
    if (code < 0 || !is_sub) {
      messages_.push_back("submit: no submit program " + name + ".SUB among the modules");
      vm_->fail_at(krl::Err::NotExecutedYet, "no submit program " + name + ".SUB", {},
                   main_module_);
      state_ = ProgramState::Error;
      return false;
    }
    sub_ = std::make_unique<Interpreter>(*image_, *clock_, *vm_);
    sub_->set_message_window(&window_);
    sub_->set_digin_source(digin_.get());
    sub_->bind_host_functions(host_);
    sub_->start(code);
  }
  last_flush_ = last_tick_ = clock_->now();
  ticker_ = std::make_unique<system::Ticker>(*clock_, options.ipo_cycle);
  state_ = ProgramState::Selected;
  return true;
}

void ProgramRun::update_step_mode() {
  if (pro_mode_ == nullptr) pro_mode_ = image_->find_static("$PRO_MODE");
  StepMode m = StepMode::Go;
  if (pro_mode_ != nullptr && vm_->statics_valid()[pro_mode_->first]) {
    // ENUM PRO_MODE GO,MSTEP,ISTEP,PSTEP,BSTEP,CSTEP (ordinals from 1); BSTEP steps like ISTEP.
    switch (vm_->statics()[pro_mode_->first]) {
      case 2:
        m = StepMode::MStep;
        break;
      case 3:
      case 5:
        m = StepMode::IStep;
        break;
      case 4:
        m = StepMode::PStep;
        break;
      case 6:
        m = StepMode::CStep;
        break;
      default:
        break;
    }
  }
  if (m != vm_->step_mode()) {
    vm_->set_step(m);
    if (m != StepMode::Go) vm_->arm_step();
  }
}

bool ProgramRun::set_override(double percent) {
  const StaticVar* v = image_->find_static("$OV_PRO");
  if (!vm_ || v == nullptr || !(percent >= 0 && percent <= 100)) return false;
  vm_->statics()[v->first] = static_cast<std::uint32_t>(std::lround(percent));
  vm_->statics_valid()[v->first] = 1;
  return true;
}

double ProgramRun::override_percent() const {
  const StaticVar* v = image_->find_static("$OV_PRO");
  if (!vm_ || v == nullptr || !vm_->statics_valid()[v->first]) return 100;
  return static_cast<double>(static_cast<std::int32_t>(vm_->statics()[v->first]));
}

std::string ProgramRun::mode_op() const {
  return options_.mode_op;
}

void ProgramRun::inject_input(const InputEvent& ev) {
  const StaticVar* var = ev.analog ? anin_var_ : in_var_;
  if (!vm_ || var == nullptr || ev.index < 1 || ev.index > var->count) return;
  vm_->statics()[var->first + ev.index - 1] =
      ev.analog ? std::bit_cast<std::uint32_t>(ev.value) : (ev.value != 0.0f ? 1u : 0u);
  vm_->statics_valid()[var->first + ev.index - 1] = 1;
}

bool ProgramRun::write_variable(const std::string& path, const std::string& value,
                                std::string& error) {
  if (!vm_) {
    error = "no program";
    return false;
  }
  return vm_->write_text(path, value, error);
}

void ProgramRun::wait_next() {
  if (ticker_) ticker_->wait_next();
}

bool ProgramRun::start() {
  if (state_ != ProgramState::Selected && state_ != ProgramState::Stopped) return false;
  // A program cannot be started while its stop message waits for acknowledgement (manual 4.x,
  // CONFIRM).
  if (stop_msg_ != 0 && window_.exists(stop_msg_)) return false;
  error_stop_ = stop_seen_ = bco_stopped_ = false;
  vm_->set_stopped(false);
  if (vm_->status() == RunStatus::Halted) vm_->resume();
  motion_->main_run().start();
  state_ = ProgramState::Running;
  step_wait_ = false;
  update_step_mode();
  vm_->arm_step();  // the next step starts here (#MSTEP, #ISTEP, #PSTEP, #CSTEP)
  return true;
}

bool ProgramRun::stop() {
  if (state_ != ProgramState::Running) return false;
  motion_->main_run().stop();
  state_ = ProgramState::Stopped;
  vm_->set_stopped(true);
  return true;
}

bool ProgramRun::reset() {
  if (state_ == ProgramState::None || !vm_ || !motion_) return false;
  motion_->main_run().reset();
  vm_->start(main_code_);
  vm_->digin_clear();
  vm_->set_stopped(false);
  error_stop_ = stop_seen_ = stop_request_ = false;
  persist_flush();
  window_.clear_program_messages();  // dialogs and Clear_P_Reset messages (KSS 8)
  state_ = ProgramState::Selected;
  return true;
}

bool ProgramRun::cancel() {
  if (state_ == ProgramState::None || !vm_ || !motion_) return false;
  motion_->main_run().reset();
  vm_->digin_clear();
  vm_->set_stopped(false);
  error_stop_ = stop_seen_ = stop_request_ = false;
  persist_flush();
  window_.clear_program_messages();  // dialogs and Clear_P_Reset messages (KSS 8)
  state_ = ProgramState::None;
  return true;
}

bool ProgramRun::select_line(std::uint32_t line) {
  if (state_ == ProgramState::None || state_ == ProgramState::Running || !vm_ || !motion_)
    return false;
  const Code& main = image_->codes[static_cast<std::size_t>(main_code_)];
  for (std::uint32_t pc = 0; pc < main.instrs.size(); ++pc) {
    if ((main.instrs[pc].flags & kStmtStart) != 0 && main.pos[pc].line >= line) {
      motion_->main_run().reset();
      vm_->start_at(main_code_, pc);
      vm_->digin_clear();
      vm_->set_stopped(false);
      error_stop_ = stop_seen_ = stop_request_ = false;
      state_ = ProgramState::Selected;
      return true;
    }
  }
  return false;
}

void ProgramRun::tick() {
  if (!vm_ || !motion_) return;  // begin() failed
  const system::RobotTimeNs now = clock_->now();
  // 1. inputs: the plugins', then the scripted ones
  if (options_.io) options_.io->inputs(*this);
  while (next_input_ < script_.size() && script_[next_input_].t <= now) {
    inject_input(script_[next_input_++]);
  }
  // 2. cyclic evaluations ($TIMER; DIGIN ON; $CYCFLAG with the interrupt conditions)
  tick_system(now - last_tick_);
  last_tick_ = now;
  // 3. interrupt conditions (also while stopped: error_stop.cpp)
  tick_stop_state();
  // 4. the main run, PULSE timing
  motion_->tick();
  vm_->tick_pulses();
  if (options_.bco_stop && state_ == ProgramState::Running) check_bco_reached();
  if (auto fault = motion_->take_fault()) {
    CodePos pos{0, fault->line, 1};
    for (const Code& c : image_->codes) {
      if (c.module == fault->module && !c.pos.empty()) {
        pos.file = c.pos[0].file;
        break;
      }
    }
    if (is_stop_message(fault->code)) {
      RuntimeError e;
      e.code = fault->code;
      e.detail = fault->detail;
      e.pos = pos;
      e.module = fault->module;
      enter_error_stop(e);
    } else {
      vm_->fail_at(fault->code, fault->detail, pos, fault->module);
    }
  }
  // 5. the interpreter; at END the program has ended when the robot has
  const bool running = state_ == ProgramState::Running;
  RunStatus rs = vm_->status();
  if (running) update_step_mode();
  if (running && step_wait_ && vm_->step_mode() == StepMode::Go) {
    // Switched from a step mode to #GO while the step's motion runs: the program goes on
    // without Start (manual 1.5.2).
    step_wait_ = false;
  }
  if (running && step_wait_) {
    // A step ended: the robot finishes the motion(s) of the step, then the program stops.
    if (motion_->idle()) {
      step_wait_ = false;
      motion_->main_run().stop();
      state_ = ProgramState::Stopped;
    }
  } else if (running && rs != RunStatus::Error && (rs != RunStatus::Ended || vm_->routines_due())) {
    rs = vm_->run(options_.budget_per_tick);
    if (vm_->take_step_hit()) {
      // #CSTEP: an approximated motion runs on into the next one; the others stop exactly
      // (they run without advance processing).
      if (vm_->step_mode() == StepMode::CStep && motion_->main_run().last_wants_approx()) {
        vm_->arm_step();
      } else {
        step_wait_ = true;
        motion_->program_end();  // no successor: exact positioning at the step's last point
      }
    }
  } else if (state_ == ProgramState::Stopped && vm_->stop_routines_due()) {
    // Stopped: only the $STOPMESS/$ALARM_STOP interrupt routines run, without stepping (they
    // are not part of the program's step).
    const StepMode m = vm_->step_mode();
    vm_->set_step(StepMode::Go);
    rs = vm_->run(options_.budget_per_tick);
    vm_->set_step(m);
  }
  if (stop_request_) {
    // The planner refused a motion with a stop message (StopHooks::move).
    stop_request_ = false;
    enter_error_stop(stop_error_);
  }
  update_wait_message();
  if (rs == RunStatus::Error && state_ != ProgramState::Error) {
    const RuntimeError& e = vm_->error();
    window_.add(system::MessageKind::Ack, static_cast<std::int32_t>(e.code), e.module,
                clock_->now(), e.message());
    motion_->main_run().stop();
    state_ = ProgramState::Error;
    persist_flush();
  }
  if (rs == RunStatus::Ended && state_ == ProgramState::Running) {
    motion_->program_end();
    if (motion_->idle()) {
      state_ = ProgramState::Ended;
      persist_flush();
    }
  }
  if (rs == RunStatus::Halted && state_ == ProgramState::Running) {
    // HALT: the program stops; the last motion is completed (manual 4.4).
    state_ = ProgramState::Stopped;
  }
  if (state_ == ProgramState::Stopped && !vm_->stopped()) vm_->set_stopped(true);
  // 5b. the submit interpreter, whatever the robot program does
  if (sub_) {
    const RunStatus ss = sub_->status();
    if (ss != RunStatus::Error && ss != RunStatus::Ended)
      sub_->run(options_.submit_budget_per_tick);
    if (sub_->status() == RunStatus::Error && !sub_error_reported_) {
      const RuntimeError& e = sub_->error();
      window_.add(system::MessageKind::Ack, static_cast<std::int32_t>(e.code), e.module,
                  clock_->now(), "submit: " + e.message());
      sub_error_reported_ = true;
    }
  }
  // 6. outputs to the plugins; 7. observers
  if (options_.io) options_.io->outputs(*this);
  if (options_.observer) options_.observer->tick(*this);
  if ((persistence_ || datalist_listener_) && now - last_flush_ >= options_.flush_interval) {
    persist_flush();
    last_flush_ = now;
  }
}

void ProgramRun::check_bco_reached() {
  for (const motion::MotionEvent& e : motion_->main_run().events()) {
    if (e.kind != motion::MotionEvent::Kind::kMotionEnd || e.detail != motion::kBcoRunDetail)
      continue;
    const std::string mode = mode_op();
    if (mode != "T1" && mode != "T2") return;
    stop();
    bco_stopped_ = true;
    note(krl::Err::BcoReached, e.src.module, static_cast<std::uint32_t>(e.src.line),
         std::string(krl::error_info(krl::Err::BcoReached).text));
    return;
  }
}

void ProgramRun::note(krl::Err code, const std::string& module, std::uint32_t line,
                      const std::string& text) {
  messages_.push_back(module + ":" + std::to_string(line) + ": note " +
                      std::to_string(static_cast<int>(code)) + ": " + text);
  window_.add(system::MessageKind::Notify, static_cast<std::int32_t>(code), module, clock_->now(),
              text + " (line " + std::to_string(line) + ")");
}

std::optional<NoteFields> parse_note(std::string_view message) {
  // The form note() writes: "MODULE:LINE: note NUMBER: text".
  constexpr std::string_view kNote = ": note ";
  const std::size_t at = message.find(kNote);
  const std::size_t colon = message.find(':');
  if (at == std::string_view::npos || colon >= at) return std::nullopt;
  const std::size_t num_end = message.find(':', at + kNote.size());
  if (num_end == std::string_view::npos) return std::nullopt;
  auto number = [](std::string_view d, std::uint32_t& out) {
    if (d.empty() || d.size() > 9 || d.find_first_not_of("0123456789") != std::string_view::npos)
      return false;
    out = static_cast<std::uint32_t>(std::stoul(std::string(d)));
    return true;
  };
  NoteFields f;
  if (!number(message.substr(colon + 1, at - colon - 1), f.line) ||
      !number(message.substr(at + kNote.size(), num_end - at - kNote.size()), f.number)) {
    return std::nullopt;
  }
  f.module = std::string(message.substr(0, colon));
  return f;
}

RunEnd ProgramRun::run(const RunOptions& options) {
  if (!begin(options)) return RunEnd::Error;
  start();
  for (;;) {
    tick();
    switch (state_) {
      case ProgramState::Ended:
        return RunEnd::Ended;
      case ProgramState::Error:
        return RunEnd::Error;
      case ProgramState::Stopped:
        if (bco_stopped_) {
          start();  // unattended: the operator's second Start after the BCO run
          break;
        }
        if (error_stop_) {
          // Unattended: nobody acknowledges the stop message. The routines on $STOPMESS run
          // (their edge is seen the tick after the stop) until they wait for a condition.
          const bool routines = vm_->stop_routines_due() && vm_->status() != RunStatus::WaitFor;
          if (stop_ticks_ < 2 || routines) break;
          persist_flush();
          return RunEnd::Error;
        }
        persist_flush();
        return RunEnd::Stopped;
      default:
        break;
    }
    if (options.shutdown && options.shutdown->load(std::memory_order_relaxed)) {
      motion_->main_run().stop();
      persist_flush();
      return RunEnd::Stopped;
    }
    if (options.max_time >= 0 && clock_->now() >= options.max_time) {
      persist_flush();
      return RunEnd::Timeout;
    }
    wait_next();
  }
}

void ProgramRun::update_wait_message() {
  std::string text = vm_->wait_message();
  if (text == wait_text_) return;
  if (wait_handle_ != 0) window_.remove(wait_handle_);
  wait_handle_ = 0;
  wait_text_ = std::move(text);
  if (!wait_text_.empty()) {
    wait_handle_ =
        window_.add(system::MessageKind::State, 0, main_module_, clock_->now(), wait_text_);
  }
}

void ProgramRun::persist_flush() {
  if (!vm_ || (!persistence_ && !datalist_listener_)) return;
  const std::vector<std::uint32_t> dirty = vm_->take_dirty();
  if (datalist_listener_ && !dirty.empty()) {
    DatalistChangeEvent ev;
    ev.robot_time_s = robot_time_s();
    for (const std::uint32_t i : dirty) {
      const StaticVar& sv = image_->statics[i];
      ev.module = sv.module;
      ev.variable = sv.name;
      ev.value = krl_text(sv.type, vm_->statics().data() + sv.first,
                          vm_->statics_valid().data() + sv.first);
      datalist_listener_(ev);
    }
  }
  if (!persistence_) return;
  persistence_->update(dirty, vm_->statics().data(), vm_->statics_valid().data());
  persistence_->flush(messages_);
}

std::size_t ProgramRun::persisted_files() const {
  return persistence_ ? persistence_->file_count() : 0;
}

std::string default_robots_dir() {
  if (const char* env = std::getenv("KRCELL_ROBOTS_DIR"); env && *env) return env;
  return KRCELL_DEFAULT_ROBOTS_DIR;
}

ProgramPointer ProgramRun::advance_pointer() const {
  if (!vm_ || vm_->depth() == 0) return {};
  const FrameView top = vm_->frame(vm_->depth() - 1);
  return ProgramPointer{std::string(top.module), top.pos.line};
}

ProgramPointer ProgramRun::main_pointer() const {
  if (motion_) {
    if (const auto& m = motion_->state().main_run) {
      last_main_ = ProgramPointer{m->module, static_cast<std::uint32_t>(m->line)};
      return last_main_;
    }
    // Between two blocks of the queue the pointer stays on the block just finished.
    if (!motion_->idle() && last_main_.line != 0) return last_main_;
  }
  return advance_pointer();
}

double ProgramRun::robot_time_s() const {
  return clock_ ? static_cast<double>(clock_->now()) / 1e9 : 0.0;
}

std::string ProgramRun::error_place() const {
  const RuntimeError& e = error();
  const std::string file =
      e.pos.file < checked_->sources.size() ? checked_->sources.file(e.pos.file).path : "";
  return file + ":" + std::to_string(e.pos.line) + ":" + std::to_string(e.pos.col);
}

void ProgramRun::write_dump(system::JsonWriter& w, RunEnd end) const {
  w.begin_object();
  w.key("status").value(run_end_name(end));
  w.key("robot_time_s").value(robot_time_s());
  const Code& main = image_->codes[static_cast<std::size_t>(main_code_)];
  w.key("vars").begin_object();
  if (vm_) {
    for (const CellName& n : main.locals) {
      const krl::Symbol* s = image_->program->symbol(n.symbol);
      if (!s || !s->type) continue;
      w.key(n.name);
      write_json(w, s->type, vm_->main_frame_cells() + n.first, vm_->main_frame_valid() + n.first);
    }
    for (const StaticVar& v : image_->statics) {
      if (v.system || v.name.empty() || v.module != main_module_ || !v.type) continue;
      w.key(v.name);
      write_json(w, v.type, vm_->statics().data() + v.first, vm_->statics_valid().data() + v.first);
    }
  }
  w.end_object();
  w.key("outputs").begin_array();
  if (vm_) {
    const StaticVar* out = image_->find_static("$OUT");
    for (std::uint32_t k = 0; k < out->count; ++k) {
      if (vm_->statics_valid()[out->first + k] && vm_->statics()[out->first + k]) w.value(k + 1);
    }
  }
  w.end_array();
  w.key("messages").begin_array();
  for (const std::string& m : messages_) w.value(m);
  w.end_array();
  w.key("message_window").begin_array();
  for (const system::Message& m : window_.messages()) {
    w.begin_object();
    w.key("handle").value(m.handle);
    w.key("kind").value(system::message_kind_name(m.kind));
    w.key("number").value(m.number);
    w.key("source").value(m.source);
    w.key("time_s").value(static_cast<double>(m.time) / 1e9);
    w.key("text").value(m.text);
    if (m.kind == system::MessageKind::Dialog) {
      w.key("softkeys").begin_array();
      for (const std::string& k : m.softkeys) w.value(k);
      w.end_array();
    }
    w.end_object();
  }
  w.end_array();
  if (end == RunEnd::Error && vm_) {
    const RuntimeError& e = error();
    w.key("error").begin_object();
    w.key("number").value(static_cast<int>(e.code));
    w.key("file").value(e.pos.file < checked_->sources.size()
                            ? checked_->sources.file(e.pos.file).path
                            : std::string());
    w.key("line").value(e.pos.line);
    w.key("column").value(e.pos.col);
    w.key("text").value(e.message());
    w.end_object();
  }
  w.end_object();
}

std::optional<std::string> ProgramRun::value_json(const std::string& path) const {
  if (!vm_) return std::nullopt;
  const Interpreter::Resolved r = vm_->resolve(path, true);
  if (!r.found) return std::nullopt;
  system::JsonWriter w;
  write_json(w, r.type, vm_->cell_at(r.addr), vm_->valid_at(r.addr));
  return w.str();
}

}  // namespace krcell::vm
