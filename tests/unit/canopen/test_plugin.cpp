// The canopen plugin loaded through the production loader (io::PluginHost, dlopen) on the
// virtual bus with simulated CiA 401 devices, on virtual robot time (clock: tick).
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "io/cell_config.h"
#include "io/errors.h"
#include "io/host.h"

namespace krcell::io {
namespace {

using namespace std::chrono_literals;

constexpr const char* kCell = R"(
plugins:
  - name: can0
    type: canopen
    owns:
      in: ["1-24"]
      out: [{range: "1-16", safe: off}]
      anin: ["1-2"]
      anout: ["1-2"]
    params:
      interface: virtual
      sync_period_ms: 4
      nodes:
        - id: 5
          name: io-left
          in: {first: 1, count: 16}
          out: {first: 1, count: 16}
          anin: [{anin: 1}, {anin: 2, gain: 2.0}]
          anout: [{anout: 1}, {anout: 2}]
          heartbeat_ms: 50
          identity: {vendor: 0xABC, product: 0x401}
          simulate:
            script: "1000 heartbeat off\n1500 reboot\n1800 emcy 0x2310 1\n"
        - id: 6
          transmission: event
          in: {first: 17, count: 8}
          simulate: {loopback: false, script: "300 in 2 1\n"}
)";

struct Host {
  PluginHost host{HostOptions{{build_plugin_dir()}, IoSize::k1024, 12ms, 256}};
  IoImage img;
  RobotTime now{0};
  std::vector<IoMessage> msgs;

