// The canopen and digin plugins through the production loader (io::PluginHost, dlopen) on a
// real SocketCAN interface, against two krcell-canopen-sim processes started by vcan-suite.sh:
//   node 6: strobe-latched encoder (transparent latch: while the strobe is low its inputs show
//           the running count), 16 inputs, strobe = output bit 7, every latch appended to
//           $KRCELL_VCAN_LATCH_LOG;
//   node 7: 8 inputs looped back from 8 outputs, event-driven PDOs.
// The controller tick runs in real time (12 ms, steady clock); every wait is bounded.
#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <set>
#include <thread>

#include "io/cell_config.h"
#include "io/errors.h"
#include "io/host.h"

namespace krcell::io {
namespace {

using namespace std::chrono_literals;

std::string env(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}

const std::string kIf = env("KRCELL_VCAN_IF", "vcan0");

std::string cell_yaml() {
  return R"(
plugins:
  - name: can
    type: canopen
    owns:
      in: ["1-32"]
      out: [{range: "1-8", safe: off}, {range: "9-16", safe: on}]
    params:
      interface: )" +
         kIf + R"(
      sync_period_ms: 4
      nodes:
        - {id: 6, name: encoder, in: {first: 1, count: 16}, out: {first: 1, count: 8},
           heartbeat_ms: 100, heartbeat_timeout_ms: 400, identity: {vendor: 0xABC}}
        - {id: 7, name: io, transmission: event, in: {first: 17, count: 8},
           out: {first: 9, count: 8}, heartbeat_ms: 100, heartbeat_timeout_ms: 400}
  - name: digin
    type: digin
    owns: {digin: [2, 3], drive_out: [8]}
    params:
      channels:
        - {digin: 2, inputs: "1-16", strobe: 8, latch_ms: 250, release_ms: 48}
        - {digin: 3, inputs: "1-16"}    # no strobe: a negative control
)";
}

struct Controller {
  PluginHost host{HostOptions{{build_plugin_dir()}, IoSize::k1024, 12ms, 1024}};
  IoImage img;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point next = t0;
  std::vector<IoMessage> msgs;

  RobotTime now() const { return std::chrono::steady_clock::now() - t0; }
  void tick(const std::function<void(IoImage&)>& program = {}) {
    next += 12ms;
    const auto wall = std::chrono::steady_clock::now();
    if (next < wall) next = wall;         // late (a slow test step): skip, do not catch up
    std::this_thread::sleep_until(next);  // the real-time clock of the controller
    const RobotTime t = now();
    host.exchange_inputs(t, img);
    if (program) program(img);
    host.exchange_outputs(t, img);
    IoMessage m;
    while (host.messages().try_pop(m)) {
      std::fprintf(stderr, "[msg %u] %s %s: %s (code 0x%X)\n", m.number, m.source.data(),
                   m.device.data(), m.text.data(), m.code);
      msgs.push_back(m);
    }
  }
  template <class Pred>
  bool run_until(Pred pred, std::chrono::milliseconds limit,
                 const std::function<void(IoImage&)>& program = {}) {
    const auto end = std::chrono::steady_clock::now() + limit;
    while (!pred()) {
      if (std::chrono::steady_clock::now() >= end) return false;
      tick(program);
    }
    return true;
  }
  std::size_t count(IoError e) const {
    std::size_t n = 0;
    for (const auto& m : msgs) n += m.number == number(e);
    return n;
  }
};

Controller* g = nullptr;

class PluginVcan : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    g = new Controller;
    CellPluginConfig cfg;
    auto d = parse_plugins_section(YAML::Load(cell_yaml()), "vcan.yaml", IoSize::k1024, cfg);
    if (d.empty()) d = g->host.load(cfg);
    if (d.empty()) d = g->host.activate();
    for (const auto& x : d) ADD_FAILURE() << x.format();
  }
  static void TearDownTestSuite() {
    g->host.deactivate();
    g->host.shutdown();
    delete g;
    g = nullptr;
  }
};

TEST_F(PluginVcan, BothNodesBootAndTheirInputsBecomeValid) {
  ASSERT_EQ(g->host.size(), 2u);
  EXPECT_TRUE(g->run_until([] { return g->img.in_valid(1) && g->img.in_valid(17); }, 10000ms))
      << g->host.health(0).devices[0].last_error;
  EXPECT_TRUE(g->img.out_valid(1));
  EXPECT_TRUE(g->img.out_valid(9));
  EXPECT_TRUE(g->host.status().all_ok() || g->host.status().degraded > 0);
}

TEST_F(PluginVcan, OutputsReachTheDeviceAndComeBackAsInputs) {
  const std::uint64_t pattern = 0x5A;
  auto program = [&](IoImage& img) { img.set_out_bits(9, 8, pattern); };
  EXPECT_TRUE(g->run_until([&] { return g->img.in_bits(17, 8) == pattern; }, 3000ms, program));
  EXPECT_TRUE(g->img.in_valid(17));
}

TEST_F(PluginVcan, TpdoSentWithCansendChangesTheMappedInputs) {
  char cmd[96];
  std::snprintf(cmd, sizeof cmd, "cansend %s 187#C3", kIf.c_str());
  ASSERT_EQ(std::system(cmd), 0) << cmd;
  // Node 7 sends its TPDO only when its inputs change, so the frame from cansend stays.
  EXPECT_TRUE(g->run_until([] { return g->img.in_bits(17, 8) == 0xC3; }, 2000ms));
}

