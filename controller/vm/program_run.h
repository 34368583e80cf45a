// One KRL program selected and run on the default cell: load and check the files, compile,
// initialise the data lists, run on the clock with scripted inputs, and report the final state.
// `krcell run` and the conformance runner use it, so both see the same behaviour.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "krl/frontend.h"
#include "motion/robot_model.h"
#include "system/clock.h"
#include "system/json.h"
#include "vm/digin_core.h"
#include "vm/image.h"
#include "vm/interpreter.h"
#include "vm/motion_link.h"
#include "vm/persistence.h"

namespace krcell::vm {

/// A scripted input change: at robot time t, $IN[index] or $ANIN[index] takes a value.
struct InputEvent {
  system::RobotTimeNs t = 0;
  bool analog = false;
  std::uint32_t index = 0;
  float value = 0;
};

/// Parses "T $IN[3]=TRUE" or "T $ANIN[2]=0.5" (T in seconds); on failure returns nullopt with
/// the reason in `error`.
std::optional<InputEvent> parse_input_event(const std::string& text, std::string& error);

enum class RunEnd : std::uint8_t { Ended, Error, Stopped, Timeout };

/// Program states as on the controller (the pendant's status bar).
enum class ProgramState : std::uint8_t { None, Selected, Running, Stopped, Ended, Error };
const char* program_state_name(ProgramState s);  ///< "none", "selected", "running" ...
const char* run_end_name(RunEnd e);              ///< "ended", "error", "stopped", "timeout"

/// The fields of a notification line of ProgramRun::messages() ("MODULE:LINE: note NUMBER:
/// text", see ProgramRun::note); nullopt for the other lines.
struct NoteFields {
  std::string module;
  std::uint32_t line = 0;
  std::uint32_t number = 0;
};
std::optional<NoteFields> parse_note(std::string_view message);

class ProgramRun;

/// Sees the controller's state once per tick, after the interpreter ran (DESIGN.md step 7):
/// `--trace`, `--events`, tests.
class TickObserver {
 public:
  virtual ~TickObserver() = default;
  virtual void tick(const ProgramRun& run) = 0;
};

/// The I/O plugins' side of the tick (DESIGN.md steps 1 and 6), e.g. the plugin host of a cell:
/// copies the plugins' inputs into the $IN/$ANIN cells and the $OUT/$ANOUT cells out.
/// It also serves the static reads of $DIGIN1..6 when a plugin owns them (DiginSource).
class IoLink : public DiginSource {
 public:
  virtual void inputs(ProgramRun& run) = 0;
  virtual void outputs(ProgramRun& run) = 0;
  bool digin_request(int, std::uint32_t&) override { return false; }
  bool digin_poll(int, std::uint32_t, std::int32_t&, bool&) override { return false; }
};

/// Directory of the shipped robot models (configs/robots): $KRCELL_ROBOTS_DIR if set, else
/// the source tree's.
std::string default_robots_dir();

struct RunOptions {
  bool fast = true;                   ///< virtual clock (false: real time)
  system::RobotTimeNs max_time = -1;  ///< robot-time limit, -1 for none
  std::vector<InputEvent> inputs;     ///< any order
  system::RobotTimeNs ipo_cycle = 12'000'000;
  /// Interpreter jumps, calls and returns per tick (loop iterations; Interpreter::run).
  std::uint64_t budget_per_tick = 50'000;
  /// Write assignments to data-list variables back to their .DAT files (the controller does;
  /// `krcell run` does unless --no-persist). Off by default for tests on checked-in files.
  bool persist = false;
  /// Robot time between two flushes of the data lists (also flushed at the end, on an error,
  /// on a stop and on shutdown).
  system::RobotTimeNs flush_interval = 100'000'000;
  /// Set (e.g. by a SIGTERM handler) to shut down: the run stops at the next tick, the data
  /// lists are flushed, run() returns Stopped.
  const std::atomic<bool>* shutdown = nullptr;
  /// Submit program (a .SUB module of the program, e.g. "SPS"): started by begin() and run by
  /// the submit interpreter after the robot interpreter in every tick (DESIGN.md step 5),
  /// independent of the robot program's state; "" for none.
  std::string submit;
  std::uint64_t submit_budget_per_tick = 5'000;  ///< its jumps, calls and returns per tick
  /// $MODE_OP at start: "T1", "T2", "AUT" or "EX".
  std::string mode_op = "T1";
  /// Manual "BCO": in T1 and T2 the BCO run is made with the Start key held down, and when the
  /// robot has reached the programmed path the motion stops until Start is pressed again. On:
  /// at the end of a BCO run in T1/T2 the program goes to Stopped with the notification 9050
  /// "Programmed path reached (BCO)"; start() goes on. run() (unattended) presses Start again
  /// itself. Off (the default for library callers): no stop.
  bool bco_stop = false;
  /// The robot (default: kr6-2 from default_robots_dir()).
  std::optional<motion::RobotModel> robot;
  /// Axis position at start-up, degrees (the manual's {A1 0,A2 -90,A3 90,A4 0,A5 0,A6 0}).
  motion::AxisVector start_axes{0, -90, 90, 0, 0, 0};
  TickObserver* observer = nullptr;
  IoLink* io = nullptr;
  /// Machine data of $DIGIN1..6 served by the core when no plugin of `io` serves them
  /// (vm/digin_core.h): input range, $DIGINnCODE, strobe output and $STROBEnLEV.
  DiginMachineData digin{};
};

/// A persistent (data-list) variable changed: its value after the change, as KRL text.
struct DatalistChangeEvent {
  std::string module;    ///< declaring module, e.g. "$CONFIG" or the program's data list
  std::string variable;  ///< upper case
  std::string value;     ///< KRL literal text ("5", "{X 1.0,Y 2.0}")
  double robot_time_s = 0;
};

/// Main-run or advance-run pointer: module and line.
struct ProgramPointer {
  std::string module;
  std::uint32_t line = 0;
};

class ProgramRun {
 public:
  /// Checks and compiles `main` (its .DAT beside it is added) with the further paths; `host`:
  /// KRL functions of the host and plugins (vm/host_functions.h). Returns
  /// null when there are compile errors; they are in `checked()` / `compile_diagnostics()`.
  static std::unique_ptr<ProgramRun> load(const std::string& main,
                                          const std::vector<std::string>& more,
                                          std::unique_ptr<krl::CheckResult>& checked,
                                          krl::DiagnosticSink& compile_diags,
                                          const HostFunctions& host = {});

