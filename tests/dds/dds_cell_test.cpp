// Integration tests: the fake cell (tests/dds/fake_cell.cpp, the real Bridge) runs as a separate
// process; this test process and probe processes subscribe and command over DDS. Every test
// uses its own domain; discovery is unicast on 127.0.0.1 (multicast does not work on lo).
#include <gtest/gtest.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>

#include "client.h"
#include "convert.h"
#include "proc.h"
#include "security.h"
#include "test_participant.h"

using namespace krcell::dds;
using krcell::dds::test::Child;
namespace m = krcell::msg;
using namespace std::chrono_literals;

namespace {

constexpr auto kWait = 15s;  // generous upper bound for any single condition

std::vector<std::string> cell_args(int domain, const std::string& cell = "cell",
                                   std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {
      FAKE_CELL, "--cell", cell, "--robot", "robot", "--domain", std::to_string(domain)};
  bool has_ds = false;
  for (const auto& e : extra) has_ds |= e == "--discovery-server";
  if (!has_ds) a.push_back("--localhost");
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

std::vector<std::string> probe_args(int domain, std::vector<std::string> extra) {
  std::vector<std::string> a = {
      DDS_PROBE,    "--cell", "cell", "--robot", "robot", "--domain", std::to_string(domain),
      "--localhost"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

struct Participant : krcell::dds::test::TestParticipant {
  using TestParticipant::TestParticipant;
  explicit Participant(int domain) : TestParticipant(domain, "dds_cell_test") {}
};
using krcell::dds::test::client_id;

// Highest n of the fake cell's "handled <n> <kind>" notify messages (commands that reached it).
int handled(const m::MessageWindow& w) {
  int n = 0;
  for (const auto& msg : w.messages()) {
    if (msg.text().rfind("handled ", 0) != 0) continue;
    n = std::max(n, std::stoi(msg.text().substr(8)));
  }
  return n;
}

m::ResultCode send(CellClient& c, m::CommandRequest r) {
  const auto rep = c.command(std::move(r), kWait);
  EXPECT_TRUE(rep.has_value()) << "no reply";
  return rep ? rep->code() : static_cast<m::ResultCode>(999);
}

// The state after a given sequence number (so it reflects everything done before).
m::CellState fresh_state(CellClient& c) {
  const auto now = c.wait_state([](const m::CellState&) { return true; }, kWait);
  EXPECT_TRUE(now.has_value());
  const std::uint64_t seq = now ? now->seq() : 0;
  auto s = c.wait_state([&](const m::CellState& x) { return x.seq() > seq + 2; }, kWait);
  EXPECT_TRUE(s.has_value());
  return s.value_or(m::CellState{});
}

}  // namespace

TEST(DdsCell, SubscriberSeesStateWhileProgramRuns) {
  constexpr int kDomain = 181;
  Child cell(cell_args(kDomain));
  Participant p(kDomain);
  CellClient c(p.p, "cell", "robot", client_id("state"), true);
  ASSERT_TRUE(c.wait_state([](const m::CellState& s) { return s.mode() == m::MODE_EX; }, kWait));
  ASSERT_EQ(send(c, make_request(m::CMD_SELECT_PROGRAM, "DEMO")), m::RESULT_OK);
  ASSERT_EQ(send(c, make_request(m::CMD_START)), m::RESULT_OK);
  const auto first = c.wait_state(
      [](const m::CellState& s) {
        return s.program_state() == m::PROGRAM_RUNNING && s.program() == "DEMO";
      },
      kWait);
  ASSERT_TRUE(first);
  // Keeps coming while running: the main-run pointer moves and axes change.
  const auto later = c.wait_state(
      [&](const m::CellState& s) {
        return s.seq() > first->seq() + 20 && s.axes() != first->axes() &&
               s.main_run().line() != first->main_run().line();
      },
      kWait);
  ASSERT_TRUE(later);
  EXPECT_EQ(later->cell(), "cell");
  EXPECT_EQ(later->robot(), "robot");
  EXPECT_EQ(later->main_run().module_name(), "DEMO");
  ASSERT_EQ(later->call_stack().size(), 1U);
  EXPECT_EQ(later->call_stack()[0].routine(), "DEMO");
  EXPECT_EQ(later->tool_number(), 1);
  EXPECT_DOUBLE_EQ(later->tool().z(), 100.0);
  EXPECT_GT(later->path_velocity_m_s(), 0.0);
  EXPECT_GT(later->stamp().sec(), 1'600'000'000);  // wall clock stamp
  const auto io = c.latest_io();
  ASSERT_TRUE(io);
  EXPECT_EQ(io->input_count(), 4096U);
  EXPECT_EQ(io->inputs().size(), 64U);
  ASSERT_EQ(io->analog_inputs().size(), 2U);
  ASSERT_EQ(io->validity().size(), 1U);
  EXPECT_EQ(io->validity()[0].owner(), "sim");
}

TEST(DdsCell, EveryCommandWorks) {
  constexpr int kDomain = 182;
  Child cell(cell_args(kDomain, "cell", {"--ack-pending"}));
  Participant p(kDomain);
  CellClient c(p.p, "cell", "robot", client_id("cmds"), true);
  ASSERT_TRUE(c.wait_state([](const m::CellState& s) { return s.ack_pending(); }, kWait));
  // acknowledge (all), then the pending flag clears
  EXPECT_EQ(send(c, make_request(m::CMD_ACKNOWLEDGE, {}, 0, 0)), m::RESULT_OK);
  EXPECT_TRUE(c.wait_state([](const m::CellState& s) { return !s.ack_pending(); }, kWait));
  EXPECT_EQ(send(c, make_request(m::CMD_SELECT_PROGRAM, "DEMO")), m::RESULT_OK);
  EXPECT_EQ(send(c, make_request(m::CMD_BLOCK_SELECTION, "DEMO", 0, 7)), m::RESULT_OK);
  EXPECT_TRUE(c.wait_state([](const m::CellState& s) { return s.main_run().line() == 7; }, kWait));
  EXPECT_EQ(send(c, make_request(m::CMD_SET_OVERRIDE, {}, 37.5)), m::RESULT_OK);
  EXPECT_TRUE(
      c.wait_state([](const m::CellState& s) { return s.override_percent() == 37.5; }, kWait));
  EXPECT_EQ(send(c, make_request(m::CMD_WRITE_VARIABLE, "COUNTER", 0, 0, "42")), m::RESULT_OK);
  EXPECT_TRUE(c.wait_datalist(
      [](const m::DatalistChange& d) { return d.variable() == "COUNTER" && d.value() == "42"; },
      kWait));
  EXPECT_EQ(send(c, make_request(m::CMD_SET_SIM_INPUT, {}, 0, 70, {}, true)), m::RESULT_OK);
  EXPECT_TRUE(c.wait_io(
      [](const m::IoState& io) {
        return io.inputs().size() > 1 && (io.inputs()[1] & (1ULL << 5)) != 0;  // $IN[70]
      },
      kWait));
  EXPECT_EQ(send(c, make_request(m::CMD_CALIBRATE_BASE, {}, 0, 3)), m::RESULT_OK);
  const auto cal =
      c.wait_calibration([](const m::BaseCalibration& b) { return b.base_number() == 3; }, kWait);
  ASSERT_TRUE(cal);
  EXPECT_DOUBLE_EQ(cal->base_in_world().x(), 300.0);
  EXPECT_EQ(send(c, make_request(m::CMD_START)), m::RESULT_OK);
  EXPECT_TRUE(c.wait_state(
      [](const m::CellState& s) { return s.program_state() == m::PROGRAM_RUNNING; }, kWait));
  EXPECT_EQ(send(c, make_request(m::CMD_STOP)), m::RESULT_OK);
  EXPECT_TRUE(c.wait_state(
      [](const m::CellState& s) { return s.program_state() == m::PROGRAM_STOPPED; }, kWait));
  EXPECT_EQ(send(c, make_request(m::CMD_RESET)), m::RESULT_OK);
  EXPECT_TRUE(c.wait_state(
      [](const m::CellState& s) { return s.program_state() == m::PROGRAM_SELECTED; }, kWait));
  EXPECT_EQ(send(c, make_request(m::CMD_CANCEL)), m::RESULT_OK);
  EXPECT_TRUE(c.wait_state(
      [](const m::CellState& s) { return s.program_state() == m::PROGRAM_NONE; }, kWait));
  // The controller's own refusals come back with its code and text.
  const auto r = c.command(make_request(m::CMD_SELECT_PROGRAM, "missing_prog"), kWait);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->code(), m::RESULT_REFUSED_STATE);
  EXPECT_EQ(r->text(), "program not found");
  EXPECT_EQ(r->kind(), m::CMD_SELECT_PROGRAM);
}

TEST(DdsCell, RefusedAndMalformedCommandsChangeNothing) {
  constexpr int kDomain = 183;
  Child cell(cell_args(kDomain, "cell", {"--mode", "T1"}));
  Participant p(kDomain);
  CellClient c(p.p, "cell", "robot", client_id("refuse"), true);
  ASSERT_EQ(send(c, make_request(m::CMD_SELECT_PROGRAM, "DEMO")), m::RESULT_OK);
  ASSERT_EQ(send(c, make_request(m::CMD_SET_OVERRIDE, {}, 50)), m::RESULT_OK);
  const auto w0 = c.wait_messages([](const m::MessageWindow& w) { return handled(w) == 2; }, kWait);
  ASSERT_TRUE(w0);

  // Remote start outside #EX.
  for (const char* mode : {"T1", "T2", "AUT"}) {
    cell.send(std::string("mode ") + mode);
    ASSERT_TRUE(
        c.wait_state([&](const m::CellState& s) { return to_string(s.mode()) == mode; }, kWait));
    EXPECT_EQ(send(c, make_request(m::CMD_START)), m::RESULT_REFUSED_MODE) << mode;
  }
  // Moving command while an acknowledgement is pending.
  cell.send("mode EX");
  cell.send("ack");
  ASSERT_TRUE(c.wait_state(
      [](const m::CellState& s) { return s.mode() == m::MODE_EX && s.ack_pending(); }, kWait));
  EXPECT_EQ(send(c, make_request(m::CMD_START)), m::RESULT_REFUSED_ACK_PENDING);

  // Malformed and out-of-range arguments.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::pair<m::CommandRequest, m::ResultCode>> bad = {
      {make_request(m::CMD_SET_OVERRIDE, {}, 150), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_SET_OVERRIDE, {}, -1), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_SET_OVERRIDE, {}, nan), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_SELECT_PROGRAM, ""), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_SELECT_PROGRAM, "../../etc/passwd"), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_SELECT_PROGRAM, std::string(300, 'A')), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_BLOCK_SELECTION, "DEMO", 0, 0), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_BLOCK_SELECTION, "DEMO", 0, -4), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_WRITE_VARIABLE, "X Y", 0, 0, "1"), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_WRITE_VARIABLE, "COUNTER", 0, 0, ""), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_SET_SIM_INPUT, {}, 0, 0, {}, true), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_SET_SIM_INPUT, {}, 0, 5000, {}, true), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_CALIBRATE_BASE, {}, 0, 0), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_CALIBRATE_BASE, {}, 0, 33), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_ACKNOWLEDGE, {}, 0, -5), m::RESULT_INVALID_ARGUMENT},
      {make_request(static_cast<m::CommandKind>(99)), m::RESULT_UNKNOWN_COMMAND},
  };
  for (auto& [req, want] : bad) {
    const auto kind = req.kind();
    EXPECT_EQ(send(c, req), want) << "kind " << kind << " name '" << req.name().substr(0, 20)
                                  << "' number " << req.number() << " real " << req.real_value();
  }
  // Nothing reached the controller and nothing changed.
  const m::CellState s = fresh_state(c);
  EXPECT_EQ(s.program_state(), m::PROGRAM_SELECTED);
  EXPECT_EQ(s.override_percent(), 50.0);
  EXPECT_EQ(s.main_run().line(), 1);
  const auto io = c.latest_io();
  ASSERT_TRUE(io);
  for (auto w : io->inputs()) EXPECT_EQ(w, 0U);
  const auto w1 = c.wait_messages([](const m::MessageWindow&) { return true; }, kWait);
  ASSERT_TRUE(w1);
  EXPECT_EQ(handled(*w1), 2);

  // After the acknowledgement the same start is accepted.
  EXPECT_EQ(send(c, make_request(m::CMD_ACKNOWLEDGE, {}, 0, 0)), m::RESULT_OK);
  ASSERT_TRUE(c.wait_state([](const m::CellState& x) { return !x.ack_pending(); }, kWait));
  EXPECT_EQ(send(c, make_request(m::CMD_START)), m::RESULT_OK);
}

