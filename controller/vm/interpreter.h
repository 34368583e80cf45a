// The bytecode interpreter: one robot (or submit) interpreter over a compiled Image.
//
// It runs until the program blocks — WAIT FOR (re-evaluated every tick), WAIT SEC, HALT, the
// end, an error — or until the per-tick instruction budget is used up, and then returns to the
// controller tick (DESIGN.md, step 5). Frames are explicit, so suspension can happen at any
// instruction and the position of every frame is known at all times.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "krl/diagnostics.h"
#include "system/clock.h"
#include "system/message_window.h"
#include "vm/image.h"

namespace krcell::vm {

enum class RunStatus : std::uint8_t {
  Ready,    ///< not started, or budget used up: call run() again (next tick)
  WaitFor,  ///< WAIT FOR: the condition is re-evaluated at the next tick
  WaitSec,  ///< WAIT SEC: until the clock reaches the end time
  Halted,   ///< HALT: until resume()
  Motion,   ///< waiting for the main run: advance window full, or an advance-run stop
  Host,     ///< a host function replied Pending: poll() again at the next tick
  Ended,    ///< the first frame returned
  Error,    ///< runtime error (error())
};
const char* run_status_name(RunStatus s);

/// Program run modes ($PRO_MODE, manual 1.5): where a step ends.
enum class StepMode : std::uint8_t {
  Go,     ///< no stop
  MStep,  ///< after each motion instruction
  IStep,  ///< after each statement
  PStep,  ///< after each statement; subprograms run whole
  CStep,  ///< after each motion instruction (the controller approximates in between)
};

/// Coherent reads of $DIGIN1..6 (manual 5.x): the I/O side strobes the encoder and delivers one
/// latched word (io::IoImage::request_digin). Tick thread; never blocks.
class DiginSource {
 public:
  virtual ~DiginSource() = default;
  /// Starts a read of $DIGINch; false when nothing serves it (the cell keeps its value).
  virtual bool digin_request(int ch, std::uint32_t& ticket) = 0;
  /// True when the word latched for `ticket` is there.
  virtual bool digin_poll(int ch, std::uint32_t ticket, std::int32_t& value, bool& valid) = 0;
};

struct RuntimeError {
  krl::Err code{};
  std::string detail;  ///< the variable, the reason ...
  CodePos pos;         ///< where
  std::string module;
  std::string routine;
  std::string message() const;  ///< description: detail
};

/// Position of one frame: routine, module and source position of the current instruction.
struct FramePos {
  std::string routine;
  std::string module;
  CodePos pos;
};

/// The same without copies: views into the image, valid while it lives.
struct FrameView {
  std::string_view routine;
  std::string_view module;
  CodePos pos;
};

class Interpreter;

/// Operand cells of an instruction (value and validity), for the controller's hooks.
struct CellSpan {
  const std::uint32_t* v = nullptr;
  const std::uint8_t* valid = nullptr;
};

/// What the robot interpreter (the advance run) needs from the controller: motion planning and
/// the main run's progress. Without hooks, MOVE and OUT_C stop with error 9008 and ADV_STOP does
/// nothing (there is no advance run to stop).
class RobotHooks {
 public:
  enum class Result : std::uint8_t {
    kDone,   ///< carry on with the next instruction
    kWait,   ///< suspend; the instruction runs again at the next tick
    kError,  ///< the hook called Interpreter::fail()
  };
  virtual ~RobotHooks() = default;
  /// A motion statement: plan it into the motion queue, or wait while the advance window
  /// ($ADVANCE) is full.
  virtual Result move(Interpreter& vm, const MotionOp& op, CellSpan target, CellSpan aux,
                      CellSpan ca) = 0;
  /// An advance-run stop: kDone once the main run has executed every planned motion.
  virtual Result advance_stop(Interpreter& vm) = 0;
  /// `$OUT_C[index] = value` (value frozen now, set by the main run).
  virtual Result out_c(Interpreter& vm, std::int32_t index, bool value) = 0;
  /// TRIGGER WHEN DISTANCE=distance DELAY=delay_ms DO ...: for the next motion statement.
  virtual Result trigger(Interpreter& vm, std::int32_t index, std::int32_t distance,
                         double delay_ms) = 0;
  /// BRAKE / BRAKE F in an interrupt routine (manual 7.3): brake the moving robot on the path
  /// (`fast`: the shortest ramp); kWait until it stands still. Stationary: kDone at once.
  virtual Result brake(Interpreter&, bool /*fast*/) { return Result::kDone; }
  /// The interrupt routine that braked returns: the braked motion goes on.
  virtual void brake_release(Interpreter&) {}
  /// RESUME (manual 7.4): a braked robot drops its planned motions (the robot stays where it
  /// braked, the next motion starts there); without BRAKE it is an advance-run stop (kWait until
  /// the main run has executed everything).
  virtual Result resume_cancel(Interpreter&) { return Result::kDone; }
  /// TRIGGER WHEN PATH=path_mm DELAY=delay_ms DO ... (manual 8.2): for the next motion.
  virtual Result trigger_path(Interpreter& vm, std::int32_t index, double path_mm, double delay_ms);
};

class Interpreter {
 public:
  Interpreter(const Image& image, const system::Clock& clock);
  /// A submit interpreter: runs beside `robot` on the same statics (globals, data lists, I/O);
  /// do not call load_statics() on it.
  Interpreter(const Image& image, const system::Clock& clock, Interpreter& robot);
  ~Interpreter() { cancel_host(); }
  Interpreter(const Interpreter&) = delete;
  Interpreter& operator=(const Interpreter&) = delete;