  std::vector<Diagnostic> load(const std::string& text) {
    CellPluginConfig cfg;
    auto d = parse_plugins_section(YAML::Load(text), "test.yaml", IoSize::k1024, cfg);
    if (!d.empty()) return d;
    return host.load(cfg);
  }
  void tick() {
    now += 12ms;
    img.begin_input_cycle();
    host.exchange_inputs(now, img);
    img.end_input_cycle();
    host.exchange_outputs(now, img);
    IoMessage m;
    while (host.messages().try_pop(m)) msgs.push_back(m);
  }
  void run_until(RobotTime t) {
    while (now < t) tick();
  }
  std::size_t count(MessageKind k) const {
    std::size_t n = 0;
    for (const auto& m : msgs) n += m.kind == k;
    return n;
  }
};

TEST(CanopenPlugin, LoadsThroughTheHostAndLoopsOutputsToInputs) {
  Host h;
  auto d = h.load(kCell);
  ASSERT_TRUE(d.empty()) << d[0].format();
  ASSERT_TRUE(h.host.activate().empty());
  ASSERT_EQ(h.host.info(0).type, "canopen");
  h.img.set_out(3, true);
  h.img.set_out(16, true);
  h.img.set_anout(1, 0.5f);
  h.img.set_anout(2, -0.25f);
  h.run_until(600ms);
  EXPECT_TRUE(h.img.in(3));
  EXPECT_TRUE(h.img.in(16));
  EXPECT_FALSE(h.img.in(4));
  EXPECT_TRUE(h.img.in_valid(1));
  EXPECT_TRUE(h.img.in_valid(16));
  EXPECT_NEAR(h.img.anin(1), 0.5f, 2.0f / 32767);
  EXPECT_NEAR(h.img.anin(2), -0.5f, 4.0f / 32767);  // gain 2
  EXPECT_TRUE(h.img.anin_valid(2));
  // Node 6: event-driven, its script set input bit 2 (0-based) -> $IN[19].
  EXPECT_TRUE(h.img.in(19));
  EXPECT_FALSE(h.img.in(18));
  EXPECT_TRUE(h.img.in_valid(24));
  // A changed output appears on the input within a few ticks (sync PDOs at 4 ms).
  h.img.set_out(4, true);
  h.tick();
  h.tick();
  h.tick();
  EXPECT_TRUE(h.img.in(4));
  PluginHealth health = h.host.health(0);
  ASSERT_EQ(health.devices.size(), 3u);  // two nodes and the bus
  EXPECT_EQ(health.devices[2].name, "bus virtual");
  EXPECT_EQ(health.devices[2].state, DeviceState::kOk);
  EXPECT_EQ(health.devices[0].name, "io-left");
  EXPECT_EQ(health.devices[0].state, DeviceState::kOk);
  EXPECT_GT(health.devices[0].samples, 100u);  // 2 sync TPDOs every 4 ms for ~0.5 s
}

TEST(CanopenPlugin, LostNodeInvalidatesInputsAndRecoversOnBootUp) {
  Host h;
  auto d = h.load(kCell);
  ASSERT_TRUE(d.empty()) << d[0].format();
  ASSERT_TRUE(h.host.activate().empty());
  h.img.set_out(5, true);
  h.run_until(900ms);
  ASSERT_TRUE(h.img.in(5));
  ASSERT_TRUE(h.img.in_valid(5));
  // Script: heartbeat off at 1000 ms -> lost about 80 ms after the last heartbeat.
  h.run_until(1200ms);
  EXPECT_FALSE(h.img.in_valid(5));
  EXPECT_TRUE(h.img.in(5));  // invalid inputs keep their last value
  EXPECT_FALSE(h.img.anin_valid(1));
  EXPECT_FALSE(h.img.out_valid(5));  // the host hands the safe state for its outputs
  EXPECT_FALSE(h.img.anout_valid(1));
  EXPECT_TRUE(h.img.in_valid(17));  // node 6 is unaffected
  ASSERT_EQ(h.count(MessageKind::kDeviceLost), 1u);
  const IoMessage* lost = nullptr;
  for (const auto& m : h.msgs)
    if (m.kind == MessageKind::kDeviceLost) lost = &m;
  EXPECT_EQ(lost->number, number(IoError::kDeviceLost));
  EXPECT_EQ(lost->device_view(), "io-left");
  EXPECT_EQ(lost->source_view(), "can0");
  EXPECT_EQ(h.host.health(0).devices[0].state, DeviceState::kLost);
  // Script: reboot at 1500 ms -> boot-up -> reconfigured -> inputs valid, message 7154.
  h.run_until(1700ms);
  EXPECT_TRUE(h.img.in_valid(5));
  EXPECT_TRUE(h.img.in(5));
  EXPECT_TRUE(h.img.out_valid(5));
  EXPECT_EQ(h.count(MessageKind::kDeviceRecovered), 1u);
  h.run_until(1900ms);
  ASSERT_EQ(h.count(MessageKind::kEmergency), 1u);
  for (const auto& m : h.msgs) {
    if (m.kind == MessageKind::kEmergency) {
      EXPECT_EQ(m.code, 0x2310u);
      EXPECT_EQ(m.number, number(IoError::kDeviceEmergency));
    }
  }
  EXPECT_EQ(h.host.health(0).devices[0].lost_count, 1u);
}

TEST(CanopenPlugin, RunsAreDeterministicUnderVirtualTime) {
  auto trace = [] {
    Host h;
    EXPECT_TRUE(h.load(kCell).empty());
    EXPECT_TRUE(h.host.activate().empty());
    std::vector<uint64_t> t;
    for (int i = 0; i < 200; ++i) {
      h.img.set_out(1 + i % 16, (i / 7) % 2 == 0);
      h.tick();
      t.push_back(h.img.in_bits(1, 24) | (uint64_t{h.img.in_valid(1)} << 32));
    }
    return t;
  };
  EXPECT_EQ(trace(), trace());
}

TEST(CanopenPlugin, BadParametersAreReportedWithKeyAndPosition) {
  auto first_error = [](const std::string& params) {
    Host h;
    const std::string cell = std::string(R"(
plugins:
  - name: can0
    type: canopen
    owns: {in: ["1-8"], out: ["1-8"]}
    params:
)") + params;
    auto d = h.load(cell);
    return d.empty() ? std::string() : d[0].format();
  };
  std::string e =
      first_error("      interface: virtual\n      nodes: [{id: 5, in: {first: 9, count: 8}}]\n");
  EXPECT_NE(e.find("7110"), std::string::npos) << e;
  EXPECT_NE(e.find("nodes[0].in"), std::string::npos) << e;
  e = first_error("      interface: virtual\n      nodes: [{id: 200}]\n");
  EXPECT_NE(e.find("nodes[0].id"), std::string::npos) << e;
  e = first_error("      interface: virtual\n      nodes: [{id: 5}, {id: 5}]\n");
  EXPECT_NE(e.find("node-id used twice"), std::string::npos) << e;
  e = first_error("      interface: virtual\n      nodes: [{id: 5, colour: red}]\n");
  EXPECT_NE(e.find("colour"), std::string::npos) << e;
  e = first_error("      interface: krcell-no-such-can\n      nodes: [{id: 5}]\n");
  EXPECT_NE(e.find("krcell-no-such-can"), std::string::npos) << e;
  e = first_error(R"(      interface: virtual
      nodes:
        - id: 5
          profile: explicit
          in: {first: 1, count: 8}
          tpdo: [{number: 1, map: ["0x6000:1:8"]}]
          rpdo: [{number: 1, map: ["0x6200:1"]}]
)");
  EXPECT_NE(e.find("INDEX:SUB:BITS"), std::string::npos) << e;
}

TEST(CanopenPlugin, ExplicitMappingIsUsed) {
  Host h;
  auto d = h.load(R"(
plugins:
  - name: can0
    type: canopen
    owns: {in: ["1-8"], out: ["1-8"], anin: ["3"]}
    params:
      interface: virtual
      nodes:
        - id: 9
          profile: explicit
          in: {first: 1, count: 8}
          out: {first: 1, count: 8}
          anin: [{anin: 3, channel: 1}]
          tpdo: [{number: 4, transmission: 1, map: ["0x6401:1:16", "0x6000:1:8"]}]
          rpdo: [{number: 3, transmission: 1, map: ["0x6200:1:8"]}]
          simulate: {script: "200 anin 0 -16384\n"}
)");
  ASSERT_TRUE(d.empty()) << d[0].format();
  ASSERT_TRUE(h.host.activate().empty());
  h.img.set_out(8, true);
  h.run_until(400ms);
  EXPECT_TRUE(h.img.in(8));
  EXPECT_TRUE(h.img.in_valid(1));
  EXPECT_NEAR(h.img.anin(3), -0.5f, 2.0f / 32767);
}

constexpr const char* kEds = R"([2000]
ParameterName=Scratch
ObjectType=0x7
DataType=0x0007
AccessType=rw
DefaultValue=0
PDOMapping=1

[6000sub1]
ParameterName=Read input 8-bit 1
DataType=0x0005
AccessType=ro
PDOMapping=1

[6200sub1]
ParameterName=Write output 8-bit 1
DataType=0x0005
AccessType=rw
PDOMapping=1
)";

