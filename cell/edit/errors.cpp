#include "edit/errors.h"

#include <array>

namespace krcell::edit {

namespace {

constexpr ErrorInfo kTable[] = {
#define EDIT_DIAG(number, id, severity, text) {number, #id, Severity::severity, text},
#include "edit/errors.def"
#undef EDIT_DIAG
};

std::string message_of(Errc code, const Where& where, std::string_view detail) {
  return format_diagnostic(code, where, detail);
}

}  // namespace

std::span<const ErrorInfo> all_errors() {
  return kTable;
}

const ErrorInfo& error_info(Errc code) {
  for (const ErrorInfo& e : kTable)
    if (e.number == static_cast<int>(code)) return e;
  return kTable[0];
}

std::string format_diagnostic(Errc code, const Where& where, std::string_view detail) {
  const ErrorInfo& info = error_info(code);
  std::string s = where.file.empty() ? std::string("krcell edit") : where.file;
  if (where.line) {
    s += ":" + std::to_string(where.line);
    s += ":" + std::to_string(where.col ? where.col : 1);
  }
  s += info.severity == Severity::Error ? ": error " : ": warning ";
  s += std::to_string(info.number);
  s += ": ";
  s += info.text;
  if (!detail.empty()) {
    s += ": ";
    s += detail;
  }
  return s;
}

EditError::EditError(Errc code, Where where, std::string detail)
    : std::runtime_error(message_of(code, where, detail)),
      code_(code),
      where_(std::move(where)),
      detail_(std::move(detail)) {}

}  // namespace krcell::edit
