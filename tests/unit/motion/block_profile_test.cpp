#include "motion/block_profile.h"

#include <gtest/gtest.h>

#include <random>

#include "test_support.h"

namespace krcell::motion {
namespace {

// Monotone s from 0 to 1, velocity within the cruise limit, acceleration within the limits,
// continuous velocity; truncate() ends at s = 1 at rest with the overlap it reports.
TEST(BlockProfileProperty, RandomProfiles) {
  std::mt19937_64 rng(testing::env_seed() + 77);
  std::uniform_real_distribution<double> lv(0.05, 5), la(0.05, 20), u(0, 1);
  for (int n = 0; n < 2000; ++n) {
    const double v = lv(rng), a = la(rng), ad = la(rng);
    double l0 = 0, a0 = 0;
    if (n % 2) {
      l0 = u(rng) * 1.0 / v;
      a0 = u(rng) * v / std::max(l0, 1e-9);
    }
    BlockProfile p = BlockProfile::build(a0, l0, a, v, ad);
    const double vlim = std::max(v, a0 * l0);
    ASSERT_GT(p.duration(), 0);
    double s_prev = 0, v_prev = 0;
    const int steps = 400;
    for (int k = 1; k <= steps; ++k) {
      const double t = p.duration() * k / steps;
      double s, vv;
      p.eval(t, s, vv);
      ASSERT_GE(s, s_prev - 1e-12);
      ASSERT_LE(vv, vlim * (1 + 1e-9));
      const double acc = (vv - v_prev) / (p.duration() / steps);
      ASSERT_LE(std::abs(acc), std::max({a, ad, a0}) * (1 + 1e-6) + 1e-9) << n << " " << k;
      s_prev = s;
      v_prev = vv;
    }
    ASSERT_DOUBLE_EQ(p.position(p.duration()), 1.0);
    // Truncation at a random time after the middle.
    const double tb = p.time_at(0.5 + 0.4 * u(rng));
    double sb, vb;
    p.eval(tb, sb, vb);
    const double l = p.truncate(tb);
    ASSERT_GT(l, 0);
    ASSERT_NEAR(l, 2 * (1 - sb) / vb, 1e-9 * l);
    ASSERT_NEAR(p.duration(), tb + l, 1e-12);
    double s_end, v_end;
    p.eval(tb + l * (1 - 1e-12), s_end, v_end);
    ASSERT_NEAR(s_end, 1.0, 1e-9);
    ASSERT_NEAR(v_end, 0.0, 1e-6 * vb);
  }
}

TEST(BlockProfile, ZeroLength) {
  const BlockProfile p = BlockProfile::build(0, 0, 1, 1, 1, true);
  EXPECT_EQ(p.duration(), 0);
  EXPECT_EQ(p.position(0.5), 1);
}

TEST(BlockProfile, SymmetricTrapezoid) {
  const BlockProfile p = BlockProfile::build(0, 0, 2, 1, 2);
  // accelerate 0.5 s (s = 0.25), cruise 0.5 s, decelerate 0.5 s.
  EXPECT_NEAR(p.duration(), 1.5, 1e-12);
  EXPECT_NEAR(p.position(0.75), 0.5, 1e-12);
  EXPECT_NEAR(p.time_at(0.5), 0.75, 1e-9);
  EXPECT_NEAR(p.peak_velocity(), 1, 1e-12);
}

}  // namespace
}  // namespace krcell::motion
