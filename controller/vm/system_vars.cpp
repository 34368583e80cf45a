// System variables at run time: the values they have when the controller boots, and the cyclic
// evaluations of one tick ($TIMER). $CYCFLAG, the motion variables of the main run and the
// I/O plugins come with their own issues.
#include <bit>
#include <string>
#include <string_view>

#include "krl/types.h"
#include "vm/program_run.h"

namespace krcell::vm {

namespace {

struct Cells {
  std::vector<std::uint32_t>& cells;
  std::vector<std::uint8_t>& valid;

  void fill(const StaticVar* v, std::uint32_t value) {
    if (!v) return;
    for (std::uint32_t k = 0; k < v->count; ++k) {
      cells[v->first + k] = value;
      valid[v->first + k] = 1;
    }
  }
  /// An ENUM variable (or each element of an ENUM array) set to the value `name` (without '#').
  void enum_value(const StaticVar* v, std::string_view name) {
    if (!v || !v->type) return;
    const krl::Type* t = v->type->is_array() ? v->type->elem : v->type;
    if (t->kind != krl::TypeKind::Enum) return;
    for (std::size_t i = 0; i < t->values.size(); ++i) {
      if (std::string(t->values[i]) == name) fill(v, static_cast<std::uint32_t>(i + 1));
    }
  }
};

}  // namespace

void ProgramRun::set_system_defaults(const RunOptions& options) {
  Cells c{vm_->statics(), vm_->statics_valid()};
  const Image& img = *image_;
  // I/O image: inputs and outputs FALSE, analog values 0.0; $IN[1025] TRUE, $IN[1026] FALSE.
  const StaticVar* in = img.find_static("$IN");
  c.fill(in, 0);
  c.fill(img.find_static("$OUT"), 0);
  c.cells[in->first + 1024] = 1;
  c.fill(img.find_static("$ANIN"), std::bit_cast<std::uint32_t>(0.0f));
  c.fill(img.find_static("$ANOUT"), std::bit_cast<std::uint32_t>(0.0f));
  // Markers and timers after boot (manual 2.4.x): timers 0 and stopped, flags FALSE.
  c.fill(img.find_static("$FLAG"), 0);
  c.fill(img.find_static("$CYCFLAG"), 0);
  timer_ = img.find_static("$TIMER");
  timer_stop_ = img.find_static("$TIMER_STOP");
  timer_flag_ = img.find_static("$TIMER_FLAG");
  timer_rest_ns_ = 0;
  c.fill(timer_, 0);
  c.fill(timer_stop_, 1);
  c.fill(timer_flag_, 0);
  // Program execution.
  c.fill(img.find_static("$OV_PRO"), 100);
  c.fill(img.find_static("$ADVANCE"), 0);  // "in the system"; BAS(#INITMOV,0) sets 3
  c.enum_value(img.find_static("$PRO_MODE"), "GO");
  c.enum_value(img.find_static("$PRO_MODE1"), "GO");
  c.enum_value(img.find_static("$MODE_OP"), options.mode_op);
  c.fill(img.find_static("$NUM_AX"), 6);
  c.fill(img.find_static("$NUM_AXT"), 6);
  // Motion defaults "in the system" (manual Table 5 and 3.x): orientation control, CIRC
  // reference, interpolation mode, CP feed reduction.
  c.enum_value(img.find_static("$ORI_TYPE"), "VAR");
  c.enum_value(img.find_static("$CIRC_TYPE"), "PATH");
  c.enum_value(img.find_static("$IPO_MODE"), "BASE");
  c.enum_value(img.find_static("$CP_VEL_TYPE"), "CONSTANT");
  // Controller signals of a healthy cell: no stop message, drives ready, the mode's flag.
  c.fill(img.find_static("$STOPMESS"), 0);
  c.fill(img.find_static("$ALARM_STOP"), 1);  // TRUE: no emergency stop
  c.fill(img.find_static("$PERI_RDY"), 1);
  c.fill(img.find_static("$PRO_ACT"), 1);
  c.fill(img.find_static("$ON_PATH"), 1);
  c.fill(img.find_static("$T1"), options.mode_op == "T1" ? 1 : 0);
  c.fill(img.find_static("$T2"), options.mode_op == "T2" ? 1 : 0);
  c.fill(img.find_static("$AUT"), options.mode_op == "AUT" ? 1 : 0);
  c.fill(img.find_static("$EXT"), options.mode_op == "EX" ? 1 : 0);
}

void ProgramRun::tick_system(system::RobotTimeNs dt) {
  if (!timer_ || dt <= 0) return;
  // $TIMER[n] counts in ms while $TIMER_STOP[n] is FALSE; $TIMER_FLAG[n] becomes TRUE when the
  // value changes from negative to zero or positive (the time-out condition).
  timer_rest_ns_ += dt;
  const auto ms = static_cast<std::int32_t>(timer_rest_ns_ / 1'000'000);
  timer_rest_ns_ -= static_cast<system::RobotTimeNs>(ms) * 1'000'000;
  if (ms == 0) return;
  auto& cells = vm_->statics();
  auto& valid = vm_->statics_valid();
  for (std::uint32_t k = 0; k < timer_->count; ++k) {
    const std::uint32_t t = timer_->first + k;
    if (!valid[t]) continue;
    const bool stopped =
        !timer_stop_ || !valid[timer_stop_->first + k] || cells[timer_stop_->first + k] != 0;
    if (stopped) continue;
    const auto old = static_cast<std::int32_t>(cells[t]);
    const auto now =
        static_cast<std::int32_t>(static_cast<std::uint32_t>(old) + static_cast<std::uint32_t>(ms));
    cells[t] = static_cast<std::uint32_t>(now);
    if (old < 0 && now >= 0 && timer_flag_) {
      cells[timer_flag_->first + k] = 1;
      valid[timer_flag_->first + k] = 1;
    }
  }
}

}  // namespace krcell::vm
