// Master and simulated CiA 401 devices on one virtual bus, virtual time: boot sequence, PDO
// round trips, heartbeat loss and recovery, EMCY, NMT, error frames, malformed frames.
#include <algorithm>

#include "cell.h"
#include "krcell/canopen/co/sdo_error.h"

namespace krcell::canopen::test {
namespace {

using Kind = MasterEvent::Kind;
const cia401::Channels kCh{16, 16, 2, 2};

class MasterSlave : public ::testing::Test {
 protected:
  void boot(uint8_t transmission, Duration sync = 4ms) {
    cell.add_device(device(5, kCh));
    MasterConfig cfg;
    cfg.sync_period = sync;
    cfg.nodes.push_back(cia401_node(5, kCh, transmission));
    cfg.nodes.back().identity.vendor = 0xABC;
    cfg.nodes.back().identity.product = 0x401;
    cell.make_master(cfg);
    cell.bus.set_monitor([this](const CanFrame& f) { frames.push_back(f); });
    cell.devices[0]->start();
    cell.master->start();
    ASSERT_TRUE(cell.run_until([&] { return cell.master->node_operational(5); }, 1s));
    ASSERT_EQ(cell.devices[0]->slave().state(), NmtState::operational);
  }
  std::array<uint8_t, 8> tpdo(int n) {
    std::array<uint8_t, 8> d{};
    EXPECT_TRUE(cell.master->tpdo(5, n, d));
    return d;
  }
  Cell cell;
  std::vector<CanFrame> frames;
};

TEST_F(MasterSlave, BootSequenceConfiguresAndStartsTheNode) {
  boot(1);
  // Order on the bus: reset communication (all), boot-up, SDO traffic, NMT start of node 5.
  // (The device's power-on boot-up comes first; the master discards it and resets the node.)
  auto reset = std::find(frames.begin(), frames.end(), CanFrame::make(0x000, {0x82, 0x00}));
  ASSERT_NE(reset, frames.end());
  ASSERT_NE(reset + 1, frames.end());
  EXPECT_EQ(reset[1], CanFrame::make(0x705, {0x00}));
  auto start = std::find(reset, frames.end(), CanFrame::make(0x000, {0x01, 0x05}));
  ASSERT_NE(start, frames.end());
  const auto sdo_requests =
      std::count_if(reset, start, [](const CanFrame& f) { return f.cob_id() == 0x605; });
  EXPECT_GE(sdo_requests, 2 + 1 + 10);  // identity, heartbeat, PDO parameters
  // Configuration reached the device.
  const ObjectDictionary& od = cell.devices[0]->slave().od();
  EXPECT_EQ(od.get(0x1017, 0), 50u);
  EXPECT_EQ(od.get(0x1800, 2), 1u);  // synchronous TPDO1
  EXPECT_EQ(od.get(0x1A00, 0), 2u);  // 2 x 8 digital inputs
  EXPECT_EQ(od.get(0x1A01, 1), 0x64010110u);
  EXPECT_EQ(cell.count(Kind::node_booted, 5), 1u);
  EXPECT_EQ(cell.count(Kind::node_operational, 5), 1u);
  EXPECT_EQ(cell.count(Kind::config_error), 0u);
}

TEST_F(MasterSlave, IdentityMismatchStopsTheBootSequence) {
  cell.add_device(device(5, kCh));
  MasterConfig cfg;
  cfg.nodes.push_back(cia401_node(5, kCh, 1));
  cfg.nodes.back().identity.product = 0x999;
  cell.make_master(cfg);
  cell.devices[0]->start();
  cell.master->start();
  cell.run_for(500ms);
  EXPECT_EQ(cell.master->node_state(5), NodeState::failed);
  EXPECT_EQ(cell.devices[0]->slave().state(), NmtState::preoperational);
  ASSERT_EQ(cell.count(Kind::config_error, 5), 1u);
  const auto& e = *std::find_if(cell.events.begin(), cell.events.end(), [](const MasterEvent& ev) {
    return ev.kind == Kind::config_error;
  });
  EXPECT_NE(e.text.find("product code is 0x00000401, configured 0x00000999"), std::string::npos)
      << e.text;
}

TEST_F(MasterSlave, BootWriteAbortIsReportedWithNodeAndObject) {
  cell.add_device(device(5, kCh));
  MasterConfig cfg;
  cfg.nodes.push_back(cia401_node(5, kCh, 1));
  cfg.nodes.back().boot_writes.push_back({0x1018, 1, {1, 0, 0, 0}});  // read-only
  cell.make_master(cfg);
  cell.devices[0]->start();
  cell.master->start();
  cell.run_for(500ms);
  EXPECT_EQ(cell.master->node_state(5), NodeState::failed);
  ASSERT_EQ(cell.count(Kind::config_error, 5), 1u);
  const auto& e = *std::find_if(cell.events.begin(), cell.events.end(), [](const MasterEvent& ev) {
    return ev.kind == Kind::config_error;
  });
  EXPECT_EQ(e.ec, SdoErrc::read_only);
  EXPECT_NE(e.text.find("node 5: configuring 0x1018:01"), std::string::npos) << e.text;
  EXPECT_NE(e.text.find("0x06010002"), std::string::npos) << e.text;
}

TEST_F(MasterSlave, SynchronousPdoRoundTrip) {
  boot(1);
  const uint64_t syncs0 = cell.master->stats().syncs_sent;
  // Outputs 0x6200 via RPDO1 and 0x6411 via RPDO2; the device loops them back to inputs.
  cell.master->set_rpdo(5, 0, {0xA5, 0x3C});
  cell.master->set_rpdo(5, 1, {0x00, 0x40, 0x00, 0xC0});  // +16384, -16384
  cell.run_for(12ms);
  EXPECT_EQ(cell.devices[0]->output(0), true);
  EXPECT_EQ(cell.devices[0]->output(1), false);
  EXPECT_EQ(cell.devices[0]->analog_output(0), 16384);
  EXPECT_EQ(cell.devices[0]->analog_output(1), -16384);
  auto di = tpdo(0);
  EXPECT_EQ(di[0], 0xA5);
  EXPECT_EQ(di[1], 0x3C);
  auto ai = tpdo(1);
  EXPECT_EQ(static_cast<int16_t>(ai[0] | (ai[1] << 8)), 16384);
  EXPECT_EQ(static_cast<int16_t>(ai[2] | (ai[3] << 8)), -16384);
  EXPECT_GE(cell.master->stats().syncs_sent - syncs0, 3u);
  // A SYNC every 4 ms: count SYNC frames in 400 ms.
  const auto before = std::count(frames.begin(), frames.end(), CanFrame::make(0x080, {}));
  cell.run_for(400ms);
  const auto after = std::count(frames.begin(), frames.end(), CanFrame::make(0x080, {}));
  EXPECT_EQ(after - before, 100);
}

TEST_F(MasterSlave, EventDrivenPdoRoundTrip) {
  boot(255, 0ms);
  frames.clear();
  cell.run_for(20ms);
  // Nothing changes -> no PDO traffic (only heartbeats).
  EXPECT_EQ(std::count_if(frames.begin(), frames.end(),
                          [](const CanFrame& f) { return f.cob_id() != 0x705; }),
            0);
  cell.master->set_rpdo(5, 0, {0x01, 0x80});
  cell.run_for(1ms);
  auto di = tpdo(0);
  EXPECT_EQ(di[0], 0x01);
  EXPECT_EQ(di[1], 0x80);
  // An input the device changes by itself arrives without SYNC.
  cell.devices[0]->set_loopback(false);
  cell.devices[0]->set_input(3, true);
  cell.run_for(1ms);
  EXPECT_EQ(tpdo(0)[0], 0x09);
}

TEST_F(MasterSlave, HeartbeatLossMarksNodeLostAndBootUpRecovers) {
  boot(1);
  cell.master->set_rpdo(5, 0, {0xFF, 0xFF});
  cell.run_for(20ms);
  ASSERT_EQ(tpdo(0)[0], 0xFF);
  cell.devices[0]->slave().set_heartbeat_enabled(false);
  // Heartbeat 50 ms, timeout 1.5 x 50 + 5 = 80 ms after the last heartbeat.
  ASSERT_TRUE(cell.run_until([&] { return cell.master->node_state(5) == NodeState::lost; }, 200ms));
  std::array<uint8_t, 8> d;
  EXPECT_FALSE(cell.master->tpdo(5, 0, d));  // inputs invalid
  EXPECT_EQ(cell.count(Kind::node_lost, 5), 1u);
  const uint64_t rpdos = cell.master->stats().rpdos_sent;
  cell.run_for(100ms);
  EXPECT_EQ(cell.master->stats().rpdos_sent, rpdos);  // outputs to a lost node are not sent
  // The device comes back (power cycle): boot-up -> reconfigured -> operational.
  cell.devices[0]->slave().set_heartbeat_enabled(true);
  cell.devices[0]->slave().reboot();
  ASSERT_TRUE(cell.run_until([&] { return cell.master->node_operational(5); }, 1s));
  EXPECT_EQ(cell.devices[0]->slave().state(), NmtState::operational);
  cell.run_for(20ms);
  EXPECT_EQ(tpdo(0)[0], 0xFF);  // outputs re-sent, looped back
  const auto& last_op =
      *std::find_if(cell.events.rbegin(), cell.events.rend(),
                    [](const MasterEvent& e) { return e.kind == Kind::node_operational; });
  EXPECT_NE(last_op.text.find("recovered"), std::string::npos);
}

TEST_F(MasterSlave, LostNodeWhoseHeartbeatResumesIsResetAndReconfigured) {
  boot(1);
  cell.devices[0]->slave().set_heartbeat_enabled(false);
  ASSERT_TRUE(cell.run_until([&] { return cell.master->node_state(5) == NodeState::lost; }, 200ms));
  cell.devices[0]->slave().set_heartbeat_enabled(true);
  ASSERT_TRUE(cell.run_until([&] { return cell.master->node_operational(5); }, 1s));
  EXPECT_EQ(cell.count(Kind::node_booted, 5), 2u);
}

TEST_F(MasterSlave, EmcyIsReportedWithItsErrorCode) {
  boot(1);
  cell.devices[0]->slave().send_emcy(0x2310, 0x03, {1, 2, 3, 4, 5});
  cell.run_for(1ms);
  ASSERT_EQ(cell.count(Kind::emcy, 5), 1u);
  const MasterEvent& e = cell.events.back();
  EXPECT_EQ(e.emcy_code, 0x2310);
  EXPECT_EQ(e.error_register, 0x03);
  EXPECT_EQ(e.mfr[4], 5);
  EXPECT_EQ(e.text, "node 5: EMCY error code 0x2310, error register 0x03");
  EXPECT_TRUE(cell.master->node_operational(5));  // EMCY alone does not stop the node
}

TEST_F(MasterSlave, MalformedAndUnknownFramesChangeNothing) {
  boot(1);
  cell.master->set_rpdo(5, 0, {0x5A, 0xC3});
  cell.run_for(20ms);
  const auto di = tpdo(0), ai = tpdo(1);
  const std::size_t events = cell.events.size();
  const MasterStats s0 = cell.master->stats();
  for (int round = 0; round < 20; ++round) {
    cell.devices[0]->send_garbage(100);
    cell.run_for(4ms);
  }
  EXPECT_EQ(tpdo(0), di);
  EXPECT_EQ(tpdo(1), ai);
  EXPECT_TRUE(cell.master->node_operational(5));
  EXPECT_EQ(cell.devices[0]->slave().state(), NmtState::operational);
  EXPECT_EQ(cell.events.size(), events) << cell.events.back().text;
  const MasterStats& s = cell.master->stats();
  EXPECT_GT(s.malformed_frames - s0.malformed_frames, 500u);
  EXPECT_GT(s.unknown_frames - s0.unknown_frames, 300u);
  EXPECT_EQ(s.malformed_frames - s0.malformed_frames + s.unknown_frames - s0.unknown_frames, 2000u);
}

TEST_F(MasterSlave, NmtStopStartAndResetAll) {
  boot(1);
  cell.master->nmt(NmtCommand::stop, 5);
  cell.run_for(10ms);
  EXPECT_EQ(cell.devices[0]->slave().state(), NmtState::stopped);
  EXPECT_EQ(cell.master->node_state(5), NodeState::stopped);
  std::array<uint8_t, 8> d;
  EXPECT_FALSE(cell.master->tpdo(5, 0, d));
  cell.run_for(200ms);  // heartbeats continue in stopped: not lost
  EXPECT_EQ(cell.master->node_state(5), NodeState::stopped);
  cell.master->nmt(NmtCommand::start, 5);
  cell.run_for(10ms);
  EXPECT_EQ(cell.devices[0]->slave().state(), NmtState::operational);
  EXPECT_TRUE(cell.master->tpdo(5, 0, d));
  cell.master->nmt(NmtCommand::enter_preoperational, 0);
  cell.run_for(1ms);
  EXPECT_EQ(cell.devices[0]->slave().state(), NmtState::preoperational);
  cell.master->nmt(NmtCommand::reset_node, 0);
  ASSERT_TRUE(cell.run_until([&] { return cell.master->node_operational(5); }, 1s));
  EXPECT_EQ(cell.count(Kind::node_booted, 5), 2u);
  cell.master->nmt(NmtCommand::reset_communication, 5);
  ASSERT_TRUE(cell.run_until([&] { return cell.master->node_operational(5); }, 1s));
  EXPECT_EQ(cell.count(Kind::node_booted, 5), 3u);
}

TEST_F(MasterSlave, ErrorFramesChangeTheBusState) {
  boot(1);
  using E = ErrorFrameInfo;
  cell.bus.inject_error(make_error_frame(E::kController, E::kTxPassive));
  cell.run_for(1ms);
  EXPECT_EQ(cell.master->bus_state(), BusState::passive);
  cell.bus.inject_error(make_error_frame(E::kBusOff));
  cell.run_for(1ms);
  EXPECT_EQ(cell.master->bus_state(), BusState::bus_off);
  const auto bus_off = std::find_if(cell.events.begin(), cell.events.end(), [](const auto& e) {
    return e.kind == Kind::bus_state && e.bus == BusState::bus_off;
  });
  ASSERT_NE(bus_off, cell.events.end());
  EXPECT_NE(bus_off->text.find("bus-off"), std::string::npos);
  cell.bus.inject_error(make_error_frame(E::kRestarted));
  cell.run_for(1ms);
  EXPECT_EQ(cell.master->bus_state(), BusState::active);
  cell.bus.inject_error(make_error_frame(E::kNoAck));
  cell.run_for(1ms);
  EXPECT_EQ(cell.events.back().kind, Kind::bus_error);
  EXPECT_EQ(cell.events.back().bus_error, MasterEvent::BusError::error_frame);
  EXPECT_EQ(cell.master->stats().error_frames, 4u);
}

// Bus-off: every node is lost at once (inputs invalid), the master sends nothing while the
// controller is bus-off, and after the restart the nodes are reset, reconfigured and
// operational again without any intervention.
TEST_F(MasterSlave, BusOffLosesEveryNodeAndRecoversAfterTheRestart) {
  boot(1);
  using E = ErrorFrameInfo;
  cell.run_for(20ms);
  ASSERT_EQ(tpdo(0).size(), 8u);
  const std::size_t booted0 = cell.count(Kind::node_booted, 5);
  cell.bus.inject_error(make_error_frame(E::kBusOff));
  cell.run_for(1ms);
  EXPECT_EQ(cell.master->bus_state(), BusState::bus_off);
  EXPECT_EQ(cell.master->node_state(5), NodeState::lost);
  EXPECT_EQ(cell.count(Kind::node_lost, 5), 1u);
  std::array<uint8_t, 8> d;
  EXPECT_FALSE(cell.master->tpdo(5, 0, d));
  EXPECT_EQ(cell.master->stats().bus_offs, 1u);
  // Nothing leaves the master for 300 ms (no SYNC, no RPDO, no NMT reset), although the
  // device keeps sending heartbeats.
  frames.clear();
  const uint64_t syncs = cell.master->stats().syncs_sent;
  cell.run_for(300ms);
  for (const CanFrame& f : frames) {
    EXPECT_FALSE(f.cob_id() == cob::nmt || f.cob_id() == cob::sync ||
                 (f.cob_id() >= 0x200 && f.cob_id() < 0x580) || f.cob_id() == 0x605)
        << std::hex << f.cob_id();
  }
  EXPECT_EQ(cell.master->stats().syncs_sent, syncs);
  EXPECT_EQ(cell.master->node_state(5), NodeState::lost);
  // The controller restarts: heartbeat -> NMT reset -> boot-up -> configured -> operational.
  cell.bus.inject_error(make_error_frame(E::kRestarted));
  ASSERT_TRUE(cell.run_until([&] { return cell.master->node_operational(5); }, 2s));
  EXPECT_EQ(cell.master->bus_state(), BusState::active);
  EXPECT_EQ(cell.count(Kind::node_booted, 5), booted0 + 1);
  EXPECT_NE(cell.events.back().text.find("recovered"), std::string::npos);
  cell.run_for(20ms);
  EXPECT_TRUE(cell.master->tpdo(5, 0, d));
  EXPECT_GT(cell.master->stats().syncs_sent, syncs);
}

TEST_F(MasterSlave, TransmitBackPressureDelaysButLosesNothing) {
  boot(1);
  cell.master_ep->set_tx_blocked(true);
  cell.run_for(8ms);  // two SYNC periods worth of frames wait in the queue
  EXPECT_GT(cell.master->tx_queue().size(), 0u);
  cell.master_ep->set_tx_blocked(false);
  cell.run_for(1ms);
  EXPECT_EQ(cell.master->tx_queue().size(), 0u);
  EXPECT_EQ(cell.master->tx_queue().dropped(), 0u);
  EXPECT_GT(cell.master->tx_queue().deferred(), 0u);
}

TEST_F(MasterSlave, ReceiveOverflowIsReported) {
  boot(1);
  // Flood the master's endpoint beyond its 4096-frame queue without letting it read.
  auto extra = cell.bus.open();
  for (int i = 0; i < 5000; ++i) ASSERT_FALSE(extra->send(CanFrame::make(0x7F1, {})));
  cell.run_for(1ms);
  EXPECT_GE(cell.count(Kind::bus_error), 1u);
  const auto it = std::find_if(cell.events.begin(), cell.events.end(), [](const MasterEvent& e) {
    return e.text.find("overflow") != std::string::npos;
  });
  ASSERT_NE(it, cell.events.end());
  EXPECT_NE(it->text.find("904 frame(s) lost"), std::string::npos) << it->text;
}

TEST(MasterConfigValidation, RejectsBadConfigurations) {
  VirtualClock clock;
  VirtualBus bus;
  auto ep = bus.open();
  auto make = [&](MasterConfig c) { Master m(*ep, clock, std::move(c)); };
  MasterConfig dup;
  dup.nodes = {NodeConfig{}, NodeConfig{}};
  dup.nodes[0].id = dup.nodes[1].id = 3;
  EXPECT_THROW(make(dup), std::invalid_argument);
  MasterConfig range;
  range.nodes.resize(1);
  range.nodes[0].id = 128;
  EXPECT_THROW(make(range), std::invalid_argument);
  MasterConfig clash;
  clash.nodes.resize(2);
  clash.nodes[0].id = 1;
  clash.nodes[1].id = 2;
  clash.nodes[1].tpdo[0].enabled = true;
  clash.nodes[1].tpdo[0].cob_id = 0x701;  // node 1's heartbeat
  try {
    make(clash);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "node 2 TPDO1: COB-ID 0x701 is used twice");
  }
  MasterConfig longmap;
  longmap.nodes.resize(1);
  longmap.nodes[0].id = 1;
  longmap.nodes[0].tpdo[0].enabled = true;
  longmap.nodes[0].tpdo[0].map.assign(5, PdoMapEntry{0x6401, 1, 16});
  EXPECT_THROW(make(longmap), std::invalid_argument);
  // With an EDS, mapping a non-mappable object is refused.
  auto eds = std::make_shared<ObjectDictionary>(cia401::make_device_dictionary(1, kCh, 1, 2, 3, 4));
  MasterConfig witheds;
  witheds.nodes.resize(1);
  witheds.nodes[0].id = 1;
  witheds.nodes[0].eds = eds;
  witheds.nodes[0].tpdo[0].enabled = true;
  witheds.nodes[0].tpdo[0].map = {PdoMapEntry{0x1018, 1, 32}};
  try {
    make(witheds);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "node 1 TPDO1: object 0x1018:01 is not PDO-mappable");
  }
  witheds.nodes[0].tpdo[0].map = {PdoMapEntry{0x6000, 1, 8}};
  EXPECT_NO_THROW(make(witheds));
}

