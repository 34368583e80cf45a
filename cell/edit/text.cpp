#include "edit/text.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace krcell::edit {

namespace {

bool is_blank(char c) {
  return c == ' ' || c == '\t';
}

std::string upper(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return r;
}

std::vector<std::string_view> split_lines(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t b = 0;
  while (b < s.size()) {
    std::size_t nl = s.find('\n', b);
    std::size_t e = nl == std::string_view::npos ? s.size() : nl;
    std::size_t ce = e;
    if (ce > b && s[ce - 1] == '\r') --ce;
    out.push_back(s.substr(b, ce - b));
    if (nl == std::string_view::npos) break;
    b = nl + 1;
  }
  return out;
}

}  // namespace

void normalize_edits(std::vector<Edit>& edits) {
  std::stable_sort(edits.begin(), edits.end(), [](const Edit& a, const Edit& b) {
    return a.begin < b.begin || (a.begin == b.begin && a.end < b.end);
  });
  for (std::size_t i = 0; i < edits.size(); ++i) {
    if (edits[i].end < edits[i].begin) throw std::logic_error("edit with end before begin");
    if (i > 0 && edits[i].begin < edits[i - 1].end)
      throw std::logic_error("overlapping edits at byte " + std::to_string(edits[i].begin));
  }
}

std::string apply_edits(std::string_view text, std::vector<Edit> edits) {
  normalize_edits(edits);
  std::string out;
  out.reserve(text.size() + 64);
  std::size_t pos = 0;
  for (const Edit& e : edits) {
    if (e.end > text.size()) throw std::logic_error("edit beyond the end of the text");
    out.append(text.substr(pos, e.begin - pos));
    out.append(e.text);
    pos = e.end;
  }
  out.append(text.substr(pos));
  return out;
}

LineIndex::LineIndex(std::string_view text) : text_(text) {
  starts_.push_back(0);
  for (std::size_t i = 0; i < text.size(); ++i)
    if (text[i] == '\n' && i + 1 < text.size()) starts_.push_back(i + 1);
}

std::uint32_t LineIndex::line_of(std::size_t offset) const {
  auto it = std::upper_bound(starts_.begin(), starts_.end(), offset);
  return static_cast<std::uint32_t>(it - starts_.begin());
}

std::uint32_t LineIndex::col_of(std::size_t offset) const {
  return static_cast<std::uint32_t>(offset - starts_[line_of(offset) - 1] + 1);
}

std::size_t LineIndex::line_begin(std::uint32_t line) const {
  if (line == 0) return 0;
  if (line > starts_.size()) return text_.size();
  return starts_[line - 1];
}

std::size_t LineIndex::line_next(std::uint32_t line) const {
  if (line >= starts_.size()) return text_.size();
  return starts_[line];
}

std::size_t LineIndex::line_content_end(std::uint32_t line) const {
  std::size_t e = line_next(line);
  if (e > line_begin(line) && e <= text_.size() && e > 0 && text_[e - 1] == '\n') {
    --e;
    if (e > line_begin(line) && text_[e - 1] == '\r') --e;
  }
  return e;
}

std::string_view line_end_of(std::string_view text) {
  const std::size_t nl = text.find('\n');
  if (nl != std::string_view::npos && nl > 0 && text[nl - 1] == '\r') return "\r\n";
  return "\n";
}

