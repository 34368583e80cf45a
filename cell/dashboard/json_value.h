// A small JSON reader for the messages the page sends (commands). Not a general-purpose
// library: documents are limited in size and depth, numbers are doubles.
#pragma once

#include <cstddef>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace krcell::dashboard {

class JsonValue {
 public:
  enum class Kind { kNull, kBool, kNumber, kString, kArray, kObject };

  Kind kind() const { return kind_; }
  bool is_object() const { return kind_ == Kind::kObject; }
  bool is_string() const { return kind_ == Kind::kString; }
  bool is_number() const { return kind_ == Kind::kNumber; }
  bool is_bool() const { return kind_ == Kind::kBool; }

  bool as_bool() const { return bool_; }
  double as_number() const { return number_; }
  const std::string& as_string() const { return string_; }
  const std::vector<JsonValue>& items() const { return items_; }
  const std::map<std::string, JsonValue, std::less<>>& members() const { return members_; }

  /// Member of an object, or nullptr (also for non-objects).
  const JsonValue* find(std::string_view key) const;

  /// Compact JSON text of this value (numbers with up to 17 significant digits).
  std::string dump() const;

  /// Parses one JSON document. On failure returns nullopt and sets `error` to
  /// "offset N: what"; limits: depth 32, 64 KiB of text.
  static std::optional<JsonValue> parse(std::string_view text, std::string& error);

 private:
  friend class JsonParser;
  Kind kind_ = Kind::kNull;
  bool bool_ = false;
  double number_ = 0;
  std::string string_;
  std::vector<JsonValue> items_;
  std::map<std::string, JsonValue, std::less<>> members_;
};

}  // namespace krcell::dashboard
