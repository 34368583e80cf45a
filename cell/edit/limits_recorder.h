// Recording of the axis ranges while programs run (manual 10.7.3, "Setting the software limit
// switches": the axis positions are monitored in the background while the motion programs run).
//
// AxisRangeRecorder is a vm::TickObserver: add it to a run (RunOptions::observer, or a
// vm::ObserverList beside the trace and the DDS bridge) and it keeps the minimum and maximum of
// every axis ($AXIS_ACT, degrees) of every IPO cycle while the program is running. The result is
// an AxisRecording (edit/limits.h) for `krcell edit limits set`. record_programs() runs programs
// in-process on the virtual clock for `krcell edit limits record`; ranges_from_trace() reads a
// `krcell run --trace` CSV instead.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "edit/limits.h"
#include "vm/program_run.h"

namespace krcell::edit {

class AxisRangeRecorder final : public vm::TickObserver {
 public:
  explicit AxisRangeRecorder(AxisRecording* into) : rec_(into) {}
  /// Tick thread: no allocation, no locks.
  void tick(const vm::ProgramRun& run) override;

 private:
  AxisRecording* rec_;
};

/// Joins two recordings (the ranges of both; samples added). The robot must agree when both
/// name one (BadRecording otherwise).
void merge_recording(AxisRecording& into, const AxisRecording& more, const std::string& what);

struct RecordRun {
  std::string main;               ///< the program's .SRC
  std::vector<std::string> more;  ///< further modules ($CONFIG.DAT, ...)
};

/// Runs each program to its end on the virtual clock (robot `robot` of `robots_dir`, robot-time
/// limit per program) and records the axis ranges. Throws EditError (BadRecording) when a program
/// does not compile or stops with an error: a recording of a failed run would be incomplete.
AxisRecording record_programs(const std::vector<RecordRun>& runs, const std::string& robot,
                              const std::string& robots_dir, double max_time_s);

/// The axis ranges of a `krcell run --trace` CSV (columns A1..A6). Throws BadRecording.
AxisRecording ranges_from_trace(const std::string& path, std::string_view csv);

}  // namespace krcell::edit