TEST(DdsCell, LateJoinerGetsConfigMessagesAndPlugins) {
  constexpr int kDomain = 184;
  Child cell(cell_args(kDomain, "cell", {"--ack-pending"}));
  {
    Participant early(kDomain);
    CellClient c(early.p, "cell", "robot", client_id("early"), false);
    // The cell has been up for a while (100 ticks) before the late joiner appears.
    ASSERT_TRUE(c.wait_state([](const m::CellState& s) { return s.seq() > 100; }, kWait));
  }
  Participant late(kDomain);
  CellClient c(late.p, "cell", "robot", client_id("late"), false);
  const auto cfg = c.wait_config(kWait);
  ASSERT_TRUE(cfg);
  EXPECT_EQ(cfg->robot_model(), "kr6-2");
  EXPECT_DOUBLE_EQ(cfg->opw().c1(), 675.0);
  ASSERT_EQ(cfg->tools().size(), 1U);
  EXPECT_EQ(cfg->tools()[0].name(), "GRIPPER");
  ASSERT_EQ(cfg->bases().size(), 1U);
  EXPECT_DOUBLE_EQ(cfg->bases()[0].value().x(), 1000.0);
  const auto w =
      c.wait_messages([](const m::MessageWindow& x) { return !x.messages().empty(); }, kWait);
  ASSERT_TRUE(w);
  EXPECT_EQ(w->messages()[0].kind(), m::MESSAGE_ACK);
  EXPECT_FALSE(w->messages()[0].acknowledged());
  const auto pl = c.wait_plugins([](const m::PluginsState&) { return true; }, kWait);
  ASSERT_TRUE(pl);
  ASSERT_EQ(pl->plugins().size(), 2U);
  ASSERT_EQ(pl->plugins()[1].devices().size(), 1U);
  EXPECT_EQ(pl->plugins()[1].devices()[0].node_id(), 5U);
  EXPECT_EQ(pl->plugins()[1].devices()[0].state(), "operational");
}

