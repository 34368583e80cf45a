// The tick path allocates nothing: operator new is counted on the tick thread while the host
// exchanges the image with sim, digin and test plugins loaded from their shared objects.
// (A separate binary: it replaces the global operator new.)
#include <gtest/gtest.h>

#include <cstdlib>
#include <new>

#include "harness.h"

namespace {
thread_local bool g_counting = false;
thread_local std::size_t g_allocations = 0;
int* volatile g_escape = nullptr;
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

namespace krcell::io {
namespace {

TEST(RealTime, ExchangeAllocatesNothing) {
  test::Cell c;
  c.start(R"(plugins:
  - name: sim
    type: sim
    owns: {in: ["1-1024"], out: ["1-1024"], anin: ["1-32"], anout: ["1-32"]}
    params:
      loopback: [{from_out: "1-100", to_in: "101-200", delay_ms: 36}]
      analog_loopback: [{from_anout: 1, to_anin: 9}]
      script: [{t: 0.5, in: 300, value: true}, {t: 1.0, anin: 10, value: 0.5}]
      generators:
        - {anin: 1, kind: sine, amplitude: 0.5, frequency_hz: 1}
        - {anin: 2, kind: noise, amplitude: 0.1, seed: 3}
      encoders: [{strobe: 1000, inputs: "900-931", latch_delay_ms: 2, counts_per_s: 5000}]
  - name: digin
    type: digin
    owns: {digin: [1], drive_out: [1000]}
    params: {channels: [{digin: 1, inputs: "900-931", strobe: 1000, latch_ms: 12}]}
)");
  // Check the counter works at all (a test that cannot fail is a defect).
  g_counting = true;
  g_escape = new int(5);  // stored in a volatile global so it cannot be elided
  g_counting = false;
  delete g_escape;
  ASSERT_EQ(g_allocations, 1u);
  g_allocations = 0;

  for (int k = 0; k < 10; ++k) c.tick();  // warm-up
  std::size_t ok = 0, served = 0;
  std::uint32_t ticket = 0;
  int k = 0;
  const std::function<void(IoImage&)> program = [&](IoImage& img) {  // built once (allocates)
    img.set_out(1 + k % 100, (k & 1) != 0);
    img.set_anout(1, static_cast<float>(k % 10) / 10.0f);
    if (k % 10 == 0) ticket = img.request_digin(1);  // static reads
    served += img.digin_done(1, ticket) ? 1 : 0;
  };
  g_counting = true;
  for (k = 0; k < 2000; ++k) {
    c.tick(program);
    // What the controller reads every tick: status and messages.
    ok += c.host.status().all_ok() ? 1 : 0;
    ok += c.host.status(1).faulted ? 0 : 1;
    ok += c.host.digin_available(1) ? 1 : 0;
    IoMessage m;
    while (c.host.messages().try_pop(m)) {
    }
  }
  g_counting = false;
  EXPECT_EQ(g_allocations, 0u);
  EXPECT_EQ(ok, 3u * 2000);
  EXPECT_GT(served, 1000u);
  EXPECT_GT(c.image.digin(1).sequence, 500u);
  EXPECT_TRUE(c.image.in(300));
}

}  // namespace
}  // namespace krcell::io