TEST(Cia401Layout, DefaultAndExplicitMappingLocateChannels) {
  NodeConfig n;
  n.id = 7;
  cia401::apply_default_mapping(n, {16, 8, 6, 2}, 1);
  auto l = cia401::make_layout(n, {16, 8, 6, 2});
  EXPECT_EQ(l.digital_inputs[9].pdo, 0);
  EXPECT_EQ(l.digital_inputs[9].bit, 9);
  EXPECT_EQ(l.analog_inputs[3].pdo, 1);
  EXPECT_EQ(l.analog_inputs[3].bit, 48);
  EXPECT_EQ(l.analog_inputs[4].pdo, 2);  // channels 5..8 in PDO3
  EXPECT_EQ(l.analog_inputs[4].bit, 0);
  EXPECT_EQ(l.analog_outputs[1].pdo, 1);
  // Explicit mapping: analog input 1 first, then the digital byte, in TPDO4.
  NodeConfig e;
  e.id = 7;
  e.tpdo[3].enabled = true;
  e.tpdo[3].map = {{0x6401, 1, 16}, {0x6000, 1, 8}};
  auto le = cia401::make_layout(e, {8, 0, 1, 0});
  EXPECT_EQ(le.digital_inputs[2].pdo, 3);
  EXPECT_EQ(le.digital_inputs[2].bit, 18);
  EXPECT_EQ(le.analog_inputs[0].bit, 0);
  EXPECT_THROW(cia401::make_layout(e, {16, 0, 1, 0}), std::invalid_argument);
}

