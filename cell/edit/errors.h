// Diagnostics of the editor tools (`krcell edit`): numbers 9700-9799 from errors.def.
//
// An EditError is thrown at the edges (reading input, validating options, refusing a result);
// it carries the number, the file, line and column, and prints as
// `file:line:col: error NNNN: text: detail` like the KRL front end. Warnings are collected in a
// Report and printed in the same form with "warning".
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace krcell::edit {

enum class Severity : std::uint8_t { Warning, Error };

enum class Errc : std::uint16_t {
#define EDIT_DIAG(number, id, severity, text) id = number,
#include "edit/errors.def"
#undef EDIT_DIAG
};

struct ErrorInfo {
  int number;
  std::string_view id;
  Severity severity;
  std::string_view text;
};

/// Every entry of errors.def in table order.
std::span<const ErrorInfo> all_errors();
const ErrorInfo& error_info(Errc code);

/// A place in a file: 1-based line and byte column; line 0 = the file as a whole.
struct Where {
  std::string file;
  std::uint32_t line = 0;
  std::uint32_t col = 0;
};

/// "file:line:col: error NNNN: text: detail" (line/col left out when 0).
std::string format_diagnostic(Errc code, const Where& where, std::string_view detail);

class EditError : public std::runtime_error {
 public:
  EditError(Errc code, Where where, std::string detail);
  Errc code() const { return code_; }
  int number() const { return static_cast<int>(code_); }
  const Where& where() const { return where_; }
  const std::string& detail() const { return detail_; }

 private:
  Errc code_;
  Where where_;
  std::string detail_;
};

}  // namespace krcell::edit
