// CANopen master against the device simulator (krcell-canopen-sim, started by vcan-suite.sh)
// over a real SocketCAN interface. Real time (SteadyClock), every wait bounded by a deadline.
// Environment: KRCELL_VCAN_IF (default vcan0), KRCELL_VCAN_NODE (default 5).
#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <memory>
#include <string>

#include "krcell/canopen/co/cia401.h"
#include "krcell/canopen/co/master.h"
#include "krcell/canopen/co/sdo_error.h"
#include "krcell/canopen/io/linux/socketcan.h"
#include "krcell/canopen/sim/device.h"

namespace krcell::canopen {
namespace {

using namespace std::chrono_literals;
using Kind = MasterEvent::Kind;

std::string env(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}

struct Env {
  std::string ifname = env("KRCELL_VCAN_IF", "vcan0");
  uint8_t node = static_cast<uint8_t>(std::stoi(env("KRCELL_VCAN_NODE", "5")));
  SteadyClock clock;
  std::unique_ptr<SocketCanChannel> ch;
  std::unique_ptr<SocketCanChannel> monitor;  // a second socket sees the master's frames
  std::unique_ptr<Master> master;
  std::vector<MasterEvent> events;
  std::vector<CanFrame> seen;

  void step() {
    pollfd p{ch->native_handle(), POLLIN, 0};
    ::poll(&p, 1, 1);
    master->poll();
    CanFrame f;
    std::error_code ec;
    while (monitor->receive(f, ec)) seen.push_back(f);
  }
  template <class Pred>
  bool run_until(Pred pred, Duration limit) {
    const TimePoint end = clock.now() + limit;
    while (!pred()) {
      if (clock.now() >= end) return false;
      step();
    }
    return true;
  }
  std::size_t count(Kind k) const {
    std::size_t n = 0;
    for (const auto& e : events) n += e.kind == k && e.node == node;
    return n;
  }
  struct Sdo {
    bool done = false;
    std::error_code ec;
    std::vector<uint8_t> data;
  };
  Sdo read(uint16_t idx, uint8_t sub) {
    Sdo r;
    master->sdo_read(node, idx, sub,
                     [&r](std::error_code ec, uint16_t, uint8_t, std::span<const uint8_t> d) {
                       r = {true, ec, {d.begin(), d.end()}};
                     });
    EXPECT_TRUE(run_until([&] { return r.done; }, 3s));
    return r;
  }
  Sdo write(uint16_t idx, uint8_t sub, std::vector<uint8_t> data) {
    Sdo r;
    master->sdo_write(node, idx, sub, std::move(data),
                      [&r](std::error_code ec, uint16_t, uint8_t, std::span<const uint8_t>) {
                        r = {true, ec, {}};
                      });
    EXPECT_TRUE(run_until([&] { return r.done; }, 3s));
    return r;
  }
  std::array<uint8_t, 8> tpdo(int p) {
    std::array<uint8_t, 8> d{};
    EXPECT_TRUE(master->tpdo(node, p, d)) << "TPDO" << p + 1 << " not valid";
    return d;
  }
};

Env* g = nullptr;

class Vcan : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    g = new Env;
    g->ch = SocketCanChannel::open(g->ifname);
    g->monitor = SocketCanChannel::open(g->ifname);
    MasterConfig cfg;
    cfg.sync_period = 4ms;
    cfg.sdo_timeout = 1s;
    NodeConfig n;
    n.id = g->node;
    cia401::apply_default_mapping(n, {8, 8, 2, 2}, 255);
    n.tpdo[1].transmission = n.rpdo[1].transmission = 1;  // analog PDOs synchronous
    n.heartbeat_ms = 100;
    n.heartbeat_timeout_ms = 400;  // generous: the VM is emulated
    n.identity.vendor = 0xABC;
    n.identity.product = 0x401;
    cfg.nodes.push_back(n);
    g->master = std::make_unique<Master>(*g->ch, g->clock, cfg);
    g->master->set_event_handler([](const MasterEvent& e) {
      g->events.push_back(e);
      std::fprintf(stderr, "[event] %s\n", e.text.c_str());
    });
    g->master->start();
  }
  static void TearDownTestSuite() {
    delete g;
    g = nullptr;
  }
};

TEST_F(Vcan, BootSequence) {
  ASSERT_TRUE(g->run_until([] { return g->master->node_operational(g->node); }, 10s))
      << "node state: " << to_string(g->master->node_state(g->node));
  EXPECT_GE(g->count(Kind::node_booted), 1u);
  EXPECT_EQ(g->count(Kind::config_error), 0u);
}