TEST(StrobeEncoder, StrobeRisingEdgeLatchesTheCounterIntoInputs) {
  Cell cell;
  sim::DeviceConfig dc = device(2, {32, 8, 0, 0});
  dc.encoder = {true, 7, 8, 16, 1000.0};  // 1 count per ms
  cell.add_device(dc);
  MasterConfig cfg;
  cfg.sync_period = 4ms;
  cfg.nodes.push_back(cia401_node(2, {32, 8, 0, 0}, 1));
  cell.make_master(cfg);
  cell.devices[0]->start();
  cell.master->start();
  ASSERT_TRUE(cell.run_until([&] { return cell.master->node_operational(2); }, 1s));
  cell.run_for(200ms);
  cell.master->set_rpdo(2, 0, {0x80});  // strobe = DO bit 7
  cell.run_for(12ms);
  const uint64_t latched = cell.devices[0]->latched_count();
  const double t_ms = std::chrono::duration<double, std::milli>(cell.clock.now()).count();
  EXPECT_GT(latched, 100u);
  EXPECT_LE(static_cast<double>(latched), t_ms);
  std::array<uint8_t, 8> d{};
  ASSERT_TRUE(cell.master->tpdo(2, 0, d));
  EXPECT_EQ(static_cast<uint64_t>(d[1] | (d[2] << 8)), latched);
  EXPECT_EQ(d[0] & 0x80, 0x80);  // loopback of the strobe bit itself
  // Holding the strobe high does not relatch.
  cell.run_for(100ms);
  EXPECT_EQ(cell.devices[0]->latched_count(), latched);
  cell.master->set_rpdo(2, 0, {0x00});
  cell.run_for(12ms);
  cell.master->set_rpdo(2, 0, {0x80});
  cell.run_for(12ms);
  EXPECT_GE(cell.devices[0]->latched_count(), latched + 100);
}

