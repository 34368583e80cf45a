#include "edit/limits.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "edit/commands.h"
#include "edit/text.h"

namespace krcell::edit {

namespace {

std::string trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return std::string(s);
}

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

/// Axis index 1..12 of "A1".."A6", "E1".."E6", or 0.
int axis_index(const std::string& name) {
  if (name.size() != 2 || name[1] < '1' || name[1] > '6') return 0;
  if (name[0] == 'A') return name[1] - '0';
  if (name[0] == 'E') return 6 + (name[1] - '0');
  return 0;
}

std::string axis_name(int i) {
  return (i <= 6 ? "A" : "E") + std::to_string(i <= 6 ? i : i - 6);
}

/// One `$SOFTN_END[i]=value` line of a machine data file.
struct LimitLine {
  std::size_t value_begin = 0, value_end = 0;
  std::uint32_t line = 0;
  double value = 0;
};

/// The $SOFTN_END / $SOFTP_END element lines: [0] negative, [1] positive, by axis index.
std::array<std::map<int, LimitLine>, 2> limit_lines(std::string_view t) {
  std::array<std::map<int, LimitLine>, 2> out;
  const LineIndex li(t);
  for (std::uint32_t l = 1; l <= li.line_count(); ++l) {
    std::size_t i = li.line_begin(l);
    const std::size_t e = li.line_content_end(l);
    while (i < e && (t[i] == ' ' || t[i] == '\t')) ++i;
    int which = -1;
    for (int k = 0; k < 2; ++k) {
      const std::string_view w = k == 0 ? "$SOFTN_END[" : "$SOFTP_END[";
      if (e - i >= w.size() && upper(std::string(t.substr(i, w.size()))) == w) which = k;
    }
    if (which < 0) continue;
    std::size_t j = i + 11;
    int idx = 0;
    while (j < e && std::isdigit(static_cast<unsigned char>(t[j]))) idx = idx * 10 + (t[j++] - '0');
    while (j < e && t[j] == ' ') ++j;
    if (j >= e || t[j] != ']') continue;
    ++j;
    while (j < e && t[j] == ' ') ++j;
    if (j >= e || t[j] != '=') continue;
    ++j;
    while (j < e && t[j] == ' ') ++j;
    std::size_t ve = j;
    while (ve < e && t[ve] != ';') ++ve;
    while (ve > j && (t[ve - 1] == ' ' || t[ve - 1] == '\t')) --ve;
    const std::optional<double> v = parse_number(t.substr(j, ve - j));
    if (!v || idx < 1 || idx > kLimitAxes) continue;
    out[which][idx] = LimitLine{j, ve, l, *v};
  }
  return out;
}

/// Backup entries: [0]/[1] by axis -> value text as it was.
std::array<std::map<int, std::string>, 2> parse_backup(const std::string& path,
                                                       std::string_view t) {
  std::array<std::map<int, std::string>, 2> out;
  if (t.empty()) return out;
  const auto lines = limit_lines(t);
  for (int k = 0; k < 2; ++k)
    for (const auto& [i, ll] : lines[k])
      out[k][i] = std::string(t.substr(ll.value_begin, ll.value_end - ll.value_begin));
  if (t.rfind("krcell-limits-backup 1", 0) != 0)
    throw EditError(Errc::NoLimitBackup, Where{path, 1, 1}, "not a krcell limits backup file");
  return out;
}

std::string format_backup(const std::array<std::map<int, std::string>, 2>& b) {
  std::string s = "krcell-limits-backup 1\n";
  s += "; software limit switches as they were before `krcell edit limits set`\n";
  for (int k = 0; k < 2; ++k)
    for (const auto& [i, v] : b[k])
      s +=
          std::string(k == 0 ? "$SOFTN_END[" : "$SOFTP_END[") + std::to_string(i) + "]=" + v + "\n";
  if (b[0].empty() && b[1].empty()) return {};
  return s;
}

}  // namespace

void AxisRecording::add_sample(const double* values, int n) {
  for (int i = 0; i < n && i < kLimitAxes; ++i) {
    Range& r = axes[i];
    if (!r.set) {
      r = {true, values[i], values[i]};
    } else {
      r.min = std::min(r.min, values[i]);
      r.max = std::max(r.max, values[i]);
    }
  }
  ++samples;
}

AxisRecording parse_recording(const std::string& path, std::string_view text) {
  AxisRecording r;
  std::istringstream in{std::string(text)};
  std::string raw;
  std::uint32_t line = 0;
  bool header = false;
  while (std::getline(in, raw)) {
    ++line;
    std::string s = raw;
    if (const auto h = s.find('#'); h != std::string::npos) s.resize(h);
    s = trim(s);
    if (s.empty()) continue;
    std::istringstream ls(s);
    std::string key;
    ls >> key;
    auto bad = [&](const std::string& why) {
      return EditError(Errc::BadRecording, Where{path, line, 1}, why);
    };
    if (!header) {
      int version = 0;
      if (key != "krcell-axis-recording" || !(ls >> version) || version != 1)
        throw bad("first line must be 'krcell-axis-recording 1'");
      header = true;
      continue;
    }
    if (key == "robot") {
      ls >> r.robot;
    } else if (key == "samples") {
      if (!(ls >> r.samples) || r.samples < 0) throw bad("samples: a count expected");
    } else if (const int idx = axis_index(upper(key))) {
      double mn = 0, mx = 0;
      std::string rest;
      if (!(ls >> mn >> mx) || (ls >> rest)) throw bad(key + ": '<min> <max>' expected");
      if (!std::isfinite(mn) || !std::isfinite(mx) || mn > mx) throw bad(key + ": min > max");
      if (r.axes[idx - 1].set) throw bad(key + " given twice");
      r.axes[idx - 1] = {true, mn, mx};
    } else {
      throw bad("unknown item '" + key + "'");
    }
  }
  if (!header) throw EditError(Errc::BadRecording, Where{path}, "empty file");
  return r;
}