TEST_F(Vcan, SdoExpeditedAndSegmented) {
  auto r = g->read(0x1018, 2);
  ASSERT_FALSE(r.ec) << r.ec.message();
  EXPECT_EQ(r.data, (std::vector<uint8_t>{0x01, 0x04, 0, 0}));
  ASSERT_FALSE(g->write(0x2000, 0, {1, 2, 3, 4}).ec);
  EXPECT_EQ(g->read(0x2000, 0).data, (std::vector<uint8_t>{1, 2, 3, 4}));
  r = g->read(0x1008, 0);
  ASSERT_FALSE(r.ec);
  EXPECT_EQ(std::string(r.data.begin(), r.data.end()), "krcell CiA 401 simulated I/O module");
  std::vector<uint8_t> blob(100);
  for (std::size_t i = 0; i < blob.size(); ++i) blob[i] = static_cast<uint8_t>(255 - i);
  ASSERT_FALSE(g->write(0x2001, 0, blob).ec);
  EXPECT_EQ(g->read(0x2001, 0).data, blob);
  EXPECT_EQ(g->read(0x3000, 0).ec, SdoErrc::no_object);
  EXPECT_EQ(g->write(0x1018, 1, {0, 0, 0, 0}).ec, SdoErrc::read_only);
}

TEST_F(Vcan, SdoBlockTransfer) {
  std::vector<uint8_t> blob(2000);
  for (std::size_t i = 0; i < blob.size(); ++i) blob[i] = static_cast<uint8_t>(i * 13 + 7);
  Env::Sdo w, r;
  g->master->sdo_write(
      g->node, 0x2001, 0, blob,
      [&w](std::error_code ec, uint16_t, uint8_t, std::span<const uint8_t>) {
        w = {true, ec, {}};
      },
      /*block=*/true);
  ASSERT_TRUE(g->run_until([&] { return w.done; }, 5s));
  ASSERT_FALSE(w.ec) << w.ec.message();
  g->master->sdo_read(
      g->node, 0x2001, 0,
      [&r](std::error_code ec, uint16_t, uint8_t, std::span<const uint8_t> d) {
        r = {true, ec, {d.begin(), d.end()}};
      },
      /*block=*/true);
  ASSERT_TRUE(g->run_until([&] { return r.done; }, 5s));
  ASSERT_FALSE(r.ec) << r.ec.message();
  EXPECT_EQ(r.data, blob);
  EXPECT_EQ(g->master->sdo_client(g->node)->block_stats().transfers, 2u);
  // Read back segmented as well: the device really holds the data.
  EXPECT_EQ(g->read(0x2001, 0).data, blob);
}

TEST_F(Vcan, PdoRoundTrip) {
  ASSERT_TRUE(g->master->set_rpdo(g->node, 0, {0x5A}));
  ASSERT_TRUE(g->master->set_rpdo(g->node, 1, {0x00, 0x20, 0x00, 0xE0}));  // 8192, -8192
  EXPECT_TRUE(g->run_until(
      [] {
        std::array<uint8_t, 8> d{}, a{};
        return g->master->tpdo(g->node, 0, d) && d[0] == 0x5A && g->master->tpdo(g->node, 1, a) &&
               a[1] == 0x20 && a[3] == 0xE0;
      },
      2s));
  // The master's frames as another socket on the bus sees them.
  bool rpdo1 = false, sync = false;
  for (const auto& f : g->seen) {
    rpdo1 = rpdo1 || (f.cob_id() == 0x200u + g->node && f.len == 1 && f.data[0] == 0x5A);
    sync = sync || (f.cob_id() == 0x080 && f.len == 0);
  }
  EXPECT_TRUE(rpdo1);
  EXPECT_TRUE(sync);
}

TEST_F(Vcan, CansendTpdoChangesTheMappedInput) {
  ASSERT_TRUE(g->master->set_rpdo(g->node, 0, {0x00}));
  ASSERT_TRUE(g->run_until(
      [] {
        std::array<uint8_t, 8> d{};
        return g->master->tpdo(g->node, 0, d) && d[0] == 0x00;
      },
      2s));
  char cmd[96];
  std::snprintf(cmd, sizeof cmd, "cansend %s %03X#C3", g->ifname.c_str(), 0x180u + g->node);
  ASSERT_EQ(std::system(cmd), 0) << cmd;
  EXPECT_TRUE(g->run_until(
      [] {
        std::array<uint8_t, 8> d{};
        return g->master->tpdo(g->node, 0, d) && d[0] == 0xC3;
      },
      2s));
}

TEST_F(Vcan, Emcy) {
  ASSERT_FALSE(g->write(sim::kControlObject, 2, {0x30, 0x81}).ec);
  ASSERT_TRUE(g->run_until([] { return g->count(Kind::emcy) >= 1; }, 2s));
  const MasterEvent* e = nullptr;
  for (const auto& ev : g->events)
    if (ev.kind == Kind::emcy) e = &ev;
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->emcy_code, 0x8130);
  EXPECT_EQ(e->error_register, 0x01);
}