std::string unified_diff(std::string_view label_old, std::string_view label_new,
                         std::string_view old_text, const std::vector<Edit>& edits_in) {
  std::vector<Edit> edits = edits_in;
  normalize_edits(edits);
  edits.erase(std::remove_if(edits.begin(), edits.end(),
                             [&](const Edit& e) {
                               return old_text.substr(e.begin, e.end - e.begin) == e.text;
                             }),
              edits.end());
  if (edits.empty()) return {};
  const LineIndex idx(old_text);
  constexpr std::uint32_t kContext = 3;
  auto line_at = [&](std::uint32_t l) {
    return old_text.substr(idx.line_begin(l), idx.line_content_end(l) - idx.line_begin(l));
  };
  // Change units: edits that touch the same old lines, with their old and new lines.
  struct Unit {
    std::uint32_t first;  // first changed old line
    std::vector<std::string_view> old_lines;
    std::vector<std::string> new_lines;
  };
  std::vector<Unit> units;
  for (std::size_t i = 0; i < edits.size();) {
    std::uint32_t l0 = idx.line_of(edits[i].begin);
    std::uint32_t l1 = edits[i].end > edits[i].begin ? idx.line_of(edits[i].end - 1) : l0;
    std::size_t j = i + 1;
    while (j < edits.size() && idx.line_of(edits[j].begin) <= l1) {
      const Edit& e = edits[j];
      l1 = std::max(l1, e.end > e.begin ? idx.line_of(e.end - 1) : idx.line_of(e.begin));
      ++j;
    }
    const std::size_t b = idx.line_begin(l0);
    const std::size_t end = idx.line_next(l1);
    std::vector<Edit> local;
    for (std::size_t k = i; k < j; ++k) {
      Edit x = edits[k];
      x.begin -= b;
      x.end = std::min(x.end, end) - b;
      local.push_back(std::move(x));
    }
    const std::string_view old_chunk = old_text.substr(b, end - b);
    const std::string new_chunk = apply_edits(old_chunk, local);
    std::vector<std::string_view> ol = split_lines(old_chunk);
    std::vector<std::string_view> nlv = split_lines(new_chunk);
    std::size_t pre = 0;
    while (pre < ol.size() && pre < nlv.size() && ol[pre] == nlv[pre]) ++pre;
    std::size_t suf = 0;
    while (suf < ol.size() - pre && suf < nlv.size() - pre &&
           ol[ol.size() - 1 - suf] == nlv[nlv.size() - 1 - suf])
      ++suf;
    Unit u;
    u.first = l0 + static_cast<std::uint32_t>(pre);
    u.old_lines.assign(ol.begin() + pre, ol.end() - suf);
    for (std::size_t k = pre; k < nlv.size() - suf; ++k) u.new_lines.emplace_back(nlv[k]);
    if (!u.old_lines.empty() || !u.new_lines.empty()) units.push_back(std::move(u));
    i = j;
  }
  if (units.empty()) return {};
  std::string out;
  out += "--- ";
  out += label_old;
  out += "\n+++ ";
  out += label_new;
  out += "\n";
  long delta = 0;
  const std::uint32_t nlines = idx.line_count();
  for (std::size_t u0 = 0; u0 < units.size();) {
    // Units closer than two contexts share a hunk.
    std::size_t u1 = u0 + 1;
    auto end_of = [&](const Unit& u) {
      return u.first + static_cast<std::uint32_t>(u.old_lines.size());
    };
    while (u1 < units.size() && units[u1].first <= end_of(units[u1 - 1]) + 2 * kContext) ++u1;
    const std::uint32_t ctx0 = units[u0].first > kContext ? units[u0].first - kContext : 1;
    const std::uint32_t last = end_of(units[u1 - 1]);
    const std::uint32_t ctx1 = std::min<std::uint32_t>(nlines + 1, last + kContext);
    std::uint32_t old_count = ctx1 - ctx0;
    std::uint32_t new_count = old_count;
    for (std::size_t k = u0; k < u1; ++k)
      new_count = new_count - static_cast<std::uint32_t>(units[k].old_lines.size()) +
                  static_cast<std::uint32_t>(units[k].new_lines.size());
    char head[96];
    std::snprintf(head, sizeof head, "@@ -%u,%u +%ld,%u @@\n", ctx0, old_count,
                  static_cast<long>(ctx0) + delta, new_count);
    out += head;
    std::uint32_t l = ctx0;
    for (std::size_t k = u0; k < u1; ++k) {
      const Unit& u = units[k];
      for (; l < u.first; ++l) {
        out += ' ';
        out += line_at(l);
        out += '\n';
      }
      for (std::string_view x : u.old_lines) {
        out += '-';
        out += x;
        out += '\n';
      }
      for (const std::string& x : u.new_lines) {
        out += '+';
        out += x;
        out += '\n';
      }
      l = end_of(u);
      delta += static_cast<long>(u.new_lines.size()) - static_cast<long>(u.old_lines.size());
    }
    for (; l < ctx1; ++l) {
      out += ' ';
      out += line_at(l);
      out += '\n';
    }
    u0 = u1;
  }
  return out;
}