// Every $DIGIN2 word is a count the encoder latched (the latch log of the simulator), and words
// keep coming while the encoder counts; $DIGIN3, read without the strobe protocol, shows
// running counts that were never latched (so the check can fail).
TEST_F(PluginVcan, DiginDeliversOnlyLatchedEncoderValues) {
  ASSERT_TRUE(g->run_until([] { return g->img.digin(2).valid; }, 5000ms));
  std::vector<std::int32_t> words, unstrobed;
  std::uint32_t seq = g->img.digin(2).sequence, seq3 = g->img.digin(3).sequence;
  std::uint32_t ticket = 0;
  int requests = 0, answered = 0;
  for (int k = 0; k < 500; ++k) {  // 6 s
    g->tick([&](IoImage& img) {
      if (ticket == 0 || img.digin_done(2, ticket)) {
        answered += ticket != 0 ? 1 : 0;
        ticket = img.request_digin(2);  // static reads back to back
        ++requests;
      }
    });
    const DiginWord w = g->img.digin(2);
    if (w.sequence != seq) {
      seq = w.sequence;
      EXPECT_TRUE(w.valid);
      words.push_back(w.value);
    }
    const DiginWord w3 = g->img.digin(3);
    if (w3.sequence != seq3) {
      seq3 = w3.sequence;
      unstrobed.push_back(w3.value);
    }
  }
  std::this_thread::sleep_for(100ms);  // the simulator flushes each line; let the last land
  const std::string log = env("KRCELL_VCAN_LATCH_LOG", "");
  ASSERT_FALSE(log.empty()) << "KRCELL_VCAN_LATCH_LOG not set";
  std::set<std::int64_t> latched;
  std::ifstream f(log);
  for (long long v; f >> v;) latched.insert(v);
  ASSERT_GT(latched.size(), 10u);
  // latch_ms covers the device's latch time plus the bus delay, generously: the VM is
  // emulated (TCG) on a shared machine, where the strobe RPDO was seen to take > 120 ms;
  // a word every ~25 ticks.
  EXPECT_GE(words.size(), 12u);
  int not_latched = 0, repeated = 0;
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (!latched.count(words[i])) {
      ++not_latched;
      std::fprintf(stderr, "word %zu = %d was never latched\n", i, words[i]);
    }
    if (i > 0) {
      // Never an older latch. The same one again happens when the emulated VM stalls the bus
      // thread through a whole strobe-low phase, so the device sees no new edge: counted.
      EXPECT_GE(words[i], words[i - 1]) << "a word from an older latch";
      repeated += words[i] == words[i - 1] ? 1 : 0;
    }
  }
  EXPECT_EQ(not_latched, 0) << words.size() << " words, " << latched.size() << " latches";
  EXPECT_LE(repeated * 5, static_cast<int>(words.size())) << repeated << " words repeated";
  std::fprintf(stderr, "DIGIN: %zu words, %zu latches, %d repeated, %zu unstrobed reads\n",
               words.size(), latched.size(), repeated, unstrobed.size());
  int unstrobed_not_latched = 0;
  for (std::int32_t v : unstrobed) unstrobed_not_latched += latched.count(v) ? 0 : 1;
  EXPECT_GT(unstrobed_not_latched, static_cast<int>(unstrobed.size()) / 4)
      << "the negative control read latched values only: the check could not fail";
  EXPECT_GE(answered, 12);
  EXPECT_GE(requests, answered);
}

// Bus-off reported by the controller (an error frame; vcan echoes it to every socket): both
// nodes lost at once with 7160 and 7151, inputs invalid, outputs handed their safe state; after
// the restart frame the nodes are reset, reconfigured and back (7162, 7154) on their own.
TEST_F(PluginVcan, BusOffAndAutomaticRecovery) {
  ASSERT_TRUE(g->run_until([] { return g->img.in_valid(1) && g->img.in_valid(17); }, 5000ms));
  int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  ASSERT_GE(fd, 0);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(::if_nametoindex(kIf.c_str()));
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  auto send_error = [&](canid_t classes) {
    can_frame fr{};
    fr.can_id = CAN_ERR_FLAG | classes;
    fr.can_dlc = CAN_ERR_DLC;
    return ::write(fd, &fr, sizeof fr) == static_cast<ssize_t>(sizeof fr);
  };
  const std::size_t lost0 = g->count(IoError::kDeviceLost);
  const std::size_t back0 = g->count(IoError::kDeviceRecovered);
  if (!send_error(CAN_ERR_BUSOFF)) {
    ::close(fd);
    GTEST_SKIP() << "this kernel does not let a raw socket send error frames";
  }
  EXPECT_TRUE(g->run_until([] { return g->count(IoError::kBusOff) == 1; }, 2000ms));
  EXPECT_TRUE(g->run_until([&] { return g->count(IoError::kDeviceLost) == lost0 + 2; }, 1000ms));
  // The messages come from the bus thread; the image follows at the plugin's next exchange
  // (one or more ticks later on a loaded machine): wait for it, bounded.
  EXPECT_TRUE(g->run_until(
      [] { return !g->img.in_valid(1) && !g->img.in_valid(17) && !g->img.out_valid(9); }, 1000ms));
  EXPECT_EQ(g->host.health(0).devices.back().state, DeviceState::kLost);  // "bus vcan0"
  g->run_until([] { return false; }, 300ms);  // stays down while bus-off
  EXPECT_FALSE(g->img.in_valid(1));
  ASSERT_TRUE(send_error(CAN_ERR_RESTARTED));
  EXPECT_TRUE(g->run_until(
      [&] {
        return g->count(IoError::kDeviceRecovered) >= back0 + 2 && g->img.in_valid(1) &&
               g->img.in_valid(17);
      },
      10000ms));
  EXPECT_EQ(g->count(IoError::kBusActive), 1u);
  EXPECT_TRUE(g->img.out_valid(9));
  EXPECT_EQ(g->host.health(0).devices.back().state, DeviceState::kOk);
  ::close(fd);
}

}  // namespace
}  // namespace krcell::io