  /// Runs until the end, an error, a HALT (stopped) or the time limit: begin(), start(), and
  /// tick() on the clock.
  RunEnd run(const RunOptions& options);

  // ---- the controller driven tick by tick (krcell serve, tests) ----
  /// Sets up the clock, the statics, the robot and the data lists; the program is Selected.
  bool begin(const RunOptions& options);
  /// One controller tick (DESIGN.md steps 1-7); does not wait for the clock.
  void tick();
  /// Waits for the next IPO cycle (the virtual clock jumps to it).
  void wait_next();
  /// tick() and wait_next().
  void step() {
    tick();
    wait_next();
  }
  /// Start key: Selected or Stopped -> Running (also ends a HALT).
  bool start();
  /// Stopped at the end of the BCO run (RunOptions::bco_stop) until start().
  bool bco_stopped() const { return bco_stopped_; }
  /// Stop key: the robot brakes on the path, the interpreter pauses. Interrupts are still
  /// detected; those on $STOPMESS/$ALARM_STOP run (motions disregarded), the others after the
  /// restart, by priority (manual 7, "Special cases").
  bool stop();
  /// An error stop (docs/interrupts.md): a motion error of the robot (software limit switch,
  /// target or path not reachable, no circle) stops the program with an acknowledgement message
  /// and $STOPMESS TRUE until it is acknowledged; the state is Stopped, start() is refused until
  /// then. KRL runtime errors (division by zero, value invalid ...) still end in Error.
  bool error_stop() const { return error_stop_; }
  /// Message-window handle of the stop message (0: none). Acknowledge it with
  /// message_window_mut().confirm(handle) (or CONFIRM in a submit program).
  std::int32_t stop_message() const { return stop_msg_; }
  /// Program reset: back to the first line; motions and $OUT_C not yet executed are dropped,
  /// data lists keep their values.
  bool reset();
  /// Deselect the program.
  bool cancel();
  /// Block selection: the program starts at the first statement of the main routine at or
  /// after `line` (the robot's BCO run is the first motion from there). Not while running.
  bool select_line(std::uint32_t line);
  ProgramState state() const { return state_; }
  /// $OV_PRO (0..100 %); false if the value is out of range.
  bool set_override(double percent);
  double override_percent() const;
  /// $MODE_OP as "T1", "T2", "AUT", "EX".
  std::string mode_op() const;
  /// An input change now (the sim plugin's command, the pendant's I/O screen).
  void inject_input(const InputEvent& ev);
  /// Writes a variable of the main program or a data list from its KRL value text
  /// ("5", "2.5", "TRUE", "#VAR", "\"text\"", "{X 1,Y 2,Z 3}" — vm/value_text.h). Aggregates
  /// change only the components they name. False with the reason; then nothing changed.
  bool write_variable(const std::string& path, const std::string& value, std::string& error);
  /// Writes the changed data lists now.
  void flush() { persist_flush(); }
  /// Called on the tick thread at each data-list flush (at most every flush_interval, and at
  /// the end, stop, reset) for every persistent variable changed since the previous flush, also
  /// when persistence is off. Must be cheap (queue the event).
  void set_datalist_listener(std::function<void(const DatalistChangeEvent&)> fn) {
    datalist_listener_ = std::move(fn);
  }
  system::MessageWindow& message_window_mut() { return window_; }
  /// The submit interpreter (null without RunOptions::submit): Ready/WaitFor/... while it
  /// runs, Ended or Error when it stopped (the error is in the message window).
  const Interpreter* submit_interpreter() const { return sub_.get(); }

