// MainRun properties on seeded random block sequences (PTP, LIN, CIRC with every approximation
// kind, random speeds), per robot model. KRCELL_SEED (default 1) and KRCELL_BLOCKS (default 300)
// choose the sequence; the soak test runs thousands of blocks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <ostream>
#include <random>
#include <set>

#include "main_run_support.h"

namespace krcell::motion {
namespace {

using Kind = MotionEvent::Kind;
constexpr double kIpo = 0.012;

long env_blocks() {
  const char* s = std::getenv("KRCELL_BLOCKS");
  return s ? std::strtol(s, nullptr, 10) : 300;
}

struct Info {
  MotionKind kind = MotionKind::kPtp;
  Approx approx = Approx::kNone;
  // TCP in $WORLD, mm (planned start / end, CIRC aux)
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero(), p1 = Eigen::Vector3d::Zero(),
                  aux = Eigen::Vector3d::Zero();
  Eigen::Vector3d center = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
  double radius = 0;
  double vel_mm_s = 0;  // $VEL.CP
  double cdis = 0;
};

// Tolerances (stated): axis velocity <= machine data * (1 + kVelTol); axis acceleration <=
// machine data * kAccFactor (PTP blends are exact; CP paths and blends through the IK are
// bounded with sampled estimates of dq/ds and d2q/ds2 and, in blends, half of the limit kept
// for the curvature part: the default run measures 0.99; before that share it reached 1.25);
// path speed <= programmed * 1.01.
constexpr double kVelTol = 0.02;
constexpr double kAccFactor = 1.02;

struct Case {
  const char* model;
  AxisVector start;
  AxisVector lo, hi;  // box of random configurations (one Status, away from singularities)
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.model;
}

class MainRunProperty : public ::testing::TestWithParam<Case> {};

TEST_P(MainRunProperty, RandomSequences) {
  const Case& c = GetParam();
  const RobotModel model = testing::model(c.model);
  const Kinematics kin(model);
  const long n_blocks = env_blocks();
  std::mt19937_64 rng(testing::env_seed() * 7919 + std::hash<std::string>{}(c.model));
  std::uniform_real_distribution<double> u(0, 1);
  auto rnd = [&](double lo, double hi) { return lo + (hi - lo) * u(rng); };

  MotionParams base_p = testing::default_params();
  base_p.tool = {10, 0, 120, 0, 0, 0};
  base_p.base = {200, -100, 50, 15, 0, 0};
  const Eigen::Isometry3d tool = to_isometry(base_p.tool), base = to_isometry(base_p.base);
  auto tcp_world = [&](const AxisVector& q) { return kin.forward(q) * tool; };
  auto in_base = [&](const AxisVector& q) { return from_isometry(base.inverse() * tcp_world(q)); };

  MainRun m(model, kIpo);
  m.set_axes(c.start);
  ASSERT_EQ(m.plan(testing::ptp(testing::axis_target(c.start), Approx::kNone, base_p)).error,
            PlanError::kOk);
  std::map<std::uint32_t, Info> info;
  long planned = 0, rejected = 0, errors = 0, approx_started = 0, napo = 0;
  std::vector<std::uint32_t> active;
  AxisVector q1 = c.start, q2 = c.start;  // setpoints of the last two ticks
  Eigen::Vector3d tcp_prev = tcp_world(c.start).translation();
  double max_vel_ratio = 0, max_acc_ratio = 0, max_speed_ratio = 0, max_line = 0, max_circle = 0;
  long ticks = 0, long_blocks = 0, long_reached = 0;
  std::map<std::uint32_t, double> block_vmax;

  auto plan_random = [&]() {
    AxisVector q;
    for (int i = 0; i < 6; ++i) q[i] = rnd(c.lo[i], c.hi[i]);
    MotionParams p = base_p;
    p.vel_cp = rnd(0.05, 0.8);
    p.acc_cp = rnd(0.8, 2.3);
    for (int i = 0; i < 6; ++i) p.vel_axis_pct[i] = rnd(20, 100), p.acc_axis_pct[i] = rnd(20, 100);
    p.apo_cdis = rnd(1, 120);
    p.apo_cori = rnd(2, 40);
    p.apo_cvel = rnd(20, 100);
    p.apo_cptp = rnd(5, 100);
    const double orr = u(rng);
    p.ori = orr < 0.3 ? OriMode::kConstant : orr < 0.8 ? OriMode::kVar : OriMode::kJoint;
    const double kr = u(rng);
    const double ar = u(rng);
    Info in;
    const Frame target = in_base(q);
    MotionRequest r;
    if (kr < 0.3) {
      in.kind = MotionKind::kPtp;
      r = testing::ptp(testing::axis_target(q), ar < 0.6 ? Approx::kPtp : Approx::kNone, p);
    } else if (kr < 0.75) {
      in.kind = MotionKind::kLin;
      const Approx ap = ar < 0.4    ? Approx::kDis
                        : ar < 0.55 ? Approx::kOri
                        : ar < 0.7  ? Approx::kVel
                                    : Approx::kNone;
      r = testing::lin(target, ap, p);
    } else {
      in.kind = MotionKind::kCirc;
      const Frame s = in_base(m.advance_axes());
      Frame aux{0.5 * (s.x + target.x) + rnd(-150, 150),
                0.5 * (s.y + target.y) + rnd(-150, 150),
                0.5 * (s.z + target.z) + rnd(-150, 150),
                0,
                0,
                0};
      const Approx ap = ar < 0.5 ? Approx::kDis : ar < 0.7 ? Approx::kVel : Approx::kNone;
      r = testing::circ(aux, target, ap, p);
      in.aux = base * Eigen::Vector3d(aux.x, aux.y, aux.z);
    }
    in.approx = r.approx;
    in.vel_mm_s = p.vel_cp * 1000;
    in.cdis = p.apo_cdis;
    in.p0 = tcp_world(m.advance_axes()).translation();
    const PlanResult pr = m.plan(r);
    if (pr.error != PlanError::kOk) {
      ++rejected;
      return;
    }
    ++planned;
    in.p1 = tcp_world(m.advance_axes()).translation();
    if (in.kind == MotionKind::kCirc) {
      const Eigen::Vector3d a = in.aux - in.p0, b = in.p1 - in.p0, n = a.cross(b);
      in.center =
          in.p0 + (a.squaredNorm() * b - b.squaredNorm() * a).cross(n) / (2 * n.squaredNorm());
      in.radius = (in.p0 - in.center).norm();
      in.normal = n.normalized();
    }
    info[pr.block] = in;
  };

  while (true) {
    while (m.pending() < 3 && planned < n_blocks) plan_random();
    if (planned >= n_blocks) m.no_successor();
    if (m.idle()) break;
    m.tick(100, 0);
    ++ticks;
    const MotionState& st = m.state();
    const std::vector<std::uint32_t> active_before = active;
    bool blend_start_cp = false;
    std::uint32_t blend_block = 0;
    for (const MotionEvent& e : m.events()) {
      if (e.kind == Kind::kMotionStart) active.push_back(e.block);
      if (e.kind == Kind::kMotionEnd) std::erase(active, e.block);
      if (e.kind == Kind::kApproxStart) {
        ++approx_started;
        blend_start_cp = true;
        blend_block = e.block;
      }
      if (e.kind == Kind::kApproxNotPossible) ++napo;
      if (e.kind == Kind::kError) {
        ++errors;
        active.clear();
        ADD_FAILURE() << "runtime error: " << e.detail << " block " << e.block << " kind "
                      << static_cast<int>(info[e.block].kind) << " active " << active.size();
      }
    }
    // Axis velocity and acceleration.
    for (int i = 0; i < 6; ++i) {
      const double v = (st.axes[i] - q1[i]) / kIpo, v0 = (q1[i] - q2[i]) / kIpo;
      max_vel_ratio = std::max(max_vel_ratio, std::abs(v) / model.axes[i].max_velocity_deg_s);
      if (ticks > 2) {
        const double ar = std::abs(v - v0) / kIpo / model.axes[i].max_acceleration_deg_s2;
        if (ar > 1.0 && std::getenv("KRCELL_DEBUG")) {
          std::printf("acc %.3f A%d tick %ld active", ar, i + 1, ticks);
          for (auto id : active) std::printf(" %u(k%d)", id, static_cast<int>(info[id].kind));
          for (const MotionEvent& e : m.events()) {
            std::printf(" ev%d:%u", static_cast<int>(e.kind), e.block);
          }
          std::printf("\n");
        }
        max_acc_ratio = std::max(max_acc_ratio, ar);
      }
    }
    const Eigen::Vector3d tcp(st.tcp_world.x, st.tcp_world.y, st.tcp_world.z);
    // Path speed and geometry.
    // Blocks active at any time in this cycle.
    std::vector<std::uint32_t> in_cycle = active_before;
    for (std::uint32_t id : active) {
      if (std::find(in_cycle.begin(), in_cycle.end(), id) == in_cycle.end()) in_cycle.push_back(id);
    }
    bool all_cp = !in_cycle.empty();
    double vprog = 0;
    for (std::uint32_t id : in_cycle) {
      auto it = info.find(id);
      if (it == info.end() || it->second.kind == MotionKind::kPtp) {
        all_cp = false;
        continue;
      }
      vprog = std::max(vprog, it->second.vel_mm_s);
    }
    const double speed = (tcp - tcp_prev).norm() / kIpo;
    if (std::getenv("KRCELL_TRACE_FROM") && ticks >= std::atol(std::getenv("KRCELL_TRACE_FROM")) &&
        ticks < std::atol(std::getenv("KRCELL_TRACE_FROM")) + 40) {
      std::printf("tick %ld speed %.2f active", ticks, speed);
      for (auto id : active) std::printf(" %u(k%d)", id, static_cast<int>(info[id].kind));
      for (const MotionEvent& e : m.events())
        std::printf(" ev%d:%u", static_cast<int>(e.kind), e.block);
      std::printf("\n");
    }
    if (all_cp) {
      if (speed / vprog > 1.01 && std::getenv("KRCELL_DEBUG")) {
        std::printf("speed %.1f prog %.1f active %zu tick %ld block %u kind %d\n", speed, vprog,
                    active.size(), ticks, active[0], static_cast<int>(info[active[0]].kind));
      }
      max_speed_ratio = std::max(max_speed_ratio, speed / vprog);
    }
    if (active.size() == 1 && in_cycle.size() == 1 && info.count(active[0])) {
      const Info& in = info[active[0]];
      block_vmax[active[0]] = std::max(block_vmax[active[0]], speed);
      if (in.kind == MotionKind::kLin) {
        max_line = std::max(max_line, testing::dist_to_segment(tcp, in.p0, in.p1));
      } else if (in.kind == MotionKind::kCirc) {
        const Eigen::Vector3d r = tcp - in.center;
        const double off = std::abs(r.dot(in.normal));
        const double dev = std::max(std::abs(r.norm() - in.radius), off);
        if (dev > 0.01 && std::getenv("KRCELL_DEBUG")) {
          std::printf("circ block %u dev %.3f tick %ld\n", active[0], dev, ticks);
        }
        max_circle = std::max(max_circle, dev);
      }
    }
    if (blend_start_cp && info.count(blend_block)) {
      const Info& in = info[blend_block];
      if (in.kind != MotionKind::kPtp && in.approx == Approx::kDis) {
        // Left no earlier than C_DIS (path length) before the corner.
        EXPECT_LE((tcp - in.p1).norm(), in.cdis + 1e-6) << "block " << blend_block;
      }
    }
    q2 = q1;
    q1 = st.axes;
    tcp_prev = tcp;
    ASSERT_LT(ticks, 50000000);
  }
  // Long LIN blocks reach their programmed speed (unless the axis-speed reduction lowered it).
  for (const auto& [id, in] : info) {
    if (in.kind != MotionKind::kLin || in.approx != Approx::kNone) continue;
    const double len = (in.p1 - in.p0).norm();
    if (len < 400 || in.vel_mm_s > 300) continue;
    ++long_blocks;
    if (block_vmax[id] >= 0.99 * in.vel_mm_s) {
      ++long_reached;
    } else if (std::getenv("KRCELL_DEBUG")) {
      std::printf("block %u len %.1f prog %.1f reached %.1f\n", id, len, in.vel_mm_s,
                  block_vmax[id]);
    }
  }
  std::printf(
      "[%s] blocks %ld (rejected %ld), ticks %ld, approximations %ld, not possible %ld, "
      "max axis vel/limit %.4f, max axis acc/limit %.3f, max path speed/programmed %.4f, "
      "LIN dev %.2e mm, CIRC dev %.2e mm, long LIN at speed %ld/%ld\n",
      c.model, planned, rejected, ticks, approx_started, napo, max_vel_ratio, max_acc_ratio,
      max_speed_ratio, max_line, max_circle, long_reached, long_blocks);
  EXPECT_EQ(errors, 0);
  EXPECT_GT(planned, n_blocks * 9 / 10);
  EXPECT_GT(approx_started, planned / 5);
  EXPECT_LE(max_vel_ratio, 1 + kVelTol);
  EXPECT_LE(max_acc_ratio, kAccFactor);
  EXPECT_LE(max_speed_ratio, 1.01);
  EXPECT_LE(max_line, 0.01);
  EXPECT_LE(max_circle, 0.01);
  EXPECT_GE(long_reached * 10, long_blocks * 8);
}

INSTANTIATE_TEST_SUITE_P(Models, MainRunProperty,
                         ::testing::Values(Case{"kr6-2",
                                                {0, -80, 100, 0, 40, 0},
                                                {-40, -100, 70, -40, 30, -60},
                                                {40, -60, 110, 40, 75, 60}},
                                           Case{"kr16-2",
                                                {0, -80, 100, 0, 40, 0},
                                                {-40, -100, 70, -40, 30, -60},
                                                {40, -60, 110, 40, 75, 60}}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           std::string s = i.param.model;
                           for (char& ch : s) {
                             if (ch == '-') ch = '_';
                           }
                           return s;
                         });

}  // namespace
}  // namespace krcell::motion
