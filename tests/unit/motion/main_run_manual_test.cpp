// MainRun on the manual's CIRC examples (CIRC_BEW, UEBERCIR, section 3.3.4 / 3.5.3): the motion
// statements replayed through plan() as the VM issues them; every block plans and runs.
#include <gtest/gtest.h>

#include "main_run_support.h"
#include "motion/main_run.h"

namespace krcell::motion {
namespace {

using testing::axis_target;
using testing::default_params;
using testing::pos_target;
using testing::ptp;
using testing::run;

constexpr double kIpo = 0.012;

Target xyz(double x, double y, double z) {
  Target t;
  t.kind = TargetKind::kPos;
  t.v = {x, y, z, 0, 0, 0};
  t.has = {true, true, true, false, false, false};
  return t;
}

MotionRequest circ_req(const Target& aux, const Target& end, const MotionParams& p,
                       std::optional<double> ca = std::nullopt, bool rel = false) {
  MotionRequest r;
  r.kind = MotionKind::kCirc;
  r.target = end;
  r.aux = aux;
  r.ca = ca;
  r.relative = rel;
  r.params = p;
  r.src = {"CIRC_BEW", 1};
  return r;
}

MotionRequest lin_a(double a, const MotionParams& p) {
  MotionRequest l;
  l.kind = MotionKind::kLin;
  l.target.kind = TargetKind::kPos;
  l.target.v[3] = a;
  l.target.has[3] = true;
  l.params = p;
  return l;
}

Target full(double x, double y, double z, double a, double b, double c) {
  Target t = xyz(x, y, z);
  t.v[3] = a, t.v[4] = b, t.v[5] = c;
  t.has.fill(true);
  return t;
}

Target rel_xy(double x, double y) {
  Target t = xyz(x, y, 0);
  t.has[2] = false;
  return t;
}

/// Largest angle (deg) between the TCP orientation in $BASE and `ref` over the samples.
double max_ori_dev(MainRun& mr, const Eigen::Quaterniond& ref) {
  double worst = 0;
  for (int k = 0; k < 100000 && !mr.idle(); ++k) {
    mr.tick(100, 0);
    const Eigen::Quaterniond q(to_isometry(mr.state().tcp_base).linear());
    worst = std::max(worst, rad_to_deg(q.angularDistance(ref)));
  }
  return worst;
}

// Section 3.3.4: every block plans (no "path not followable") and runs. The final CIRC_REL is a
// half circle with $CIRC_TYPE #PATH, $ORI_TYPE #VAR and the start orientation as end
// orientation: the relative change is exactly 180 degrees; the tool keeps its orientation in
// $BASE instead of turning a full revolution with the circle (which ran A4 into -350).
TEST(MainRunManual, CircBewRunsAndRelativeHalfCircleKeepsOrientation) {
  MainRun m(testing::model("kr6-2"), kIpo);
  m.set_axes({0, -90, 90, 0, 0, 0});
  MotionParams p = default_params();
  p.vel_cp = 2.0;
  p.circ = CircMode::kBase;
  const AxisVector home = {0, -90, 90, 0, 0, 0};
  auto step = [&](const MotionRequest& r, int line) {
    const PlanResult res = m.plan(r);
    EXPECT_EQ(res.error, PlanError::kOk) << "line " << line << ": " << res.detail;
  };
  step(ptp(axis_target(home), Approx::kNone, p), 13);
  step(ptp(pos_target({980, -238, 718, 133, 66, 146}, 6, 50), Approx::kNone, p), 14);
  step(circ_req(xyz(925, -285, 718), full(867, -192, 718, 155, 75, 160), p), 17);
  p.ori = OriMode::kConstant;
  step(circ_req(xyz(982, -221, 718), full(1061, -118, 718, -162, 60, 177), p, 300.0), 22);
  p.circ = CircMode::kPath;
  Target e = xyz(982, -221, 718);
  e.v[3] = 0, e.has[3] = true;
  step(circ_req(xyz(867, -192, 718), e, p, -150.0), 27);
  p.ori = OriMode::kVar;
  step(lin_a(100, p), 30);
  step(circ_req(xyz(963.08, -85.39, 718), full(892.05, 67.25, 718.01, 97.34, 57.07, 151.11), p),
       33);
  run(m);
  ASSERT_TRUE(m.idle());
  const Eigen::Quaterniond ref(to_isometry(m.state().tcp_base).linear());
  const Eigen::Vector3d p0(m.state().tcp_base.x, m.state().tcp_base.y, m.state().tcp_base.z);
  step(circ_req(rel_xy(-50, 50), rel_xy(0, 100), p, std::nullopt, true), 36);
  EXPECT_LT(max_ori_dev(m, ref), 1e-6);
  EXPECT_NEAR(m.state().tcp_base.x, p0.x(), 1e-6);
  EXPECT_NEAR(m.state().tcp_base.y, p0.y() + 100, 1e-6);
  step(ptp(axis_target(home), Approx::kNone, p), 38);
  run(m);
  EXPECT_TRUE(m.idle());
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(m.state().axes[i], home[i], 1e-9) << i;
}

// Section 3.5.3 (UEBERCIR): the approximated CIRC program; the $OUT[3] advance-run stop makes
// the C_ORI block an exact stop ("approximation not possible"), everything else blends.
TEST(MainRunManual, UebercirRuns) {
  MainRun m(testing::model("kr6-2"), kIpo);
  m.set_axes({0, -90, 90, 0, 0, 0});
  MotionParams p = default_params();
  p.vel_cp = 2.0;
  p.circ = CircMode::kBase;
  p.apo_cdis = 20;
  p.apo_cori = 10;
  p.apo_cvel = 50;
  const AxisVector home = {0, -90, 90, 0, 0, 0};
  int napo = 0, errors = 0;
  auto tick_all = [&] {
    for (int k = 0; k < 100000 && !m.idle(); ++k) {
      m.tick(100, 0);
      for (const MotionEvent& ev : m.events()) {
        napo += ev.kind == MotionEvent::Kind::kApproxNotPossible;
        errors += ev.kind == MotionEvent::Kind::kError;
      }
    }
  };
  auto step = [&](MotionRequest r, int line) {
    r.src = {"UEBERCIR", line};
    const PlanResult res = m.plan(r);
    EXPECT_EQ(res.error, PlanError::kOk) << "line " << line << ": " << res.detail;
  };
  step(ptp(axis_target(home), Approx::kNone, p), 10);
  step(ptp(pos_target({980, -238, 718, 133, 66, 146}, 6, 50), Approx::kNone, p), 11);
  MotionRequest c0 = circ_req(xyz(925, -285, 718), full(867, -192, 718, 155, 75, 160), p);
  c0.approx = Approx::kDis;
  step(c0, 15);
  p.ori = OriMode::kConstant;
  MotionRequest c = circ_req(xyz(982, -221, 718), full(1061, -118, 718, -162, 60, 177), p, 150.0);
  c.approx = Approx::kOri;
  step(c, 21);
  m.no_successor();  // $OUT[3]=TRUE
  tick_all();
  p.ori = OriMode::kVar;
  p.circ = CircMode::kPath;
  c = circ_req(xyz(963.08, -85.39, 718), full(892.05, 67.25, 718.01, 97.34, 57.07, 151.11), p);
  c.approx = Approx::kOri;
  step(c, 28);
  c = circ_req(rel_xy(-50, 50), rel_xy(0, 100), p, std::nullopt, true);
  c.approx = Approx::kVel;
  step(c, 34);
  p.apo_cdis = 40;
  c = circ_req(rel_xy(-50, 50), rel_xy(0, 100), p, std::nullopt, true);
  c.approx = Approx::kDis;
  step(c, 38);
  step(circ_req(rel_xy(-50, 50), rel_xy(0, 100), p, std::nullopt, true), 40);
  step(ptp(axis_target(home), Approx::kNone, p), 42);
  m.no_successor();
  tick_all();
  EXPECT_TRUE(m.idle());
  EXPECT_EQ(errors, 0);
  EXPECT_EQ(napo, 1);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(m.state().axes[i], home[i], 1e-9) << i;
}

}  // namespace
}  // namespace krcell::motion
