#include "motion/block_profile.h"

#include <algorithm>
#include <cmath>

namespace krcell::motion {

BlockProfile BlockProfile::build(double a0, double l0, double a_acc, double v_cruise, double a_dec,
                                 bool zero_length) noexcept {
  BlockProfile p;
  if (zero_length) {
    p.n_ = 1;
    p.seg_[0] = Seg{0, 1, 0, 0};
    return p;
  }
  int n = 0;
  double t = 0, s = 0, v = 0;
  if (l0 > 0) {
    p.seg_[n++] = Seg{0, 0, 0, a0};
    s = a0 * l0 * l0 / 2;
    v = a0 * l0;
    t = l0;
    p.l0_ = l0;
  }
  // Peak velocity: the cruise velocity, or lower if acceleration and deceleration meet.
  double vp = std::max(v_cruise, v);
  const double need = s + (vp * vp - v * v) / (2 * a_acc) + vp * vp / (2 * a_dec);
  if (need > 1.0) {
    const double vp2 = (1.0 - s + v * v / (2 * a_acc)) / (1.0 / (2 * a_acc) + 1.0 / (2 * a_dec));
    vp = std::sqrt(std::max(vp2, 0.0));
  }
  if (vp < v) {  // phase 0 already too fast to stop with a_dec: decelerate harder from here
    vp = v;
    a_dec = v * v / (2 * std::max(1.0 - s, 1e-15));
  }
  // Acceleration.
  const double ta = (vp - v) / a_acc;
  if (ta > 0) {
    p.seg_[n++] = Seg{t, s, v, a_acc};
    s += v * ta + a_acc * ta * ta / 2;
    t += ta;
    v = vp;
  }
  // Cruise.
  const double s_dec = vp * vp / (2 * a_dec);
  const double tc = vp > 0 ? (1.0 - s_dec - s) / vp : 0;
  if (tc > 0) {
    p.seg_[n++] = Seg{t, s, vp, 0};
    s += vp * tc;
    t += tc;
  }
  // Deceleration: starts exactly where it must to end at s = 1.
  const double s0 = 1.0 - s_dec;
  p.seg_[n++] = Seg{t, s0, vp, -a_dec};
  p.n_ = n;
  p.duration_ = t + vp / a_dec;
  p.peak_ = vp;
  return p;
}

void BlockProfile::eval(double t, double& s, double& v) const noexcept {
  if (t >= duration_) {
    s = 1;
    v = 0;
    return;
  }
  if (t <= 0) {
    s = 0;
    v = 0;
    return;
  }
  int i = n_ - 1;
  while (i > 0 && t < seg_[i].t0) --i;
  const Seg& g = seg_[i];
  const double d = t - g.t0;
  s = std::clamp(g.s0 + g.v0 * d + g.a * d * d / 2, 0.0, 1.0);
  v = std::max(0.0, g.v0 + g.a * d);
}

double BlockProfile::position(double t) const noexcept {
  double s, v;
  eval(t, s, v);
  return s;
}

double BlockProfile::time_at(double s_target) const noexcept {
  if (s_target <= 0) return 0;
  if (s_target >= 1) return duration_;
  double lo = 0, hi = duration_;
  for (int k = 0; k < 80 && hi - lo > 1e-13; ++k) {
    const double mid = 0.5 * (lo + hi);
    if (position(mid) >= s_target) {
      hi = mid;
    } else {
      lo = mid;
    }
  }
  return hi;
}

double BlockProfile::truncate(double t_b) noexcept {
  double s, v;
  eval(t_b, s, v);
  const double rest = 1.0 - s;
  if (!(v > 1e-12) || !(rest > 1e-15) || t_b <= 0) return 0;
  int n = 0;
  while (n < n_ && seg_[n].t0 < t_b) ++n;
  if (n >= static_cast<int>(seg_.size())) n = static_cast<int>(seg_.size()) - 1;
  const double a = v * v / (2 * rest);
  seg_[n] = Seg{t_b, s, v, -a};
  n_ = n + 1;
  duration_ = t_b + v / a;
  return duration_ - t_b;
}

}  // namespace krcell::motion