  /// Sets all statics invalid, loads constants and runs every module's data-list initialisation.
  /// Returns false on a runtime error in an initial value (error()).
  bool load_statics();
  /// Starts code `code_index` (a routine without parameters) as the first frame. Interrupt
  /// declarations and cyclic flags of an earlier run are dropped.
  void start(std::int32_t code_index);
  /// Block selection: as start(), at instruction `pc` of that code.
  void start_at(std::int32_t code_index, std::uint32_t pc);
  /// Runs until `budget` jumps, calls and returns are done (every loop iteration is one; the
  /// straight instructions between them are not counted). Returns the state it stopped in.
  RunStatus run(std::uint64_t budget);
  /// Ends a HALT.
  void resume();
  /// DESIGN.md step 3: evaluates the condition of every switched-on interrupt and queues the
  /// rising edges (kept while disabled). Runs between ticks, outside run().
  void check_interrupts();
  /// DESIGN.md step 4 (after the main run): ANOUT ON, and the PULSE outputs whose time is up.
  void tick_pulses();
  /// A trigger's switching point was reached (main run): an assignment runs at once, a
  /// subprogram call is queued like an interrupt with the trigger's priority.
  void fire_trigger(std::int32_t index);
  /// Trigger subprograms or interrupts are waiting to run (also after the advance run reached
  /// END while the robot still executes the last motions and their triggers).
  bool routines_due() const;
  /// Priorities of the interrupt routines running now (innermost last).
  const std::vector<std::uint8_t>& running_interrupts() const { return int_running_; }
  /// The controller's side of motion statements (null: none; see RobotHooks).
  void set_hooks(RobotHooks* hooks) { hooks_ = hooks; }
  /// The message window (CONFIRM, Set_KrlMsg ...; null: none).
  void set_message_window(system::MessageWindow* w) { window_ = w; }
  system::MessageWindow* message_window() const { return window_; }
  /// Robot time now (the interpreter's clock).
  system::RobotTimeNs now() const { return clock_.now(); }

  RunStatus status() const { return status_; }
  /// While waiting in WAIT FOR: the message-window text ("Waiting for input 5"), else empty.
  std::string wait_message() const;
  const RuntimeError& error() const { return error_; }
  std::size_t depth() const { return frames_.size(); }
  std::vector<FramePos> call_stack() const;
  /// Frame i (0: the program's first) without allocating; i < depth().
  FrameView frame(std::size_t i) const;
  /// Jumps, calls and returns executed so far (the budget's unit), plus each run's last one.
  std::uint64_t instructions() const { return executed_; }

  // Cells, for the controller (I/O image, system variables) and for dumps.
  std::vector<std::uint32_t>& statics() { return statics_; }
  std::vector<std::uint8_t>& statics_valid() { return statics_valid_; }
  const std::vector<std::uint32_t>& statics() const { return statics_; }
  const std::vector<std::uint8_t>& statics_valid() const { return statics_valid_; }
  /// Cells of the first frame (the main program's runtime variables); valid after Ended too.
  const std::uint32_t* main_frame_cells() const { return stack_.data(); }
  const std::uint8_t* main_frame_valid() const { return stack_valid_.data(); }

