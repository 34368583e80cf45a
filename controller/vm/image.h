// The compiled program: bytecode of every routine, the layout of the statics (data lists,
// globals, system variables) and the debug information that maps cells and instructions back
// to KRL names and source positions.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "krl/diagnostics.h"
#include "vm/bytecode.h"
#include "vm/host_functions.h"

namespace krcell::krl {
struct Program;
struct Type;
class SourceManager;
}  // namespace krcell::krl

namespace krcell::vm {

/// A named variable in the statics.
struct StaticVar {
  std::uint32_t first = 0;  ///< first static cell
  std::uint32_t count = 0;
  std::uint32_t symbol = 0;  ///< krl::Symbol id
  std::string name;          ///< upper case
  std::string module;        ///< declaring module ("" for system variables)
  const krl::Type* type = nullptr;
  bool system = false;      ///< a system variable ($...)
  bool persistent = false;  ///< a data-list variable (assignments are written to its .DAT)
  bool constant = false;
};

/// A motion statement as compiled: what MOVE hands to the controller with the operand cells.
/// Component offsets index the target (or auxiliary point) cells; -1 where the type has none.
struct MotionOp {
  std::uint8_t kind = 0;         ///< motion::MotionKind (PTP, LIN, CIRC)
  bool relative = false;         ///< _REL
  bool relative_tool = false;    ///< _REL ... #TOOL (KSS 8): relative in the tool frame
  bool spline = false;           ///< written as a KSS 8 spline motion (SPTP, SLIN, SCIRC, SPL)
  std::uint8_t approx = 0;       ///< motion::Approx
  std::uint8_t target_kind = 0;  ///< motion::TargetKind
  std::uint8_t aux_kind = 0;
  bool has_aux = false;
  bool has_ca = false;
  /// X, Y, Z, A, B, C, S, T (Cartesian) or A1 .. A6 (axis) offsets.
  std::int16_t target_off[8] = {-1, -1, -1, -1, -1, -1, -1, -1};
  std::int16_t aux_off[8] = {-1, -1, -1, -1, -1, -1, -1, -1};
  std::string module;  ///< module of the statement
  std::uint32_t line = 0;
};

/// The message-window text of a WAIT FOR (manual 4.3.1): prefix, the index value (if any), suffix:
/// "Waiting for input " 5 "", "Waiting until timer " 7 " >= 300", "Waiting for not OUT_NAME".
struct WaitText {
  std::string prefix;
  std::string suffix;
  bool has_index = false;
};

/// An INTERRUPT DECL: its condition and its action compiled as parameterless codes that read
/// statics only (conditions or arguments on runtime variables of the declaring routine are not
/// compiled: cond_code is then -1 and `unsupported` says why).
struct InterruptDecl {
  std::int32_t cond_code = -1;    ///< function returning BOOL
  std::int32_t action_code = -1;  ///< the DO statement (the interrupt routine's call)
  bool global = false;
  std::string module;
  std::uint32_t line = 0;
  std::string unsupported;
  /// Runtime variables of the declaring routine the codes may use: cell k of their frame holds
  /// the address of the declaring frame's cell `first` (or, if `second`, the address stored
  /// there: a parameter passed by reference). Bound by the interpreter before each run.
  std::vector<std::pair<std::uint32_t, bool>> outer;
};

/// A signal declaration, for GET_SIG_INF: SIGNAL NAME $IN[first] TO $IN[first+width-1].
struct SignalInfo {
  std::string name;  ///< upper case
  bool output = false;
  bool system = false;  ///< a controller signal ($MOVE_ENABLE ...)
  std::uint32_t first = 0;
  std::uint32_t width = 1;
};

/// A TRIGGER statement's action, compiled as a code of its own (statics only).
struct TriggerDecl {
  std::int32_t code = -1;
  bool call = false;       ///< a subprogram call (runs like an interrupt routine)
  std::int32_t prio = -1;  ///< PRIO=, -1 automatic
  std::string unsupported;
};

struct Image {
  std::vector<Code> codes;
  /// krl::RoutineInfo id -> index into codes (-1: not compiled, e.g. builtins, prototypes)
  std::vector<std::int32_t> routine_code;
  /// Per module (krl::ModuleInfo id): index of its data-list initialisation code, or -1.
  std::vector<std::int32_t> module_init;
  std::uint32_t static_cells = 0;
  std::vector<StaticVar> statics;
  /// Static cell -> index into statics (for persistence and messages).
  std::vector<std::uint32_t> static_owner;
  /// String literals and other constant cell runs, copied into the statics at load.
  std::vector<std::uint32_t> const_cells;  ///< (cell, value) pairs flattened
  const krl::Program* program = nullptr;
  /// ANIN ON / ANOUT ON: the cyclic assignment `target = expression` as a code of its own
  /// (CYC_ASSIGN operand b), -1 with the reason.
  struct CyclicAssign {
    std::int32_t code = -1;
    bool anout = false;
    std::string unsupported;
    double delay_s = 0;  ///< ANOUT ... DELAY=t (s): + delayed, - set early
  };
  std::vector<CyclicAssign> cyclic_assigns;
  /// TRIGGER statements (TRIGGER operand a).
  std::vector<TriggerDecl> triggers;
  /// Declared signals (user SIGNALs on $IN/$OUT and the controller's own).
  std::vector<SignalInfo> signals;
  /// INTERRUPT DECL statements (INT_DECL operand a).
  std::vector<InterruptDecl> interrupts;
  /// $CYCFLAG[n] = expression: the expression's code (CYC_SET operand b), -1 with the reason.
  struct CycExpr {
    std::int32_t code = -1;
    std::string unsupported;
  };
  std::vector<CycExpr> cyc_exprs;
  /// WAIT_FOR texts (operand c - 1).
  std::vector<WaitText> wait_texts;
  /// MOVE operands (index a).
  std::vector<MotionOp> motions;
  /// Host functions called (CALL_HOST operand a): name and argument kinds, bound to the
  /// host's HostFunction objects at load (vm/host_functions.h).
  struct HostCall {
    std::string name;  ///< upper case
    std::vector<HostValue::Kind> params;
    bool function = false;
    HostValue::Kind ret = HostValue::Kind::Int;  ///< Int, Real or Bool when `function`
  };
  std::vector<HostCall> host_calls;
  /// Reasons of UNSUPPORTED instructions (statements this version cannot execute).
  std::vector<std::string> unsupported;

  const StaticVar* find_static(std::string_view upper_name, std::string_view module = {}) const;
  /// Index of the code of a routine by name (main routine of a module first), or -1.
  std::int32_t find_code(std::string_view upper_name) const;
};

/// Compiles a checked program. Errors here are internal (the checker has accepted the program);
/// they are reported as diagnostics with the position of the construct.
std::unique_ptr<Image> compile(const krl::Program& program, krl::DiagnosticSink& diags);

/// Number of cells a value of `t` occupies.
std::uint32_t cell_count(const krl::Type* t);

/// `krcell disasm`: a readable listing of one code object.
std::string disassemble(const Image& image, const Code& code, const krl::SourceManager* sources);

}  // namespace krcell::vm