TEST(DdsCell, CellKeepsPublishingWhileSubscriberKilledAndRestarted) {
  constexpr int kDomain = 185;
  Child cell(cell_args(kDomain));
  Participant p(kDomain);
  CellClient c(p.p, "cell", "robot", client_id("watch"), false);
  Child probe(probe_args(kDomain, {"--states", "100000000", "--timeout-ms", "60000"}));
  ASSERT_TRUE(c.wait_state([](const m::CellState& s) { return s.seq() > 10; }, kWait));
  probe.kill_now();
  const auto at_kill = c.wait_state([](const m::CellState&) { return true; }, kWait);
  ASSERT_TRUE(at_kill);
  // The cell goes on: 50 more ticks arrive here after the subscriber died.
  ASSERT_TRUE(
      c.wait_state([&](const m::CellState& s) { return s.seq() > at_kill->seq() + 50; }, kWait));
  Child again(probe_args(kDomain, {"--states", "20"}));
  EXPECT_EQ(again.wait(kWait), 0);
  ASSERT_TRUE(
      c.wait_state([&](const m::CellState& s) { return s.seq() > at_kill->seq() + 100; }, kWait));
  EXPECT_TRUE(cell.running());
  EXPECT_EQ(cell.wait(0ms), -1);  // still running
}

