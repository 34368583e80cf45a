// $DIGIN over a sim latched encoder: coherence property, sign interpretation, errors.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <set>

#include "digin/digin_channel.h"
#include "harness.h"

namespace krcell::io {
namespace {

using test::Cell;
using namespace std::chrono_literals;

std::string cell_yaml(int bits, double counts_per_s, double encoder_delay_ms, double latch_ms,
                      double release_ms, const char* code = "unsigned", bool level = true,
                      std::int64_t start = 0) {
  const std::string last = std::to_string(100 + bits - 1);
  const std::string lv = level ? "true" : "false";
  return R"(plugins:
  - name: sim
    type: sim
    owns: {in: ["1-200"], out: ["1-200"]}
    params:
      encoders:
        - {strobe: 150, inputs: "100-)" +
         last + R"(", level: )" + lv + ", latch_delay_ms: " + std::to_string(encoder_delay_ms) +
         ", counts_per_s: " + std::to_string(counts_per_s) + ", start: " + std::to_string(start) +
         R"(}
  - name: digin
    type: digin
    owns: {digin: [2], drive_out: [150]}
    params:
      channels:
        - {digin: 2, inputs: "100-)" +
         last + R"(", code: )" + code + ", strobe: 150, strobe_level: " + lv +
         ", latch_ms: " + std::to_string(latch_ms) + ", release_ms: " + std::to_string(release_ms) +
         "}\n";
}

// The encoder counter at robot time t (as the sim models it), modulo 2^bits.
std::uint64_t counter_at(RobotTime t, double counts_per_s, std::int64_t start, int bits) {
  const double ts = std::chrono::duration<double>(t).count();
  const auto c = start + static_cast<std::int64_t>(std::floor(counts_per_s * ts));
  return static_cast<std::uint64_t>(c) & ((std::uint64_t{1} << bits) - 1);
}

struct DiginRun {
  int words = 0;     // new words delivered
  int coherent = 0;  // words equal to a latched value
  bool strobe_pulsed = false;
};

// Property: every delivered $DIGIN word is a value the encoder latched, i.e. the counter at a
// strobe edge (the sim latches at the robot time of the tick whose step 6 raised the strobe),
// and not an older one than `max_age`.
DiginRun run_property(Cell& c, int ticks, int bits, double counts_per_s, std::int64_t start,
                      RobotTime max_age, bool level = true) {
  DiginRun r;
  std::uint32_t seq = 0;
  std::vector<RobotTime> edges;
  bool prev_active = false;
  const std::uint64_t mask = (std::uint64_t{1} << bits) - 1;
  for (int k = 0; k < ticks; ++k) {
    const RobotTime now = c.now;
    c.tick();
    const bool active = c.image.out(150) == level;
    if (active && !prev_active) edges.push_back(now);
    prev_active = active;
    r.strobe_pulsed = r.strobe_pulsed || active;
    const DiginWord w = c.image.digin(2);
    if (w.sequence == seq) continue;
    EXPECT_TRUE(c.image.digin_changed(2));
    seq = w.sequence;
    ++r.words;
    EXPECT_TRUE(w.valid);
    bool found = false;
    for (RobotTime ts : edges)
      found =
          found || (now - ts <= max_age &&
                    counter_at(ts, counts_per_s, start, bits) ==
                        (static_cast<std::uint64_t>(static_cast<std::uint32_t>(w.value)) & mask));
    r.coherent += found ? 1 : 0;
  }
  return r;
}

TEST(Digin, CoherentWordsFromALatchedEncoder) {
  // Seeded random configurations; the encoder counts fast so that live and torn words differ
  // from every latched value.
  std::mt19937 rng(20261212);
  for (int iter = 0; iter < 20; ++iter) {
    const int bits = 8 + static_cast<int>(rng() % 25);  // 8..32
    const double rate = 1000.0 + static_cast<double>(rng() % 200000);
    const double enc_delay = static_cast<double>(rng() % 10);          // 0..9 ms
    const double latch = enc_delay + static_cast<double>(rng() % 20);  // >= encoder delay
    const double release = static_cast<double>(rng() % 30);
    const std::int64_t start = static_cast<std::int64_t>(rng() % 100000);
    Cell c;
    c.start(cell_yaml(bits, rate, enc_delay, latch, release, "unsigned", (iter % 2) == 0, start));
    const RobotTime max_age = std::chrono::duration_cast<RobotTime>(
        std::chrono::duration<double, std::milli>(latch + release + 3 * 12.0));
    const DiginRun r = run_property(c, 300, bits, rate, start, max_age, (iter % 2) == 0);
    EXPECT_TRUE(r.strobe_pulsed);
    EXPECT_GT(r.words, 300 / (2 + static_cast<int>((latch + release) / 12.0) + 1) - 2)
        << "iter " << iter;
    EXPECT_EQ(r.coherent, r.words) << "iter " << iter << " bits " << bits << " rate " << rate
                                   << " enc_delay " << enc_delay << " latch " << latch;
  }
}

TEST(Digin, TooShortLatchTimeReadsTornWords) {
  // Negative control: the property above can fail. The encoder needs 20 ms to settle, the
  // digin waits only one tick (12 ms): words are torn mixes of two latches.
  Cell c;
  const int bits = 24;
  const double rate = 123457.0;
  c.start(cell_yaml(bits, rate, 20.0, 0.0, 0.0));
  const DiginRun r = run_property(c, 200, bits, rate, 0, 60ms);
  EXPECT_GT(r.words, 50);
  EXPECT_EQ(r.coherent, 0);  // every word is a torn mix
}

TEST(Digin, StrobeLevelAndTiming) {
  Cell c;
  c.start(cell_yaml(12, 1000.0, 0.0, 12.0, 24.0, "unsigned", false));
  // Low-active strobe: idle TRUE, pulse FALSE. Pattern with latch 12 ms, release 24 ms at 12 ms
  // ticks: active for one tick until read, then inactive for release.
  std::vector<bool> strobe;
  for (int k = 0; k < 12; ++k) {
    c.tick();
    strobe.push_back(c.image.out(150));
  }
  // tick 0: active (FALSE); tick 1: read -> released (TRUE); ticks 2..3 release; tick 3 idle ->
  // strobe again at tick 3 ... period 3 ticks.
  const std::vector<bool> expected = {false, true, true, false, true, true,
                                      false, true, true, false, true, true};
  EXPECT_EQ(strobe, expected);
}

// A static read (`N = $DIGIN2`) as the interpreter does it: request_digin() in the program
// step, wait until digin_done(). Property: the answering word is the counter at a strobe edge
// at or after the request, for every request, in both trigger modes; with `trigger: request`
// the strobe only moves on request.
struct StaticReads {
  int requests = 0, answered = 0, latched_after = 0;
  int max_wait = 0;
};
StaticReads run_static_reads(Cell& c, int reads, double rate, std::uint32_t seed) {
  std::mt19937 rng(seed);
  StaticReads r;
  RobotTime last_edge{-1};
  bool prev_active = false;
  auto tick = [&](const std::function<void(IoImage&)>& program = {}) {
    const RobotTime now = c.now;
    c.tick(program);
    const bool active = c.image.out(150);
    if (active && !prev_active) last_edge = now;
    prev_active = active;
  };
  for (int k = 0; k < reads; ++k) {
    for (unsigned idle = rng() % 4; idle > 0; --idle) tick();
    RobotTime asked{0};
    std::uint32_t ticket = 0;
    tick([&](IoImage& img) {
      asked = c.now;
      ticket = img.request_digin(2);
    });
    ++r.requests;
    int waited = 0;
    while (!c.image.digin_done(2, ticket) && waited < 20) {
      tick();
      ++waited;
    }
    if (!c.image.digin_done(2, ticket)) continue;
    ++r.answered;
    r.max_wait = std::max(r.max_wait, waited);
    const DiginWord w = c.image.digin(2);
    EXPECT_TRUE(w.valid);
    // The word came from the latest edge (the strobe is low again only after the read).
    if (last_edge >= asked &&
        static_cast<std::uint64_t>(w.value) == counter_at(last_edge, rate, 0, 16))
      ++r.latched_after;
  }
  return r;
}

TEST(Digin, StaticReadRequestIsAnsweredByAWordLatchedAfterIt) {
  const double rate = 1000.0;  // one count per ms: words from different ticks differ
  std::string yaml = cell_yaml(16, rate, 0.0, 12.0, 0.0);
  yaml.insert(yaml.rfind('}'), ", trigger: request");
  Cell c;
  c.start(yaml);
  for (int k = 0; k < 10; ++k) {
    c.tick();
    EXPECT_FALSE(c.image.out(150)) << "no request, no strobe";
  }
  EXPECT_EQ(c.image.digin(2).sequence, 0u);
  const StaticReads r = run_static_reads(c, 40, rate, 7);
  EXPECT_EQ(r.answered, r.requests);
  EXPECT_EQ(r.latched_after, r.requests);
  EXPECT_EQ(r.max_wait, 1);  // strobe in step 6 of the request tick, read one cycle later
  // Without requests the strobe rests again.
  c.tick();
  c.tick();
  EXPECT_FALSE(c.image.out(150));
}

TEST(Digin, ContinuousLatchingAnswersRequestsOnlyWithALaterLatch) {
  const double rate = 1000.0;
  Cell c;
  c.start(cell_yaml(16, rate, 0.0, 24.0, 0.0));  // a latch spans two ticks
  const StaticReads r = run_static_reads(c, 40, rate, 11);
  EXPECT_EQ(r.answered, r.requests);
  EXPECT_EQ(r.latched_after, r.requests);
  EXPECT_GE(r.max_wait, 3);  // a request during a latch waits for the next one
  // Tickets compare modulo 2^32 and bad channels give 0.
  IoImage img;
  EXPECT_EQ(img.request_digin(7), 0u);
  EXPECT_EQ(img.request_digin(1), 1u);
  EXPECT_FALSE(img.digin_done(1, 1));
  EXPECT_TRUE(img.digin_done(1, 0));
}

TEST(Digin, SignedInterpretation) {
  using plugins::digin::interpret;
  EXPECT_EQ(interpret(0x800, 12, true), -2048);
  EXPECT_EQ(interpret(0x7ff, 12, true), 2047);
  EXPECT_EQ(interpret(0xfff, 12, true), -1);
  EXPECT_EQ(interpret(0xfff, 12, false), 4095);
  EXPECT_EQ(interpret(0xffffffffu, 32, true), -1);
  EXPECT_EQ(interpret(0x1fff, 12, false), 4095);  // bits above the signal are ignored
  // Through the plugin: start at -5 on 12 bits, #SIGNED.
  Cell c;
  c.start(cell_yaml(12, 0.0, 0.0, 12.0, 0.0, "signed", true, -5));
  for (int k = 0; k < 4; ++k) c.tick();
  EXPECT_EQ(c.image.digin(2).value, -5);
  EXPECT_TRUE(c.image.digin(2).valid);
}

TEST(Digin, InvalidInputBitsGiveAnInvalidWord) {
  Cell c;
  c.start(R"(plugins:
  - {name: dev, type: test_lossy, owns: {in: ["1-8"], out: ["1-8"]},
     params: {lose_at_s: 0.1, recover_at_s: 0.2}}
  - {name: digin, type: digin, owns: {digin: [1]},
     params: {channels: [{digin: 1, inputs: "1-8"}]}}
)");
  std::vector<bool> valid;
  for (int k = 0; k < 25; ++k) {
    c.tick();
    valid.push_back(c.image.digin(1).valid);
  }
  EXPECT_TRUE(valid[5]);
  EXPECT_FALSE(valid[10]);  // t = 120 ms
  EXPECT_TRUE(valid[20]);
  int lost = 0, back = 0;
  for (const auto& m : c.drain()) {
    lost += m.number == 7159 ? 1 : 0;
    back += m.number == 7154 && m.device_view() == "$DIGIN1" ? 1 : 0;
  }
  EXPECT_EQ(lost, 1);
  EXPECT_EQ(back, 1);
}

TEST(Digin, ConfigErrors) {
  Cell c;
  auto d = c.load(R"(plugins:
  - {name: sim, type: sim, owns: {in: ["1-100"], out: ["1-100"]}}
  - name: digin
    type: digin
    owns: {digin: [1, 2], drive_out: [50]}
    params:
      channels:
        - {digin: 1, inputs: "1-33", strobe: 50}
)");
  EXPECT_TRUE(test::has_diag(d, IoError::kPluginBadParam,
                             {"plugins[1].params.channels[0].inputs", "at most 32 inputs"}))
      << test::format_all(d);
  Cell c2;
  d = c2.load(R"(plugins:
  - name: digin
    type: digin
    owns: {digin: [1, 2], drive_out: [50]}
    params:
      channels:
        - {digin: 1, inputs: "1-8", strobe: 50}
        - {digin: 2, inputs: "1-8", strobe: 50}
)");
  EXPECT_TRUE(test::has_diag(d, IoError::kPluginBadParam,
                             {"plugins[0].params.channels[1].strobe", "strobes may not share"}))
      << test::format_all(d);
  Cell c3;
  d = c3.load(R"(plugins:
  - {name: digin, type: digin, owns: {digin: [1]},
     params: {channels: [{digin: 1, inputs: "1-8", strobe: 51, code: bcd}]}}
)");
  EXPECT_TRUE(test::has_diag(d, IoError::kPluginBadParam,
                             {"plugins[0].params.channels[0].code", "'bcd' is not one of"}))
      << test::format_all(d);
  Cell c4;
  d = c4.load(R"(plugins:
  - {name: digin, type: digin, owns: {digin: [1]},
     params: {channels: [{digin: 1, inputs: "1-8", trigger: request}]}}
)");
  EXPECT_TRUE(test::has_diag(d, IoError::kPluginBadParam,
                             {"plugins[0].params.channels[0].trigger", "needs a strobe"}))
      << test::format_all(d);
}

}  // namespace
}  // namespace krcell::io
