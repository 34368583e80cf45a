#include "motion/kinematics.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "motion/frame.h"
#include "test_support.h"

namespace krcell::motion {
namespace {

using testing::env_count;
using testing::env_seed;

double max_pose_error_mm(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  // Translation error plus the orientation error expressed at 1 m lever arm.
  const double dt = (a.translation() - b.translation()).norm();
  const double dr = (a.linear() - b.linear()).cwiseAbs().maxCoeff() * 1000.0;
  return std::max(dt, dr);
}

double axis_distance_mod360(const AxisVector& a, const AxisVector& b) {
  double m = 0;
  for (int i = 0; i < kAxisCount; ++i) m = std::max(m, std::abs(wrap_deg_180(a[i] - b[i])));
  return m;
}

TEST(Kinematics, ManualHomePoseKr6_2) {
  // KRL manual 3.2.3: {A1 0,A2 -90,A3 90,A4 0,A5 0,A6 0} is
  // {POS: X 1025,Y 0,Z 1480,A 0,B 90,C 0,S 'B010',T 'B000010'} with $TOOL = $NULLFRAME.
  const Kinematics kin(testing::model("kr6-2"));
  const AxisVector home = {0, -90, 90, 0, 0, 0};
  const Frame f = from_isometry(kin.forward(home));
  EXPECT_NEAR(f.x, 1025, 1e-9);
  EXPECT_NEAR(f.y, 0, 1e-9);
  EXPECT_NEAR(f.z, 1480, 1e-9);
  EXPECT_NEAR(f.a, 0, 1e-9);
  EXPECT_NEAR(f.b, 90, 1e-9);
  EXPECT_NEAR(f.c, 0, 1e-9);
  EXPECT_EQ(kin.status_of(home), 0b010);
  EXPECT_EQ(turn_of(home), 0b000010);

  const IkResult r = kin.solve(to_isometry({1025, 0, 1480, 0, 90, 0}), 0b010, 0b000010);
  ASSERT_EQ(r.status, IkStatus::kOk) << to_string(r.status);
  for (int i = 0; i < kAxisCount; ++i) EXPECT_NEAR(r.axes[i], home[i], 1e-9) << "A" << i + 1;
}

// Axis directions of the KUKA controller (the manual's home pose cannot tell them apart; these
// follow the KUKA zero position and the axis directions of the ROS-Industrial KUKA URDFs:
// A1 about -Z, A2/A3/A5 about +Y, A4/A6 about the negative outward axis).
TEST(Kinematics, KukaAxisDirections) {
  const Kinematics kin(testing::model("kr6-2"));
  // Mechanical zero: arm stretched horizontally forward, A4 axis 125 mm above A3.
  const Eigen::Vector3d w0 = kin.wrist_point({0, 0, 0, 0, 0, 0});
  EXPECT_LE((w0 - Eigen::Vector3d(260 + 680 + 670, 0, 675 + 125)).norm(), 1e-9);
  // A1 positive turns clockwise seen from above: the arm swings to -Y.
  const Eigen::Vector3d w1 = kin.wrist_point({90, -90, 90, 0, 0, 0});
  EXPECT_NEAR(w1.x(), 0, 1e-9);
  EXPECT_NEAR(w1.y(), -930, 1e-9);
  // A2 positive lowers the upper arm forward; A3 positive lowers the forearm.
  EXPECT_LT(kin.wrist_point({0, -80, 90, 0, 0, 0}).z(), 1480);
  EXPECT_GT(kin.wrist_point({0, -80, 90, 0, 0, 0}).x(), 930);
  EXPECT_LT(kin.wrist_point({0, -90, 100, 0, 0, 0}).z(), 1480);
  // A5 positive tilts the flange down in the home position.
  const Eigen::Matrix3d r5 = kin.forward({0, -90, 90, 0, 30, 0}).linear();
  EXPECT_LE((r5.col(2) - Eigen::Vector3d(std::cos(deg_to_rad(30)), 0, -0.5)).norm(), 1e-12);
  // A4 positive (about -X in the home position) turns that tilted flange axis towards -Y.
  const Eigen::Matrix3d r4 = kin.forward({0, -90, 90, 90, 30, 0}).linear();
  EXPECT_LE((r4.col(2) - Eigen::Vector3d(std::cos(deg_to_rad(30)), -0.5, 0)).norm(), 1e-12);
  // A6 positive (about the negative flange Z axis) turns the flange X axis from down to -Y.
  const Eigen::Matrix3d r6 = kin.forward({0, -90, 90, 0, 0, 90}).linear();
  EXPECT_LE((r6.col(0) - Eigen::Vector3d(0, -1, 0)).norm(), 1e-12);
}

TEST(Kinematics, StatusPhiIsTheExtendedPosition) {
  const Kinematics kin(testing::model("kr6-2"));
  // a2 = -125, c3 = 670: the forearm is in line with the upper arm at A3 = atan(125/670).
  EXPECT_NEAR(kin.status_phi_deg(), rad_to_deg(std::atan2(125.0, 670.0)), 1e-12);
  const Kinematics sixx(testing::model("kr6-r900-sixx"));
  EXPECT_NEAR(sixx.status_phi_deg(), rad_to_deg(std::atan2(35.0, 420.0)), 1e-12);
  // At phi the wrist root point lies on the line A2-A3 (farthest from A2).
  const AxisVector ext = {0, -90, kin.status_phi_deg(), 0, 30, 0};
  const Eigen::Vector3d w = kin.wrist_point(ext);
  EXPECT_NEAR(w.x(), 260, 1e-9);
  EXPECT_NEAR(w.z(), 675 + 680 + std::hypot(125.0, 670.0), 1e-9);
}

TEST(Kinematics, StatusBitsAsInTheManual) {
  const Kinematics kin(testing::model("kr6-2"));
  // Fig. 20 configurations: basic, A5 about 45, A3 about 80 -> S = 'B010'.
  EXPECT_EQ(kin.status_of({0, -60, 80, 0, 45, 0}), 0b010);
  // A4 turned by 180, A5 negative: bit 2.
  EXPECT_EQ(kin.status_of({0, -60, 80, 180, -45, 0}), 0b110);
  // A3 below phi: bit 1 cleared.
  EXPECT_EQ(kin.status_of({0, -60, -50, 0, 45, 0}), 0b000);
  // Arm over the top (A2 behind the vertical): wrist root point at negative x in the A1 frame.
  EXPECT_EQ(kin.status_of({0, -150, 30, 0, 45, 0}) & 1, 1);
  // A1 itself does not change bit 0 (the A1 frame turns with A1).
  for (double a1 : {-170.0, -90.0, 45.0, 180.0}) {
    EXPECT_EQ(kin.status_of({a1, -60, 80, 0, 45, 0}), 0b010) << a1;
    EXPECT_EQ(kin.status_of({a1, -150, 30, 0, 45, 0}) & 1, 1) << a1;
  }
  // A5 table: -180 <= A5 < 0 or A5 >= 180 sets bit 2.
  EXPECT_EQ(kin.status_of({0, -60, 80, 0, -180, 0}) & 4, 4);
  EXPECT_EQ(kin.status_of({0, -60, 80, 0, 180, 0}) & 4, 4);
  EXPECT_EQ(kin.status_of({0, -60, 80, 0, -190, 0}) & 4, 0);
  EXPECT_EQ(kin.status_of({0, -60, 80, 0, 0, 0}) & 4, 0);
}

TEST(Kinematics, TurnBits) {
  // Manual: T 'B10011' means A1, A2 and A5 negative.
  EXPECT_EQ(turn_of({-1, -2, 3, 4, -5, 6}), 0b10011);
  EXPECT_EQ(turn_of({0, 0, 0, 0, 0, 0}), 0);
  EXPECT_EQ(turn_of({-0.001, 1, 1, 1, 1, -350}), 0b100001);
  EXPECT_DOUBLE_EQ(apply_turn_bit(10, true), -350);
  EXPECT_DOUBLE_EQ(apply_turn_bit(-10, false), 350);
  EXPECT_DOUBLE_EQ(apply_turn_bit(-10, true), -10);
  EXPECT_DOUBLE_EQ(apply_turn_bit(0, false), 0);
}

TEST(Kinematics, NearestTurn) {
  double v = 0;
  ASSERT_TRUE(nearest_turn(-50, 300, -350, 350, v));
  EXPECT_DOUBLE_EQ(v, 310);
  ASSERT_TRUE(nearest_turn(170, -170, -185, 185, v));
  EXPECT_DOUBLE_EQ(v, 170);  // -190 is outside the limits
  ASSERT_TRUE(nearest_turn(179, -179, -350, 350, v));
  EXPECT_DOUBLE_EQ(v, -181);
  EXPECT_FALSE(nearest_turn(100, 0, -10, 10, v));
}

AxisVector random_axes(const RobotModel& m, std::mt19937_64& rng) {
  AxisVector q;
  for (int i = 0; i < kAxisCount; ++i) {
    std::uniform_real_distribution<double> d(m.axes[i].soft_min_deg, m.axes[i].soft_max_deg);
    q[i] = d(rng);
  }
  return q;
}

class KinematicsProperty : public ::testing::TestWithParam<std::string> {};

std::string ModelTestName(const ::testing::TestParamInfo<std::string>& param_info) {
  std::string s = param_info.param;
  for (char& ch : s) {
    if (ch == '-') ch = '_';
  }
  return s;
}

// FK(IK(p)) = p for every valid solution, and IK(FK(q)) contains q (away from singularities).
TEST_P(KinematicsProperty, ForwardOfInverseIsIdentity) {
  const RobotModel m = testing::model(GetParam());
  const Kinematics kin(m);
  std::mt19937_64 rng(env_seed());
  const long count = env_count(100000);
  long checked_contains = 0;
  double worst = 0;
  for (long n = 0; n < count; ++n) {
    const AxisVector q = random_axes(m, rng);
    const Eigen::Isometry3d p = kin.forward(q);
    const IkSolutions sols = kin.inverse_all(p);
    ASSERT_GE(sols.count_valid(), 1) << "sample " << n;
    for (int i = 0; i < 8; ++i) {
      if (!sols.valid[i]) continue;
      const double e = max_pose_error_mm(kin.forward(sols.axes[i]), p);
      worst = std::max(worst, e);
      ASSERT_LE(e, 1e-9) << "sample " << n << " solution " << i;
      const double xa1 = sols.wrist_x_a1_mm[i];
      if (std::abs(xa1) > 1e-6) {
        ASSERT_EQ(kin.status_of(sols.axes[i]) & 1, xa1 < 0 ? 1 : 0) << "sample " << n;
      }
    }
    const Eigen::Vector3d w = kin.wrist_point(q);
    const bool singular = std::abs(q[4]) < 1e-3 || std::abs(q[2] - kin.status_phi_deg()) < 1e-3 ||
                          std::hypot(w.x(), w.y()) < 1e-3;
    if (singular) continue;
    double best = 1e9;
    for (int i = 0; i < 8; ++i) {
      if (sols.valid[i]) best = std::min(best, axis_distance_mod360(sols.axes[i], q));
    }
    ASSERT_LE(best, 1e-6) << "sample " << n << ": IK does not contain q";
    ++checked_contains;
  }
  EXPECT_GT(checked_contains, count * 9 / 10);
  RecordProperty("worst_error_mm", std::to_string(worst));
  std::printf("%s: %ld poses, worst FK(IK(p)) error %.3g mm (orientation at 1 m)\n",
              GetParam().c_str(), count, worst);
}

// Every shipped model uses the KUKA axis conventions: the home position {0,-90,90,0,0,0} has the
// upper arm vertical, the forearm horizontal and the flange {A 0,B 90,C 0}.
TEST_P(KinematicsProperty, HomePositionFollowsTheConventions) {
  const RobotModel m = testing::model(GetParam());
  const Kinematics kin(m);
  const AxisVector home = {0, -90, 90, 0, 0, 0};
  const Frame f = from_isometry(kin.forward(home));
  const OpwParameters& p = m.opw;
  EXPECT_NEAR(f.x, p.a1 + p.c3 + p.c4, 1e-9);
  EXPECT_NEAR(f.y, p.b, 1e-9);
  EXPECT_NEAR(f.z, p.c1 + p.c2 - p.a2, 1e-9);
  EXPECT_NEAR(f.a, 0, 1e-9);
  EXPECT_NEAR(f.b, 90, 1e-9);
  EXPECT_NEAR(f.c, 0, 1e-9);
  EXPECT_EQ(kin.status_of(home), 0b010);
  EXPECT_TRUE(kin.within_limits(home));
}

// Status and Turn of q select exactly q again.
TEST_P(KinematicsProperty, StatusAndTurnSelectTheAxisVector) {
  const RobotModel m = testing::model(GetParam());
  const Kinematics kin(m);
  std::mt19937_64 rng(env_seed() + 17);
  const long count = std::max(1L, env_count(100000) / 10);
  for (long n = 0; n < count; ++n) {
    const AxisVector q = random_axes(m, rng);
    const Eigen::Vector3d w = kin.wrist_point(q);
    if (std::abs(q[4]) < 0.1 || std::abs(q[2] - kin.status_phi_deg()) < 0.1 ||
        std::hypot(w.x(), w.y()) < 1.0) {
      continue;
    }
    const IkResult r = kin.solve(kin.forward(q), kin.status_of(q), turn_of(q));
    ASSERT_EQ(r.status, IkStatus::kOk) << "sample " << n << ": " << to_string(r.status);
    for (int i = 0; i < kAxisCount; ++i) ASSERT_NEAR(r.axes[i], q[i], 1e-6) << n << " A" << i + 1;
  }
}

// Later PTP: same Status, per axis the Turn with the shortest travel.
TEST_P(KinematicsProperty, NearestKeepsStatusAndMinimisesTravel) {
  const RobotModel m = testing::model(GetParam());
  const Kinematics kin(m);
  std::mt19937_64 rng(env_seed() + 29);
  const long count = std::max(1L, env_count(100000) / 20);
  for (long n = 0; n < count; ++n) {
    const AxisVector start = random_axes(m, rng);
    const AxisVector q = random_axes(m, rng);
    if (std::abs(q[4]) < 0.1 || std::abs(q[2] - kin.status_phi_deg()) < 0.1) continue;
    const Eigen::Vector3d w = kin.wrist_point(q);
    if (std::hypot(w.x(), w.y()) < 1.0) continue;
    const int s = kin.status_of(q);
    const IkResult r = kin.solve_nearest(kin.forward(q), s, start);
    ASSERT_EQ(r.status, IkStatus::kOk) << n;
    EXPECT_EQ(kin.status_of(r.axes), s);
    ASSERT_LE(max_pose_error_mm(kin.forward(r.axes), kin.forward(q)), 1e-9);
    for (int i = 0; i < kAxisCount; ++i) {
      // Same angle as q modulo 360, and no other turn of it inside the limits is closer.
      ASSERT_NEAR(wrap_deg_180(r.axes[i] - q[i]), 0, 1e-6);
      for (int k = -2; k <= 2; ++k) {
        const double alt = r.axes[i] + 360.0 * k;
        if (alt < m.axes[i].soft_min_deg || alt > m.axes[i].soft_max_deg) continue;
        ASSERT_GE(std::abs(alt - start[i]) + 1e-9, std::abs(r.axes[i] - start[i]));
      }
    }
  }
}

// Every model shipped in configs/robots.
INSTANTIATE_TEST_SUITE_P(Models, KinematicsProperty,
                         ::testing::ValuesIn(list_robot_models(testing::robots_dir())),
                         ModelTestName);

TEST(Kinematics, WristSingularityPolicy) {
  const Kinematics kin(testing::model("kr6-2"));
  // A5 = 0: A4 and A6 only matter as a sum (with the sign conventions).
  const AxisVector q = {10, -80, 100, 40, 0, 20};
  const Eigen::Isometry3d p = kin.forward(q);
  const IkResult zero = kin.solve(p, kin.status_of(q), turn_of(q));
  ASSERT_EQ(zero.status, IkStatus::kOk);
  EXPECT_NEAR(zero.axes[3], 0, 1e-9);
  EXPECT_NEAR(zero.axes[5], 60, 1e-6);
  EXPECT_LE(max_pose_error_mm(kin.forward(zero.axes), p), 1e-9);
  const IkResult keep = kin.solve(p, kin.status_of(q), turn_of(q),
                                  SingularityPolicy::kKeepReference, AxisVector{0, 0, 0, 25, 0, 0});
  ASSERT_EQ(keep.status, IkStatus::kOk);
  EXPECT_NEAR(keep.axes[3], 25, 1e-9);
  EXPECT_NEAR(keep.axes[5], 35, 1e-6);
  EXPECT_LE(max_pose_error_mm(kin.forward(keep.axes), p), 1e-9);
}

TEST(Kinematics, OverheadSingularityPolicy) {
  const RobotModel m = testing::model("kr6-2");
  const Kinematics kin(m);
  // Find A2/A3 that put the wrist root point on the A1 axis: x1 = 0.
  // Upper arm tilted back so that a1 + c2 sin t2 + ... = 0: search A3 for A2 = -110.
  double lo = -129, hi = 150;
  auto x1 = [&](double a3) { return kin.wrist_point({0, -110, a3, 0, 30, 0}).x(); };
  ASSERT_LT(x1(lo) * x1(hi), 0);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (x1(lo) * x1(mid) <= 0 ? hi : lo) = mid;
  }
  const AxisVector q = {50, -110, 0.5 * (lo + hi), 20, 30, 10};
  ASSERT_LT(std::hypot(kin.wrist_point(q).x(), kin.wrist_point(q).y()), 1e-6);
  const Eigen::Isometry3d p = kin.forward(q);
  const IkResult r = kin.solve(p, kin.status_of(q), turn_of(q));
  ASSERT_EQ(r.status, IkStatus::kOk) << to_string(r.status);
  EXPECT_DOUBLE_EQ(r.axes[0], 0);  // $SINGUL_POS[1] default: A1 to 0
  EXPECT_LE(max_pose_error_mm(kin.forward(r.axes), p), 1e-6);
  const IkResult keep =
      kin.solve(p, kin.status_of(q), turn_of(q), SingularityPolicy::kKeepReference, q);
  ASSERT_EQ(keep.status, IkStatus::kOk);
  EXPECT_DOUBLE_EQ(keep.axes[0], 50);
  EXPECT_LE(max_pose_error_mm(kin.forward(keep.axes), p), 1e-6);
}

TEST(Kinematics, BaseAndToolTransforms) {
  const Kinematics kin(testing::model("kr6-2"));
  // With $BASE = $WORLD = $ROBROOT and a 100 mm tool along the flange Z axis, the TCP of the
  // home position lies 100 mm further along +X (the flange Z axis points forward there).
  const Eigen::Isometry3d id = Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d tool = to_isometry({0, 0, 100, 0, 0, 0});
  const Eigen::Isometry3d flange = kin.forward({0, -90, 90, 0, 0, 0});
  const Frame tcp = from_isometry(tcp_in_base(id, id, flange, tool));
  EXPECT_NEAR(tcp.x, 1125, 1e-9);
  EXPECT_NEAR(tcp.z, 1480, 1e-9);
  // Round trip with a shifted base and a rotated robot root.
  const Eigen::Isometry3d robroot = to_isometry({-300, 200, 50, 30, 0, 0});
  const Eigen::Isometry3d base = to_isometry({1000, 0, 1000, 10, 20, 30});
  const Eigen::Isometry3d t = tcp_in_base(robroot, base, flange, tool);
  EXPECT_LE(max_pose_error_mm(flange_in_robroot(robroot, base, t, tool), flange), 1e-9);
}

TEST(Kinematics, FailureCodes) {
  const Kinematics kin(testing::model("kr6-2"));
  EXPECT_EQ(kin.solve(to_isometry({5000, 0, 0, 0, 90, 0}), 2, 2).status, IkStatus::kUnreachable);
  EXPECT_EQ(kin.inverse_all(to_isometry({5000, 0, 0, 0, 90, 0})).count_valid(), 0);
  // Reachable pose, but Turn asks for A1 = 100 - 360 = -260, outside +-185.
  const AxisVector q = {100, -80, 100, 10, 30, 10};
  EXPECT_EQ(kin.solve(kin.forward(q), kin.status_of(q), turn_of(q) | 1).status,
            IkStatus::kOutOfLimits);
}

}  // namespace
}  // namespace krcell::motion