TEST(DdsCell, Ros2MirrorsReadableWithRosTypes) {
  constexpr int kDomain = 186;
  Child cell(cell_args(kDomain));
  Participant p(kDomain);
  CellClient c(p.p, "cell", "robot", client_id("ros"), true);
  ASSERT_EQ(send(c, make_request(m::CMD_SELECT_PROGRAM, "DEMO")), m::RESULT_OK);
  ASSERT_EQ(send(c, make_request(m::CMD_START)), m::RESULT_OK);  // axes move
  Child probe(probe_args(kDomain, {"--ros", "20"}));
  EXPECT_EQ(probe.wait(kWait), 0);
}

TEST(DdsCell, QosProfileFileIsAccepted) {
  constexpr int kDomain = 189;
  Child cell(cell_args(kDomain, "cell", {"--qos", QOS_XML}));
  Participant p(kDomain);
  CellClient c(p.p, "cell", "robot", client_id("qos"), true);
  EXPECT_TRUE(c.wait_config(kWait));
  EXPECT_EQ(send(c, make_request(m::CMD_SET_OVERRIDE, {}, 12)), m::RESULT_OK);
}

TEST(DdsSecurity, OnlyOperatorsCanCommand) {
  constexpr int kDomain = 187;
  const std::string dir = testing::TempDir() + "krcell-sec-" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  SecurityInitOptions so;
  so.dir = dir;
  ASSERT_EQ(security_init(so), 0);
  Child cell(cell_args(kDomain, "cell", {"--security", dir, "--identity", "cell"}));

  ParticipantOptions op;
  op.domain_id = kDomain;
  op.localhost_only = true;
  op.security_dir = dir;
  op.identity = "operator";
  Participant operator_p(op);
  CellClient oc(operator_p.p, "cell", "robot", client_id("operator"), true);
  ASSERT_EQ(send(oc, make_request(m::CMD_SET_OVERRIDE, {}, 55)), m::RESULT_OK);
  ASSERT_TRUE(
      oc.wait_state([](const m::CellState& s) { return s.override_percent() == 55; }, kWait));

  // A monitor reads but cannot create a command writer; it never changes anything.
  Child mon_read(
      probe_args(kDomain, {"--security", dir, "--identity", "monitor", "--states", "5"}));
  Child mon_cmd(probe_args(kDomain, {"--security", dir, "--identity", "monitor", "--override", "66",
                                     "--timeout-ms", "4000"}));
  // An unauthenticated participant sees nothing and reaches nothing.
  Child anon_read(probe_args(kDomain, {"--states", "1", "--timeout-ms", "3000"}));
  Child anon_cmd(probe_args(kDomain, {"--override", "77", "--timeout-ms", "3000"}));
  EXPECT_EQ(mon_read.wait(kWait), 0);
  EXPECT_EQ(mon_cmd.wait(kWait), 10);
  EXPECT_EQ(anon_read.wait(kWait), 11);
  EXPECT_EQ(anon_cmd.wait(kWait), 11);
  const m::CellState s = fresh_state(oc);
  EXPECT_EQ(s.override_percent(), 55.0);
  const auto w = oc.wait_messages([](const m::MessageWindow&) { return true; }, kWait);
  ASSERT_TRUE(w);
  EXPECT_EQ(handled(*w), 1);  // only the operator's command reached the controller
  std::filesystem::remove_all(dir);
}

