// $POS_BACK/$POS_FOR/$POS_RET and the AXIS forms (MotionState::back, fore, ret; manual 7.2,
// Table 16, Fig. 43/44).
#include <gtest/gtest.h>

#include "main_run_support.h"

namespace krcell::motion {
namespace {

using testing::axis_target;
using testing::default_params;
using testing::lin;
using testing::ptp;
using Kind = MotionEvent::Kind;

constexpr double kIpo = 0.012;
const AxisVector kStart = {0, -80, 100, 0, 40, 0};

struct Fixture {
  RobotModel model = testing::model("kr6-2");
  Kinematics kin{model};
  MainRun m{model, kIpo};
  Frame start_tcp;
  Fixture() {
    m.set_axes({10, -70, 90, 5, 30, 0});
    EXPECT_EQ(m.plan(ptp(axis_target(kStart))).error, PlanError::kOk);
    testing::run(m);
    start_tcp = from_isometry(kin.forward(kStart));
  }
  Frame offset(double dx, double dy, double dz) const {
    Frame f = start_tcp;
    f.x -= dx, f.y += dy, f.z += dz;
    return f;
  }
};

Eigen::Vector3d xyz(const Frame& f) {
  return {f.x, f.y, f.z};
}

struct Tick {
  MotionState st;
  std::vector<MotionEvent> events;
};

std::vector<Tick> record(MainRun& m) {
  std::vector<Tick> out;
  for (int k = 0; k < 100000 && !m.idle(); ++k) {
    m.tick(100, 0);
    out.push_back({m.state(), m.events()});
  }
  return out;
}

int find(const std::vector<Tick>& tr, Kind k, int line = -1) {
  for (int i = 0; i < static_cast<int>(tr.size()); ++i) {
    for (const MotionEvent& e : tr[i].events) {
      if (e.kind == k && (line < 0 || e.src.line == line)) return i;
    }
  }
  return -1;
}

TEST(MainRunPathPoints, ExactStopsGiveBlockStartAndEnd) {
  Fixture f;
  // At rest after the first PTP: the PTP's start and end.
  EXPECT_LT((xyz(f.m.state().fore.pos) - xyz(f.start_tcp)).norm(), 1e-6);
  const Frame p1 = f.offset(250, 0, 0), p2 = f.offset(250, 200, -50);
  ASSERT_EQ(f.m.plan(lin(p1, Approx::kNone, default_params(), 10)).error, PlanError::kOk);
  ASSERT_EQ(f.m.plan(lin(p2, Approx::kNone, default_params(), 11)).error, PlanError::kOk);
  const std::vector<Tick> tr = record(f.m);
  const int s2 = find(tr, Kind::kMotionStart, 11);
  ASSERT_GT(s2, 2);
  for (int k = 0; k < static_cast<int>(tr.size()); ++k) {
    const MotionState& st = tr[k].st;
    const Frame& b = k < s2 ? f.start_tcp : p1;
    const Frame& e = k < s2 ? p1 : p2;
    ASSERT_LT((xyz(st.back.pos) - xyz(b)).norm(), 1e-6) << k;
    ASSERT_LT((xyz(st.fore.pos) - xyz(e)).norm(), 1e-6) << k;
    // The axis forms describe the same points.
    ASSERT_LT((f.kin.forward(st.fore.axes).translation() - xyz(st.fore.pos)).norm(), 1e-6);
    ASSERT_EQ(st.fore.status, f.kin.status_of(st.fore.axes));
    // Moving on the path: $POS_RET follows the setpoint.
    ASSERT_EQ(st.ret.axes, st.axes);
  }
  // At rest the last block's values stay.
  EXPECT_LT((xyz(f.m.state().back.pos) - xyz(p1)).norm(), 1e-6);
  EXPECT_LT((xyz(f.m.state().fore.pos) - xyz(p2)).norm(), 1e-6);
}

TEST(MainRunPathPoints, ApproximationContourEnds) {
  Fixture f;
  MotionParams p = default_params();
  p.vel_cp = 0.4;
  p.apo_cdis = 30;
  const Frame c = f.offset(300, 0, 0), e = f.offset(300, 300, 0);
  ASSERT_EQ(f.m.plan(lin(c, Approx::kDis, p, 10)).error, PlanError::kOk);
  ASSERT_EQ(f.m.plan(lin(e, Approx::kNone, p, 11)).error, PlanError::kOk);
  const std::vector<Tick> tr = record(f.m);
  const int as = find(tr, Kind::kApproxStart), ae = find(tr, Kind::kApproxEnd);
  ASSERT_GT(as, 1);
  ASSERT_GT(ae, as);
  const Eigen::Vector3d corner = xyz(c);
  // The contour's start: on the first line, C_DIS before the corner; its end on the second
  // line where the first block ends (symmetric: C_DIS after the corner).
  const MotionState& in = tr[as].st;
  const Eigen::Vector3d cs = xyz(in.back.pos), ce = xyz(in.fore.pos);
  EXPECT_NEAR((cs - corner).norm(), 30, 1e-3);
  EXPECT_NEAR((ce - corner).norm(), 30, 0.4 * 1000 * kIpo);
  EXPECT_LT(testing::dist_to_segment(cs, xyz(f.start_tcp), corner), 1e-6);
  EXPECT_LT(testing::dist_to_segment(ce, corner, xyz(e)), 1e-6);
  // The setpoint where the contour starts is within one cycle of travel of $POS_BACK.
  EXPECT_LT((xyz(in.tcp_base) - cs).norm(), 0.4 * 1000 * kIpo + 1e-6);
  for (int k = 0; k < static_cast<int>(tr.size()); ++k) {
    const MotionState& st = tr[k].st;
    if (k < as) {  // first block alone: from its start to the contour start
      ASSERT_LT((xyz(st.back.pos) - xyz(f.start_tcp)).norm(), 1e-6) << k;
      ASSERT_LT((xyz(st.fore.pos) - cs).norm(), 1e-9) << k;
    } else if (k < ae) {  // in the contour
      ASSERT_LT((xyz(st.back.pos) - cs).norm(), 1e-9) << k;
      ASSERT_LT((xyz(st.fore.pos) - ce).norm(), 1e-9) << k;
    } else {  // second block alone: from the contour end to its end point
      ASSERT_LT((xyz(st.back.pos) - ce).norm(), 1e-9) << k;
      ASSERT_LT((xyz(st.fore.pos) - xyz(e)).norm(), 1e-6) << k;
    }
  }
}

}  // namespace
}  // namespace krcell::motion

