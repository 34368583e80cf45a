// Path-parameter profile of one main-run block: s: 0 -> 1 over the block's local time.
//
// A piecewise constant-acceleration (trapezoid) profile with up to six segments:
//   [phase 0: the approximation overlap with the previous block, acceleration a0 for L0 s]
//   acceleration -> cruise -> deceleration.
// When the block is approximated into its successor, truncate() replaces everything after the
// approximation start by one linear deceleration that reaches s = 1 with ds/dt = 0 (the
// superposition blend of main_run.cpp). Evaluation is continuous in time; the main run samples
// it at its override-scaled program time, so nothing here is tied to the IPO cycle.
//
// Units: s is dimensionless, times in s, velocity 1/s, acceleration 1/s^2. noexcept, no
// allocation.
#pragma once

#include <array>

namespace krcell::motion {

class BlockProfile {
 public:
  /// Builds the profile: phase 0 (acceleration a0 >= 0 for l0 >= 0 s), then acceleration
  /// a_acc up to v_cruise, cruise, deceleration a_dec to rest at s = 1. The cruise velocity is
  /// lowered if the block is too short to reach it. All limits must be > 0; the caller keeps
  /// a0 * l0 <= v_cruise and a0 * l0^2 / 2 <= 0.5. With zero_length the profile is empty
  /// (duration 0, s = 1 at once).
  static BlockProfile build(double a0, double l0, double a_acc, double v_cruise, double a_dec,
                            bool zero_length = false) noexcept;

  /// s and ds/dt at local time t (t <= 0: s = 0; t >= duration: s = 1).
  void eval(double t, double& s, double& v) const noexcept;
  double position(double t) const noexcept;
  double duration() const { return duration_; }
  /// Largest ds/dt of the profile (at a segment boundary).
  double peak_velocity() const { return peak_; }
  /// End of phase 0 (0 if the block starts from rest alone).
  double phase0_end() const { return l0_; }
  /// Start time and velocity of the final deceleration segment.
  double decel_start() const { return seg_[n_ - 1].t0; }
  double decel_start_velocity() const { return seg_[n_ - 1].v0; }
  double decel() const { return -seg_[n_ - 1].a; }

  /// Earliest time at which s >= s_target (s_target in [0, 1]).
  double time_at(double s_target) const noexcept;

  /// Replaces the profile after t_b by a linear deceleration reaching s = 1 at rest. Returns
  /// the overlap time 2 (1 - s(t_b)) / v(t_b); 0 if the profile cannot be truncated there.
  double truncate(double t_b) noexcept;

 private:
  struct Seg {
    double t0 = 0, s0 = 0, v0 = 0, a = 0;
  };
  std::array<Seg, 6> seg_{};
  int n_ = 1;
  double duration_ = 0;
  double peak_ = 0;
  double l0_ = 0;
};

}  // namespace krcell::motion
