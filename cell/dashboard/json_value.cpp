#include "dashboard/json_value.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "dashboard/model.h"

namespace krcell::dashboard {

namespace {
constexpr std::size_t kMaxText = 64 * 1024;
constexpr int kMaxDepth = 32;
}  // namespace

class JsonParser {
 public:
  explicit JsonParser(std::string_view t) : t_(t) {}

  bool document(JsonValue& v) {
    ws();
    if (!value(v, 0)) return false;
    ws();
    if (i_ != t_.size()) return fail("trailing characters");
    return true;
  }
  std::string error() const { return "offset " + std::to_string(err_at_) + ": " + err_; }

 private:
  bool fail(const char* what) {
    if (err_.empty()) {
      err_ = what;
      err_at_ = i_;
    }
    return false;
  }
  void ws() {
    while (i_ < t_.size() &&
           (t_[i_] == ' ' || t_[i_] == '\t' || t_[i_] == '\n' || t_[i_] == '\r')) {
      ++i_;
    }
  }
  bool literal(std::string_view word) {
    if (t_.substr(i_, word.size()) != word) return fail("invalid literal");
    i_ += word.size();
    return true;
  }
  bool value(JsonValue& v, int depth) {
    if (depth > kMaxDepth) return fail("nesting too deep");
    if (i_ >= t_.size()) return fail("value expected");
    const char c = t_[i_];
    if (c == '{') return object(v, depth);
    if (c == '[') return array(v, depth);
    if (c == '"') {
      v.kind_ = JsonValue::Kind::kString;
      return string(v.string_);
    }
    if (c == 't') {
      v.kind_ = JsonValue::Kind::kBool;
      v.bool_ = true;
      return literal("true");
    }
    if (c == 'f') {
      v.kind_ = JsonValue::Kind::kBool;
      v.bool_ = false;
      return literal("false");
    }
    if (c == 'n') {
      v.kind_ = JsonValue::Kind::kNull;
      return literal("null");
    }
    return number(v);
  }
  bool number(JsonValue& v) {
    const std::size_t start = i_;
    if (i_ < t_.size() && t_[i_] == '-') ++i_;
    const auto digits = [&] {
      const std::size_t s = i_;
      while (i_ < t_.size() && t_[i_] >= '0' && t_[i_] <= '9') ++i_;
      return i_ > s;
    };
    if (!digits()) return fail("number expected");
    if (i_ < t_.size() && t_[i_] == '.') {
      ++i_;
      if (!digits()) return fail("digits expected after '.'");
    }
    if (i_ < t_.size() && (t_[i_] == 'e' || t_[i_] == 'E')) {
      ++i_;
      if (i_ < t_.size() && (t_[i_] == '+' || t_[i_] == '-')) ++i_;
      if (!digits()) return fail("digits expected in exponent");
    }
    const std::string text(t_.substr(start, i_ - start));
    v.kind_ = JsonValue::Kind::kNumber;
    v.number_ = std::strtod(text.c_str(), nullptr);
    if (!std::isfinite(v.number_)) return fail("number out of range");
    return true;
  }
  static void put_utf8(std::string& out, unsigned cp) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }
  bool hex4(unsigned& cp) {
    if (i_ + 4 > t_.size()) return fail("short \\u escape");
    cp = 0;
    for (int k = 0; k < 4; ++k) {
      const char h = t_[i_++];
      cp <<= 4;
      if (h >= '0' && h <= '9') {
        cp |= static_cast<unsigned>(h - '0');
      } else if (h >= 'a' && h <= 'f') {
        cp |= static_cast<unsigned>(h - 'a' + 10);
      } else if (h >= 'A' && h <= 'F') {
        cp |= static_cast<unsigned>(h - 'A' + 10);
      } else {
        return fail("bad \\u escape");
      }
    }
    return true;
  }
  bool string(std::string& out) {
    ++i_;  // opening quote
    while (i_ < t_.size()) {
      const char c = t_[i_++];
      if (c == '"') return true;
      if (static_cast<unsigned char>(c) < 0x20) return fail("control character in string");
      if (c != '\\') {
        out += c;
        continue;
      }
      if (i_ >= t_.size()) break;
      const char e = t_[i_++];
      switch (e) {
        case '"':
        case '\\':
        case '/':
          out += e;
          break;
        case 'b':
          out += '\b';
          break;
        case 'f':
          out += '\f';
          break;
        case 'n':
          out += '\n';
          break;
        case 'r':
          out += '\r';
          break;
        case 't':
          out += '\t';
          break;
        case 'u': {
          unsigned cp = 0;
          if (!hex4(cp)) return false;
          if (cp >= 0xD800 && cp < 0xDC00) {  // surrogate pair
            unsigned lo = 0;
            if (t_.substr(i_, 2) != "\\u") return fail("lone surrogate");
            i_ += 2;
            if (!hex4(lo) || lo < 0xDC00 || lo > 0xDFFF) return fail("bad surrogate pair");
            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
          } else if (cp >= 0xDC00 && cp <= 0xDFFF) {
            return fail("lone surrogate");
          }
          put_utf8(out, cp);
          break;
        }
        default:
          return fail("bad escape");
      }
    }
    return fail("unterminated string");
  }
  bool array(JsonValue& v, int depth) {
    v.kind_ = JsonValue::Kind::kArray;
    ++i_;
    ws();
    if (i_ < t_.size() && t_[i_] == ']') {
      ++i_;
      return true;
    }
    while (true) {
      JsonValue item;
      ws();
      if (!value(item, depth + 1)) return false;
      v.items_.push_back(std::move(item));
      ws();
      if (i_ < t_.size() && t_[i_] == ',') {
        ++i_;
        continue;
      }
      if (i_ < t_.size() && t_[i_] == ']') {
        ++i_;
        return true;
      }
      return fail("',' or ']' expected");
    }
  }
  bool object(JsonValue& v, int depth) {
    v.kind_ = JsonValue::Kind::kObject;
    ++i_;
    ws();
    if (i_ < t_.size() && t_[i_] == '}') {
      ++i_;
      return true;
    }
    while (true) {
      ws();
      if (i_ >= t_.size() || t_[i_] != '"') return fail("member name expected");
      std::string name;
      if (!string(name)) return false;
      ws();
      if (i_ >= t_.size() || t_[i_] != ':') return fail("':' expected");
      ++i_;
      ws();
      JsonValue member;
      if (!value(member, depth + 1)) return false;
      if (!v.members_.emplace(std::move(name), std::move(member)).second) {
        return fail("duplicate member name");
      }
      ws();
      if (i_ < t_.size() && t_[i_] == ',') {
        ++i_;
        continue;
      }
      if (i_ < t_.size() && t_[i_] == '}') {
        ++i_;
        return true;
      }
      return fail("',' or '}' expected");
    }
  }

