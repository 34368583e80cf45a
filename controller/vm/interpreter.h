// The bytecode interpreter: one robot (or submit) interpreter over a compiled Image.
//
// It runs until the program blocks — WAIT FOR (re-evaluated every tick), WAIT SEC, HALT, the
// end, an error — or until the per-tick instruction budget is used up, and then returns to the
// controller tick (DESIGN.md, step 5). Frames are explicit, so suspension can happen at any
// instruction and the position of every frame is known at all times.
#pragma once

#include <array>
#include <cstdint>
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
  Ended,    ///< the first frame returned
  Error,    ///< runtime error (error())
};
const char* run_status_name(RunStatus s);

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
};

class Interpreter {
 public:
  Interpreter(const Image& image, const system::Clock& clock);

  /// Sets all statics invalid, loads constants and runs every module's data-list initialisation.
  /// Returns false on a runtime error in an initial value (error()).
  bool load_statics();
  /// Starts code `code_index` (a routine without parameters) as the first frame. Interrupt
  /// declarations and cyclic flags of an earlier run are dropped.
  void start(std::int32_t code_index);
  /// Block selection: as start(), at instruction `pc` of that code.
  void start_at(std::int32_t code_index, std::uint32_t pc);
  /// Runs at most `budget` instructions. Returns the state it stopped in.
  RunStatus run(std::uint64_t budget);
  /// Ends a HALT.
  void resume();
  /// DESIGN.md step 3: evaluates the condition of every switched-on interrupt and queues the
  /// rising edges (kept while disabled). Runs between ticks, outside run().
  void check_interrupts();
  /// DESIGN.md step 4: ends the PULSE outputs whose time is up.
  void tick_pulses();
  /// A trigger's switching point was reached (main run): an assignment runs at once, a
  /// subprogram call is queued like an interrupt with the trigger's priority.
  void fire_trigger(std::int32_t index);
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
  /// An error found outside the interpreter (the main run) at a given place: the program stops.
  void fail_at(krl::Err code, std::string detail, const CodePos& pos, std::string module);

 private:
  struct Frame {
    std::int32_t code = 0;
    std::uint32_t pc = 0;
    std::uint32_t fp = 0;
    Ref ret_dst = 0;            ///< caller frame cell for a function's value
    std::uint8_t int_prio = 0;  ///< > 0: the action of the interrupt with this priority
    RunStatus saved_status = RunStatus::Ready;  ///< of the interrupted program
    system::RobotTimeNs saved_wait_end = 0;
  };
  struct IntSlot {
    bool declared = false, on = false, enabled = true, pending = false, last = false, init = false,
         global = false;
    std::int32_t decl = -1;
    std::size_t level = 0;  ///< frame depth of the declaring routine
  };
  /// Runs a parameterless code to its end above the current frames (a condition with a BOOL
  /// result, or a trigger's assignment without one).
  bool eval_condition(std::int32_t code, bool& out, bool has_result = true);
  void dispatch_interrupt();
  void push_interrupt_frame(std::int32_t code, std::uint8_t prio);

  void push_frame(std::int32_t code, std::uint32_t fp, Ref ret_dst);
  std::string name_of(Ref r, const Frame& f) const;
  void mark_dirty(std::uint32_t static_cell);

  const Image& img_;
  const system::Clock& clock_;
  std::vector<std::uint32_t> stack_;
  std::vector<std::uint8_t> stack_valid_;
  std::vector<std::uint32_t> statics_;
  std::vector<std::uint8_t> statics_valid_;
  std::vector<Frame> frames_;
  std::vector<std::uint8_t> dirty_flag_;  // per Image::statics entry
  std::vector<std::uint32_t> dirty_;
  RunStatus status_ = RunStatus::Ready;
  RobotHooks* hooks_ = nullptr;
  system::MessageWindow* window_ = nullptr;
  RuntimeError error_;
  system::RobotTimeNs wait_end_ = 0;
  std::int32_t wait_text_ = 0;   // WAIT_FOR c of the current wait
  std::int32_t wait_index_ = 0;  // its index value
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
  };
  std::vector<CyclicSlot> cyclic_;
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
};

}  // namespace krcell::vm
