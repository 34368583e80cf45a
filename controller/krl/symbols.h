// Symbols of a checked KRL program: variables, constants, parameters, signals, system variables,
// routines and their scopes, plus the system tables (sysvars.def, builtins.def) they come from.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "krl/types.h"

namespace krcell::krl {

namespace ast {
struct Decl;
struct Routine;
struct Module;
}  // namespace ast

inline constexpr std::uint32_t kNoIndex = 0xffffffffu;

enum class SymKind : std::uint8_t {
  Variable,    ///< DECL/typed declaration (also in data lists)
  Constant,    ///< DECL CONST (data lists)
  Parameter,   ///< a routine parameter (its declaration in the routine gives the type)
  Signal,      ///< SIGNAL name ... (BOOL for one bit, INT for a TO range, REAL for analog)
  SystemVar,   ///< $NAME from sysvars.def (or declared in a system data list)
  Routine,     ///< DEF/DEFFCT, a builtin function, or an EXT/EXTFCT prototype
  Import,      ///< IMPORT type name IS /R1/MODULE..VAR (an alias of another data-list variable)
  Undeclared,  ///< placeholder entered after reporting an undeclared name (type Error)
};

/// Where a variable lives (its lifetime, manual 2.1).
enum class Storage : std::uint8_t {
  Local,     ///< runtime variable of one routine (lost at END)
  DataList,  ///< variable of a module's data list (.DAT), visible in that module
  Global,    ///< GLOBAL in a PUBLIC data list, or any variable of $CONFIG.DAT / $OPERATE.DAT
  System,    ///< system variable
};

enum class ParamMode : std::uint8_t { In, Out };

/// Access rights of a system variable (sysvars.def).
enum class SysAccess : std::uint8_t {
  ReadOnly,           ///< never written by programs
  ReadWrite,          ///< read and written everywhere
  ReadWriteNoSubmit,  ///< written only by robot programs, not by submit (.SUB) programs
  WriteMotion,        ///< motion parameter: written by robot programs (not in .SUB)
};

/// The I/O a SIGNAL (or a system variable) is bound to.
enum class IoKind : std::uint8_t { None, In, Out, OutC, AnIn, AnOut, DigIn, ConstFalse };

struct SignalInfo {
  IoKind io = IoKind::None;
  std::uint32_t first = 0;  ///< first bit / channel number (1-based); 0 if not constant
  std::uint32_t last = 0;   ///< last bit (== first for a single bit or channel)
  std::uint32_t width() const { return last >= first && first ? last - first + 1 : 0; }
};

struct Symbol {
  std::uint32_t id = 0;  ///< 1-based index in Program::symbols (the AST's sema_symbol slots)
  SymKind kind = SymKind::Variable;
  Storage storage = Storage::Local;
  Name name;
  /// Variables, constants, parameters, signals, system variables: the value type.
  /// Routines: the return type (TypeTable::void_type() for DEF).
  const Type* type = nullptr;
  SourceLoc loc;                     ///< declaration (invalid for built-in symbols)
  std::uint32_t module = kNoIndex;   ///< Program::modules index (declaring module)
  std::uint32_t routine = kNoIndex;  ///< Program::routines index: owner of a local/parameter;
                                     ///< the routine itself for kind Routine
  bool global = false;               ///< visible in all modules
  bool is_const = false;
  bool initialized = false;    ///< data-list variable with an initial value
  bool system_module = false;  ///< declared in a shipped system module
  bool read_only = false;      ///< inputs, $IN-signals, CONST, read-only system variables
  /// An undeclared name used in a routine: an implicit POS runtime variable (manual 2.2.1, "The
  /// declaration can be entirely omitted for variables (not arrays!) of the data type POS").
  bool implicit = false;

  // Parameters
  ParamMode mode = ParamMode::Out;
  std::uint16_t param_index = 0;

  // Signals
  SignalInfo signal;

  // System variables
  SysAccess access = SysAccess::ReadWrite;
  bool advance_stop = false;              ///< reading it stops the advance run
  std::uint32_t sysvar_index = kNoIndex;  ///< index into system_variables()

  // Imports: the data-list variable this name stands for (null if not found)
  const Symbol* import_target = nullptr;

  // Constants with a literal initial value (array dimensions, STEP)
  bool has_int_value = false;
  std::int64_t int_value = 0;

