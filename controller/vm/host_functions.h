// KRL functions and subprograms the host or a plugin provides (e.g. the vision plugin's
// VISION_CALIB_BASE(n)). The checker knows them by their prototype, the compiler emits
// CALL_HOST, and the interpreter calls them on the tick thread:
//
//   * call() once, with the argument values; it must not block. Done: the result is there.
//     Pending: the interpreter waits at the call (an advance-run stop; interrupts still run)
//     and calls poll() once per tick until Done or Error. Error: runtime error stop 9040 with
//     the reply's number and text in the message window.
//   * On Done, `writes` are assigned first, in order, with the rules of
//     ProgramRun::write_variable (vm/value_text.h) — how a result reaches a data list so that
//     the controller's persistence writes the .DAT. A failed write is a runtime error.
//   * cancel() when the program is reset, deselected or destroyed while a call is Pending.
//
// Parameters: IN parameters of INT, REAL, BOOL, CHAR and CHAR[] (a string); OUT parameters
// are not offered. Return types INT, REAL, BOOL (or none: EXT).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace krcell::vm {

struct HostValue {
  enum class Kind : std::uint8_t { Int, Real, Bool, Char, String };
  Kind kind = Kind::Int;
  std::int32_t i = 0;  ///< Int, Char (code)
  double r = 0;        ///< Real
  bool b = false;      ///< Bool
  std::string s;       ///< String
};

struct HostReply {
  enum class Status : std::uint8_t { Done, Pending, Error };
  Status status = Status::Done;
  HostValue value;         ///< the function's result (its kind is ignored; converted)
  std::int32_t error = 0;  ///< Error: the number shown with the text
  std::string text;        ///< Error: what went wrong
  std::vector<std::pair<std::string, std::string>> writes;  ///< Done: (path, KRL value text)
};

class HostFunction {
 public:
  virtual ~HostFunction() = default;
  /// "EXTFCT INT VISION_CALIB_BASE(INT:IN)" or "EXT NAME(REAL:IN)".
  virtual std::string prototype() const = 0;
  virtual HostReply call(const std::vector<HostValue>& args) = 0;
  virtual HostReply poll() = 0;
  virtual void cancel() noexcept {}
};

using HostFunctions = std::vector<std::shared_ptr<HostFunction>>;

/// The prototypes of `fns`, for krl::CheckOptions::host_prototypes.
std::vector<std::string> host_prototypes(const HostFunctions& fns);

}  // namespace krcell::vm
