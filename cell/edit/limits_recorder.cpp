#include "edit/limits_recorder.h"

#include <sstream>

#include "edit/commands.h"
#include "krl/frontend.h"
#include "motion/robot_model.h"

namespace krcell::edit {

void AxisRangeRecorder::tick(const vm::ProgramRun& run) {
  if (run.state() != vm::ProgramState::Running || run.motion() == nullptr) return;
  const motion::AxisVector& a = run.motion()->state().axes;
  rec_->add_sample(a.data(), static_cast<int>(a.size()));
}

void merge_recording(AxisRecording& into, const AxisRecording& more, const std::string& what) {
  if (!into.robot.empty() && !more.robot.empty() && into.robot != more.robot)
    throw EditError(Errc::BadRecording, Where{what},
                    "robot " + more.robot + " differs from " + into.robot);
  if (into.robot.empty()) into.robot = more.robot;
  for (int i = 0; i < kLimitAxes; ++i) {
    const AxisRecording::Range& m = more.axes[i];
    if (!m.set) continue;
    AxisRecording::Range& r = into.axes[i];
    if (!r.set) {
      r = m;
    } else {
      r.min = std::min(r.min, m.min);
      r.max = std::max(r.max, m.max);
    }
  }
  into.samples += more.samples;
}

AxisRecording record_programs(const std::vector<RecordRun>& runs, const std::string& robot,
                              const std::string& robots_dir, double max_time_s) {
  AxisRecording rec;
  const motion::RobotModel model = load_model(robot, robots_dir);
  rec.robot = model.name;
  for (const RecordRun& r : runs) {
    std::unique_ptr<krl::CheckResult> checked;
    krl::DiagnosticSink diags;
    std::unique_ptr<vm::ProgramRun> run = vm::ProgramRun::load(r.main, r.more, checked, diags);
    if (!run) {
      std::string first;
      if (checked)
        for (const krl::Diagnostic& d : checked->user_diagnostics())
          if (d.severity == krl::Severity::Error) {
            first = krl::format_diagnostic(checked->sources, d);
            break;
          }
      throw EditError(Errc::BadRecording, Where{r.main}, "does not compile: " + first);
    }
    AxisRangeRecorder observer(&rec);
    vm::RunOptions o;
    o.fast = true;
    o.robot = model;
    o.max_time = static_cast<system::RobotTimeNs>(max_time_s * 1e9);
    o.observer = &observer;
    const vm::RunEnd end = run->run(o);
    if (end == vm::RunEnd::Error)
      throw EditError(
          Errc::BadRecording, Where{r.main},
          "the run stopped with an error: " + run->error_place() + " " + run->error().detail);
  }
  return rec;
}

AxisRecording ranges_from_trace(const std::string& path, std::string_view csv) {
  AxisRecording rec;
  std::istringstream in{std::string(csv)};
  std::string line;
  std::uint32_t n = 0;
  int col[6] = {-1, -1, -1, -1, -1, -1};
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) f.push_back(cell);
    if (col[0] < 0) {
      for (std::size_t i = 0; i < f.size(); ++i)
        for (int a = 0; a < 6; ++a)
          if (f[i] == "A" + std::to_string(a + 1)) col[a] = static_cast<int>(i);
      for (int a = 0; a < 6; ++a)
        if (col[a] < 0)
          throw EditError(Errc::BadRecording, Where{path, n, 1},
                          "not a krcell trace: no column A" + std::to_string(a + 1));
      continue;
    }
    double v[6];
    for (int a = 0; a < 6; ++a) {
      const std::optional<double> x =
          static_cast<std::size_t>(col[a]) < f.size() ? parse_number(f[col[a]]) : std::nullopt;
      if (!x)
        throw EditError(Errc::BadRecording, Where{path, n, 1},
                        "no number in column A" + std::to_string(a + 1));
      v[a] = *x;
    }
    rec.add_sample(v, 6);
  }
  if (rec.samples == 0) throw EditError(Errc::BadRecording, Where{path}, "no samples");
  return rec;
}

}  // namespace krcell::edit