  /// Statics variables written since the last call (indices into Image::statics), persistent
  /// ones only; the list is cleared by the call.
  std::vector<std::uint32_t> take_dirty();

  /// Maximum nesting of subprogram calls (the controller's limit is 20 levels).
  static constexpr std::size_t kMaxDepth = 20;

  /// A variable by its name as text ("PDAT_ACT.APO_MODE", "P[2].X", "$VEL.CP"), looked up
  /// from the current routine (its parameters and locals), then the data lists and globals
  /// (the current module's first) and the system variables: VARSTATE, dumps.
  struct Resolved {
    bool found = false;
    std::int32_t addr = 0;  ///< absolute address of the first cell
    std::uint32_t count = 0;
    const krl::Type* type = nullptr;
  };
  /// `main_frame`: from the program's first frame instead of the current routine (dumps).
  Resolved resolve(std::string_view path, bool main_frame = false) const;

  // For builtins: cell access by absolute address (>= 0 stack, < 0 statics).
  std::uint32_t* cell_at(std::int32_t addr);
  std::uint8_t* valid_at(std::int32_t addr);
  const Image& image() const { return img_; }
  /// A builtin wrote the cell at `addr`: a persistent static becomes dirty.
  void note_write(std::int32_t addr) {
    if (addr < 0) mark_dirty(static_cast<std::uint32_t>(~addr));
  }
  void fail(krl::Err code, std::string detail);
  /// Functions of the host and plugins for CALL_HOST (host_calls.cpp), matched by name to
  /// Image::host_calls; a call of one that is missing stops with 9048.
  void bind_host_functions(const HostFunctions& fns);
  /// ANOUT ON ... DELAY=-t with $VEL_ACT as control element (manual 5.5.1, the adhesive
  /// example): the path velocity (m/s) `ahead_s` from now as the main run has planned it; false
  /// when there is none (then the value is extrapolated like any other control element).
  using VelocityForecast = std::function<bool(double ahead_s, double& v)>;
  void set_velocity_forecast(VelocityForecast f) { forecast_ = std::move(f); }
  /// Assigns a KRL value text (vm/value_text.h) to the variable `path` (resolve()); false with
  /// the reason, nothing changed. Inputs ($IN) are refused.
  bool write_text(std::string_view path, std::string_view value, std::string& error);
  /// Stepping (ProgramRun reads $PRO_MODE): run() returns Ready at the first instruction of
  /// the next statement where a step ends (take_step_hit() then says so). arm_step() marks the
  /// current statement as the step's start (Start key).
  void set_step(StepMode m) { step_mode_ = m; }
  StepMode step_mode() const { return step_mode_; }
  void arm_step();
  bool take_step_hit() {
    const bool h = step_hit_;
    step_hit_ = false;
    return h;
  }
  /// Motion statements executed so far (MSTEP/CSTEP steps end after one).
  std::uint64_t motions_issued() const { return moves_; }
  /// Where static $DIGINn reads come from (null: the cells as they are).
  void set_digin_source(DiginSource* d) { digin_ = d; }
  /// A host call is Pending: cancel it (reset, deselect).
  void cancel_host() noexcept;
  /// An error found outside the interpreter (the main run) at a given place: the program stops.
  void fail_at(krl::Err code, std::string detail, const CodePos& pos, std::string module);

  // ---- stops and DIGIN ON (interrupts/io helper: interrupts_rt.cpp, digin_cyclic.cpp) ----
  /// The program is stopped (Stop key, HALT, error stop): run() then serves only interrupts whose
  /// condition reads $STOPMESS or $ALARM_STOP (manual 7, "Special cases") and returns as soon as
  /// they have returned (the program itself does not go on); the other interrupts are detected
  /// by check_interrupts() and stay pending until the program runs again (then by priority).
  void set_stopped(bool on);
  bool stopped() const { return stopped_; }
  /// While stopped: a $STOPMESS/$ALARM_STOP interrupt is pending (on, enabled) or a routine
  /// started during the stop still runs.
  bool stop_routines_due() const;
  /// DESIGN.md step 2: DIGIN ON (manual 5.6): the $DIGINn words latched for this cycle (through
  /// the DiginSource) and the cyclic assignments. Runs between ticks, outside run().
  void tick_digin();
  /// Drops the DIGIN ON assignments (program reset, selection).
  void digin_clear() {
    digin_slots_.clear();
    digin_cyc_ticket_.fill(0);
  }