TEST(Script, DrivesInputsAndFaults) {
  auto steps = sim::parse_script(
      "# comment\n10 in 2 1\n20 anin 1 -100\n30 emcy 0x5000 0x81\n40 heartbeat off\n", "s.txt");
  ASSERT_EQ(steps.size(), 4u);
  EXPECT_EQ(steps[1].value, -100);
  EXPECT_EQ(steps[2].error_register, 0x81);
  try {
    sim::parse_script("10 in 2\n", "s.txt");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "s.txt:1: 'in' takes 2 argument(s)");
  }
  EXPECT_THROW(sim::parse_script("20 in 1 1\n10 in 1 0\n", "s.txt"), std::runtime_error);
  EXPECT_THROW(sim::parse_script("10 frobnicate\n", "s.txt"), std::runtime_error);

  Cell cell;
  sim::DeviceConfig dc = device(4, {8, 8, 2, 2});
  dc.loopback = false;
  dc.script = sim::parse_script("300 in 2 1\n300 anin 1 -100\n310 emcy 0x5000 0x81\n", "s.txt");
  cell.add_device(dc);
  MasterConfig cfg;
  cfg.sync_period = 4ms;
  cfg.nodes.push_back(cia401_node(4, {8, 8, 2, 2}, 1));
  cell.make_master(cfg);
  cell.devices[0]->start();
  cell.master->start();
  ASSERT_TRUE(cell.run_until([&] { return cell.master->node_operational(4); }, 290ms));
  std::array<uint8_t, 8> d{};
  cell.run_for(5ms);
  ASSERT_TRUE(cell.master->tpdo(4, 0, d));
  EXPECT_EQ(d[0], 0);
  cell.run_for(Duration(std::chrono::milliseconds(320)) - cell.clock.now());
  ASSERT_TRUE(cell.master->tpdo(4, 0, d));
  EXPECT_EQ(d[0], 0x04);
  ASSERT_TRUE(cell.master->tpdo(4, 1, d));
  EXPECT_EQ(static_cast<int16_t>(d[2] | (d[3] << 8)), -100);
  EXPECT_EQ(cell.count(MasterEvent::Kind::emcy, 4), 1u);
}

}  // namespace
}  // namespace krcell::canopen::test