TEST(CanopenPlugin, EdsGivesBootWriteSizesAndIsCheckedAgainstTheMapping) {
  const auto dir = std::filesystem::temp_directory_path() / "krcell-canopen-eds-test";
  std::filesystem::create_directories(dir);
  { std::ofstream(dir / "module.eds") << kEds; }
  auto cell = [&](const std::string& sdo) {
    return std::string(R"(
plugins:
  - name: can0
    type: canopen
    owns: {in: ["1-8"], out: ["1-8"]}
    params:
      interface: virtual
      nodes:
        - id: 3
          eds: )") +
           (dir / "module.eds").string() + R"(
          in: {first: 1, count: 8}
          out: {first: 1, count: 8}
          boot_sdo: [)" +
           sdo + R"(]
          simulate: {}
)";
  };
  {
    Host h;
    auto d = h.load(cell("{index: 0x2000, value: 0x12345678}"));  // size 4 from the EDS
    ASSERT_TRUE(d.empty()) << d[0].format();
    ASSERT_TRUE(h.host.activate().empty());
    h.img.set_out(2, true);
    h.run_until(400ms);
    EXPECT_TRUE(h.img.in(2));
    EXPECT_EQ(h.host.health(0).devices[0].state, DeviceState::kOk);
  }
  {
    Host h;
    auto d = h.load(cell("{index: 0x2100, value: 1}"));
    ASSERT_FALSE(d.empty());
    EXPECT_NE(d[0].format().find("not in the EDS"), std::string::npos) << d[0].format();
  }
  std::filesystem::remove_all(dir);
}