  double robot_time_s() const;
  /// The runtime error (state Error) or the motion error of the last error stop.
  const RuntimeError& error() const {
    return state_ != ProgramState::Error && stop_seen_ ? stop_error_ : vm_->error();
  }
  /// file:line:col of the runtime error.
  std::string error_place() const;
  const Image& image() const { return *image_; }
  const Interpreter& interpreter() const { return *vm_; }
  /// For the I/O link and the cell's commands: the statics (I/O image, variables).
  Interpreter& interpreter_mut() { return *vm_; }
  /// The motion link (null before run()).
  const MotionLink* motion() const { return motion_.get(); }
  /// The message window (WAIT FOR texts, runtime errors, notes, program messages).
  const system::MessageWindow& message_window() const { return window_; }
  /// Robot time now, ns.
  system::RobotTimeNs now() const { return clock_ ? clock_->now() : 0; }
  /// Advance-run pointer: the statement the robot interpreter is at.
  ProgramPointer advance_pointer() const;
  /// Main-run pointer: the motion being executed, else the advance-run pointer.
  ProgramPointer main_pointer() const;

  /// Persistence warnings and write errors, as "file:line:col: warning: ..." lines.
  const std::vector<std::string>& messages() const { return messages_; }
  /// Number of data-list files and variables persisted (after run() started).
  std::size_t persisted_files() const;

  /// `--dump json`: status, robot_time_s, vars, outputs, messages, error.
  void write_dump(system::JsonWriter& w, RunEnd end) const;
  /// The value of a variable of the main program (its runtime variables, then its data list),
  /// as JSON text, for `NAME`, `NAME[2]`, `NAME[1,2]`, `NAME.X` paths. nullopt if not found.
  std::optional<std::string> value_json(const std::string& path) const;

