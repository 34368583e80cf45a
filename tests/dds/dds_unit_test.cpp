// In-process tests of the bridge's building blocks: command rules, lock-free buffers,
// conversions.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "bridge.h"
#include "config.h"
#include "convert.h"
#include "security.h"
#include "spsc.h"

using namespace krcell::dds;

namespace {

Command cmd(CommandKind k, std::string_view name = {}, std::int64_t number = 0, double real = 0,
            std::string_view value = {}) {
  Command c;
  c.kind = k;
  c.name = name;
  c.number = number;
  c.real_value = real;
  c.value = value;
  return c;
}

Result check(const Command& c, Mode mode = Mode::EX, bool ack = false) {
  return check_command(c, mode, ack, 4096).code;
}

}  // namespace

TEST(CommandRules, StartOnlyInEx) {
  EXPECT_EQ(check(cmd(CommandKind::Start), Mode::EX), Result::Ok);
  for (Mode m : {Mode::T1, Mode::T2, Mode::AUT})
    EXPECT_EQ(check(cmd(CommandKind::Start), m), Result::RefusedMode) << to_string(m);
}

TEST(CommandRules, MovingRefusedWhileAckPending) {
  EXPECT_EQ(check(cmd(CommandKind::Start), Mode::EX, true), Result::RefusedAckPending);
  // Stopping, resetting, cancelling and acknowledging must stay possible.
  for (CommandKind k :
       {CommandKind::Stop, CommandKind::Reset, CommandKind::Cancel, CommandKind::Acknowledge})
    EXPECT_EQ(check(cmd(k), Mode::EX, true), Result::Ok) << to_string(k);
}

TEST(CommandRules, OverrideRange) {
  EXPECT_EQ(check(cmd(CommandKind::SetOverride, {}, 0, 0.0)), Result::Ok);
  EXPECT_EQ(check(cmd(CommandKind::SetOverride, {}, 0, 100.0)), Result::Ok);
  for (double v : {-0.001, 100.001, std::numeric_limits<double>::quiet_NaN(),
                   std::numeric_limits<double>::infinity()})
    EXPECT_EQ(check(cmd(CommandKind::SetOverride, {}, 0, v)), Result::InvalidArgument) << v;
}

TEST(CommandRules, Arguments) {
  EXPECT_EQ(check(cmd(CommandKind::SelectProgram, "DEMO")), Result::Ok);
  EXPECT_EQ(check(cmd(CommandKind::SelectProgram, "Program/cell_1/DEMO")), Result::Ok);
  for (const char* bad : {"", "../etc/passwd", "/abs", "A B", "dir//x", "x/"})
    EXPECT_EQ(check(cmd(CommandKind::SelectProgram, bad)), Result::InvalidArgument) << bad;
  EXPECT_EQ(check(cmd(CommandKind::BlockSelection, "DEMO", 1)), Result::Ok);
  EXPECT_EQ(check(cmd(CommandKind::BlockSelection, "DEMO", 0)), Result::InvalidArgument);
  EXPECT_EQ(check(cmd(CommandKind::BlockSelection, "", 3)), Result::InvalidArgument);
  EXPECT_EQ(check(cmd(CommandKind::BlockSelection, "1DEMO", 3)), Result::InvalidArgument);
  EXPECT_EQ(check(cmd(CommandKind::WriteVariable, "COUNT", 0, 0, "3")), Result::Ok);
  EXPECT_EQ(check(cmd(CommandKind::WriteVariable, "$OV_PRO", 0, 0, "50")), Result::Ok);
  EXPECT_EQ(check(cmd(CommandKind::WriteVariable, "P[2].X", 0, 0, "1.5")), Result::Ok);
  EXPECT_EQ(check(cmd(CommandKind::WriteVariable, "P[2", 0, 0, "1")), Result::InvalidArgument);
  EXPECT_EQ(check(cmd(CommandKind::WriteVariable, "COUNT", 0, 0, "")), Result::InvalidArgument);
  EXPECT_EQ(check(cmd(CommandKind::WriteVariable, "COUNT", 0, 0, "1\n2")), Result::InvalidArgument);
  EXPECT_EQ(check(cmd(CommandKind::SetSimInput, {}, 1)), Result::Ok);
  EXPECT_EQ(check(cmd(CommandKind::SetSimInput, {}, 4096)), Result::Ok);
  EXPECT_EQ(check(cmd(CommandKind::SetSimInput, {}, 0)), Result::InvalidArgument);
  EXPECT_EQ(check(cmd(CommandKind::SetSimInput, {}, 4097)), Result::InvalidArgument);
  EXPECT_EQ(check_command(cmd(CommandKind::SetSimInput, {}, 1025), Mode::EX, false, 1024).code,
            Result::InvalidArgument);
  EXPECT_EQ(check(cmd(CommandKind::CalibrateBase, {}, 1)), Result::Ok);
  EXPECT_EQ(check(cmd(CommandKind::CalibrateBase, {}, 32)), Result::Ok);
  EXPECT_EQ(check(cmd(CommandKind::CalibrateBase, {}, 33)), Result::InvalidArgument);
  EXPECT_EQ(check(cmd(CommandKind::Acknowledge, {}, -1)), Result::InvalidArgument);
  EXPECT_EQ(check(cmd(static_cast<CommandKind>(42))), Result::UnknownCommand);
}

