#include "vm/value_text.h"

#include <bit>
#include <cctype>
#include <cmath>
#include <cstdlib>

#include "krl/source.h"
#include "krl/types.h"
#include "vm/image.h"

namespace krcell::vm {
namespace {

class Parser {
 public:
  Parser(std::string_view s, std::vector<CellWrite>& out, std::string& error)
      : s_(s), out_(out), error_(error) {}

  bool whole(const krl::Type* type) {
    if (!value(type, 0)) return false;
    skip();
    if (pos_ != s_.size()) return fail("unexpected text after the value");
    return true;
  }

 private:
  std::string_view s_;
  std::size_t pos_ = 0;
  std::vector<CellWrite>& out_;
  std::string& error_;

  bool fail(std::string why) {
    error_ = std::move(why) + " at column " + std::to_string(pos_ + 1);
    return false;
  }
  void skip() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  bool eat(char c) {
    skip();
    if (pos_ < s_.size() && s_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  std::string word() {
    skip();
    const std::size_t b = pos_;
    while (pos_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[pos_])) ||
                                s_[pos_] == '_' || s_[pos_] == '$' || s_[pos_] == '#' ||
                                s_[pos_] == '.' || s_[pos_] == '+' || s_[pos_] == '-')) {
      ++pos_;
    }
    return krl::to_upper_ascii(s_.substr(b, pos_ - b));
  }
  void put(std::uint32_t offset, std::uint32_t bits, bool valid = true) {
    out_.push_back({offset, bits, valid});
  }

  bool value(const krl::Type* t, std::uint32_t offset) {
    switch (t->kind) {
      case krl::TypeKind::Int: {
        const std::string w = word();
        char* end = nullptr;
        const long long x = std::strtoll(w.c_str(), &end, 10);
        if (w.empty() || *end != '\0' || x < INT32_MIN || x > INT32_MAX) {
          return fail("not an INT: '" + w + "'");
        }
        put(offset, static_cast<std::uint32_t>(static_cast<std::int32_t>(x)));
        return true;
      }
      case krl::TypeKind::Real: {
        const std::string w = word();
        char* end = nullptr;
        const float x = std::strtof(w.c_str(), &end);
        if (w.empty() || *end != '\0' || !std::isfinite(x)) return fail("not a REAL: '" + w + "'");
        put(offset, std::bit_cast<std::uint32_t>(x));
        return true;
      }
      case krl::TypeKind::Bool: {
        const std::string w = word();
        if (w != "TRUE" && w != "FALSE") return fail("not a BOOL: '" + w + "'");
        put(offset, w == "TRUE" ? 1 : 0);
        return true;
      }
      case krl::TypeKind::Enum: {
        std::string w = word();
        if (!w.empty() && w[0] == '#') w.erase(0, 1);
        for (std::size_t i = 0; i < t->values.size(); ++i) {
          if (std::string(t->values[i]) == w) {
            put(offset, static_cast<std::uint32_t>(i + 1));
            return true;
          }
        }
        return fail("not a value of ENUM " + std::string(t->name) + ": '" + w + "'");
      }
      case krl::TypeKind::Char: {
        std::string text;
        if (!quoted(text)) return false;
        if (text.size() != 1) return fail("a CHAR takes one character");
        put(offset, static_cast<unsigned char>(text[0]));
        return true;
      }
      case krl::TypeKind::Array:
        if (t->is_char_array()) {
          std::string text;
          if (!quoted(text)) return false;
          if (text.size() > t->dims[0]) {
            return fail("string of " + std::to_string(text.size()) + " characters for CHAR[" +
                        std::to_string(t->dims[0]) + "]");
          }
          // The manual's assignment rule: the rest of the array becomes empty (invalid).
          for (std::uint32_t i = 0; i < t->dims[0]; ++i) {
            if (i < text.size()) {
              put(offset + i, static_cast<unsigned char>(text[i]));
            } else {
              put(offset + i, 0, false);
            }
          }
          return true;
        }
        return fail("arrays are written element by element (NAME[i])");
      case krl::TypeKind::Struc:
        return aggregate(t, offset);
      default:
        return fail("values of this type cannot be written");
    }
  }

  bool quoted(std::string& text) {
    skip();
    if (pos_ >= s_.size() || (s_[pos_] != '"' && s_[pos_] != '\'')) {
      return fail("expected a quoted text");
    }
    const char q = s_[pos_++];
    while (pos_ < s_.size() && s_[pos_] != q) text += s_[pos_++];
    if (pos_ >= s_.size()) return fail("unterminated text");
    ++pos_;
    return true;
  }

  bool aggregate(const krl::Type* t, std::uint32_t offset) {
    if (!eat('{')) return fail("expected '{' for a " + std::string(t->name) + " aggregate");
    // Optional type prefix `{E6POS: ...}`.
    const std::size_t save = pos_;
    const std::string head = word();
    if (!eat(':')) pos_ = save;
    (void)head;
    if (eat('}')) return true;
    do {
      const std::string name = word();
      std::uint32_t off = offset;
      const krl::Type* ct = nullptr;
      for (const krl::Component& c : t->components) {
        if (std::string(c.name) == name) {
          ct = c.type;
          break;
        }
        off += cell_count(c.type);
      }
      if (ct == nullptr) return fail(std::string(t->name) + " has no component '" + name + "'");
      if (!value(ct, off)) return false;
    } while (eat(','));
    if (!eat('}')) return fail("expected ',' or '}'");
    return true;
  }
};

}  // namespace

bool parse_value_text(std::string_view text, const krl::Type* type, std::vector<CellWrite>& out,
                      std::string& error) {
  std::vector<CellWrite> tmp;
  Parser p(text, tmp, error);
  if (!p.whole(type)) return false;
  out.insert(out.end(), tmp.begin(), tmp.end());
  return true;
}

}  // namespace krcell::vm