std::string format_real(double v) {
  double r = std::round(v * 1e6) / 1e6;
  if (std::fabs(r) < 5e-7) r = 0.0;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6f", r);
  std::string s(buf);
  while (s.size() > 1 && s.back() == '0' && s[s.size() - 2] != '.') s.pop_back();
  if (s == "-0.0") s = "0.0";
  return s;
}

std::string format_int_like(std::int64_t v, std::string_view like) {
  std::string_view l = like;
  while (!l.empty() && is_blank(l.front())) l.remove_prefix(1);
  if (l.size() >= 2 && l[0] == '\'' && (l[1] == 'B' || l[1] == 'b') && v >= 0) {
    std::size_t digits = 0;
    for (std::size_t i = 2; i < l.size() && l[i] != '\''; ++i)
      if (l[i] == '0' || l[i] == '1') ++digits;
    std::string bits;
    for (std::uint64_t x = static_cast<std::uint64_t>(v); x; x >>= 1)
      bits.insert(bits.begin(), char('0' + (x & 1)));
    if (bits.empty()) bits = "0";
    while (bits.size() < digits) bits.insert(bits.begin(), '0');
    return "'" + std::string(1, l[1]) + bits + "'";
  }
  if (l.size() >= 2 && l[0] == '\'' && (l[1] == 'H' || l[1] == 'h') && v >= 0) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "'%c%llX'", l[1], static_cast<unsigned long long>(v));
    return buf;
  }
  return std::to_string(v);
}

std::optional<double> parse_number(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  if (s.empty()) return std::nullopt;
  if (s.size() >= 3 && s.front() == '\'' && s.back() == '\'') {
    const char r = static_cast<char>(std::toupper(static_cast<unsigned char>(s[1])));
    std::string digits;
    for (char c : s.substr(2, s.size() - 3))
      if (!is_blank(c)) digits += c;
    if (digits.empty()) return std::nullopt;
    const int base = r == 'B' ? 2 : r == 'H' ? 16 : 0;
    if (base == 0) return std::nullopt;
    char* endp = nullptr;
    const unsigned long long v = std::strtoull(digits.c_str(), &endp, base);
    if (*endp != '\0') return std::nullopt;
    return static_cast<double>(v);
  }
  std::string t;
  for (char c : s)
    if (!is_blank(c)) t += c;  // `0.1 E01` and `- 5`
  char* endp = nullptr;
  const double v = std::strtod(t.c_str(), &endp);
  if (endp == t.c_str() || *endp != '\0' || !std::isfinite(v)) return std::nullopt;
  return v;
}

bool is_name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '$';
}

const AggField* Aggregate::find(std::string_view upper_name) const {
  for (const AggField& f : fields)
    if (f.name == upper_name) return &f;
  return nullptr;
}