TEST(CommandRules, HotEditAndDialogArguments) {
  EXPECT_EQ(check(cmd(CommandKind::HotEdit, "XP1", 0, 0, "BASE 1,2,3,0,0,0")), Result::Ok);
  EXPECT_EQ(check(cmd(CommandKind::HotEdit, "XP1", 0, 0, "tts 0.5, -1")), Result::Ok);
  EXPECT_EQ(check(cmd(CommandKind::HotEdit, "", 0, 0, "BASE 1")), Result::InvalidArgument);
  EXPECT_EQ(check(cmd(CommandKind::HotEdit, "XP1", 0, 0, "JOINT 1")), Result::InvalidArgument);
  EXPECT_EQ(check(cmd(CommandKind::HotEdit, "XP1", 0, 0, "BASE")), Result::InvalidArgument);
  EXPECT_EQ(check(cmd(CommandKind::HotEdit, "XP1", 0, 0, "BASE 1,,2")), Result::InvalidArgument);
  EXPECT_EQ(check(cmd(CommandKind::HotEdit, "XP1", 0, 0, "BASE 1,2,3,4,5,6,7")),
            Result::InvalidArgument);
  EXPECT_EQ(check(cmd(CommandKind::HotEdit, "XP1", 0, 0, "BASE inf")), Result::InvalidArgument);
  EXPECT_EQ(check(cmd(CommandKind::HotEditUndo, "")), Result::Ok);
  EXPECT_EQ(check(cmd(CommandKind::HotEditUndo, "a b")), Result::InvalidArgument);
  EXPECT_EQ(check(cmd(CommandKind::HotEditSave)), Result::Ok);
  EXPECT_EQ(check(cmd(CommandKind::DialogAnswer, {}, 4, 0, "7")), Result::Ok);
  EXPECT_EQ(check(cmd(CommandKind::DialogAnswer, {}, 4, 0, "8")), Result::InvalidArgument);
  EXPECT_EQ(check(cmd(CommandKind::DialogAnswer, {}, 4, 0, "")), Result::InvalidArgument);
  EXPECT_EQ(check(cmd(CommandKind::DialogAnswer, {}, 0, 0, "1")), Result::InvalidArgument);
  Name sys;
  Frame f;
  ASSERT_TRUE(parse_hotedit_value(" world 1.5,-2, 3 ,4,5,6", sys, f));
  EXPECT_EQ(sys.view(), "WORLD");
  EXPECT_DOUBLE_EQ(f.x, 1.5);
  EXPECT_DOUBLE_EQ(f.y, -2);
  EXPECT_DOUBLE_EQ(f.z, 3);
  EXPECT_DOUBLE_EQ(f.c, 6);
  ASSERT_TRUE(parse_hotedit_value("TCP 0,0,2", sys, f));
  EXPECT_DOUBLE_EQ(f.z, 2);
  EXPECT_DOUBLE_EQ(f.a, 0);
  EXPECT_EQ(to_string(CommandKind::DialogAnswer), "dialog_answer");
}

TEST(FixedString, Truncates) {
  FixedString<4> s("abcdef");
  EXPECT_EQ(s.view(), "abcd");
  EXPECT_STREQ(s.c_str(), "abcd");
  s = "xy";
  EXPECT_EQ(s.size(), 2U);
}