 private:
  ProgramRun() = default;
  const krl::CheckResult* checked_ = nullptr;
  HostFunctions host_;  ///< functions of the host and plugins (CALL_HOST)
  std::unique_ptr<Image> image_;
  std::unique_ptr<system::VirtualClock> vclock_;
  std::unique_ptr<system::RealClock> rclock_;
  system::Clock* clock_ = nullptr;
  std::unique_ptr<Interpreter> vm_;
  std::unique_ptr<Interpreter> sub_;  ///< submit interpreter (shares vm_'s statics)
  bool sub_error_reported_ = false;
  RunOptions options_;
  ProgramState state_ = ProgramState::None;
  const StaticVar* in_var_ = nullptr;
  const StaticVar* anin_var_ = nullptr;
  std::vector<InputEvent> script_;
  std::size_t next_input_ = 0;
  system::RobotTimeNs last_flush_ = 0, last_tick_ = 0;
  std::unique_ptr<MotionLink> motion_;
  std::unique_ptr<system::Ticker> ticker_;
  system::MessageWindow window_;
  mutable ProgramPointer last_main_;
  std::int32_t wait_handle_ = 0;  ///< status message of the current WAIT FOR
  std::string wait_text_;
  void update_wait_message();
  /// RunOptions::bco_stop: the BCO run ended in this tick in T1/T2 -> stop with 9050.
  void check_bco_reached();
  /// A notification of the program (9028, 9050): a "MODULE:LINE: note NUMBER: text" line in
  /// messages() (parse_note() reads it back) and a Notify message in the window.
  void note(krl::Err code, const std::string& module, std::uint32_t line, const std::string& text);
  std::int32_t main_code_ = -1;
  std::string main_module_;
  std::unique_ptr<Persistence> persistence_;
  std::function<void(const DatalistChangeEvent&)> datalist_listener_;
  std::vector<std::string> messages_;

  // system_vars.cpp: values at load and the cyclic evaluations of DESIGN.md step 2.
  // Program run modes ($PRO_MODE): a step ended at a statement boundary; the program becomes
  // Stopped when the robot stands.
  void update_step_mode();
  bool step_wait_ = false;
  const StaticVar* pro_mode_ = nullptr;
  const StaticVar* timer_ = nullptr;
  const StaticVar* timer_stop_ = nullptr;
  const StaticVar* timer_flag_ = nullptr;
  system::RobotTimeNs timer_rest_ns_ = 0;  ///< robot time not yet counted in whole ms
  void set_system_defaults(const RunOptions& options);
  void tick_system(system::RobotTimeNs dt);
  void persist_flush();

  // error_stop.cpp: error stops, $STOPMESS, interrupts during a stop; DIGIN of the core.
  /// Between the interpreter and the motion link: while the program is stopped, motion
  /// statements of the program wait and those of interrupt routines are disregarded; a motion
  /// error of the planner becomes an error stop instead of a runtime error.
  class StopHooks final : public RobotHooks {
   public:
    StopHooks(ProgramRun& run, MotionLink& link) : run_(run), link_(link) {}
    Result move(Interpreter& vm, const MotionOp& op, CellSpan target, CellSpan aux,
                CellSpan ca) override;
    Result advance_stop(Interpreter& vm) override;
    Result out_c(Interpreter& vm, std::int32_t index, bool value) override;
    Result trigger(Interpreter& vm, std::int32_t index, std::int32_t distance,
                   double delay_ms) override {
      return link_.trigger(vm, index, distance, delay_ms);
    }
    Result brake(Interpreter& vm, bool fast) override;
    void brake_release(Interpreter& vm) override;
    Result resume_cancel(Interpreter& vm) override { return link_.resume_cancel(vm); }
    Result trigger_path(Interpreter& vm, std::int32_t index, double path_mm,
                        double delay_ms) override {
      return link_.trigger_path(vm, index, path_mm, delay_ms);
    }

   private:
    ProgramRun& run_;
    MotionLink& link_;
  };
  std::unique_ptr<StopHooks> stop_hooks_;
  std::unique_ptr<CoreDigin> digin_;
  bool error_stop_ = false;
  bool bco_stopped_ = false;   ///< stopped at the end of the BCO run (RunOptions::bco_stop)
  bool stop_seen_ = false;     ///< error() reports stop_error_ (after an error stop)
  bool stop_request_ = false;  ///< the planner refused a motion in this tick (StopHooks)
  int stop_ticks_ = 0;         ///< ticks since the error stop began
  std::int32_t stop_msg_ = 0;
  RuntimeError stop_error_;
  const StaticVar* stopmess_ = nullptr;
  /// The motion errors that are stop messages of the robot rather than program errors.
  static bool is_stop_message(krl::Err code);
  void enter_error_stop(const RuntimeError& e);
  /// Step 2/3 while stopped or running: $STOPMESS from the message window, DIGIN, interrupts.
  void tick_stop_state();
};

}  // namespace krcell::vm
