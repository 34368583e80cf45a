// Helpers for the MainRun tests: request builders and a tick recorder.
#pragma once

#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "motion/main_run.h"
#include "test_support.h"

namespace krcell::motion::testing {

inline MotionParams default_params() {
  MotionParams p;
  p.vel_axis_pct.fill(100);
  p.acc_axis_pct.fill(100);
  p.vel_cp = 0.5;
  p.acc_cp = 2.3;
  return p;
}

inline Target axis_target(const AxisVector& q) {
  Target t;
  t.kind = TargetKind::kAxis;
  for (int i = 0; i < 6; ++i) t.v[i] = q[i], t.has[i] = true;
  return t;
}

inline Target pos_target(const Frame& f, int s = -1, int tu = -1) {
  Target t;
  t.kind = TargetKind::kPos;
  t.v = {f.x, f.y, f.z, f.a, f.b, f.c};
  t.has.fill(true);
  t.s = s;
  t.t = tu;
  return t;
}

inline MotionRequest ptp(const Target& t, Approx ap = Approx::kNone,
                         const MotionParams& p = default_params(), int line = 1) {
  MotionRequest r;
  r.kind = MotionKind::kPtp;
  r.target = t;
  r.approx = ap;
  r.params = p;
  r.src = {"TEST", line};
  return r;
}

inline MotionRequest lin(const Frame& f, Approx ap = Approx::kNone,
                         const MotionParams& p = default_params(), int line = 1) {
  MotionRequest r;
  r.kind = MotionKind::kLin;
  r.target = pos_target(f);
  r.approx = ap;
  r.params = p;
  r.src = {"TEST", line};
  return r;
}

inline MotionRequest circ(const Frame& aux, const Frame& end, Approx ap = Approx::kNone,
                          const MotionParams& p = default_params(), int line = 1,
                          std::optional<double> ca = std::nullopt) {
  MotionRequest r = lin(end, ap, p, line);
  r.kind = MotionKind::kCirc;
  r.aux = pos_target(aux);
  r.ca = ca;
  return r;
}

/// One recorded IPO cycle.
struct Sample {
  AxisVector axes;
  Eigen::Vector3d tcp;  // TCP in $WORLD, mm
  double vel_m_s;
  std::vector<MotionEvent> events;
};

/// Ticks until idle (or max_ticks), recording every cycle.
inline std::vector<Sample> run(MainRun& m, int max_ticks = 100000, double ov = 100,
                               double max_tcp = 0) {
  std::vector<Sample> out;
  for (int k = 0; k < max_ticks && !m.idle(); ++k) {
    m.tick(ov, max_tcp);
    const MotionState& s = m.state();
    out.push_back(
        {s.axes, {s.tcp_world.x, s.tcp_world.y, s.tcp_world.z}, s.path_velocity_m_s, m.events()});
  }
  return out;
}

inline bool has_event(const Sample& s, MotionEvent::Kind k) {
  for (const MotionEvent& e : s.events) {
    if (e.kind == k) return true;
  }
  return false;
}

inline int find_event(const std::vector<Sample>& tr, MotionEvent::Kind k, int from = 0) {
  for (int i = from; i < static_cast<int>(tr.size()); ++i) {
    if (has_event(tr[i], k)) return i;
  }
  return -1;
}

inline double dist_to_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                              const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double l2 = d.squaredNorm();
  const double u = l2 > 0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (a + u * d - p).norm();
}

}  // namespace krcell::motion::testing