TEST_F(Vcan, FloodOfMalformedFramesChangesNothing) {
  const MasterStats s0 = g->master->stats();
  const uint64_t ovfl0 = g->ch->stats().rx_overflow;
  const std::array<uint8_t, 8> di = g->tpdo(0);
  const std::size_t events0 = g->events.size();
  for (int i = 0; i < 5; ++i) ASSERT_FALSE(g->write(sim::kControlObject, 3, {200, 0}).ec);
  g->run_until([] { return false; }, 300ms);  // let the flood drain
  const MasterStats& s = g->master->stats();
  const uint64_t rejected =
      s.malformed_frames - s0.malformed_frames + s.unknown_frames - s0.unknown_frames;
  const uint64_t lost = g->ch->stats().rx_overflow - ovfl0;
  EXPECT_EQ(rejected + lost, 1000u) << "rejected " << rejected << ", overflow " << lost;
  EXPECT_GT(rejected, 0u);
  EXPECT_TRUE(g->master->node_operational(g->node));
  EXPECT_EQ(g->tpdo(0), di);
  for (std::size_t i = events0; i < g->events.size(); ++i) {
    EXPECT_TRUE(g->events[i].kind == Kind::bus_error) << g->events[i].text;  // at most overflow
  }
}

TEST_F(Vcan, HeartbeatLossAndRecovery) {
  const std::size_t booted = g->count(Kind::node_booted);
  ASSERT_FALSE(g->write(sim::kControlObject, 1, {0xE8, 0x03}).ec);  // pause 1000 ms
  ASSERT_TRUE(g->run_until([] { return g->master->node_state(g->node) == NodeState::lost; }, 2s));
  std::array<uint8_t, 8> d;
  EXPECT_FALSE(g->master->tpdo(g->node, 0, d));
  EXPECT_EQ(g->count(Kind::node_lost), 1u);
  ASSERT_TRUE(g->run_until([] { return g->master->node_operational(g->node); }, 10s))
      << to_string(g->master->node_state(g->node));
  EXPECT_EQ(g->count(Kind::node_booted), booted + 1);
  const MasterEvent* op = nullptr;
  for (const auto& ev : g->events)
    if (ev.kind == Kind::node_operational) op = &ev;
  ASSERT_NE(op, nullptr);
  EXPECT_NE(op->text.find("recovered"), std::string::npos);
}

TEST_F(Vcan, StopAndStartTheNode) {
  g->master->nmt(NmtCommand::stop, g->node);
  g->run_until([] { return false; }, 100ms);
  std::array<uint8_t, 8> d;
  EXPECT_FALSE(g->master->tpdo(g->node, 0, d));
  g->master->nmt(NmtCommand::start, g->node);
  ASSERT_TRUE(g->master->set_rpdo(g->node, 0, {0x11}));
  EXPECT_TRUE(g->run_until(
      [] {
        std::array<uint8_t, 8> x{};
        return g->master->tpdo(g->node, 0, x) && x[0] == 0x11;
      },
      2s));
}

// Error frames as the kernel delivers them: written by a raw socket with CAN_ERR_FLAG (vcan
// echoes them; a real controller generates them itself).
TEST_F(Vcan, KernelErrorFramesChangeTheBusState) {
  int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  ASSERT_GE(fd, 0);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(::if_nametoindex(g->ifname.c_str()));
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  auto send_error = [&](canid_t classes, uint8_t ctrl) {
    can_frame f{};
    f.can_id = CAN_ERR_FLAG | classes;
    f.can_dlc = CAN_ERR_DLC;
    f.data[1] = ctrl;
    return ::write(fd, &f, sizeof f) == static_cast<ssize_t>(sizeof f);
  };
  if (!send_error(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE)) {
    ::close(fd);
    GTEST_SKIP() << "this kernel does not let a raw socket send error frames";
  }
  EXPECT_TRUE(g->run_until([] { return g->master->bus_state() == BusState::passive; }, 2s));
  ASSERT_TRUE(send_error(CAN_ERR_BUSOFF, 0));
  EXPECT_TRUE(g->run_until([] { return g->master->bus_state() == BusState::bus_off; }, 2s));
  ASSERT_TRUE(send_error(CAN_ERR_RESTARTED, 0));
  EXPECT_TRUE(g->run_until([] { return g->master->bus_state() == BusState::active; }, 2s));
  EXPECT_GE(g->ch->stats().error_frames, 3u);
  ::close(fd);
}

}  // namespace
}  // namespace krcell::canopen
