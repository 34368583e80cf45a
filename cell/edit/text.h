// Byte-exact text editing for the editor tools: replacements on a file's bytes, line tables,
// unified diffs, KRL number formatting and the aggregates of data-list values
// (`{X 10.0,Y 0.0,...}`, `{VEL 100,ACC 100,APO_DIST 100}`).
//
// Everything not covered by an Edit stays byte for byte (comments, folds, CRLF, Latin-1).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace krcell::edit {

/// Replace bytes [begin, end) of a text by `text` (begin == end inserts).
struct Edit {
  std::size_t begin = 0;
  std::size_t end = 0;
  std::string text;
};

/// Applies edits (any order; they must not overlap, insertions at the same offset keep their
/// order). Throws std::logic_error on overlapping edits (a bug in a command).
std::string apply_edits(std::string_view text, std::vector<Edit> edits);

/// Sorts edits by offset and checks that they do not overlap (throws std::logic_error).
void normalize_edits(std::vector<Edit>& edits);

/// Line table of a text: line numbers are 1-based, columns count bytes from 1.
class LineIndex {
 public:
  explicit LineIndex(std::string_view text);
  std::uint32_t line_of(std::size_t offset) const;
  std::uint32_t col_of(std::size_t offset) const;
  std::size_t line_begin(std::uint32_t line) const;  ///< first byte of the line
  /// Offset after the line's line end (the next line's first byte, or the text size).
  std::size_t line_next(std::uint32_t line) const;
  /// Offset of the line's line end ('\r' of CRLF or '\n'), or the text size.
  std::size_t line_content_end(std::uint32_t line) const;
  std::uint32_t line_count() const { return static_cast<std::uint32_t>(starts_.size()); }

 private:
  std::string_view text_;
  std::vector<std::size_t> starts_;
};

/// "\r\n" if the first line end of the text is CRLF, else "\n".
std::string_view line_end_of(std::string_view text);

/// Unified diff (3 lines of context) of `old_text` and the text after `edits`. Empty when
/// nothing changes. `label_old`/`label_new` name the files in the ---/+++ lines.
std::string unified_diff(std::string_view label_old, std::string_view label_new,
                         std::string_view old_text, const std::vector<Edit>& edits);

/// A KRL REAL for a data list: rounded to 1e-6, trailing zeros dropped, at least one decimal
/// ("1000.0", "-12.5", "0.000123"); -0 prints as "0.0".
std::string format_real(double v);

/// An INT in the style of `like` (its old text): 'B0101' binary keeps its digit count (at least),
/// 'H1F' hexadecimal, else decimal.
std::string format_int_like(std::int64_t v, std::string_view like);

/// Parses a KRL number as written in a data list: 12, -5, 1.5, 10., 1.0E+03, 'B010', 'H1F'.
std::optional<double> parse_number(std::string_view s);

/// True if `c` can be part of a KRL name.
bool is_name_char(char c);

/// One `NAME value` component of an aggregate. Offsets are into the whole text.
struct AggField {
  std::string name;  ///< upper case, without `[]`
  std::size_t name_begin = 0;
  std::size_t value_begin = 0;  ///< first byte of the value
  std::size_t value_end = 0;    ///< after the value's last byte (trailing blanks excluded)
};

/// An aggregate `{[TYPE:] NAME value, ...}` found in a text.
struct Aggregate {
  std::size_t begin = 0;  ///< the '{'
  std::size_t end = 0;    ///< after the '}'
  std::string type;       ///< "POS" for {POS: ...}, else empty
  std::vector<AggField> fields;
  const AggField* find(std::string_view upper_name) const;
};

/// Parses the aggregate whose '{' is at `begin` (strings and nested braces are skipped).
/// Returns nullopt with `why` set when the text is not an aggregate of that form.
std::optional<Aggregate> parse_aggregate(std::string_view text, std::size_t begin,
                                         std::string* why = nullptr);

/// Collects value changes to one aggregate as Edits: only changed values are rewritten, each in
/// the style of its old text; missing components are appended before the '}'.
class AggregateEditor {
 public:
  AggregateEditor(std::string_view text, Aggregate agg) : text_(text), agg_(std::move(agg)) {}

  const Aggregate& aggregate() const { return agg_; }
  bool has(std::string_view name) const { return agg_.find(name) != nullptr; }
  /// The numeric value of a component (nullopt if missing or not a number).
  std::optional<double> number(std::string_view name) const;
  /// The text of a component's value, empty if missing.
  std::string_view value_text(std::string_view name) const;

  /// Sets a REAL component (no edit when the value is unchanged within 1e-9).
  void set_real(std::string_view name, double v);
  /// Sets a number in the style of the old text: with decimals if it had a '.', else as short
  /// as possible (100, 0.5).
  void set_number_like(std::string_view name, double v);
  /// Sets an INT component in the style of the old text.
  void set_int(std::string_view name, std::int64_t v);
  /// Sets a component to raw text.
  void set_text(std::string_view name, std::string value);

  const std::vector<Edit>& edits() const { return edits_; }
  /// Edits including appended components.
  std::vector<Edit> take_edits();

 private:
  std::string_view text_;
  Aggregate agg_;
  std::vector<Edit> edits_;
  std::vector<std::pair<std::string, std::string>> appended_;
};

}  // namespace krcell::edit