std::optional<Aggregate> parse_aggregate(std::string_view t, std::size_t begin, std::string* why) {
  auto fail = [&](const std::string& w) -> std::optional<Aggregate> {
    if (why) *why = w;
    return std::nullopt;
  };
  if (begin >= t.size() || t[begin] != '{') return fail("'{' expected");
  Aggregate agg;
  agg.begin = begin;
  std::size_t i = begin + 1;
  auto skip_blank = [&] {
    while (i < t.size() && is_blank(t[i])) ++i;
  };
  skip_blank();
  // Optional type: NAME ':'
  {
    std::size_t j = i;
    while (j < t.size() && is_name_char(t[j])) ++j;
    std::size_t k = j;
    while (k < t.size() && is_blank(t[k])) ++k;
    if (j > i && k < t.size() && t[k] == ':') {
      agg.type = upper(t.substr(i, j - i));
      i = k + 1;
    }
  }
  for (;;) {
    skip_blank();
    if (i >= t.size()) return fail("'}' missing");
    if (t[i] == '}') {
      agg.end = i + 1;
      return agg;
    }
    AggField f;
    f.name_begin = i;
    while (i < t.size() && is_name_char(t[i])) ++i;
    if (i == f.name_begin) return fail("component name expected");
    f.name = upper(t.substr(f.name_begin, i - f.name_begin));
    if (i + 1 < t.size() && t[i] == '[' && t[i + 1] == ']') i += 2;
    skip_blank();
    f.value_begin = i;
    int depth = 0;
    char quote = 0;
    for (; i < t.size(); ++i) {
      const char c = t[i];
      if (quote) {
        if (c == quote) quote = 0;
        continue;
      }
      if (c == '\n') return fail("value continues past the line end");
      if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '{' || c == '(' || c == '[') {
        ++depth;
      } else if (c == ')' || c == ']') {
        --depth;
      } else if (c == '}') {
        if (depth == 0) break;
        --depth;
      } else if (c == ',' && depth == 0) {
        break;
      }
    }
    if (quote) return fail("string not closed");
    if (i >= t.size()) return fail("'}' missing");
    f.value_end = i;
    while (f.value_end > f.value_begin && is_blank(t[f.value_end - 1])) --f.value_end;
    if (f.value_end == f.value_begin) return fail("value of " + f.name + " missing");
    agg.fields.push_back(std::move(f));
    if (t[i] == ',') ++i;
  }
}

std::optional<double> AggregateEditor::number(std::string_view name) const {
  const AggField* f = agg_.find(name);
  if (!f) return std::nullopt;
  return parse_number(text_.substr(f->value_begin, f->value_end - f->value_begin));
}

std::string_view AggregateEditor::value_text(std::string_view name) const {
  const AggField* f = agg_.find(name);
  if (!f) return {};
  return text_.substr(f->value_begin, f->value_end - f->value_begin);
}

void AggregateEditor::set_text(std::string_view name, std::string value) {
  if (const AggField* f = agg_.find(name)) {
    if (text_.substr(f->value_begin, f->value_end - f->value_begin) == value) return;
    for (Edit& e : edits_)
      if (e.begin == f->value_begin) {
        e.text = std::move(value);
        return;
      }
    edits_.push_back({f->value_begin, f->value_end, std::move(value)});
    return;
  }
  for (auto& a : appended_)
    if (a.first == name) {
      a.second = std::move(value);
      return;
    }
  appended_.emplace_back(std::string(name), std::move(value));
}

void AggregateEditor::set_real(std::string_view name, double v) {
  const std::optional<double> old = number(name);
  if (old && std::fabs(*old - v) <= 1e-9) return;
  if (!old && !has(name) && std::fabs(v) <= 1e-9) return;  // a missing component stays 0
  if (has(name)) {
    set_number_like(name, v);
  } else {
    set_text(name, format_real(v));
  }
}

void AggregateEditor::set_number_like(std::string_view name, double v) {
  const std::optional<double> old = number(name);
  if (old && std::fabs(*old - v) <= 1e-9) return;
  std::string t = format_real(v);
  const std::string_view like = value_text(name);
  if (like.find('.') == std::string_view::npos && t.size() > 2 &&
      t.compare(t.size() - 2, 2, ".0") == 0)
    t.resize(t.size() - 2);
  set_text(name, t);
}

void AggregateEditor::set_int(std::string_view name, std::int64_t v) {
  const std::optional<double> old = number(name);
  if (old && *old == static_cast<double>(v)) return;
  set_text(name, format_int_like(v, value_text(name)));
}

std::vector<Edit> AggregateEditor::take_edits() {
  std::vector<Edit> out = edits_;
  if (!appended_.empty()) {
    std::string add;
    for (const auto& [n, v] : appended_) {
      if (!agg_.fields.empty() || !add.empty()) add += ",";
      add += n + " " + v;
    }
    out.push_back({agg_.end - 1, agg_.end - 1, add});
  }
  return out;
}

}  // namespace krcell::edit