 private:
  struct Frame {
    std::int32_t code = 0;
    std::uint32_t pc = 0;
    std::uint32_t fp = 0;
    Ref ret_dst = 0;             ///< caller frame cell for a function's value
    std::uint8_t int_prio = 0;   ///< > 0: the action of the interrupt with this priority
    bool braked = false;         ///< an interrupt routine that executed BRAKE
    std::uint8_t int_level = 0;  ///< interrupt routine: depth of the declaring routine (0: trigger)
    RunStatus saved_status = RunStatus::Ready;  ///< of the interrupted program
    system::RobotTimeNs saved_wait_end = 0;
  };
  struct IntSlot {
    bool declared = false, on = false, enabled = true, pending = false, last = false, init = false,
         global = false;
    std::int32_t decl = -1;
    std::size_t level = 0;  ///< frame depth of the declaring routine
    /// $POS_ACT / $AXIS_ACT when the event was recognised ($POS_INT / $AXIS_INT of the call).
    std::array<std::uint32_t, 16> pos{};
    std::array<std::uint32_t, 12> axis{};
  };
  /// Runs a parameterless code to its end above the current frames (a condition with a BOOL
  /// result, or a trigger's assignment without one).
  bool eval_condition(std::int32_t code, bool& out, bool has_result = true,
                      const InterruptDecl* outer = nullptr, std::uint32_t outer_fp = 0);
  /// Fills the by-reference cells of an interrupt code's frame at `fp` with the addresses of
  /// the declaring routine's runtime variables (frame at `outer_fp`).
  void bind_outer(std::uint32_t fp, const InterruptDecl& d, std::uint32_t outer_fp);
  /// Frame pointer of the routine that declared the interrupt in `slot`.
  std::uint32_t decl_fp(const IntSlot& slot) const {
    return slot.level > 0 && slot.level <= frames_.size() ? frames_[slot.level - 1].fp : 0;
  }
  /// Non-GLOBAL interrupts declared by the routine at depth `level` end with it.
  void drop_interrupts_of_level(std::size_t level);
  /// INTERRUPT ON: takes the current state of the conditions of the priorities first..last
  /// that were just switched on as the reference for edge detection. False on an error.
  bool init_switched_on(std::int32_t first, std::int32_t last);
  std::uint32_t local_int_levels_ = 0;  ///< bit d: a non-GLOBAL interrupt declared at depth d
  /// Static cells of $IN: a write through a reference (an OUT parameter bound to $IN[n]) stops
  /// with 9011; direct writes are refused by the checker.
  std::uint32_t in_first_ = 0, in_count_ = 0;
  void dispatch_interrupt();
  void push_interrupt_frame(std::int32_t code, std::uint8_t prio, std::size_t level = 0);
  /// interrupts_rt.cpp: $POS_INT/$AXIS_INT; RESUME; cells of the interrupt position variables.
  void save_interrupt_position(IntSlot& slot);
  void load_interrupt_position(const IntSlot& slot);
  /// Index of the innermost interrupt (or trigger) routine frame, or -1.
  std::ptrdiff_t innermost_interrupt_frame() const;
  /// RESUME: unwinds to the declaring level of the innermost interrupt routine (`check_only`:
  /// only whether it may); false with error() set if it may not.
  bool resume_unwind(bool check_only);
  struct IntPosCells {
    bool init = false;
    std::int32_t pos_act = -1, axis_act = -1, pos_int = -1, axis_int = -1;
    std::uint32_t pos_n = 0, axis_n = 0;
  } int_pos_;