  std::string_view t_;
  std::size_t i_ = 0;
  std::string err_;
  std::size_t err_at_ = 0;
};

const JsonValue* JsonValue::find(std::string_view key) const {
  if (kind_ != Kind::kObject) return nullptr;
  auto it = members_.find(key);
  return it == members_.end() ? nullptr : &it->second;
}

std::string JsonValue::dump() const {
  switch (kind_) {
    case Kind::kNull:
      return "null";
    case Kind::kBool:
      return bool_ ? "true" : "false";
    case Kind::kNumber: {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.17g", number_);
      return buf;
    }
    case Kind::kString:
      return json_quote(string_);
    case Kind::kArray: {
      std::string out = "[";
      for (std::size_t k = 0; k < items_.size(); ++k) {
        if (k) out += ',';
        out += items_[k].dump();
      }
      return out + "]";
    }
    case Kind::kObject: {
      std::string out = "{";
      bool first = true;
      for (const auto& [name, member] : members_) {
        if (!first) out += ',';
        first = false;
        out += json_quote(name);
        out += ':';
        out += member.dump();
      }
      return out + "}";
    }
  }
  return "null";
}

std::optional<JsonValue> JsonValue::parse(std::string_view text, std::string& error) {
  if (text.size() > kMaxText) {
    error = "offset 0: document larger than 64 KiB";
    return std::nullopt;
  }
  JsonParser p(text);
  JsonValue v;
  if (!p.document(v)) {
    error = p.error();
    return std::nullopt;
  }
  return v;
}

}  // namespace krcell::dashboard
