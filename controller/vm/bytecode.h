// krcell's bytecode: instructions, compiled routines and the compiled program image.
//
// The VM is a register machine over 32-bit cells. Every KRL value is a run of cells: INT, REAL
// (binary32 bits), BOOL, CHAR and ENUM (ordinal) take one cell; a STRUC is its components in
// order; an array is its elements in row-major order. Every cell has a validity byte.
//
// Cells live in two places: the stack (frames of routine activations: parameters, locals,
// temporaries) and the statics (data-list variables of all modules, globals, system variables).
// An instruction operand that names a cell is a *reference*: r >= 0 is cell r of the current
// frame, r < 0 is static cell -(r+1). A register may also hold an *address*: a >= 0 is absolute
// stack cell a, a < 0 static cell -(a+1); addresses come from LEA/INDEX and carry OUT parameters.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "krl/diagnostics.h"

namespace krcell::vm {

enum class Op : std::uint16_t {
#define KRL_OP(name, mnemonic, format, meaning) name,
#include "vm/opcodes.def"
#undef KRL_OP
  kCount
};

struct OpInfo {
  std::string_view name;
  std::string_view mnemonic;
  std::string_view format;
  std::string_view meaning;
};
const OpInfo& op_info(Op op);

/// The first part of a fused instruction (`add.i.f+jf.gt` is `add.i.f`); any other op itself.
/// Stepping runs the parts apart.
constexpr Op unfused(Op op) {
  if (op >= Op::ADD_JF_EQ_IKF && op <= Op::ADD_JF_GE_IKF) return Op::ADD_IF;
  if (op >= Op::ADDK_JF_EQ_IKF && op <= Op::ADDK_JF_GE_IKF) return Op::ADD_IKF;
  return op;
}

/// Instruction flags.
enum : std::uint16_t {
  kStmtStart = 1,  ///< first instruction of a KRL statement (stepping, pointers)
};

struct Instr {
  Op op;
  std::uint16_t flags = 0;
  std::int32_t a = 0, b = 0, c = 0, d = 0;
};

using Ref = std::int32_t;
constexpr Ref static_ref(std::uint32_t cell) {
  return -static_cast<Ref>(cell) - 1;
}
constexpr bool is_static(Ref r) {
  return r < 0;
}
constexpr std::uint32_t static_index(Ref r) {
  return static_cast<std::uint32_t>(-(r + 1));
}

/// Source position of an instruction.
struct CodePos {
  std::uint32_t file = 0;  ///< SourceManager file id
  std::uint32_t line = 0;
  std::uint32_t col = 0;
};

/// One array dimension step of an INDEX instruction.
struct DimInfo {
  std::uint32_t count;   ///< number of elements in this dimension (index 1..count)
  std::uint32_t stride;  ///< cells per index step
  /// An open-array parameter (`T[]`, `X[,]`): 0 for a declared array; else the frame cell + 1
  /// where the caller put this dimension's count (the stride follows in the next cell).
  std::uint32_t dyn = 0;
};

/// A named run of cells, for messages ("value of COUNT invalid") and dumps.
struct CellName {
  std::uint32_t first = 0;  ///< frame cell (locals) or static cell (statics)
  std::uint32_t count = 0;
  std::uint32_t symbol = 0;  ///< krl::Symbol id
  std::string name;          ///< upper case
};

struct Code {
  std::string name;           ///< routine name, upper case
  std::string module;         ///< module name
  std::uint32_t routine = 0;  ///< krl::RoutineInfo id
  bool function = false;
  std::uint32_t result_cells = 0;
  std::uint32_t param_cells = 0;  ///< cells the caller provides (IN values, OUT addresses)
  std::uint32_t frame_cells = 0;  ///< parameters + locals + temporaries
  std::vector<Instr> instrs;
  std::vector<CodePos> pos;      ///< per instruction
  std::vector<DimInfo> dims;     ///< INDEX tables
  std::vector<CellName> locals;  ///< parameters and locals (frame cells)
  /// Parameters in order: by reference (address cell) or by value (cells).
  struct ParamSlot {
    std::uint32_t cell = 0;
    std::uint32_t cells = 0;
    bool by_ref = false;
  };
  std::vector<ParamSlot> params;
};

}  // namespace krcell::vm