std::string format_recording(const AxisRecording& r) {
  std::string s = "krcell-axis-recording 1\n";
  if (!r.robot.empty()) s += "robot " + r.robot + "\n";
  s += "samples " + std::to_string(r.samples) + "\n";
  for (int i = 0; i < kLimitAxes; ++i) {
    if (!r.axes[i].set) continue;
    s += axis_name(i + 1) + " " + format_real(r.axes[i].min) + " " + format_real(r.axes[i].max) +
         "\n";
  }
  return s;
}

std::string limits_backup_path(const std::string& machine_path) {
  return machine_path + ".krcell-limits";
}

LimitsResult set_limits(const std::string& machine_path, std::string_view machine_text,
                        std::string_view backup_text, const AxisRecording& rec,
                        const std::vector<int>& axes_in, double buffer, Report& rep) {
  if (!(buffer >= 0)) throw EditError(Errc::ValueRange, Where{"--buffer"}, "must be >= 0");
  std::vector<int> axes = axes_in;
  if (axes.empty())
    for (int i = 1; i <= kLimitAxes; ++i)
      if (rec.axes[i - 1].set) axes.push_back(i);
  if (axes.empty()) throw EditError(Errc::BadRecording, Where{machine_path}, "no axis recorded");
  const auto lines = limit_lines(machine_text);
  auto backup = parse_backup(limits_backup_path(machine_path), backup_text);
  std::vector<Edit> edits;
  for (int i : axes) {
    if (i < 1 || i > kLimitAxes)
      throw EditError(Errc::BadOption, Where{"--axes"}, "axis " + std::to_string(i));
    if (!rec.axes[i - 1].set)
      throw EditError(Errc::BadRecording, Where{machine_path},
                      axis_name(i) + " is not in the recording");
    for (int k = 0; k < 2; ++k) {
      auto it = lines[k].find(i);
      if (it == lines[k].end())
        throw EditError(
            Errc::LimitNotFound, Where{machine_path},
            std::string(k == 0 ? "$SOFTN_END[" : "$SOFTP_END[") + std::to_string(i) + "]");
      const LimitLine& ll = it->second;
      std::string old(machine_text.substr(ll.value_begin, ll.value_end - ll.value_begin));
      backup[k].emplace(i, old);  // keeps an existing original
      const std::optional<double> orig = parse_number(backup[k][i]);
      const double o = orig ? *orig : ll.value;
      double v = k == 0 ? rec.axes[i - 1].min - buffer : rec.axes[i - 1].max + buffer;
      if ((k == 0 && v < o) || (k == 1 && v > o)) {
        rep.warn(Errc::LimitClamped, Where{machine_path, ll.line, 1},
                 axis_name(i) + ": " + format_real(v) + " -> " + format_real(o));
        v = o;
      }
      const std::string txt = format_real(v);
      if (std::fabs(v - ll.value) > 1e-9) {
        edits.push_back({ll.value_begin, ll.value_end, txt});
        rep.change(Where{machine_path, ll.line, 1},
                   std::string(k == 0 ? "$SOFTN_END[" : "$SOFTP_END[") + std::to_string(i) + "] " +
                       old + " -> " + txt);
      }
    }
  }
  return {apply_edits(machine_text, edits), format_backup(backup)};
}

LimitsResult reset_limits(const std::string& machine_path, std::string_view machine_text,
                          std::string_view backup_text, const std::vector<int>& axes_in,
                          Report& rep) {
  if (backup_text.empty())
    throw EditError(Errc::NoLimitBackup, Where{limits_backup_path(machine_path)}, "no backup file");
  auto backup = parse_backup(limits_backup_path(machine_path), backup_text);
  std::vector<int> axes = axes_in;
  if (axes.empty()) {
    std::set<int> all;
    for (int k = 0; k < 2; ++k)
      for (const auto& [i, v] : backup[k]) all.insert(i);
    axes.assign(all.begin(), all.end());
  }
  const auto lines = limit_lines(machine_text);
  std::vector<Edit> edits;
  for (int i : axes) {
    bool any = false;
    for (int k = 0; k < 2; ++k) {
      auto b = backup[k].find(i);
      if (b == backup[k].end()) continue;
      any = true;
      auto it = lines[k].find(i);
      if (it == lines[k].end())
        throw EditError(
            Errc::LimitNotFound, Where{machine_path},
            std::string(k == 0 ? "$SOFTN_END[" : "$SOFTP_END[") + std::to_string(i) + "]");
      const LimitLine& ll = it->second;
      const std::string old(machine_text.substr(ll.value_begin, ll.value_end - ll.value_begin));
      if (old != b->second) {
        edits.push_back({ll.value_begin, ll.value_end, b->second});
        rep.change(Where{machine_path, ll.line, 1},
                   std::string(k == 0 ? "$SOFTN_END[" : "$SOFTP_END[") + std::to_string(i) + "] " +
                       old + " -> " + b->second + " (reset)");
      }
      backup[k].erase(b);
    }
    if (!any)
      throw EditError(Errc::NoLimitBackup, Where{limits_backup_path(machine_path)},
                      axis_name(i) + " has no saved limits");
  }
  return {apply_edits(machine_text, edits), format_backup(backup)};
}

}  // namespace krcell::edit