namespace krcell::motion {
namespace {

// LIN_REL / CIRC_REL / PTP_REL ... #TOOL: the offset is given in the $TOOL frame of the start.
TEST(MainRunRelativeTool, OffsetInToolFrame) {
  Fixture f;
  MotionParams p = default_params();
  p.tool = {0, 0, 100, 0, -90, 0};  // tool X axis along the flange's Z (out of the flange)
  // Move the TCP 50 mm along the tool's X and turn 10 degrees about the tool's Z.
  const Eigen::Isometry3d tool = to_isometry(p.tool);
  const Eigen::Isometry3d start = f.kin.forward(kStart) * tool;
  MotionRequest r = lin(Frame{}, Approx::kNone, p, 10);
  r.relative = true;
  r.relative_tool = true;
  r.target.has = {true, false, false, true, false, false};
  r.target.v = {50, 0, 0, 10, 0, 0};
  ASSERT_EQ(f.m.plan(r).error, PlanError::kOk);
  const std::vector<Tick> tr = record(f.m);
  ASSERT_FALSE(tr.empty());
  const Eigen::Isometry3d want = start * to_isometry(Frame{50, 0, 0, 10, 0, 0});
  const Eigen::Isometry3d got = to_isometry(tr.back().st.tcp_world);
  EXPECT_LT((got.translation() - want.translation()).norm(), 1e-6);
  EXPECT_LT(rotation_angle_between(got.linear(), want.linear()), 1e-9);
  // The path is the straight line along the tool's X axis of the start.
  const Eigen::Vector3d dir = start.linear().col(0);
  for (const Tick& t : tr) {
    const Eigen::Vector3d d = xyz(t.st.tcp_world) - start.translation();
    ASSERT_LT((d - dir * d.dot(dir)).norm(), 1e-6);
  }
  // The same numbers without #TOOL move along the $BASE axes instead.
  r.relative_tool = false;
  ASSERT_EQ(f.m.plan(r).error, PlanError::kOk);
  const Eigen::Vector3d before = xyz(tr.back().st.tcp_world);
  const std::vector<Tick> tr2 = record(f.m);
  EXPECT_NEAR((xyz(tr2.back().st.tcp_world) - before).x(), 50, 1e-6);
}

}  // namespace
}  // namespace krcell::motion