TEST(DdsDiscoveryServer, ThreeCellsAndMonitorThroughOneServer) {
  constexpr int kDomain = 188;
  if (std::string(FAST_DISCOVERY_SERVER).empty() ||
      std::string(FAST_DISCOVERY_SERVER).find("NOTFOUND") != std::string::npos)
    GTEST_SKIP() << "fast-discovery-server not installed (Debian package fastdds-tools)";
  const std::string port = std::to_string(40000 + 10 * kDomain + (getpid() % 10));
  const std::string server = "127.0.0.1:" + port;
  // Start the server binary itself, not the `fastdds` wrapper, so stopping it stops the server.
  Child ds({FAST_DISCOVERY_SERVER, "-i", "0", "-l", "127.0.0.1", "-p", port});
  std::vector<std::unique_ptr<Child>> cells;
  for (const char* name : {"c1", "c2", "c3"})
    cells.push_back(
        std::make_unique<Child>(cell_args(kDomain, name, {"--discovery-server", server})));
  const std::string out =
      testing::TempDir() + "krcell-monitor-" + std::to_string(getpid()) + ".txt";
  Child monitor({DDS_MONITOR, "--domain", std::to_string(kDomain), "--discovery-server", server,
                 "--once", "--expect", "3", "--wait-ms", "20000"},
                out);
  ASSERT_EQ(monitor.wait(30s), 0);
  std::ifstream f(out);
  std::stringstream text;
  text << f.rdbuf();
  for (const char* name : {"== c1/robot  mode EX", "== c2/robot  mode EX", "== c3/robot  mode EX"})
    EXPECT_NE(text.str().find(name), std::string::npos) << name << " missing in:\n" << text.str();
  EXPECT_NE(text.str().find("cells 3"), std::string::npos);

  // Commands work through the server as well.
  ParticipantOptions o;
  o.domain_id = kDomain;
  o.discovery_server = server;
  Participant p(o);
  CellClient c(p.p, "c2", "robot", client_id("ds"), true);
  EXPECT_EQ(send(c, make_request(m::CMD_SET_OVERRIDE, {}, 21)), m::RESULT_OK);
  EXPECT_TRUE(
      c.wait_state([](const m::CellState& s) { return s.override_percent() == 21; }, kWait));
  std::filesystem::remove(out);
}
