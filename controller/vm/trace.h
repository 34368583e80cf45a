// Observers of a run: `krcell run --trace FILE.csv` (one row per IPO cycle) and
// `--events FILE.jsonl` (one JSON object per event). Formats are in docs/cli.md.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "vm/program_run.h"

namespace krcell::vm {

/// t,A1..A6,X,Y,Z,A,B,C,VEL,MODULE,LINE,ADV_LINE: robot time in s, axes in degrees, the TCP of
/// the current $TOOL in $WORLD (mm, degrees), path velocity in m/s, main-run module and line,
/// advance-run line.
class TraceWriter final : public TickObserver {
 public:
  explicit TraceWriter(std::ostream& out);
  void tick(const ProgramRun& run) override;

 private:
  std::ostream& out_;
};

/// Events: output, input (digital and analog), message, motion_start, motion_end,
/// approx_start, approx_end, approx_not_possible, error — each with `t` (s) and `kind`.
class EventWriter final : public TickObserver {
 public:
  explicit EventWriter(std::ostream& out);
  void tick(const ProgramRun& run) override;

 private:
  void diff(const ProgramRun& run, const char* var, const char* kind, bool analog,
            std::vector<std::uint32_t>& last, std::vector<std::uint8_t>& last_valid);
  std::ostream& out_;
  std::vector<std::uint32_t> out_last_, in_last_, anout_last_, anin_last_;
  std::vector<std::uint8_t> out_v_, in_v_, anout_v_, anin_v_;
  std::size_t messages_seen_ = 0;
  bool error_seen_ = false;
};

/// Several observers in order.
class ObserverList final : public TickObserver {
 public:
  void add(TickObserver* o) { list_.push_back(o); }
  void tick(const ProgramRun& run) override {
    for (TickObserver* o : list_) o->tick(run);
  }
  bool empty() const { return list_.empty(); }

 private:
  std::vector<TickObserver*> list_;
};

}  // namespace krcell::vm
