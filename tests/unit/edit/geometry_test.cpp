// Properties of the editor geometry: mirror, shifts, reference bases and adjust.
#include "edit/geometry.h"

#include <gtest/gtest.h>

#include <random>

#include "motion/robot_model.h"
#include "test_support.h"

namespace krcell::edit {
namespace {

using motion::same_pose;
using motion::to_isometry;

constexpr double kMm = 1e-6;
constexpr double kDeg = 1e-6;
constexpr int kCount = 2000;

Frame random_frame(std::mt19937& g) {
  std::uniform_real_distribution<double> p(-1500, 1500), a(-180, 180), b(-89, 89);
  return Frame{p(g), p(g), p(g), a(g), b(g), a(g)};
}

AxisVector random_axes(std::mt19937& g, const motion::RobotModel& m) {
  AxisVector a{};
  for (int i = 0; i < motion::kAxisCount; ++i) {
    // Keep clear of the limits (mirrored A1/A4/A6 stay inside symmetric limits) and of the
    // wrist singularity, where A4/A6 are not unique.
    const double lo = m.axes[i].soft_min_deg + 1, hi = m.axes[i].soft_max_deg - 1;
    const double lim = (i == 0 || i == 3 || i == 5) ? std::min(-lo, hi) : 0;
    std::uniform_real_distribution<double> d(lim ? -lim : lo, lim ? lim : hi);
    a[i] = d(g);
  }
  if (std::fabs(a[4]) < 1) a[4] = a[4] < 0 ? -5 : 5;
  return a;
}

TEST(EditGeometry, MirrorTwiceIsIdentity) {
  std::mt19937 g(1);
  for (int k = 0; k < kCount; ++k) {
    const Frame f = random_frame(g);
    const Frame m2 = mirror_frame(mirror_frame(f));
    EXPECT_NEAR(m2.x, f.x, kMm);
    EXPECT_NEAR(m2.y, f.y, kMm);
    EXPECT_NEAR(m2.z, f.z, kMm);
    EXPECT_NEAR(m2.a, f.a, kDeg);
    EXPECT_NEAR(m2.b, f.b, kDeg);
    EXPECT_NEAR(m2.c, f.c, kDeg);
  }
}

TEST(EditGeometry, MirrorFrameIsTheReflectionInXZ) {
  std::mt19937 g(2);
  for (int k = 0; k < kCount; ++k) {
    const Frame f = random_frame(g);
    const Eigen::Isometry3d r = reflect_xz(to_isometry(f));
    EXPECT_TRUE(same_pose(motion::from_isometry(r), mirror_frame(f), kMm, kDeg));
    EXPECT_NEAR(r.linear().determinant(), 1.0, 1e-12);
    // A point on the Y side maps to the other side.
    EXPECT_NEAR(r.translation().y(), -f.y, kMm);
  }
}

class MirrorKinematics : public ::testing::TestWithParam<std::string> {};

// The manual's mirror: the IK solution of the mirrored pose is the original axis vector with
// A1, A4 and A6 negated, with the same Status and a Turn that matches those axes.
TEST_P(MirrorKinematics, MirroredPoseSolvesToMirroredAxes) {
  const motion::RobotModel model = motion::find_robot_model(testing::robots_dir(), GetParam());
  if (model.opw.b != 0) GTEST_SKIP() << "lateral offset: no joint-space mirror";
  const motion::Kinematics kin(model);
  std::mt19937 g(3);
  int solved = 0;
  for (int k = 0; k < kCount; ++k) {
    const AxisVector a = random_axes(g, model);
    const AxisVector m = mirror_axes(model, a);
    for (int i : {0, 3, 5}) EXPECT_DOUBLE_EQ(m[i], -a[i]);  // all shipped models: offset 0
    for (int i : {1, 2, 4}) EXPECT_DOUBLE_EQ(m[i], a[i]);
    const Eigen::Isometry3d f = kin.forward(a);
    const Eigen::Isometry3d fm = kin.forward(m);
    EXPECT_TRUE(
        same_pose(motion::from_isometry(fm), motion::from_isometry(reflect_xz(f)), kMm, kDeg));
    EXPECT_EQ(kin.status_of(m), kin.status_of(a));
    const motion::IkResult r = kin.solve(reflect_xz(f), kin.status_of(a), motion::turn_of(m));
    if (r.status != motion::IkStatus::kOk) continue;  // e.g. a Turn at an axis limit
    ++solved;
    for (int i = 0; i < motion::kAxisCount; ++i) EXPECT_NEAR(r.axes[i], m[i], 1e-6) << i;
  }
  EXPECT_GT(solved, kCount * 9 / 10);
}

INSTANTIATE_TEST_SUITE_P(Models, MirrorKinematics,
                         ::testing::Values("kr6-2", "kr16-2", "kr6-r900-sixx", "kr210-r2700-2"));

TEST(EditGeometry, ShiftThenInverseShiftIsIdentity) {
  std::mt19937 g(4);
  for (int k = 0; k < kCount; ++k) {
    const Frame p = random_frame(g);
    Frame o = random_frame(g);
    const Frame base = random_frame(g);
    for (ShiftSystem s : {ShiftSystem::Base, ShiftSystem::World, ShiftSystem::Tcp}) {
      if (s == ShiftSystem::Tcp) {
        // X of a TCP shift is ignored, so only offsets whose inverse has no X either can be
        // undone by a TCP shift: Y, Z and a rotation about the tool X axis.
        o.x = 0;
        o.a = o.b = 0;
      }
      const Frame q = shift_frame(shift_frame(p, s, o, base), s, motion::inverse(o), base);
      EXPECT_TRUE(same_pose(q, p, kMm, kDeg)) << static_cast<int>(s);
    }
  }
}

TEST(EditGeometry, TcpShiftIgnoresX) {
  const Frame p{1000, 0, 1000, 0, 90, 0};
  EXPECT_TRUE(same_pose(shift_frame(p, ShiftSystem::Tcp, {50, 0, 0, 0, 0, 0}, {}), p, kMm, kDeg));
  // R = Ry(90) turns the tool Z axis onto +X of the base.
  const Frame q = shift_frame(p, ShiftSystem::Tcp, {0, 0, 10, 0, 0, 0}, {});
  EXPECT_NEAR(q.x, 1010, kMm);
  EXPECT_NEAR(q.z, 1000, kMm);
}

TEST(EditGeometry, WorldShiftIsABaseShiftSeenFromWorld) {
  std::mt19937 g(5);
  for (int k = 0; k < 200; ++k) {
    const Frame p = random_frame(g), o = random_frame(g), base = random_frame(g);
    const Frame q = shift_frame(p, ShiftSystem::World, o, base);
    // In WORLD: base:q == o:(base:p)
    EXPECT_TRUE(same_pose(motion::compose(base, q), motion::compose(o, motion::compose(base, p)),
                          1e-6, 1e-6));
  }
}

TEST(EditGeometry, AdjustKeepsTheFlange) {
  const motion::RobotModel model = motion::find_robot_model(testing::robots_dir(), "kr6-2");
  const motion::Kinematics kin(model);
  std::mt19937 g(6);
  std::uniform_real_distribution<double> t(-200, 200), r(-60, 60);
  int solved = 0;
  for (int k = 0; k < kCount; ++k) {
    const AxisVector a = random_axes(g, model);
    const Frame t_old{t(g), t(g), t(g) + 300, r(g), r(g), r(g)};
    const Frame t_new{t(g), t(g), t(g) + 300, r(g), r(g), r(g)};
    const Frame b_old{t(g), t(g), t(g), r(g), r(g), r(g)};
    const Frame b_new{t(g), t(g), t(g), r(g), r(g), r(g)};
    const Frame p = point_of_flange(kin.forward(a), t_old, b_old);
    CartPoint old_pt{p, kin.status_of(a), motion::turn_of(a)};
    // TCP adjust, then base adjust: the same flange pose, the same axes (S and T unchanged).
    CartPoint tcp_pt = old_pt;
    tcp_pt.frame = adjust_tool(p, t_old, t_new);
    CartPoint base_pt = old_pt;
    base_pt.frame = adjust_base(p, b_old, b_new);
    const auto ax_old = axes_of(kin, old_pt, t_old, b_old);
    const auto ax_tcp = axes_of(kin, tcp_pt, t_new, b_old);
    const auto ax_base = axes_of(kin, base_pt, t_old, b_new);
    if (!ax_old) continue;
    ++solved;
    ASSERT_TRUE(ax_tcp);
    ASSERT_TRUE(ax_base);
    const Eigen::Isometry3d f_old = kin.forward(*ax_old);
    for (const auto* ax : {&*ax_tcp, &*ax_base}) {
      const Eigen::Isometry3d f = kin.forward(*ax);
      EXPECT_LT((f.translation() - f_old.translation()).norm(), 1e-6);
      EXPECT_LT(motion::rotation_angle_between(f.linear(), f_old.linear()), 1e-8);
    }
  }
  EXPECT_GT(solved, kCount * 9 / 10);
}

TEST(EditGeometry, BaseFromThreePoints) {
  const auto b = base_from_points({100, 0, 0}, {200, 0, 0}, {150, 50, 0});
  ASSERT_TRUE(b);
  EXPECT_TRUE(same_pose(motion::from_isometry(*b), Frame{100, 0, 0, 0, 0, 0}, kMm, kDeg));
  EXPECT_FALSE(base_from_points({0, 0, 0}, {0, 0, 0}, {1, 1, 0}));
  EXPECT_FALSE(base_from_points({0, 0, 0}, {100, 0, 0}, {200, 0, 0}));
}

TEST(EditGeometry, TwoPointOffsetTakesTheFirstPointToTheSecond) {
  const Frame r1{1000, -200, 1000, 10, 90, 0}, r2{1030, -160, 1005, 15, 90, 0};
  const Frame o = two_point_offset(r1, r2);
  const Frame moved = motion::compose(o, r1);
  EXPECT_NEAR(moved.x, r2.x, kMm);
  EXPECT_NEAR(moved.y, r2.y, kMm);
  EXPECT_NEAR(moved.z, r1.z, kMm);  // Z is not part of the 2-point offset
  EXPECT_NEAR(o.a, 5, kDeg);
  EXPECT_NEAR(o.b, 0, kDeg);
  EXPECT_NEAR(o.c, 0, kDeg);
}

}  // namespace
}  // namespace krcell::edit
