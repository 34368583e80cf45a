// The sim plugin through the production loader, on virtual time.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "harness.h"
#include "sim/encoder_model.h"
#include "sim/generators.h"

namespace krcell::io {
namespace {

using test::Cell;
using namespace std::chrono_literals;

TEST(SimPlugin, LoopbackDelayOnRobotTime) {
  for (int delay_ms : {0, 12, 24, 30, 100}) {
    Cell c;
    c.start(R"(plugins:
  - name: sim
    type: sim
    owns: {in: ["1-200"], out: ["1-200"]}
    params:
      loopback: [{from_out: "1-70", to_in: "101-170", delay_ms: )" +
            std::to_string(delay_ms) + "}]\n");
    // The program sets $OUT[1] and $OUT[70] at tick 3 (t = 36 ms).
    int first_seen = -1;
    for (int k = 0; k < 30; ++k) {
      c.tick([&](IoImage& img) {
        if (k == 3) {
          img.set_out(1, true);
          img.set_out(70, true);
        }
      });
      if (first_seen < 0 && c.image.in(101)) {
        first_seen = k;
        EXPECT_TRUE(c.image.in(170)) << "a range moves as a whole (word boundary at 64)";
        EXPECT_FALSE(c.image.in(102));
      }
    }
    // Visible at the first tick whose time is >= 36 ms + delay, and never before the next tick.
    const int expected = std::max(4, static_cast<int>(std::ceil((36.0 + delay_ms) / 12.0)));
    EXPECT_EQ(first_seen, expected) << "delay_ms=" << delay_ms;
  }
}

TEST(SimPlugin, LoopbackWithoutDelayShowsNextTick) {
  Cell c;
  c.start(R"(plugins:
  - {name: sim, type: sim, owns: {in: ["1-8"], out: ["1-8"]},
     params: {loopback: [{from_out: "1-4", to_in: "5-8"}]}})");
  c.tick([](IoImage& img) { img.set_out(2, true); });
  EXPECT_FALSE(c.image.in(6));  // not in the same tick
  c.tick();
  EXPECT_TRUE(c.image.in(6));
  EXPECT_FALSE(c.image.in(5));
}

TEST(SimPlugin, DemoCellRuns) {
  // configs/cells/demo.yaml through the production loader, 6 s of robot time.
#ifdef KRCELL_IO_NO_VISION
  GTEST_SKIP() << "the demo cell names the vision plugin, not built (KRCELL_WITH_VISION=OFF)";
#endif
  Cell c;
  c.cfg = load_cell_plugins(std::string(KRCELL_IO_SOURCE_DIR) + "/configs/cells/demo.yaml",
                            IoSize::k1024);
  auto d = c.host.load(c.cfg);
  ASSERT_TRUE(d.empty()) << test::format_all(d);
  ASSERT_TRUE(c.host.activate().empty());
  std::uint32_t words = 0, last_seq = 0;
  int last_out_tick = -1, echoed_tick = -1;
  for (int k = 0; k < 500; ++k) {
    const RobotTime t = c.now;
    c.tick([&](IoImage& img) {
      if (k == 100) {
        img.set_out(1, true);
        last_out_tick = k;
      }
    });
    EXPECT_EQ(c.image.in(1), t >= 1000ms && t < 5000ms) << t.count();
    if (echoed_tick < 0 && c.image.in(17)) echoed_tick = k;
    const DiginWord w = c.image.digin(3);
    if (w.sequence != last_seq) {
      last_seq = w.sequence;
      ++words;
      EXPECT_TRUE(w.valid);
      EXPECT_GE(w.value, 0);
      EXPECT_LE(w.value, 4095);
    }
    EXPECT_FLOAT_EQ(c.image.anin(4), 0.25f);
  }
  EXPECT_EQ(echoed_tick, last_out_tick + 2);  // delay_ms 24 = two IPO cycles
  EXPECT_GT(words, 200u);                     // one word every second tick
  for (std::size_t i = 0; i < c.host.size(); ++i)
    EXPECT_EQ(c.host.health(i).state, LifecycleState::kActive);
}

TEST(SimPlugin, ScriptedInputsOverRobotTime) {
  Cell c;
  c.start(R"(plugins:
  - name: sim
    type: sim
    owns: {in: ["1-16"], anin: ["1-2"]}
    params:
      script:
        - {t: 0.100, in: 3, value: true}
        - {t: 0.050, anin: 2, value: -0.5}
        - {t: 0.200, index: 3, value: false}
)");
  for (int k = 0; k < 25; ++k) {
    c.tick();
    const RobotTime t = c.now - c.cycle;
    EXPECT_EQ(c.image.in(3), t >= 100ms && t < 200ms) << t.count();
    EXPECT_FLOAT_EQ(c.image.anin(2), t >= 50ms ? -0.5f : 0.0f);
    if (t >= 100ms && t < 112ms) {
      EXPECT_TRUE(c.image.in_rose(3));
    }
  }
}

TEST(SimPlugin, TwoDriversForOneInputAreRefused) {
  Cell c;
  auto d = c.load(R"(plugins:
  - name: sim
    type: sim
    owns: {in: ["1-16"], out: ["1-16"]}
    params:
      loopback: [{from_out: "1-4", to_in: "5-8"}]
      script: [{t: 1, in: 6, value: true}]
)");
  EXPECT_TRUE(
      test::has_diag(d, IoError::kPluginBadParam,
                     {"plugins[0].params.script[0].in", "$IN[6] is already driven by loopback[0]"}))
      << test::format_all(d);
}

TEST(SimPlugin, GeneratorsFollowTheirFormulas) {
  Cell c(IoSize::k1024, 4ms);
  c.start(R"(plugins:
  - name: sim
    type: sim
    owns: {anin: ["1-5"]}
    params:
      generators:
        - {anin: 1, kind: constant, value: 0.25}
        - {anin: 2, kind: sine, amplitude: 0.5, frequency_hz: 2, offset: 0.1, phase_deg: 90}
        - {anin: 3, kind: ramp, from: -1, to: 1, start_s: 0.1, duration_s: 0.4}
        - {anin: 4, kind: ramp, from: 0, to: 0.5, duration_s: 0.2, repeat: true}
        - {anin: 5, kind: sine, amplitude: 2, frequency_hz: 1}
)");
  double sum = 0, sumsq = 0;
  for (int k = 0; k < 500; ++k) {
    c.tick();
    const double t = std::chrono::duration<double>(c.now - c.cycle).count();
    EXPECT_FLOAT_EQ(c.image.anin(1), 0.25f);
    const double sine = 0.1 + 0.5 * std::sin(2 * std::numbers::pi * 2 * t + std::numbers::pi / 2);
    EXPECT_NEAR(c.image.anin(2), sine, 1e-6) << t;
    const double ramp = t < 0.1 ? -1.0 : (t > 0.5 ? 1.0 : -1.0 + 2.0 * (t - 0.1) / 0.4);
    EXPECT_NEAR(c.image.anin(3), ramp, 1e-5) << t;
    const double u = t / 0.2 - std::floor(t / 0.2);
    EXPECT_NEAR(c.image.anin(4), 0.5 * u, 1e-5) << t;
    EXPECT_LE(std::abs(c.image.anin(5)), 1.0f);  // clamped
    EXPECT_TRUE(c.image.anin_valid(5));
    sum += c.image.anin(2);
    sumsq += c.image.anin(2) * c.image.anin(2);
  }
  EXPECT_NEAR(sum / 500, 0.1, 0.01);  // 4 full periods: mean is the offset
}

TEST(SimGenerators, NoiseIsDeterministicBoundedAndSeeded) {
  plugins::sim::Generator g;
  g.kind = plugins::sim::Generator::Kind::kNoise;
  g.amplitude = 0.2;
  g.value = 0.3;
  g.seed = 11;
  plugins::sim::Generator h = g;
  h.seed = 12;
  double sum = 0;
  int differ = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const RobotTime t = std::chrono::milliseconds(4 * k);
    const float v = plugins::sim::evaluate(g, t);
    ASSERT_EQ(v, plugins::sim::evaluate(g, t));  // a function of (seed, time)
    ASSERT_GE(v, 0.1f - 1e-6f);
    ASSERT_LE(v, 0.5f + 1e-6f);
    sum += v;
    differ += v != plugins::sim::evaluate(h, t) ? 1 : 0;
  }
  EXPECT_NEAR(sum / n, 0.3, 0.005);  // uniform: mean = offset, sd of mean ~ 0.0008
  EXPECT_GT(differ, n * 99 / 100);
}

TEST(SimPlugin, SimulatedDeviceLoss) {
  Cell c;
  c.start(R"(plugins:
  - name: sim
    type: sim
    owns: {in: ["1-16"], out: [{range: "1-8", safe: on}], anin: ["1-2"]}
    params:
      loopback: [{from_out: "1-8", to_in: "1-8"}]
      faults: [{from_s: 0.120, to_s: 0.240, in: "1-4", out: "1-8", anin: "2"}]
)");
  for (int k = 0; k < 30; ++k) {
    const RobotTime t = c.now;
    c.tick();  // the program leaves $OUT[1..8] FALSE
    const bool lost = t >= 120ms && t < 240ms;
    const bool lost_before = t - c.cycle >= 120ms && t - c.cycle < 240ms;
    EXPECT_EQ(c.image.in_valid(4), !lost) << t.count();
    EXPECT_TRUE(c.image.in_valid(5));
    EXPECT_EQ(c.image.anin_valid(2), !lost);
    EXPECT_TRUE(c.image.anin_valid(1));
    if (k > 0) {
      EXPECT_EQ(c.image.in(1), lost_before) << "safe state 'on' reaches the loopback";
    }
  }
  auto msgs = c.drain();
  ASSERT_EQ(msgs.size(), 2u);
  EXPECT_EQ(msgs[0].number, 7151);
  EXPECT_EQ(msgs[0].time, 120ms);
  EXPECT_EQ(msgs[0].device_view(), "faults[0]");
  EXPECT_EQ(msgs[1].number, 7154);
  EXPECT_EQ(msgs[1].time, 240ms);
}

TEST(SimPlugin, AnalogLoopback) {
  Cell c;
  c.start(R"(plugins:
  - {name: sim, type: sim, owns: {anin: ["1-2"], anout: ["1-2"]},
     params: {analog_loopback: [{from_anout: 2, to_anin: 1, delay_ms: 12}]}})");
  c.tick([](IoImage& img) { img.set_anout(2, -0.75f); });  // t = 0
  EXPECT_FLOAT_EQ(c.image.anin(1), 0.0f);
  c.tick();  // t = 12: due at 12
  EXPECT_FLOAT_EQ(c.image.anin(1), -0.75f);
}

TEST(SimEncoderModel, TornWhileLatchingThenStable) {
  plugins::sim::EncoderConfig cfg;
  cfg.strobe = 1;
  cfg.first_in = 1;
  cfg.bits = 12;
  cfg.latch_delay = 5ms;
  cfg.counts_per_s = 1000;
  plugins::sim::LatchedEncoder e(cfg);
  EXPECT_EQ(e.inputs(100ms), 100u);  // transparent
  e.on_strobe(200ms, true);
  EXPECT_EQ(e.latched(), 200u);
  const std::uint64_t torn = e.inputs(202ms);
  EXPECT_NE(torn, 200u);  // high 6 bits frozen (200), low 6 bits still running (202)
  EXPECT_EQ(torn, (200u & ~63u) | (202u & 63u));
  EXPECT_EQ(e.inputs(205ms), 200u);
  EXPECT_EQ(e.inputs(300ms), 200u);  // held while the strobe is active
  e.on_strobe(300ms, false);
  EXPECT_EQ(e.inputs(312ms), 312u);
  EXPECT_EQ(e.counter(std::chrono::seconds(5)), 5000u & 4095u);  // wraps at 12 bits
}

}  // namespace
}  // namespace krcell::io
