// MainRun: $TECHIN path correction (set_correction) on LIN/CIRC, limited in size and rate by
// the model's machine data, persistent across blocks, never superposed on PTP.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "main_run_support.h"
#include "motion/main_run.h"

namespace krcell::motion {
namespace {

using testing::axis_target;
using testing::default_params;
using testing::lin;
using testing::ptp;

constexpr double kIpo = 0.012;
const AxisVector kStart = {0, -80, 100, 0, 40, 0};

struct Fixture {
  RobotModel model;
  Kinematics kin;
  MainRun m;
  MotionParams p = default_params();
  Frame start_base;  // start TCP in $BASE
  explicit Fixture(double max_off = 10, double rate = 50)
      : model(with_limits(max_off, rate)), kin(model), m(model, kIpo) {
    // $BASE turned 90 degrees about Z and shifted: the correction is in $BASE coordinates.
    p.base = {100, -50, 20, 90, 0, 0};
    p.vel_cp = 0.2;
    m.set_axes(kStart);
    EXPECT_EQ(m.plan(ptp(axis_target(kStart), Approx::kNone, p)).error, PlanError::kOk);
    testing::run(m);
    start_base = m.state().tcp_base;
  }
  static RobotModel with_limits(double max_off, double rate) {
    RobotModel r = testing::model("kr6-2");
    r.techin_max_offset_mm = max_off;
    r.techin_max_rate_mm_s = rate;
    return r;
  }
  /// Start TCP moved along $BASE Y (the base's Y is world -X: towards the robot).
  Frame along(double dy) const {
    Frame f = start_base;
    f.y += dy;
    return f;
  }
};

Eigen::Vector3d pos(const Frame& f) {
  return {f.x, f.y, f.z};
}

/// Perpendicular offset of p from the line through a along unit direction d.
Eigen::Vector3d perp(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& d) {
  const Eigen::Vector3d r = p - a;
  return r - d * r.dot(d);
}

TEST(MainRunCorrection, ConstantCorrectionOffsetsLinByLimitedValue) {
  Fixture f(10, 50);
  const Frame end = f.along(-200);
  ASSERT_EQ(f.m.plan(lin(end, Approx::kNone, f.p)).error, PlanError::kOk);
  // Request 3 mm in X and 40 mm in Z of $BASE: longer than 10 mm, limited to 10 mm along it.
  const Eigen::Vector3d req(3, 0, 40);
  const Eigen::Vector3d limited = req.normalized() * 10;
  f.m.set_correction(req);
  const Eigen::Vector3d a = pos(f.start_base), d(0, -1, 0);
  Eigen::Vector3d prev = Eigen::Vector3d::Zero();
  int k = 0, reached = -1;
  double worst_rate = 0, worst_track = 0;
  for (; k < 100000 && !f.m.idle(); ++k) {
    f.m.tick(100, 0);
    const Eigen::Vector3d c = f.m.correction_mm();
    worst_rate = std::max(worst_rate, (c - prev).norm() / kIpo);
    prev = c;
    // The trace: TCP in $BASE off the programmed line by exactly the applied correction
    // (perpendicular here, so compare the perpendicular offset).
    const Eigen::Vector3d off = perp(pos(f.m.state().tcp_base), a, d);
    worst_track = std::max(worst_track, (off - perp(c, Eigen::Vector3d::Zero(), d)).norm());
    if (reached < 0 && (c - limited).norm() < 1e-9) reached = k;
  }
  EXPECT_TRUE(f.m.idle());
  EXPECT_LE(worst_rate, 50 * (1 + 1e-9));
  EXPECT_GE(worst_rate, 50 * (1 - 1e-9));  // the ramp runs at the rate limit
  EXPECT_LE(worst_track, 1e-6);
  // 10 mm at 50 mm/s: 0.2 s = 16.7 cycles.
  EXPECT_EQ(reached, static_cast<int>(std::ceil(10.0 / (50 * kIpo))) - 1);
  // End point: programmed end plus the correction, in $BASE.
  const Eigen::Vector3d e = pos(f.m.state().tcp_base) - pos(end);
  EXPECT_LE((e - limited).norm(), 1e-6);
}

TEST(MainRunCorrection, RampedCorrectionFollowsAtRateLimitAndPersistsAcrossBlocks) {
  Fixture f(30, 50);
  f.p.vel_cp = 0.1;  // about 2.2 s for both blocks
  const Frame mid = f.along(-100), end = f.along(-200);
  ASSERT_EQ(f.m.plan(lin(mid, Approx::kNone, f.p)).error, PlanError::kOk);
  ASSERT_EQ(f.m.plan(lin(end, Approx::kNone, f.p)).error, PlanError::kOk);
  const Eigen::Vector3d a = pos(f.start_base), d(0, -1, 0);
  Eigen::Vector3d prev = Eigen::Vector3d::Zero();
  double worst_rate = 0, worst_track = 0, worst_lag = 0;
  int k = 0;
  for (; k < 100000 && !f.m.idle(); ++k) {
    // Ramp of 20 mm/s in $BASE Z (below the rate limit) up to 8 mm, then a step back to 2 mm.
    const double t = k * kIpo;
    const double want = t < 1.5 ? std::min(8.0, 20 * t) : 2.0;
    f.m.set_correction({0, 0, want});
    f.m.tick(100, 0);
    const Eigen::Vector3d c = f.m.correction_mm();
    worst_rate = std::max(worst_rate, (c - prev).norm() / kIpo);
    prev = c;
    if (t < 1.5) worst_lag = std::max(worst_lag, std::abs(c.z() - want));
    const Eigen::Vector3d off = perp(pos(f.m.state().tcp_base), a, d);
    worst_track = std::max(worst_track, (off - c).norm());
  }
  EXPECT_TRUE(f.m.idle());
  EXPECT_GT(k * kIpo, 1.5 + 6.0 / 50);  // the step back happened and was completed
  EXPECT_LE(worst_rate, 50 * (1 + 1e-9));
  EXPECT_LE(worst_lag, 1e-9);  // a ramp below the rate limit is followed exactly
  EXPECT_LE(worst_track, 1e-6);
  EXPECT_NEAR(f.m.correction_mm().z(), 2.0, 1e-9);
  EXPECT_NEAR(f.m.state().tcp_base.z, end.z + 2.0, 1e-6);
}

// CIRC (with a C_DIS blend into a LIN): every cycle equals the uncorrected run plus the
// applied correction, in $BASE.
TEST(MainRunCorrection, CircAndBlendShiftedByAppliedCorrection) {
  auto trace = [](bool corrected) {
    Fixture f(10, 50);
    f.p.apo_cdis = 15;
    Frame aux = f.along(-60), end = f.along(-120);
    aux.x -= 40;
    EXPECT_EQ(f.m.plan(testing::circ(aux, end, Approx::kDis, f.p)).error, PlanError::kOk);
    EXPECT_EQ(f.m.plan(lin(f.along(-220), Approx::kNone, f.p)).error, PlanError::kOk);
    std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> out;  // TCP, correction
    for (int k = 0; k < 100000 && !f.m.idle(); ++k) {
      if (corrected) f.m.set_correction({0, 2 + 0.01 * k, -6});
      f.m.tick(100, 0);
      out.emplace_back(pos(f.m.state().tcp_base), f.m.correction_mm());
    }
    return out;
  };
  const auto plain = trace(false), corr = trace(true);
  ASSERT_EQ(plain.size(), corr.size());
  double worst = 0;
  for (std::size_t k = 0; k < plain.size(); ++k) {
    EXPECT_TRUE(plain[k].second.isZero(0.0));
    worst = std::max(worst, (corr[k].first - plain[k].first - corr[k].second).norm());
  }
  EXPECT_LE(worst, 1e-6);
  EXPECT_GT(corr.back().second.norm(), 6);          // it was applied
  EXPECT_LE(corr.back().second.norm(), 10 + 1e-9);  // and limited
}

TEST(MainRunCorrection, NotAppliedToPtpAndFadesOutWithoutJump) {
  Fixture f(10, 50);
  const Frame end = f.along(-150);
  ASSERT_EQ(f.m.plan(lin(end, Approx::kNone, f.p)).error, PlanError::kOk);
  const AxisVector target = {30, -70, 90, 10, 30, 20};
  ASSERT_EQ(f.m.plan(ptp(axis_target(target), Approx::kNone, f.p)).error, PlanError::kOk);
  f.m.set_correction({0, 0, 5});
  Eigen::Vector3d prev_tcp = pos(f.m.state().tcp_world);
  double max_step = 0;
  for (int k = 0; k < 100000 && !f.m.idle(); ++k) {
    f.m.tick(100, 0);
    const Eigen::Vector3d tcp = pos(f.m.state().tcp_world);
    max_step = std::max(max_step, (tcp - prev_tcp).norm());
    prev_tcp = tcp;
  }
  // PTP end point exactly as programmed: the correction faded out (5 mm at 50 mm/s << PTP).
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(f.m.state().axes[i], target[i], 1e-9) << i;
  EXPECT_LE(f.m.correction_mm().norm(), 1e-12);
  // No setpoint jump: below the fastest PTP TCP speed per cycle (about 3 m/s here).
  EXPECT_LE(max_step, 3000 * kIpo);
  // A request during a PTP from rest is not applied at all.
  f.m.set_correction({0, 0, 5});
  ASSERT_EQ(f.m.plan(ptp(axis_target(kStart), Approx::kNone, f.p)).error, PlanError::kOk);
  for (int k = 0; k < 100000 && !f.m.idle(); ++k) {
    f.m.tick(100, 0);
    EXPECT_LE(f.m.correction_mm().norm(), 1e-12);
  }
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(f.m.state().axes[i], kStart[i], 1e-9) << i;
}

}  // namespace
}  // namespace krcell::motion
