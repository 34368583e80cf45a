// 10 simulated CiA 401 nodes with 4 TPDOs + 4 RPDOs each, synchronous at a 4 ms SYNC, for
// 60 s of robot time over a real SocketCAN interface (vcan0): the master and every device have
// their own CAN_RAW socket (the devices with kernel receive filters), all in this process on
// one virtual clock. Each 4 ms step: advance the clock, poll until the bus is quiet, then check
// that every TPDO produced exactly one new sample and that the values looped through the
// devices arrive in sequence (no lost, duplicated or reordered frame). Label vcan-long.
// Environment: KRCELL_VCAN_IF (default vcan0), KRCELL_VCAN_LONG_S (robot seconds, default 60).
#include <gtest/gtest.h>
#include <poll.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "krcell/canopen/co/cia401.h"
#include "krcell/canopen/co/master.h"
#include "krcell/canopen/io/linux/socketcan.h"
#include "krcell/canopen/sim/device.h"

namespace krcell::canopen {
namespace {

using namespace std::chrono_literals;

constexpr int kNodes = 10;
const cia401::Channels kCh{64, 64, 8, 8};

std::string env(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}

uint32_t word(const std::array<uint8_t, 8>& d) {
  return d[0] | (d[1] << 8) | (d[2] << 16) | (uint32_t{d[3]} << 24);
}

struct Bus {
  std::string ifname = env("KRCELL_VCAN_IF", "vcan0");
  VirtualClock clock;
  std::unique_ptr<SocketCanChannel> master_ch;
  std::vector<std::unique_ptr<SocketCanChannel>> dev_ch;
  std::vector<std::unique_ptr<sim::Device>> devices;
  std::unique_ptr<Master> master;
  std::vector<MasterEvent> events;
  uint64_t late_rounds = 0;  // polls that needed a wait for the kernel to deliver

