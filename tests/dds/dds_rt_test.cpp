// Proves the tick side of the bridge is real-time safe: while the controller thread calls
// publish*() and poll_commands() (with commands arriving from DDS and executing), it performs no
// heap allocation and takes no mutex. operator new and pthread_mutex_lock are interposed in this
// binary and count calls made while the calling thread is "watched".
#include <dlfcn.h>
#include <gtest/gtest.h>
#include <pthread.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <memory>
#include <new>
#include <thread>

#include "bridge.h"
#include "client.h"

#if defined(__SANITIZE_ADDRESS__)
// AddressSanitizer owns operator new and flags malloc/free pairs behind it: no interposition.
TEST(DdsRealtime, SkippedUnderAddressSanitizer) {
  GTEST_SKIP() << "not with -fsanitize=address";
}
#else
namespace {
thread_local bool t_watch = false;
std::atomic<long> g_allocs{0};
std::atomic<long> g_locks{0};
}  // namespace

// Replacement allocation functions: new is malloc, delete is free (GCC cannot see that they pair).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (t_watch) g_allocs.fetch_add(1);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  return operator new(n);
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
#pragma GCC diagnostic pop

extern "C" int pthread_mutex_lock(pthread_mutex_t* m) {
  using Fn = int (*)(pthread_mutex_t*);
  static Fn real = reinterpret_cast<Fn>(dlsym(RTLD_NEXT, "pthread_mutex_lock"));
  if (t_watch) g_locks.fetch_add(1);
  return real(m);
}

using namespace krcell::dds;
namespace m = krcell::msg;

namespace {

class Handler : public CommandHandler {
 public:
  double override_percent = 100;
  int calls = 0;
  CommandResult ok() {
    ++calls;
    return {Result::Ok, Text("ok")};
  }
  CommandResult select_program(std::string_view) override { return ok(); }
  CommandResult start() override { return ok(); }
  CommandResult stop() override { return ok(); }
  CommandResult reset() override { return ok(); }
  CommandResult cancel() override { return ok(); }
  CommandResult set_override(double p) override {
    override_percent = p;
    return ok();
  }
  CommandResult acknowledge(std::uint32_t) override { return ok(); }
  CommandResult block_selection(std::string_view, std::int32_t) override { return ok(); }
  CommandResult write_variable(std::string_view, std::string_view) override { return ok(); }
  CommandResult set_sim_input(std::uint32_t, bool) override { return ok(); }
  CommandResult calibrate_base(std::int32_t) override { return ok(); }
};

}  // namespace

TEST(DdsRealtime, TickSideNeitherAllocatesNorLocks) {
  BridgeConfig cfg;
  cfg.cell = "rt";
  cfg.robot = "robot";
  cfg.participant.domain_id = 231;
  cfg.participant.localhost_only = true;
  Bridge bridge(cfg);
  ParticipantOptions po;
  po.domain_id = 231;
  po.localhost_only = true;
  auto* participant = create_participant(po);
  auto client_ptr = std::make_unique<CellClient>(participant, "rt", "robot", "rt-test", true);
  CellClient& client = *client_ptr;

  Handler handler;
  CellSnapshot s;
  s.mode = Mode::EX;
  IoSnapshot io;
  MessageList messages;
  messages.count = 1;
  messages.entries[0].text = "hello";
  DatalistChange change;
  change.variable = "COUNTER";

  std::atomic<bool> stop{false}, go{false};
  std::atomic<int> ok_replies{0};
  const int kCommands = 20;
  std::thread commander([&] {
    // One command during the warm-up (first use of every path), the rest while watched.
    if (const auto r = client.command(make_request(m::CMD_STOP), std::chrono::seconds(10));
        r && r->code() == m::RESULT_OK)
      ok_replies.fetch_add(1);
    while (!go.load() && !stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    for (int i = 1; i < kCommands && !stop.load(); ++i) {
      const auto r =
          client.command(make_request(m::CMD_SET_OVERRIDE, {}, 10.0 + i), std::chrono::seconds(10));
      if (r && r->code() == m::RESULT_OK) ok_replies.fetch_add(1);
    }
  });
  // The controller tick: 1 ms period, watched after a warm-up of 100 ticks.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  int ticks = 0;
  while ((handler.calls < kCommands || ticks < 300) &&
         std::chrono::steady_clock::now() < deadline) {
    if (ticks >= 100 && handler.calls >= 1) go.store(true);
    t_watch = go.load();  // after the warm-up and the first command
    ++s.seq;
    bridge.poll_commands(handler);
    bridge.publish(s, io);
    if (ticks % 10 == 0) bridge.publish_messages(messages);
    if (ticks % 50 == 0) bridge.publish_datalist_change(change);
    t_watch = false;
    ++ticks;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));  // the IPO period
  }
  // Let the last reply go out, then stop.
  for (int i = 0; i < 5000 && ok_replies.load() < handler.calls; ++i) {
    bridge.poll_commands(handler);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  stop.store(true);
  commander.join();
  EXPECT_EQ(handler.calls, kCommands);
  EXPECT_EQ(ok_replies.load(), kCommands);
  EXPECT_DOUBLE_EQ(handler.override_percent, 10.0 + kCommands - 1);
  EXPECT_GT(ticks, 100);
  EXPECT_EQ(g_allocs.load(), 0) << "heap allocations on the tick side";
  EXPECT_EQ(g_locks.load(), 0) << "mutex locks on the tick side";
  client_ptr.reset();
  delete_participant(participant);
}

// The interposition works (otherwise the test above could not fail).
TEST(DdsRealtime, InterpositionCountsWhenWatched) {
  const long a0 = g_allocs.load(), l0 = g_locks.load();
  t_watch = true;
  auto* p = new int(3);
  asm volatile("" : : "r"(p) : "memory");  // keep the allocation (new/delete pairs may be elided)
  pthread_mutex_t mx = PTHREAD_MUTEX_INITIALIZER;
  pthread_mutex_lock(&mx);
  pthread_mutex_unlock(&mx);
  t_watch = false;
  delete p;
  EXPECT_EQ(g_allocs.load() - a0, 1);
  EXPECT_EQ(g_locks.load() - l0, 1);
}
#endif  // __SANITIZE_ADDRESS__
