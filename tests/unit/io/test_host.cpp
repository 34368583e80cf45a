// Plugin host: loading through dlopen, start-up errors, fault handling and safe states.
#include <gtest/gtest.h>

#include "harness.h"
#include "sim/sim_plugin.h"

namespace krcell::io {
namespace {

using test::Cell;
using test::has_diag;
using namespace std::chrono_literals;

TEST(PluginHost, LoadsSimThroughDlopen) {
  Cell c;
  c.start(R"(plugins:
  - {name: sim0, type: sim, owns: {in: ["1-8"], out: ["1-8"]}})");
  ASSERT_EQ(c.host.size(), 1u);
  const InstanceInfo info = c.host.info(0);
  EXPECT_EQ(info.name, "sim0");
  EXPECT_EQ(info.library.filename(), "krcell_plugin_sim.so");
  EXPECT_EQ(info.state, LifecycleState::kActive);
  EXPECT_EQ(info.owns, "in 1-8, out 1-8");
  c.tick();
  EXPECT_TRUE(c.image.in_valid(8));
  EXPECT_FALSE(c.image.in_valid(9));  // unowned inputs are invalid
  EXPECT_TRUE(c.image.out_valid(1));
  EXPECT_EQ(c.host.health(0).state, LifecycleState::kActive);
  ASSERT_FALSE(c.host.health(0).devices.empty());
}

TEST(PluginHost, TwoInstancesOfOneSharedObject) {
  Cell c;
  c.start(R"(plugins:
  - {name: a, type: sim, owns: {in: ["1-8"], out: ["1-8"]},
     params: {loopback: [{from_out: "1-8", to_in: "1-8"}]}}
  - {name: b, type: sim, owns: {in: ["9-16"], out: ["9-16"]},
     params: {script: [{t: 0, in: 16, value: true}]}})");
  c.tick([](IoImage& img) { img.set_out(3, true); });
  c.tick();
  EXPECT_TRUE(c.image.in(3));
  EXPECT_TRUE(c.image.in(16));
  EXPECT_FALSE(c.image.in(11));
  EXPECT_EQ(c.host.find("b"), 1);
  EXPECT_EQ(c.host.find("zz"), -1);
}

TEST(PluginHost, MissingPluginNamesInstanceKeyAndDirectories) {
  Cell c;
  auto d = c.load(R"(plugins:
  - name: can0
    type: nosuchbus
)");
  EXPECT_TRUE(has_diag(d, IoError::kPluginNotFound,
                       {"test.yaml:2:5: error 7105: plugin 'can0': plugins[0].type:",
                        "krcell_plugin_nosuchbus.so", "test-plugins"}))
      << test::format_all(d);
  EXPECT_EQ(c.host.size(), 0u);
}

TEST(PluginHost, AbiMismatchIsRefusedBeforeTheFactoryRuns) {
  Cell c;
  auto d = c.load("plugins: [{name: old, type: test_badabi}]");
  EXPECT_TRUE(
      has_diag(d, IoError::kPluginAbiMismatch,
               {"plugin 'old'", "built for plugin ABI " + std::to_string(kPluginAbiVersion + 41),
                "this controller has ABI " + std::to_string(kPluginAbiVersion)}))
      << test::format_all(d);
}

TEST(PluginHost, SharedObjectWithoutAbiSymbol) {
  Cell c;
  auto d = c.load("plugins: [{name: x, type: test_noabi}]");
  EXPECT_TRUE(has_diag(d, IoError::kPluginNoAbi, {"plugin 'x'", "krcell_io_plugin_abi"}))
      << test::format_all(d);
}

TEST(PluginHost, ExplicitPathThatIsNotALibrary) {
  Cell c;
  auto d = c.load("plugins: [{name: x, type: ./harness.h.so}]");
  EXPECT_TRUE(has_diag(d, IoError::kPluginNotFound, {"plugin 'x'", "does not exist"}))
      << test::format_all(d);
}

TEST(PluginHost, BadParameterNamesFullKeyAndPosition) {
  Cell c;
  auto d = c.load(R"(plugins:
  - name: sim0
    type: sim
    owns: {in: ["1-8"], out: ["1-8"]}
    params:
      loopback:
        - {from_out: "1-8", to_in: "1-8", delay_ms: -5}
)");
  EXPECT_TRUE(has_diag(d, IoError::kPluginBadParam,
                       {"test.yaml:7:53: error 7110: plugin 'sim0': "
                        "plugins[0].params.loopback[0].delay_ms: '-5' is outside"}))
      << test::format_all(d);
  EXPECT_EQ(c.host.size(), 0u);
}

TEST(PluginHost, UnknownParameterIsAnError) {
  Cell c;
  auto d = c.load(R"(plugins:
  - {name: sim0, type: sim, owns: {in: ["1-8"]}, params: {loopbak: []}})");
  EXPECT_TRUE(has_diag(d, IoError::kPluginBadParam, {"plugins[0].params.loopbak", "unknown key"}))
      << test::format_all(d);
}

TEST(PluginHost, ParameterNeedingUnownedRange) {
  Cell c;
  auto d = c.load(R"(plugins:
  - {name: sim0, type: sim, owns: {in: ["1-8"], out: ["1-8"]},
     params: {loopback: [{from_out: "1-8", to_in: "9-16"}]}})");
  EXPECT_TRUE(has_diag(
      d, IoError::kPluginBadParam,
      {"plugins[0].params.loopback[0].to_in", "in 9-16 is not owned", "owns: in 1-8, out 1-8"}))
      << test::format_all(d);
}

TEST(PluginHost, OneBadInstanceLoadsNothing) {
  Cell c;
  auto d = c.load(R"(plugins:
  - {name: good, type: sim, owns: {in: ["1-8"]}}
  - {name: bad, type: test_badabi}
)");
  EXPECT_EQ(d.size(), 1u) << test::format_all(d);
  EXPECT_EQ(c.host.size(), 0u);
}

TEST(PluginHost, ActivateFailureIsReported) {
  Cell c;
  ASSERT_TRUE(c.load(R"(plugins:
  - {name: sim0, type: sim, owns: {in: ["1-8"]}}
  - {name: dev, type: test_lossy, owns: {in: ["9-10"], out: ["9-10"]}, params: {fail_activate: true}}
)")
                  .empty());
  auto d = c.host.activate();
  EXPECT_TRUE(has_diag(d, IoError::kPluginActivateFailed, {"plugin 'dev'", "boot-up"}))
      << test::format_all(d);
  EXPECT_EQ(c.host.info(0).state, LifecycleState::kInactive);  // rolled back
}

TEST(PluginHost, BuiltinSimIsTheEmbeddedDefault) {
  HostOptions o = test::test_options();
  o.plugin_dirs.clear();  // no shared objects at all
  PluginHost host(o);
  host.register_builtin("sim", [] { return plugins::sim::create_sim_plugin(); });
  auto d = host.load_default_sim();
  ASSERT_TRUE(d.empty()) << test::format_all(d);
  ASSERT_TRUE(host.activate().empty());
  EXPECT_TRUE(host.info(0).library.empty());
  IoImage img;
  host.exchange_inputs(RobotTime{0}, img);
  EXPECT_TRUE(img.in_valid(1));
  EXPECT_TRUE(img.in_valid(1024));
  EXPECT_TRUE(img.in(1025));
  EXPECT_TRUE(img.anin_valid(32));
}

TEST(PluginHost, DeviceLossGivesSafeStateAndRecoversAutomatically) {
  Cell c;
  c.start(R"(plugins:
  - name: dev
    type: test_lossy
    owns:
      in: ["1-3"]
      out: [{range: "1", safe: off}, {range: "2", safe: on}, {range: "3", safe: hold}]
    params: {lose_at_s: 0.120, recover_at_s: 0.240}
)");
  // The program sets all three outputs TRUE, FALSE, TRUE from the start.
  auto program = [](IoImage& img) {
    img.set_out(1, true);
    img.set_out(2, false);
    img.set_out(3, true);
  };
  std::vector<bool> seen_lost, seen_recovered;
  for (int k = 0; k < 40; ++k) {
    const RobotTime t = c.now;
    c.tick(program);
    // $IN[1..3] mirror what the device was handed in the previous tick's step 6.
    const bool lost_now = t >= 120ms && t < 240ms;
    const bool lost_before = t - c.cycle >= 120ms && t - c.cycle < 240ms;
    if (k == 0) continue;
    EXPECT_EQ(c.image.in_valid(1), !lost_now) << "t=" << t.count();
    if (lost_before) {
      EXPECT_FALSE(c.image.in(1)) << "safe off";
      EXPECT_TRUE(c.image.in(2)) << "safe on";
      EXPECT_TRUE(c.image.in(3)) << "hold";
    } else {
      EXPECT_TRUE(c.image.in(1));
      EXPECT_FALSE(c.image.in(2));
      EXPECT_TRUE(c.image.in(3));
    }
    // The program's image is never overwritten by the safe state.
    EXPECT_TRUE(c.image.out(1));
    EXPECT_FALSE(c.image.out(2));
  }
  auto msgs = c.drain();
  int lost = 0, recovered = 0;
  for (const auto& m : msgs) {
    if (m.number == 7151 && m.kind == MessageKind::kDeviceLost) {
      ++lost;
      EXPECT_EQ(m.time, 120ms);
      EXPECT_EQ(m.source_view(), "dev");
    }
    if (m.number == 7154 && m.kind == MessageKind::kDeviceRecovered) {
      ++recovered;
      EXPECT_EQ(m.time, 240ms);
    }
  }
  EXPECT_EQ(lost, 1);
  EXPECT_EQ(recovered, 1);
}

TEST(PluginHost, HoldKeepsTheValueFromBeforeTheLoss) {
  Cell c;
  c.start(R"(plugins:
  - {name: dev, type: test_lossy, owns: {in: ["1"], out: [{range: "1", safe: hold}]},
     params: {lose_at_s: 0.060, recover_at_s: 0.120}}
)");
  // The program toggles $OUT[1] every tick; during the loss the device keeps the last value.
  bool v = false;
  std::vector<bool> handed;
  for (int k = 0; k < 15; ++k) {
    c.tick([&](IoImage& img) { img.set_out(1, v = !v); });
    handed.push_back(c.image.in(1));
  }
  // Loss is seen from t=60ms (tick 5): ticks 6..10 mirror what was handed during ticks 5..9.
  ASSERT_TRUE(handed[5]);  // handed at tick 4 (k even: TRUE), the last value before the loss
  for (int k = 6; k <= 10; ++k) EXPECT_EQ(handed[k], handed[5]) << k;
  EXPECT_NE(handed[11], handed[12]);  // toggling again after the recovery
}

TEST(PluginHost, PluginFaultInvalidatesEverythingAndRecovers) {
  Cell c;
  c.start(R"(plugins:
  - {name: dev, type: test_lossy, owns: {in: ["5-6"], out: [{range: "5-6", safe: off}]},
     params: {fault_at_s: 0.036, fault_until_s: 0.072}}
)");
  std::vector<bool> valid;
  for (int k = 0; k < 10; ++k) {
    c.tick([](IoImage& img) { img.set_out(5, true); });
    valid.push_back(c.image.in_valid(5));
  }
  EXPECT_TRUE(valid[1]);
  EXPECT_FALSE(valid[3]);
  EXPECT_FALSE(valid[5]);
  EXPECT_TRUE(valid[6]);
  auto msgs = c.drain();
  ASSERT_GE(msgs.size(), 2u);
  EXPECT_EQ(msgs[0].number, 7152);
  EXPECT_EQ(msgs[0].time, 36ms);
  EXPECT_EQ(msgs[1].number, 7153);
  EXPECT_EQ(msgs[1].time, 72ms);
  // While faulted, the device was handed the safe state (FALSE) instead of TRUE.
}

// The per-tick status the controller reads without allocating: faulted, degraded, and
// whether a $DIGIN read request will be served.
TEST(PluginHost, PerTickStatusFollowsFaultsAndDeviceLoss) {
  Cell c;
  c.start(R"(plugins:
  - {name: dev, type: test_lossy, owns: {in: ["5-6"], out: ["5-6"]},
     params: {fault_at_s: 0.036, fault_until_s: 0.072, lose_at_s: 0.2, recover_at_s: 0.3}}
  - {name: digin, type: digin, owns: {digin: [2]},
     params: {channels: [{digin: 2, inputs: "5-6"}]}}
)");
  EXPECT_EQ(c.host.status(0).state, LifecycleState::kActive);
  EXPECT_EQ(c.host.status(1).role, PluginInfo::Role::kDerived);
  EXPECT_EQ(c.host.status(7).state, LifecycleState::kUnconfigured);  // bad index: default
  EXPECT_TRUE(c.host.digin_available(2));
  EXPECT_FALSE(c.host.digin_available(1));
  std::vector<HostStatus> st;
  std::vector<InstanceStatus> dev;
  for (int k = 0; k < 30; ++k) {
    c.tick();
    st.push_back(c.host.status());
    dev.push_back(c.host.status(0));
  }
  EXPECT_TRUE(st[1].all_ok());
  EXPECT_EQ(st[1].instances, 2u);
  EXPECT_EQ(st[1].active, 2u);
  EXPECT_EQ(st[3].faulted, 1u);  // t = 36 ms .. 72 ms
  EXPECT_TRUE(dev[3].faulted);
  EXPECT_EQ(dev[3].state, LifecycleState::kFault);
  EXPECT_EQ(dev[3].last_status, CycleStatus::kFault);
  EXPECT_FALSE(st[3].all_ok());
  EXPECT_TRUE(st[7].all_ok());
  EXPECT_EQ(st[20].degraded, 2u);  // t = 240 ms: device lost, its DIGIN word invalid
  EXPECT_EQ(dev[20].last_status, CycleStatus::kDegraded);
  EXPECT_FALSE(dev[20].faulted);
  EXPECT_TRUE(st[28].all_ok());
  c.host.deactivate();
  EXPECT_FALSE(c.host.digin_available(2));
  EXPECT_EQ(c.host.status().active, 0u);
}

TEST(PluginHost, WriteOutsideOwnershipIsDroppedAndReportedOnce) {
  Cell c;
  c.start(R"(plugins:
  - {name: dev, type: test_lossy, owns: {in: ["1-2"], out: ["1-2"]}, params: {violate: true}}
)");
  for (int k = 0; k < 5; ++k) c.tick();
  EXPECT_FALSE(c.image.in(3));
  auto msgs = c.drain();
  int n = 0;
  for (const auto& m : msgs) n += m.number == 7150 ? 1 : 0;
  EXPECT_EQ(n, 1);
}

TEST(PluginHost, DeactivatedInstanceInputsBecomeInvalid) {
  Cell c;
  c.start("plugins: [{name: sim0, type: sim, owns: {in: [\"1-8\"], out: [\"1-8\"]}}]");
  c.tick();
  EXPECT_TRUE(c.image.in_valid(1));
  EXPECT_TRUE(c.host.deactivate().empty());
  c.tick();
  EXPECT_FALSE(c.image.in_valid(1));
  EXPECT_FALSE(c.image.out_valid(1));
  EXPECT_EQ(c.host.info(0).state, LifecycleState::kInactive);
}

TEST(PluginHost, OverlapWithAlreadyLoadedInstance) {
  Cell c;
  ASSERT_TRUE(c.load("plugins: [{name: a, type: sim, owns: {in: [\"1-8\"]}}]").empty());
  CellPluginConfig more;
  auto d = parse_plugins_section(YAML::Load("plugins: [{name: b, type: sim, owns: {in: [\"8\"]}}]"),
                                 "more.yaml", IoSize::k1024, more);
  ASSERT_TRUE(d.empty());
  d = c.host.load(more);
  EXPECT_TRUE(has_diag(d, IoError::kConfigOverlap, {"plugin 'b'", "owned by plugin 'a'"}))
      << test::format_all(d);
}

}  // namespace
}  // namespace krcell::io
