#include "vision/config_dat.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "system/atomic_file.h"
#include "vision/error.h"
#include "vm/datalist_text.h"

namespace krcell::vision {
namespace {

constexpr const char* kName = "BASE_DATA";

struct Line {
  std::size_t begin = 0;    // first byte
  std::size_t content = 0;  // end of the text before the line ending
  std::size_t next = 0;     // first byte of the next line (== content when no line ending)
};

std::vector<Line> split_lines(const std::string& t) {
  std::vector<Line> lines;
  std::size_t b = 0;
  while (b < t.size()) {
    std::size_t e = t.find('\n', b);
    Line l;
    l.begin = b;
    if (e == std::string::npos) {
      l.content = l.next = t.size();
    } else {
      l.next = e + 1;
      l.content = (e > b && t[e - 1] == '\r') ? e - 1 : e;
    }
    lines.push_back(l);
    b = l.next;
  }
  return lines;
}

bool is_blank(char c) {
  return c == ' ' || c == '\t';
}
bool is_ident(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '$';
}

// Case-insensitive keyword at t[p..] followed by a non-identifier character.
bool word_at(const std::string& t, std::size_t p, std::size_t end, const char* w) {
  std::size_t i = 0;
  for (; w[i]; ++i) {
    if (p + i >= end) return false;
    if (std::toupper(static_cast<unsigned char>(t[p + i])) != w[i]) return false;
  }
  return p + i >= end || !is_ident(t[p + i]);
}

std::size_t skip_blanks(const std::string& t, std::size_t p, std::size_t end) {
  while (p < end && is_blank(t[p])) ++p;
  return p;
}

// Parses "[digits]" at p; returns the position after ']' and the index, or npos. `computed`
// is set when the brackets hold something other than a number.
std::size_t index_at(const std::string& t, std::size_t p, std::size_t end, long& index,
                     bool& computed) {
  computed = false;
  p = skip_blanks(t, p, end);
  if (p >= end || t[p] != '[') return std::string::npos;
  p = skip_blanks(t, p + 1, end);
  const std::size_t d0 = p;
  index = 0;
  while (p < end && std::isdigit(static_cast<unsigned char>(t[p]))) {
    index = index * 10 + (t[p] - '0');
    if (index > 1000000) break;
    ++p;
  }
  const bool digits = p > d0;
  p = skip_blanks(t, p, end);
  if (!digits || p >= end || t[p] != ']') {
    computed = true;
    return std::string::npos;
  }
  return p + 1;
}

struct Element {
  long index = 0;
  std::size_t line = 0;  // index into lines
  std::size_t value_begin = 0, value_end = 0;
  bool multiline = false;
};

struct Scan {
  std::string text;
  std::vector<Line> lines;
  bool declared = false;
  long size = 0;
  std::size_t decl_line = 0;
  std::vector<Element> elements;
  int computed_line = 0;  // 1-based line of an element line with a computed index, 0 if none
  std::string eol = "\n";
};

// End of an initial value starting at p: up to a ';' comment or the line end, outside strings
// and braces; trailing blanks excluded. `open` is set when braces are not closed on the line.
std::size_t value_end(const std::string& t, std::size_t p, std::size_t end, bool& open) {
  int depth = 0;
  bool str = false;
  std::size_t q = p;
  for (; q < end; ++q) {
    const char c = t[q];
    if (str) {
      if (c == '"') str = false;
      continue;
    }
    if (c == '"')
      str = true;
    else if (c == '{')
      ++depth;
    else if (c == '}')
      --depth;
    else if (c == ';' && depth == 0)
      break;
  }
  open = depth > 0 || str;
  while (q > p && is_blank(t[q - 1])) --q;
  return q;
}

Scan scan(const std::filesystem::path& path) {
  Scan s;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw VisionError(VisionErrc::kConfigDatUnreadable, path.string(),
                      "cannot read $CONFIG.DAT (robot_dir / vision.config_dat of the cell config)");
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  s.text = ss.str();
  s.lines = split_lines(s.text);
  for (const auto& l : s.lines) {
    if (l.next > l.content) {
      s.eol = s.text.substr(l.content, l.next - l.content);
      break;
    }
  }
  const std::string& t = s.text;
  for (std::size_t li = 0; li < s.lines.size(); ++li) {
    const Line& l = s.lines[li];
    std::size_t p = skip_blanks(t, l.begin, l.content);
    const std::size_t e = l.content;
    // Declaration: [DECL] [GLOBAL] FRAME BASE_DATA[n]
    std::size_t q = p;
    bool decl = false;
    if (word_at(t, q, e, "DECL")) q = skip_blanks(t, q + 4, e), decl = true;
    if (word_at(t, q, e, "GLOBAL")) q = skip_blanks(t, q + 6, e), decl = true;
    if (word_at(t, q, e, "FRAME")) {
      q = skip_blanks(t, q + 5, e);
      if (word_at(t, q, e, kName)) {
        long n = 0;
        bool computed = false;
        const std::size_t r = index_at(t, q + 9, e, n, computed);
        if (r == std::string::npos) {
          throw VisionError(VisionErrc::kBaseDataInvalid, path.string(), static_cast<int>(li + 1),
                            static_cast<int>(q - l.begin + 1),
                            "BASE_DATA must be declared with a constant size");
        }
        s.declared = true;
        s.size = n;
        s.decl_line = li;
        continue;
      }
    }
    if (decl) continue;
    // Element line: BASE_DATA[n]=value
    if (!word_at(t, p, e, kName)) continue;
    long n = 0;
    bool computed = false;
    std::size_t r = index_at(t, p + 9, e, n, computed);
    if (r == std::string::npos) {
      if (computed && s.computed_line == 0) s.computed_line = static_cast<int>(li + 1);
      continue;
    }
    r = skip_blanks(t, r, e);
    if (r >= e || t[r] != '=') continue;  // BASE_DATA[3].X=... (one component) is not an element
    r = skip_blanks(t, r + 1, e);
    Element el;
    el.index = n;
    el.line = li;
    el.value_begin = r;
    el.value_end = value_end(t, r, e, el.multiline);
    s.elements.push_back(el);
  }
  return s;
}

const Element* find_element(const Scan& s, int n, const std::filesystem::path& path) {
  if (!s.declared) {
    throw VisionError(VisionErrc::kBaseDataInvalid, path.string(),
                      "no declaration 'DECL FRAME BASE_DATA[..]' in this data list");
  }
  if (n < 1 || n > s.size) {
    throw VisionError(VisionErrc::kBaseDataInvalid, path.string(),
                      static_cast<int>(s.decl_line + 1), 1,
                      "BASE_DATA[" + std::to_string(n) + "]: index outside the declared size " +
                          std::to_string(s.size));
  }
  const Element* found = nullptr;
  for (const auto& el : s.elements) {
    if (el.index == n) found = &el;  // the last line wins, as when the data list is loaded
  }
  if (found && found->multiline) {
    throw VisionError(VisionErrc::kBaseDataInvalid, path.string(),
                      static_cast<int>(found->line + 1),
                      static_cast<int>(found->value_begin - s.lines[found->line].begin + 1),
                      "BASE_DATA[" + std::to_string(n) +
                          "]: the initial value continues on the next line; not persistable");
  }
  if (!found && s.computed_line) {
    throw VisionError(VisionErrc::kBaseDataInvalid, path.string(), s.computed_line, 1,
                      "BASE_DATA element line with a computed index: cannot tell whether it "
                      "sets BASE_DATA[" +
                          std::to_string(n) + "]");
  }
  return found;
}

std::string number_text(double v) {
  if (std::abs(v) < 5e-5) v = 0.0;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4f", v);
  std::string s = buf;
  while (s.size() > 2 && s.back() == '0' && s[s.size() - 2] != '.') s.pop_back();
  return s;
}

}  // namespace

std::string krl_frame_text(const motion::Frame& f) {
  return "{X " + number_text(f.x) + ",Y " + number_text(f.y) + ",Z " + number_text(f.z) + ",A " +
         number_text(f.a) + ",B " + number_text(f.b) + ",C " + number_text(f.c) + "}";
}

std::optional<motion::Frame> parse_krl_frame(const std::string& text) {
  std::size_t p = 0;
  auto skip = [&] {
    while (p < text.size() && std::isspace(static_cast<unsigned char>(text[p]))) ++p;
  };
  skip();
  if (p >= text.size() || text[p] != '{') return std::nullopt;
  ++p;
  motion::Frame f;
  bool seen[6] = {};
  for (;;) {
    skip();
    if (p < text.size() && text[p] == '}') break;
    if (p >= text.size()) return std::nullopt;
    const char k = static_cast<char>(std::toupper(static_cast<unsigned char>(text[p++])));
    if (p < text.size() && is_ident(text[p])) return std::nullopt;  // not a one-letter name
    const char* keys = "XYZABC";
    const char* kp = std::strchr(keys, k);
    if (!k || !kp) return std::nullopt;
    const auto ki = static_cast<std::size_t>(kp - keys);
    if (seen[ki]) return std::nullopt;
    seen[ki] = true;
    skip();
    const char* start = text.c_str() + p;
    char* endp = nullptr;
    const double v = std::strtod(start, &endp);
    if (endp == start) return std::nullopt;
    p += static_cast<std::size_t>(endp - start);
    double* fields[6] = {&f.x, &f.y, &f.z, &f.a, &f.b, &f.c};
    *fields[ki] = v;
    skip();
    if (p < text.size() && text[p] == ',') {
      ++p;
      continue;
    }
    if (p < text.size() && text[p] == '}') break;
    return std::nullopt;
  }
  ++p;
  skip();
  if (p != text.size()) return std::nullopt;
  return f;
}

std::optional<motion::Frame> read_base_data(const std::filesystem::path& config_dat, int n) {
  const Scan s = scan(config_dat);
  const Element* el = find_element(s, n, config_dat);
  if (!el) return std::nullopt;
  const std::string v = s.text.substr(el->value_begin, el->value_end - el->value_begin);
  auto f = parse_krl_frame(v);
  if (!f) {
    throw VisionError(VisionErrc::kBaseDataInvalid, config_dat.string(),
                      static_cast<int>(el->line + 1),
                      static_cast<int>(el->value_begin - s.lines[el->line].begin + 1),
                      "BASE_DATA[" + std::to_string(n) + "] is not a FRAME aggregate: " + v);
  }
  return f;
}

BaseDataWrite write_base_data(const std::filesystem::path& config_dat, int n,
                              const motion::Frame& f) {
  const Scan s = scan(config_dat);
  const Element* el = find_element(s, n, config_dat);
  BaseDataWrite w;
  w.file = config_dat;
  w.index = n;
  w.new_value = krl_frame_text(f);
  vm::DatalistText dl(config_dat, s.text);
  vm::DatalistText::SpanId id = 0;
  if (el) {
    w.old_value = s.text.substr(el->value_begin, el->value_end - el->value_begin);
    id = dl.add_span(static_cast<std::uint32_t>(el->value_begin),
                     static_cast<std::uint32_t>(el->value_end));
    dl.replace(id, w.new_value);
  } else {
    // After the element line with the largest smaller index, else after the declaration.
    std::size_t after = s.decl_line;
    long best = 0;
    for (const auto& e : s.elements) {
      if (e.index < n && e.index >= best && e.line > s.decl_line) {
        best = e.index;
        after = e.line;
      }
    }
    const Line& l = s.lines[after];
    const std::string indent =
        s.text.substr(l.begin, skip_blanks(s.text, l.begin, l.content) - l.begin);
    const bool has_eol = l.next > l.content;
    const std::string eol = has_eol ? s.text.substr(l.content, l.next - l.content) : s.eol;
    const std::string head = indent + kName + "[" + std::to_string(n) + "]=";
    id = dl.add_span(static_cast<std::uint32_t>(l.next), static_cast<std::uint32_t>(l.next),
                     has_eol ? head : eol + head, has_eol ? eol : std::string());
    dl.replace(id, w.new_value);
    w.inserted = true;
  }
  const std::string& out = dl.render();
  w.changed = out != s.text;
  // 1-based line of the element in the new text.
  const std::string_view sp = dl.span_text(id);
  const std::size_t at = static_cast<std::size_t>(sp.data() - out.data());
  std::size_t vpos = at + sp.find(w.new_value);
  w.line =
      1 + static_cast<int>(std::count(out.begin(), out.begin() + static_cast<long>(vpos), '\n'));
  std::string what;
  if (auto ec = dl.flush(&what)) {
    throw VisionError(VisionErrc::kBaseDataWriteFailed, config_dat.string(),
                      "writing BASE_DATA[" + std::to_string(n) + "] failed (" + what + ": " +
                          ec.message() + "); the file is unchanged");
  }
  return w;
}

}  // namespace krcell::vision