TEST(TripleBuffer, ReaderSeesLatestCompleteValue) {
  struct Big {
    std::uint64_t a[64];
  };
  TripleBuffer<Big> tb;
  EXPECT_EQ(tb.read(), nullptr);
  std::atomic<bool> done{false};
  std::atomic<std::uint64_t> last{0};
  std::uint64_t reads = 0, torn = 0, backwards = 0;
  std::thread reader([&] {
    while (!done.load()) {
      if (const Big* b = tb.read()) {
        ++reads;
        for (auto v : b->a) torn += v != b->a[0] ? 1 : 0;
        backwards += b->a[0] < last.load() ? 1 : 0;
        last.store(b->a[0]);
      }
    }
  });
  constexpr std::uint64_t kWrites = 200000;
  for (std::uint64_t i = 1; i <= kWrites; ++i) {
    Big& b = tb.back();
    for (auto& v : b.a) v = i;
    tb.commit();
  }
  // Wait until the reader has taken the final value.
  while (last != kWrites) std::this_thread::yield();
  done.store(true);
  reader.join();
  EXPECT_EQ(torn, 0U);
  EXPECT_EQ(backwards, 0U);
  EXPECT_GT(reads, 0U);
}

TEST(SpscRing, KeepsOrderAndReportsFull) {
  SpscRing<int> r(3);
  EXPECT_TRUE(r.push(1));
  EXPECT_TRUE(r.push(2));
  EXPECT_TRUE(r.push(3));
  EXPECT_FALSE(r.push(4));
  int v = 0;
  ASSERT_TRUE(r.pop(v));
  EXPECT_EQ(v, 1);
  EXPECT_TRUE(r.push(4));
  for (int want : {2, 3, 4}) {
    ASSERT_TRUE(r.pop(v));
    EXPECT_EQ(v, want);
  }
  EXPECT_FALSE(r.pop(v));
}

TEST(SpscRing, ConcurrentTransferIsLosslessAndOrdered) {
  SpscRing<std::uint64_t> r(16);
  constexpr std::uint64_t kN = 300000;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kN; ++i)
      while (!r.push(i)) std::this_thread::yield();
  });
  std::uint64_t expect = 0, v = 0;
  while (expect < kN)
    if (r.pop(v)) {
      ASSERT_EQ(v, expect);
      ++expect;
    }
  producer.join();
}

TEST(Convert, QuaternionMatchesKrlAbc) {
  // R = Rz(A)*Ry(B)*Rx(C): compare the quaternion's rotation of unit vectors with the matrix.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> deg(-180.0, 180.0);
  for (int n = 0; n < 1000; ++n) {
    const double a = deg(rng), b = deg(rng) / 2, c = deg(rng);
    const Quaternion q = abc_to_quaternion(a, b, c);
    EXPECT_NEAR(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w, 1.0, 1e-12);
    const double ra = a * std::numbers::pi / 180, rb = b * std::numbers::pi / 180,
                 rc = c * std::numbers::pi / 180;
    const double ca = std::cos(ra), sa = std::sin(ra), cb = std::cos(rb), sb = std::sin(rb),
                 cc = std::cos(rc), sc = std::sin(rc);
    const double R[3][3] = {{ca * cb, ca * sb * sc - sa * cc, ca * sb * cc + sa * sc},
                            {sa * cb, sa * sb * sc + ca * cc, sa * sb * cc - ca * sc},
                            {-sb, cb * sc, cb * cc}};
    const double Q[3][3] = {
        {1 - 2 * (q.y * q.y + q.z * q.z), 2 * (q.x * q.y - q.z * q.w), 2 * (q.x * q.z + q.y * q.w)},
        {2 * (q.x * q.y + q.z * q.w), 1 - 2 * (q.x * q.x + q.z * q.z), 2 * (q.y * q.z - q.x * q.w)},
        {2 * (q.x * q.z - q.y * q.w), 2 * (q.y * q.z + q.x * q.w),
         1 - 2 * (q.x * q.x + q.y * q.y)}};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) ASSERT_NEAR(Q[i][j], R[i][j], 1e-12) << a << " " << b << " " << c;
  }
}

