// Built-in functions executed in C++ (standard functions, string functions, the geometric
// operator). The checker knows their signatures from krl/builtins.def; the compiler maps a call
// to a BuiltinId and passes each argument as two cells: a value, or an address and a cell count.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace krcell::krl {
struct Type;
class TypeTable;
}  // namespace krcell::krl

namespace krcell::vm {

class Interpreter;

enum class BuiltinId : std::int32_t {
  None,
  AbsI,
  AbsR,
  Sqrt,
  Sin,
  Cos,
  Tan,
  Acos,
  Atan2,
  StrDeclLen,
  StrLen,
  StrClear,
  StrAdd,
  StrFind,
  StrComp,
  StrCopy,
  GetSigInf,
  VarState,
  SetKrlMsg,
  ExistsKrlMsg,
  ClearKrlMsg,
  SetKrlDlg,
  ExistsKrlDlg,
  GeoOp,  ///< the geometric operator ':' (not callable by name)
};

/// The implementation of a builtin named `upper_name` (first argument type picks ABS's form).
BuiltinId builtin_id(std::string_view upper_name, const krl::Type* first_arg);
std::string_view builtin_name(BuiltinId id);
/// Parameters passed by reference that are not arrays.
bool builtin_arg_by_ref(BuiltinId id, std::size_t index);
/// The type a value argument is converted to (nullptr: as it is).
const krl::Type* builtin_arg_type(BuiltinId id, std::size_t index, const krl::TypeTable& types);

/// The characters assigned to the CHAR array of `count` cells at address `addr` (the valid
/// prefix; count 0: an open array parameter, up to the first invalid cell, at most 1024).
std::string string_at(Interpreter& vm, std::int32_t addr, std::int32_t count);

}  // namespace krcell::vm