  const ast::Decl* decl = nullptr;  ///< declaring AST node (null for built-in symbols)
};

/// Scope: names to symbols of one level (routine, module, global, system).
using Scope = NameMap<Symbol*>;
/// Type namespace of one level (STRUC and ENUM names).
using TypeScope = NameMap<const Type*>;

struct Param {
  Name name;
  const Type* type = nullptr;  ///< Error if the parameter was not declared in the routine
  ParamMode mode = ParamMode::Out;
  SourceLoc loc;
  const Symbol* symbol = nullptr;  ///< the parameter's symbol in the routine (null: prototypes)
};

/// Host: a function offered by the host or a plugin at run time (vm/host_functions.h).
enum class BuiltinKind : std::uint8_t { None, Plain, Numeric, StringFn, Variadic, Special, Host };

struct RoutineInfo {
  std::uint32_t id = 0;  ///< index in Program::routines
  Name name;
  std::uint32_t module = kNoIndex;     ///< declaring module (kNoIndex for builtins)
  const ast::Routine* node = nullptr;  ///< null for builtins
  const Symbol* symbol = nullptr;      ///< the Routine symbol
  bool function = false;               ///< DEFFCT
  const Type* return_type = nullptr;   ///< void_type() for DEF
  std::vector<Param> params;
  bool global = false;  ///< GLOBAL DEF/DEFFCT, or the main routine of a .SRC/.SUB
  bool main = false;    ///< first routine of its file
  bool submit = false;  ///< declared in a .SUB file
  bool system = false;  ///< shipped system module
  BuiltinKind builtin = BuiltinKind::None;  ///< builtins.def function (no body)
  bool interrupt_routine = false;           ///< named as the action of an INTERRUPT DECL somewhere
  /// An EXT/EXTFCT prototype (no body): `impl` is the routine it was linked to (null when the
  /// module is missing). Calls through a prototype are checked against the prototype and
  /// resolved (sema_symbol) to impl's symbol when there is one.
  bool prototype = false;
  const RoutineInfo* impl = nullptr;
  const ast::Decl* proto_decl = nullptr;  ///< the ExtDecl of a prototype
  Scope scope;                            ///< parameters and local declarations
  TypeScope types;                        ///< local STRUC/ENUM
  std::vector<const Symbol*> locals;      ///< in declaration order (parameters first)
};

/// One program module: a .SRC (or .SUB) with its .DAT of the same name.
struct ModuleInfo {
  std::uint32_t id = 0;
  Name name;
  const ast::Module* src = nullptr;     ///< .SRC or .SUB, may be null (data list only)
  const ast::Module* dat = nullptr;     ///< .DAT, may be null
  bool submit = false;                  ///< a .SUB
  bool system = false;                  ///< shipped system module
  bool is_public = false;               ///< DEFDAT ... PUBLIC
  bool system_data = false;             ///< $CONFIG, $OPERATE, $MACHINE, ...: all names global
  Scope scope;                          ///< data-list variables, EXT prototypes, local routines
  TypeScope types;                      ///< data-list STRUC/ENUM
  std::vector<std::uint32_t> routines;  ///< Program::routines indices, file order
  std::vector<const Symbol*> data;      ///< data-list variables in declaration order
};

// ---- system tables -------------------------------------------------------------------------

struct SysVarEntry {
  std::string_view name;  ///< "$OUT"
  std::string_view type;  ///< "BOOL[4096]"
  SysAccess access;
  bool advance_stop;
  std::string_view description;
};
/// Every entry of sysvars.def (empty until the table exists).
std::span<const SysVarEntry> system_variables();

struct BuiltinEntry {
  std::string_view name;
  BuiltinKind kind;
  std::string_view prototype;  ///< "EXTFCT REAL SIN(REAL:IN)"
};
/// Every entry of builtins.def (empty until the table exists).
std::span<const BuiltinEntry> builtin_functions();

/// A parsed type string "BOOL[4096]", "CHAR[24]", "REAL[5,4]", "CHAR[]": the base name and up
/// to 3 dimensions (0 = open). Returns false when the text is not of that form.
struct TypeSpelling {
  std::string_view base;
  std::uint8_t ndims = 0;
  std::uint32_t dims[3] = {0, 0, 0};
};
bool parse_type_spelling(std::string_view text, TypeSpelling& out);

/// A parsed builtin prototype "EXTFCT REAL NAME(REAL:IN, CHAR[]:OUT)" or "EXT NAME(INT:IN)".
struct ProtoSpelling {
  bool function = false;
  TypeSpelling return_type;
  std::string_view name;
  struct P {
    TypeSpelling type;
    ParamMode mode = ParamMode::Out;
  };
  std::vector<P> params;
  bool variadic = false;  ///< "..." at the end of the list
};
bool parse_prototype(std::string_view text, ProtoSpelling& out);

}  // namespace krcell::krl