// CAN controller problems from error frames become numbered messages; bus-off loses every
// node (inputs invalid, outputs in the safe state) and recovery after the restart is automatic.
TEST(CanopenPlugin, BusErrorsAreNumberedMessagesAndBusOffRecoversAutomatically) {
  Host h;
  auto d = h.load(R"(
plugins:
  - name: can0
    type: canopen
    owns: {in: ["1-16"], out: [{range: "1-8", safe: on}, "9-16"]}
    params:
      interface: virtual
      nodes:
        - id: 5
          in: {first: 1, count: 8}
          out: {first: 1, count: 8}
          heartbeat_ms: 50
          simulate:
            script: "600 buserror passive\n610 buserror protocol\n611 buserror protocol\n612 buserror protocol\n620 buserror active\n1000 buserror busoff\n1300 buserror restarted\n"
        - id: 6
          in: {first: 9, count: 8}
          out: {first: 9, count: 8}
          heartbeat_ms: 50
          simulate: {}
)");
  ASSERT_TRUE(d.empty()) << d[0].format();
  ASSERT_TRUE(h.host.activate().empty());
  h.img.set_out(3, false);
  h.img.set_out(10, true);
  h.run_until(900ms);
  ASSERT_TRUE(h.img.in_valid(1));
  ASSERT_TRUE(h.img.in(10));
  auto numbers = [&](IoError e) {
    std::size_t n = 0;
    for (const auto& m : h.msgs) n += m.number == number(e);
    return n;
  };
  EXPECT_EQ(numbers(IoError::kBusErrorPassive), 1u);
  EXPECT_EQ(numbers(IoError::kBusActive), 1u);
  EXPECT_EQ(numbers(IoError::kBusProblem), 1u);  // three error frames in 3 ms: rate-limited
  for (const auto& m : h.msgs) {
    if (m.number == number(IoError::kBusErrorPassive)) {
      EXPECT_EQ(m.kind, MessageKind::kWarning);
      EXPECT_EQ(m.source_view(), "can0");
      EXPECT_NE(m.text_view().find("error-passive"), std::string_view::npos) << m.text_view();
    }
  }
  EXPECT_EQ(numbers(IoError::kDeviceLost), 0u);

  h.run_until(1100ms);  // bus-off at 1000 ms
  EXPECT_EQ(numbers(IoError::kBusOff), 1u);
  EXPECT_EQ(numbers(IoError::kDeviceLost), 2u);  // both nodes, at once
  for (const auto& m : h.msgs)
    if (m.number == number(IoError::kBusOff)) {
      EXPECT_EQ(m.kind, MessageKind::kError);
    }
  EXPECT_FALSE(h.img.in_valid(1));
  EXPECT_FALSE(h.img.in_valid(9));
  EXPECT_FALSE(h.img.out_valid(3));  // the host hands the safe state (on) for 1-8
  EXPECT_FALSE(h.img.out_valid(10));
  PluginHealth health = h.host.health(0);
  ASSERT_EQ(health.devices.size(), 3u);
  EXPECT_EQ(health.devices[2].state, DeviceState::kLost);
  EXPECT_EQ(health.devices[0].state, DeviceState::kLost);

  h.run_until(2500ms);  // restarted at 1300 ms: reset, boot, configure, start
  EXPECT_EQ(numbers(IoError::kBusActive), 2u);
  EXPECT_EQ(numbers(IoError::kDeviceRecovered), 2u);
  EXPECT_TRUE(h.img.in_valid(1));
  EXPECT_TRUE(h.img.in_valid(9));
  EXPECT_TRUE(h.img.out_valid(3));
  EXPECT_TRUE(h.img.in(10));
  EXPECT_FALSE(h.img.in(3));  // the program's value again, not the safe state
  health = h.host.health(0);
  EXPECT_EQ(health.devices[2].state, DeviceState::kOk);
  EXPECT_EQ(health.devices[0].state, DeviceState::kOk);
}

// A boot write the device refuses stops the node (inputs stay invalid) with 7168 and the
// CiA 301 abort code.
TEST(CanopenPlugin, NodeConfigurationFailureIsMessage7168WithTheAbortCode) {
  Host h;
  auto d = h.load(R"(
plugins:
  - name: can0
    type: canopen
    owns: {in: ["1-8"], out: ["1-8"]}
    params:
      interface: virtual
      nodes:
        - id: 5
          in: {first: 1, count: 8}
          out: {first: 1, count: 8}
          boot_sdo: [{index: 0x1018, sub: 1, value: 1, size: 4}]
          simulate: {}
)");
  ASSERT_TRUE(d.empty()) << d[0].format();
  ASSERT_TRUE(h.host.activate().empty());
  h.run_until(500ms);
  const IoMessage* m = nullptr;
  for (const auto& x : h.msgs)
    if (x.number == number(IoError::kDeviceConfigFailed)) m = &x;
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->kind, MessageKind::kError);
  EXPECT_EQ(m->code, 0x06010002u);  // attempt to write a read-only object
  EXPECT_EQ(m->device_view(), "node 5");
  EXPECT_FALSE(h.img.in_valid(1));
}

}  // namespace
}  // namespace krcell::io