namespace krcell::canopen::test {
namespace {

TEST(SimulatorControlObject, FaultsCanBeInjectedBySdo) {
  Cell cell;
  const cia401::Channels ch{8, 8, 0, 0};
  cell.add_device(device(3, ch));
  MasterConfig cfg;
  cfg.sync_period = 4ms;
  cfg.nodes.push_back(cia401_node(3, ch, 1));
  cell.make_master(cfg);
  cell.devices[0]->start();
  cell.master->start();
  ASSERT_TRUE(cell.run_until([&] { return cell.master->node_operational(3); }, 1s));
  bool done = false;
  auto cb = [&](std::error_code ec, uint16_t, uint8_t, std::span<const uint8_t>) {
    EXPECT_FALSE(ec) << ec.message();
    done = true;
  };
  // EMCY on request.
  cell.master->sdo_write(3, sim::kControlObject, 2, {0x00, 0x50}, cb);
  ASSERT_TRUE(cell.run_until([&] { return done; }, 1s));
  EXPECT_EQ(cell.count(MasterEvent::Kind::emcy, 3), 1u);
  // Garbage on request: counted, nothing else happens.
  done = false;
  const MasterStats s0 = cell.master->stats();
  cell.master->sdo_write(3, sim::kControlObject, 3, {50, 0}, cb);
  ASSERT_TRUE(cell.run_until([&] { return done; }, 1s));
  const MasterStats& s = cell.master->stats();
  EXPECT_EQ(s.malformed_frames + s.unknown_frames - s0.malformed_frames - s0.unknown_frames, 50u);
  // Heartbeat pause of 300 ms: lost, then recovered by itself.
  done = false;
  cell.master->sdo_write(3, sim::kControlObject, 1, {0x2C, 0x01}, cb);
  ASSERT_TRUE(cell.run_until([&] { return done; }, 1s));
  ASSERT_TRUE(cell.run_until([&] { return cell.master->node_state(3) == NodeState::lost; }, 300ms));
  ASSERT_TRUE(cell.run_until([&] { return cell.master->node_operational(3); }, 1s));
  EXPECT_EQ(cell.count(MasterEvent::Kind::node_lost, 3), 1u);
}

}  // namespace
}  // namespace krcell::canopen::test

namespace krcell::canopen::test {
namespace {

// Found on vcan: the node's last pre-operational heartbeat, sent before it processed the NMT
// start, reached the master after the start and made it mark the node stopped.
TEST_F(MasterSlave, StaleHeartbeatRightAfterTheStartIsTolerated) {
  boot(1);
  auto other = cell.bus.open();
  ASSERT_FALSE(other->send(CanFrame::make(0x705, {0x7F})));  // in flight across the start
  cell.run_for(1ms);
  EXPECT_TRUE(cell.master->node_operational(5));
  EXPECT_EQ(cell.count(Kind::node_state, 5), 0u);
  // Once the node confirmed operational, the same report is an unexpected state change.
  cell.run_for(60ms);  // a heartbeat (50 ms) reporting operational
  ASSERT_FALSE(other->send(CanFrame::make(0x705, {0x7F})));
  cell.run_for(1ms);
  EXPECT_EQ(cell.master->node_state(5), NodeState::stopped);
  EXPECT_EQ(cell.count(Kind::node_state, 5), 1u);
}

}  // namespace
}  // namespace krcell::canopen::test