  /// CALL_HOST: false when the program must stop here (Pending: status Host; or an error).
  bool host_call(std::int32_t index, const std::uint32_t* args, std::int32_t nargs,
                 std::uint32_t* result, std::uint8_t* result_valid);
  std::vector<std::shared_ptr<HostFunction>> hosts_;  // per Image::host_calls entry
  /// DIGIN_READ: false while the latch is pending (status Host).
  bool digin_read(std::int32_t ch, Ref cell);
  DiginSource* digin_ = nullptr;
  bool step_boundary(const Code& code, std::uint32_t pc) const;
  StepMode step_mode_ = StepMode::Go;
  bool step_hit_ = false;
  const Code* step_code_ = nullptr;
  std::uint32_t step_line_ = 0;
  std::size_t step_depth_ = 0;
  std::uint64_t step_moves_ = 0, moves_ = 0;
  std::int32_t digin_pending_ = 0;  // channel of the pending read, 0 none
  std::uint32_t digin_ticket_ = 0;
  std::int32_t host_pending_ = -1;  // index of the Pending call
  std::size_t host_depth_ = 0;      // its frame depth

  void push_frame(std::int32_t code, std::uint32_t fp, Ref ret_dst);
  std::string name_of(Ref r, const Frame& f) const;
  void mark_dirty(std::uint32_t static_cell);

  const Image& img_;
  const system::Clock& clock_;
  std::vector<std::uint32_t> stack_;
  std::vector<std::uint8_t> stack_valid_;
  // The statics (and their dirty marks for persistence) are shared with a submit interpreter.
  struct Shared {
    std::vector<std::uint32_t> statics;
    std::vector<std::uint8_t> statics_valid;
    std::vector<std::uint8_t> dirty_flag;
    std::vector<std::uint32_t> dirty;
  };
  std::shared_ptr<Shared> shared_;
  std::vector<std::uint32_t>& statics_ = shared_->statics;
  std::vector<std::uint8_t>& statics_valid_ = shared_->statics_valid;
  /// The call stack: std::vector's push is not inlined into the dispatch loop (a call per KRL
  /// call); this one is, and it keeps the storage (no shrinking, references stay valid until a
  /// push beyond the capacity).
  class FrameStack {
   public:
    std::size_t size() const { return n_; }
    std::size_t capacity() const { return v_.size(); }
    bool empty() const { return n_ == 0; }
    Frame& back() { return v_[n_ - 1]; }
    const Frame& back() const { return v_[n_ - 1]; }
    Frame& front() { return v_[0]; }
    const Frame& front() const { return v_[0]; }
    Frame& operator[](std::size_t i) { return v_[i]; }
    const Frame& operator[](std::size_t i) const { return v_[i]; }
    Frame* begin() { return v_.data(); }
    Frame* end() { return v_.data() + n_; }
    const Frame* begin() const { return v_.data(); }
    const Frame* end() const { return v_.data() + n_; }
    void reserve(std::size_t k) {
      if (v_.size() < k) v_.resize(k);
    }
    /// The new top frame.
    Frame* push_back(const Frame& f) {
      if (n_ == v_.size()) v_.resize(n_ == 0 ? 16 : 2 * n_);
      Frame* top = v_.data() + n_++;
      *top = f;
      return top;
    }
    void pop_back() { --n_; }
    void clear() { n_ = 0; }