TEST(Convert, JointStateInRadians) {
  CellSnapshot s;
  s.axes_deg = {0, -90, 90, 0, 45, 180};
  s.wall_ns = 1'700'000'000'123'456'789;
  sensor_msgs::msg::dds_::JointState_ j;
  to_joint_state(s, j);
  ASSERT_EQ(j.position().size(), 6U);
  EXPECT_EQ(j.name()[0], "A1");
  EXPECT_EQ(j.name()[5], "A6");
  EXPECT_DOUBLE_EQ(j.position()[1], -std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(j.position()[5], std::numbers::pi);
  EXPECT_EQ(j.header().stamp().sec(), 1'700'000'000);
  EXPECT_EQ(j.header().stamp().nanosec(), 123'456'789U);
}

TEST(Convert, IoBitsPackedPerSize) {
  IoSnapshot io;
  io.input_count = 1024;
  io.output_count = 2048;
  io.set_input(1, true);
  io.set_input(1024, true);
  io.set_output(65, true);
  krcell::msg::IoState m;
  to_msg(io, m);
  ASSERT_EQ(m.inputs().size(), 16U);
  ASSERT_EQ(m.outputs().size(), 32U);
  EXPECT_EQ(m.inputs()[0], 1U);
  EXPECT_EQ(m.inputs()[15], std::uint64_t{1} << 63);
  EXPECT_EQ(m.outputs()[1], 1U);
}

TEST(Config, DdsSectionParsed) {
  const YAML::Node n = YAML::Load(
      "domain: 7\nrobot: r1\ndiscovery_server: 127.0.0.1:11811\npublish_rate_hz: 50\n"
      "ros2_mirrors: false\nsecurity: {dir: sec, identity: cell}\n");
  const BridgeConfig c = bridge_config_from_yaml(n, "demo", "robot", "demo.yaml", "/etc/krcell");
  EXPECT_EQ(c.cell, "demo");
  EXPECT_EQ(c.robot, "r1");
  EXPECT_EQ(c.participant.domain_id, 7);
  EXPECT_EQ(c.participant.discovery_server, "127.0.0.1:11811");
  EXPECT_DOUBLE_EQ(c.publish_rate_hz, 50.0);
  EXPECT_FALSE(c.ros2_mirrors);
  EXPECT_EQ(c.participant.security_dir, "/etc/krcell/sec");
  EXPECT_EQ(c.participant.identity, "cell");
  const BridgeConfig d = bridge_config_from_yaml(YAML::Node(), "demo", "robot");
  EXPECT_EQ(d.participant.domain_id, 0);
  EXPECT_DOUBLE_EQ(d.publish_rate_hz, 0.0);
}

TEST(Config, ErrorsNameFileLineAndKey) {
  auto error = [](const char* text) -> std::string {
    try {
      bridge_config_from_yaml(YAML::Load(text), "demo", "robot", "demo.yaml");
    } catch (const DdsError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(error("domain: 1\ndomian: 2\n"), "demo.yaml:2:1: dds: unknown key 'domian'");
  EXPECT_EQ(error("domain: 300\n"), "demo.yaml:1:9: dds: domain must be 0..232");
  EXPECT_EQ(error("domain: x\n"), "demo.yaml:1:9: dds: bad value for 'domain'");
  EXPECT_EQ(error("cell: a/b\n"), "demo.yaml:1:1: dds: cell name 'a/b' must be [A-Za-z0-9_-]+");
  EXPECT_EQ(error("security: {identity: x}\n"), "demo.yaml:1:11: dds: security: 'dir' is required");
}

TEST(SecurityCli, UsageErrors) {
  std::vector<std::string> args = {"security", "init"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  EXPECT_EQ(security_main(static_cast<int>(argv.size()), argv.data()), 2);
  args = {"security", "init", "/tmp/x", "--domains", "5:1"};
  argv.clear();
  for (auto& a : args) argv.push_back(a.data());
  EXPECT_EQ(security_main(static_cast<int>(argv.size()), argv.data()), 2);
}

TEST(Config, ShippedExampleParses) {
  const YAML::Node doc = YAML::LoadFile(KRCELL_SOURCE_DIR "/configs/dds/cell-dds-example.yaml");
  const BridgeConfig c = bridge_config_from_yaml(doc["dds"], "demo", "x", "cell-dds-example.yaml");
  EXPECT_EQ(c.cell, "demo");
  EXPECT_EQ(c.robot, "robot");
  EXPECT_EQ(c.participant.domain_id, 0);
  EXPECT_TRUE(c.ros2_mirrors);
}
