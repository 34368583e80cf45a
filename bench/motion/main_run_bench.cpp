// Main-run benchmarks: IPO tick compute time during blended CP motion (LIN/CIRC with C_DIS), and
// planning cost. The percentile benchmark times every tick of a blended program and reports
// p50/p99/max as counters (microseconds).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "motion/kinematics.h"
#include "motion/main_run.h"

namespace {

using namespace krcell::motion;

constexpr double kIpo = 0.012;
const AxisVector kStart = {0, -80, 100, 0, 40, 0};

OriMode g_ori = OriMode::kVar;

MotionParams params() {
  MotionParams p;
  p.ori = g_ori;
  p.vel_axis_pct.fill(100);
  p.acc_axis_pct.fill(100);
  p.vel_cp = 0.5;
  p.apo_cdis = 30;
  p.tool = {0, 0, 120, 0, 0, 0};
  return p;
}

MotionRequest cp(MotionKind kind, const Frame& f, const Frame& aux = {}) {
  MotionRequest r;
  r.kind = kind;
  r.target.kind = TargetKind::kPos;
  r.target.v = {f.x, f.y, f.z, f.a, f.b, f.c};
  r.target.has.fill(true);
  if (kind == MotionKind::kCirc) {
    Target a;
    a.v = {aux.x, aux.y, aux.z, 0, 0, 0};
    a.has = {true, true, true, false, false, false};
    r.aux = a;
  }
  r.approx = Approx::kDis;
  r.params = params();
  r.src = {"BENCH", 1};
  return r;
}

/// A square of LINs with a CIRC, every corner approximated with C_DIS 30 mm.
void plan_program(MainRun& m, const Frame& s) {
  auto at = [&](double dx, double dy, double dz) {
    Frame f = s;
    f.x -= dx, f.y += dy, f.z += dz;
    return f;
  };
  for (int rep = 0; rep < 3; ++rep) {
    m.plan(cp(MotionKind::kLin, at(200, 0, 0)));
    m.plan(cp(MotionKind::kLin, at(200, 200, 0)));
    m.plan(cp(MotionKind::kCirc, at(0, 200, 0), at(100, 300, 0)));
    m.plan(cp(MotionKind::kLin, at(0, 0, 0)));
  }
  m.no_successor();
}

void prepare(MainRun& m, const Frame& s) {
  if (m.idle()) {
    MotionRequest home;
    home.kind = MotionKind::kPtp;
    home.target.kind = TargetKind::kAxis;
    home.target.v = kStart;
    home.target.has.fill(true);
    home.params = params();
    m.plan(home);
    while (!m.idle()) m.tick(100, 0);
    plan_program(m, s);
  }
}

void BM_TickBlendedCp(benchmark::State& state) {
  const RobotModel model = find_robot_model(KRCELL_ROBOTS_DIR, kDefaultRobotModel);
  const Kinematics kin(model);
  const Frame s = from_isometry(kin.forward(kStart) * to_isometry(params().tool));
  MainRun m(model, kIpo);
  m.set_axes(kStart);
  for (auto _ : state) {
    if (m.idle()) {
      state.PauseTiming();
      prepare(m, s);
      state.ResumeTiming();
    }
    m.tick(100, 0);
    benchmark::DoNotOptimize(m.state());
  }
}
BENCHMARK(BM_TickBlendedCp);

void BM_TickPercentiles(benchmark::State& state) {
  const RobotModel model = find_robot_model(KRCELL_ROBOTS_DIR, kDefaultRobotModel);
  const Kinematics kin(model);
  const Frame s = from_isometry(kin.forward(kStart) * to_isometry(params().tool));
  std::vector<double> us;
  us.reserve(1 << 20);
  g_ori = state.range(0) ? OriMode::kJoint : OriMode::kVar;
  for (auto _ : state) {
    MainRun m(model, kIpo);
    m.set_axes(kStart);
    prepare(m, s);
    while (!m.idle()) {
      const auto t0 = std::chrono::steady_clock::now();
      m.tick(100, 0);
      const auto t1 = std::chrono::steady_clock::now();
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
  }
  std::sort(us.begin(), us.end());
  auto pct = [&](double p) { return us[static_cast<std::size_t>(p * (us.size() - 1))]; };
  state.counters["ticks"] = static_cast<double>(us.size());
  state.counters["p50_us"] = pct(0.50);
  state.counters["p99_us"] = pct(0.99);
  state.counters["max_us"] = us.back();
  g_ori = OriMode::kVar;
}
// Arg 0: $ORI_TYPE #VAR, 1: #JOINT.
BENCHMARK(BM_TickPercentiles)->Arg(0)->Arg(1)->Iterations(20)->Unit(benchmark::kMillisecond);

void BM_PlanLin(benchmark::State& state) {
  const RobotModel model = find_robot_model(KRCELL_ROBOTS_DIR, kDefaultRobotModel);
  const Kinematics kin(model);
  const Frame s = from_isometry(kin.forward(kStart) * to_isometry(params().tool));
  MainRun m(model, kIpo);
  m.set_axes(kStart);
  prepare(m, s);
  m.reset();
  MotionRequest home;
  home.kind = MotionKind::kPtp;
  home.target.kind = TargetKind::kAxis;
  home.target.v = kStart;
  home.target.has.fill(true);
  home.params = params();
  Frame a = s, b = s;
  a.x -= 300;
  int k = 0;
  for (auto _ : state) {
    if (m.pending() > 64) {
      state.PauseTiming();
      m.reset();
      m.plan(home);
      state.ResumeTiming();
    }
    if (!m.configured()) m.plan(home);
    // Arg 0: every request differs (by a micrometre): the full path check. Arg 1: the same
    // two requests again and again (a program loop): plan-cache hits.
    Frame t = (k & 1) ? a : b;
    if (state.range(0) == 0) t.y += 1e-3 * (k % 1024);
    ++k;
    benchmark::DoNotOptimize(m.plan(cp(MotionKind::kLin, t)));
  }
}
BENCHMARK(BM_PlanLin)->Arg(0)->Arg(1);

}  // namespace