   private:
    std::vector<Frame> v_;
    std::size_t n_ = 0;
  };
  FrameStack frames_;
  std::vector<std::uint8_t>& dirty_flag_ = shared_->dirty_flag;  // per Image::statics entry
  std::vector<std::uint32_t>& dirty_ = shared_->dirty;
  RunStatus status_ = RunStatus::Ready;
  RobotHooks* hooks_ = nullptr;
  system::MessageWindow* window_ = nullptr;
  RuntimeError error_;
  system::RobotTimeNs wait_end_ = 0;
  std::int32_t wait_text_ = 0;   // WAIT_FOR c of the current wait
  std::int32_t wait_index_ = 0;  // its index value
  /// Validity bytes kept beyond the top frame (push_frame clears small frames with one store).
  static constexpr std::uint32_t kFrameSlack = 8;
  std::uint64_t executed_ = 0;
  struct Pulse {
    std::int32_t addr;
    bool level;
    system::RobotTimeNs end;
  };
  std::vector<Pulse> pulses_;
  struct CyclicSlot {
    std::uint32_t key;  // static cell of the analog channel
    std::int32_t code;
    bool anout;
    double delay_s = 0;  // ANOUT DELAY (interrupts_rt.cpp: apply_anout_delay)
    // DELAY < 0 and the code reads $VEL_ACT: that variable, looked up at ANOUT ON (the code
    // reads forecast_'s value); nullptr otherwise.
    const StaticVar* vel = nullptr;
    bool held = false;             // ANIN ON: the input is invalid, the target keeps its value
    std::vector<float> history{};  // DELAY > 0: computed values of the last cycles (ring)
    std::size_t head = 0, filled = 0;
    float last = 0;  // DELAY < 0: the previous computed value
    system::RobotTimeNs last_t = -1;
  };
  /// `forecast`: this cycle's value was computed from the velocity forecast (DELAY < 0).
  void apply_anout_delay(CyclicSlot& c, bool forecast);
  /// run()'s copy of an instruction with its handler's address in front (direct threading):
  /// a dispatch is one load through the instruction pointer. The operands are Instr's, except
  /// that a jump target (format J) counts from the instruction itself.
  struct ThreadedInstr {
    void* handler;
    std::int32_t a, b, c, d;
    Op op;
    std::uint16_t flags;
  };
  /// What run() needs of a code when it calls it or returns into it.
  struct ThreadedCode {
    const ThreadedInstr* start;  ///< the threaded copy of its first instruction
    const DimInfo* dims;
    std::uint32_t param_cells;
    std::uint32_t frame_cells;
    bool small_locals;  ///< at most kFrameSlack locals: invalidated by one 8-byte store
  };
  /// The threaded copy of every code (labels[op] per instruction; index: the code), built on
  /// first use for all codes; one set for #GO and one for the stepping modes.
  const ThreadedCode* threaded(void* const* labels, bool stepping);
  struct Threaded {
    std::vector<ThreadedInstr> instrs;
    std::vector<ThreadedCode> code;
  };
  std::array<Threaded, 2> threaded_;
  std::vector<CyclicSlot> cyclic_;
  VelocityForecast forecast_;
  std::vector<std::pair<std::uint8_t, std::int32_t>> trig_pending_;  // prio, trigger index
  std::array<IntSlot, 129> ints_{};
  std::array<std::int32_t, 256> cyc_ = make_cyc();  // $CYCFLAG[n] code, -1 none
  static std::array<std::int32_t, 256> make_cyc() {
    std::array<std::int32_t, 256> a{};
    a.fill(-1);
    return a;
  }
  std::uint32_t cycflag_first_ = UINT32_MAX;  // static cell + 1 of $CYCFLAG[1], 0: none
  std::vector<std::uint8_t> int_running_;
  bool in_eval_ = false;
  bool eval_returned_ = false;
  std::size_t stop_depth_ = 0;

  // ---- stops and DIGIN ON (interrupts/io helper) ----
  bool stopped_ = false;
  std::size_t stop_base_ = 0;  ///< int_running_.size() when the stop began
  /// dispatch_interrupt(): start the action of the highest-priority pending, enabled and
  /// switched-on interrupt below priority `limit` (`stop_class_only`: while stopped, only the
  /// $STOPMESS/$ALARM_STOP interrupts; the others wait for the restart).
  void start_pending_interrupt(std::size_t limit, bool stop_class_only);
  /// The condition of interrupt `slot` reads $STOPMESS or $ALARM_STOP.
  bool stop_class(const IntSlot& slot) const;
  /// The code (an index of Image::codes) reads the first cell of the static `var` directly.
  bool code_reads(std::int32_t code, std::string_view var) const;
  mutable std::vector<std::int8_t> stop_class_;  ///< per Image::interrupts: -1 unknown, 0, 1
  /// RET of a routine started while stopped, back at the stop's level: the interrupted state.
  RunStatus back_to_stop(const Frame& done);
  /// 1..6 if static cell `key` is $DIGINn, else 0.
  int digin_channel(std::uint32_t key) const;
  /// CYC_ASSIGN on a $DIGINn cell: DIGIN ON (at most 6) / DIGIN OFF. False with error().
  bool digin_assign(const Instr& ins);
  struct DiginSlot {
    std::uint32_t key = 0;  ///< static cell of $DIGINn
    std::int32_t code = -1;
    int ch = 0;
    bool held = false;  ///< the word is invalid: the target keeps its value
  };
  std::vector<DiginSlot> digin_slots_;
  std::array<std::uint32_t, 6> digin_cyc_ticket_{};  ///< outstanding cyclic read, 0 none
  mutable std::array<std::int64_t, 6> digin_cell_{-2, -2, -2, -2, -2, -2};  ///< -2 unknown
};

}  // namespace krcell::vm