  uint64_t traffic() const {
    uint64_t n = 0;
    auto add = [&](const SocketCanChannel& c) {
      const ChannelStats s = c.stats();
      n += s.rx_frames + s.tx_frames + s.error_frames;
    };
    add(*master_ch);
    for (const auto& c : dev_ch) add(*c);
    return n;
  }
  void poll_all() {
    master->poll();
    for (auto& d : devices) d->poll();
  }
  /// Poll until one full round moves no frame (vcan delivers within the sending write()).
  void settle() {
    for (int round = 0; round < 200; ++round) {
      const uint64_t before = traffic();
      poll_all();
      if (traffic() == before && master->tx_queue().size() == 0) return;
    }
    ADD_FAILURE() << "bus did not settle";
  }
  /// Waits (bounded) for frames the kernel has not delivered yet.
  void wait_a_little() {
    ++late_rounds;
    std::vector<pollfd> fds;
    fds.push_back({master_ch->native_handle(), POLLIN, 0});
    for (auto& c : dev_ch) fds.push_back({c->native_handle(), POLLIN, 0});
    ::poll(fds.data(), fds.size(), 1);
    settle();
  }
};

NodeConfig node(uint8_t id) {
  NodeConfig n;
  n.id = id;
  cia401::apply_default_mapping(n, kCh, 1);           // TPDO1..3 / RPDO1..3: DI, AI 1-4, AI 5-8
  n.tpdo[3] = {true, 0, 1, 0, 0, {{0x2000, 0, 32}}};  // scratch object, written by RPDO4
  n.rpdo[3] = {true, 0, 1, 0, 0, {{0x2000, 0, 32}}};
  n.heartbeat_ms = 100;
  return n;
}

TEST(VcanLong, TenNodesFourPdosEach4msSyncNoLostFrame) {
  Bus b;
  std::error_code ec;
  b.master_ch = SocketCanChannel::open(b.ifname, ec);
  ASSERT_TRUE(b.master_ch) << b.ifname << ": " << ec.message();
  ASSERT_FALSE(b.master_ch->set_receive_buffer(1 << 20));
  MasterConfig cfg;
  cfg.sync_period = 4ms;
  for (int i = 1; i <= kNodes; ++i) {
    const auto id = static_cast<uint8_t>(i);
    b.dev_ch.push_back(SocketCanChannel::open(b.ifname));
    // A device only needs NMT, SYNC, its RPDOs and its SDO requests.
    ASSERT_FALSE(b.dev_ch.back()->set_filters({{0x000, 0x7FF},
                                               {0x080, 0x7FF},
                                               {0x200u + id, 0x7FF},
                                               {0x300u + id, 0x7FF},
                                               {0x400u + id, 0x7FF},
                                               {0x500u + id, 0x7FF},
                                               {0x600u + id, 0x7FF}}));
    sim::DeviceConfig dc;
    dc.node_id = id;
    dc.channels = kCh;
    b.devices.push_back(std::make_unique<sim::Device>(*b.dev_ch.back(), b.clock, dc));
    cfg.nodes.push_back(node(id));
  }
  b.master = std::make_unique<Master>(*b.master_ch, b.clock, cfg);
  b.master->set_event_handler([&](const MasterEvent& e) { b.events.push_back(e); });
  for (auto& d : b.devices) d->start();
  b.master->start();
  auto all_operational = [&] {
    for (int i = 1; i <= kNodes; ++i)
      if (!b.master->node_operational(static_cast<uint8_t>(i))) return false;
    return true;
  };
  for (int ms = 0; ms < 5000 && !all_operational(); ++ms) {
    b.clock.advance(1ms);
    b.settle();
  }
  ASSERT_TRUE(all_operational());
  for (int k = 0; k < 5; ++k) {  // a first sample of every PDO
    b.clock.advance(4ms);
    b.settle();
  }
  const std::size_t events0 = b.events.size();
  std::array<std::array<uint64_t, 4>, kNodes> last_count{};
  std::array<uint32_t, kNodes> last_value{};
  for (int i = 0; i < kNodes; ++i)
    for (int p = 0; p < 4; ++p) {
      std::array<uint8_t, 8> d;
      ASSERT_TRUE(b.master->tpdo(static_cast<uint8_t>(i + 1), p, d, nullptr, &last_count[i][p]));
    }
  const uint64_t syncs0 = b.master->stats().syncs_sent;
  const int seconds = std::stoi(env("KRCELL_VCAN_LONG_S", "60"));
  const int cycles = seconds * 1000 / 4;
  uint32_t counter = 1000;
  int checked = 0;
  for (int c = 0; c < cycles; ++c) {
    for (int i = 0; i < kNodes; ++i) {
      const uint32_t v = counter + static_cast<uint32_t>(i);
      b.master->set_rpdo(static_cast<uint8_t>(i + 1), 3,
                         {static_cast<uint8_t>(v), static_cast<uint8_t>(v >> 8),
                          static_cast<uint8_t>(v >> 16), static_cast<uint8_t>(v >> 24)});
      b.master->set_rpdo(static_cast<uint8_t>(i + 1), 0,
                         {static_cast<uint8_t>(c), 1, 2, 3, 4, 5, 6, 7});
    }
    ++counter;
    b.clock.advance(4ms);
    b.settle();
    auto complete = [&] {
      for (int i = 0; i < kNodes; ++i)
        for (int p = 0; p < 4; ++p) {
          std::array<uint8_t, 8> d;
          uint64_t n = 0;
          if (!b.master->tpdo(static_cast<uint8_t>(i + 1), p, d, nullptr, &n) ||
              n < last_count[i][p] + 1)
            return false;
        }
      return true;
    };
    for (int w = 0; w < 100 && !complete(); ++w) b.wait_a_little();
    for (int i = 0; i < kNodes; ++i) {
      for (int p = 0; p < 4; ++p) {
        std::array<uint8_t, 8> d;
        uint64_t n = 0;
        ASSERT_TRUE(b.master->tpdo(static_cast<uint8_t>(i + 1), p, d, nullptr, &n))
            << "node " << i + 1 << " TPDO" << p + 1 << " cycle " << c;
        ASSERT_EQ(n, last_count[i][p] + 1)
            << "node " << i + 1 << " TPDO" << p + 1 << " cycle " << c;
        last_count[i][p] = n;
        if (p == 3) {
          const uint32_t v = word(d);
          if (c >= 2) {
            ASSERT_EQ(v, last_value[i] + 1) << "node " << i + 1 << " cycle " << c;
            ++checked;
          }
          last_value[i] = v;
        }
      }
    }
  }
  EXPECT_EQ(b.master->stats().syncs_sent - syncs0, static_cast<uint64_t>(cycles));
  EXPECT_EQ(b.master->stats().syncs_late, 0u);
  EXPECT_EQ(b.master_ch->stats().rx_overflow, 0u);
  for (auto& c : b.dev_ch) EXPECT_EQ(c->stats().rx_overflow, 0u);
  EXPECT_EQ(b.master->tx_queue().dropped(), 0u);
  EXPECT_EQ(b.master->stats().malformed_frames, 0u);
  EXPECT_EQ(checked, kNodes * (cycles - 2));
  for (std::size_t i = events0; i < b.events.size(); ++i)
    ADD_FAILURE() << "unexpected event: " << b.events[i].text;
  for (auto& d : b.devices) EXPECT_GE(d->slave().rpdos_received(), 4u * cycles);
  const ChannelStats ms = b.master_ch->stats();
  std::printf(
      "vcan long run: %d s robot time, %d SYNC cycles, master rx %llu tx %llu frames, "
      "%llu polls waited for the kernel\n",
      seconds, cycles, static_cast<unsigned long long>(ms.rx_frames),
      static_cast<unsigned long long>(ms.tx_frames),
      static_cast<unsigned long long>(b.late_rounds));
}

}  // namespace
}  // namespace krcell::canopen
