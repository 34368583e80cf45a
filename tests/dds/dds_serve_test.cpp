// Integration tests against the real `krcell serve` (not the fake cell): the test cell of
// tests/dds/cells/ (serve.yaml, R1/Program/SERVE_T.SRC ...) is copied into a temporary directory
// per test (persistence writes the .DAT files there, never into the source tree), the cell runs
// as a separate process on its own DDS domain with unicast discovery on 127.0.0.1, and this
// process (and dds_probe processes) subscribe and command over DDS. Every wait is on a
// condition with a bounded timeout.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>

#include "client.h"
#include "convert.h"
#include "proc.h"
#include "test_participant.h"

using namespace krcell::dds;
using krcell::dds::test::Child;
namespace m = krcell::msg;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

constexpr auto kWait = 15s;  // upper bound for any single condition
const char* const kCell = "servetest";
const char* const kRobot = "R1";

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Polls a file (bounded) until pred holds for its text; returns the last text read.
std::string wait_file(const fs::path& p, const std::function<bool(const std::string&)>& pred,
                      std::chrono::milliseconds timeout = kWait) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::string text;
  for (;;) {
    text = read_file(p);
    if (pred(text) || std::chrono::steady_clock::now() >= deadline) return text;
    std::this_thread::sleep_for(20ms);  // polling interval, not a settle time
  }
}

bool contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

// One `krcell serve` process on a private copy of the test cell.
class ServeCell {
 public:
  explicit ServeCell(int domain, std::vector<std::string> extra = {},
                     const std::function<void(const fs::path&)>& prepare = {})
      : domain_(domain) {
    dir_ = fs::path(testing::TempDir()) /
           ("krcell-serve-" + std::to_string(getpid()) + "-" + std::to_string(domain));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    fs::copy(fs::path(CELLS_DIR) / "serve.yaml", dir_ / "serve.yaml");
    fs::copy(fs::path(CELLS_DIR) / "R1", dir_ / "R1", fs::copy_options::recursive);
    fs::create_directories(dir_ / "R1" / "System");
    fs::copy_file(fs::path(KRL_SYSTEM_DIR) / "$CONFIG.DAT", dir_ / "R1" / "System" / "$CONFIG.DAT");
    if (prepare) prepare(dir_);
    std::vector<std::string> args = {KRCELL_BIN, "serve",
                                     "--config", (dir_ / "serve.yaml").string(),
                                     "--domain", std::to_string(domain)};
    args.insert(args.end(), extra.begin(), extra.end());
    proc_.start(args, log().string());
  }
  ~ServeCell() {
    proc_.stop();
    if (!testing::Test::HasFailure()) fs::remove_all(dir_);
  }
  const fs::path& dir() const { return dir_; }
  fs::path dat(const char* module) const {
    return dir_ / "R1" / "Program" / (std::string(module) + ".DAT");
  }
  fs::path log() const { return dir_ / "serve.log"; }
  Child& proc() { return proc_; }
  int domain() const { return domain_; }
  std::string log_text() const { return read_file(log()); }

 private:
  int domain_;
  fs::path dir_;
  Child proc_;
};

struct Participant : krcell::dds::test::TestParticipant {
  using TestParticipant::TestParticipant;
  explicit Participant(int domain) : TestParticipant(domain, "dds_serve_test") {}
};
using krcell::dds::test::client_id;

m::CommandReply send(CellClient& c, m::CommandRequest r) {
  const auto kind = r.kind();
  const auto rep = c.command(std::move(r), kWait);
  EXPECT_TRUE(rep.has_value()) << "no reply to kind " << kind;
  if (!rep) {
    m::CommandReply none;
    none.code(static_cast<m::ResultCode>(999));
    return none;
  }
  return *rep;
}
m::ResultCode code(CellClient& c, m::CommandRequest r) {
  return send(c, std::move(r)).code();
}

// A state produced after everything sent so far was executed (two ticks later).
m::CellState fresh_state(CellClient& c) {
  const auto now = c.wait_state([](const m::CellState&) { return true; }, kWait);
  EXPECT_TRUE(now.has_value());
  const std::uint64_t seq = now ? now->seq() : 0;
  auto s = c.wait_state([&](const m::CellState& x) { return x.seq() > seq + 2; }, kWait);
  EXPECT_TRUE(s.has_value());
  return s.value_or(m::CellState{});
}

auto state_is(m::ProgramState st) {
  return [st](const m::CellState& s) { return s.program_state() == st; };
}

}  // namespace

TEST(DdsServe, SubscriberSeesStateWhileProgramRuns) {
  ServeCell cell(191, {"--mode", "EX"});
  Participant p(cell.domain());
  CellClient c(p.p, kCell, kRobot, client_id("state"), true);
  const auto sel = c.wait_state(state_is(m::PROGRAM_SELECTED), kWait);
  ASSERT_TRUE(sel) << cell.log_text();
  EXPECT_EQ(sel->program(), "SERVE_T");
  EXPECT_EQ(sel->mode(), m::MODE_EX);
  ASSERT_EQ(code(c, make_request(m::CMD_START)), m::RESULT_OK);
  const auto first = c.wait_state(state_is(m::PROGRAM_RUNNING), kWait);
  ASSERT_TRUE(first);
  // While it runs the samples keep coming, the axes move and the main-run pointer moves.
  std::set<int> lines;
  double a1_min = 1e9, a1_max = -1e9, v_max = 0;
  const auto later = c.wait_state(
      [&](const m::CellState& s) {
        lines.insert(s.main_run().line());
        a1_min = std::min(a1_min, s.axes()[0]);
        a1_max = std::max(a1_max, s.axes()[0]);
        v_max = std::max(v_max, s.path_velocity_m_s());
        return s.program_state() == m::PROGRAM_RUNNING && lines.size() >= 2 &&
               a1_max - a1_min > 5.0 && s.seq() > first->seq() + 20;
      },
      kWait);
  ASSERT_TRUE(later) << "lines seen " << lines.size() << ", A1 " << a1_min << ".." << a1_max;
  EXPECT_EQ(later->cell(), kCell);
  EXPECT_EQ(later->robot(), kRobot);
  EXPECT_EQ(later->main_run().module_name(), "SERVE_T");
  ASSERT_GE(later->call_stack().size(), 1U);
  EXPECT_EQ(later->call_stack()[0].routine(), "SERVE_T");
  EXPECT_GT(v_max, 0.0);
  EXPECT_LE(a1_max, 20.0 + 1e-6);  // the program swings A1 between -20 and 20 degrees
  EXPECT_GE(a1_min, -20.0 - 1e-6);
  EXPECT_GT(later->robot_time_s(), first->robot_time_s());
  EXPECT_GT(later->stamp().sec(), 1'600'000'000);
  const auto io = c.latest_io();
  ASSERT_TRUE(io);
  EXPECT_EQ(io->input_count(), 1026U);  // 1024 and the constants $IN[1025], $IN[1026]
}

TEST(DdsServe, EveryCommandWorks) {
  ServeCell cell(192, {"--mode", "EX"});
  Participant p(cell.domain());
  CellClient c(p.p, kCell, kRobot, client_id("cmds"), true);
  ASSERT_TRUE(c.wait_state(state_is(m::PROGRAM_SELECTED), kWait)) << cell.log_text();

  // Override (the controller keeps $OV_PRO as an integer percentage).
  EXPECT_EQ(code(c, make_request(m::CMD_SET_OVERRIDE, {}, 40)), m::RESULT_OK);
  EXPECT_TRUE(
      c.wait_state([](const m::CellState& s) { return s.override_percent() == 40; }, kWait));
  // Write a data-list variable: the controller's persistence writes it into the .DAT.
  EXPECT_EQ(code(c, make_request(m::CMD_WRITE_VARIABLE, "LIMIT", 0, 0, "77")), m::RESULT_OK);
  EXPECT_TRUE(contains(
      wait_file(cell.dat("SERVE_T"), [](const std::string& t) { return contains(t, "LIMIT=77"); }),
      "LIMIT=77"));
  // Block selection: the pointer goes to the statement at or after the line.
  EXPECT_EQ(code(c, make_request(m::CMD_BLOCK_SELECTION, "SERVE_T", 0, 18)), m::RESULT_OK);
  EXPECT_TRUE(
      c.wait_state([](const m::CellState& s) { return s.advance_run().line() == 18; }, kWait));
  EXPECT_EQ(code(c, make_request(m::CMD_RESET)), m::RESULT_OK);

  // Start, then $IN[20] from the sim input makes the program raise an acknowledgement message.
  EXPECT_EQ(code(c, make_request(m::CMD_START)), m::RESULT_OK);
  ASSERT_TRUE(c.wait_state(state_is(m::PROGRAM_RUNNING), kWait));
  EXPECT_EQ(code(c, make_request(m::CMD_SET_SIM_INPUT, {}, 0, 20, {}, true)), m::RESULT_OK);
  EXPECT_TRUE(c.wait_io(
      [](const m::IoState& io) { return !io.inputs().empty() && (io.inputs()[0] & (1ULL << 19)); },
      kWait));
  ASSERT_TRUE(c.wait_state([](const m::CellState& s) { return s.ack_pending(); }, kWait));
  const auto w = c.wait_messages(
      [](const m::MessageWindow& x) {
        for (const auto& msg : x.messages())
          if (msg.number() == 4711 && msg.kind() == m::MESSAGE_ACK) return true;
        return false;
      },
      kWait);
  ASSERT_TRUE(w);
  EXPECT_EQ(code(c, make_request(m::CMD_STOP)), m::RESULT_OK);
  ASSERT_TRUE(c.wait_state(state_is(m::PROGRAM_STOPPED), kWait));
  // A moving command is refused while the acknowledgement is pending; stop/reset never are.
  EXPECT_EQ(code(c, make_request(m::CMD_START)), m::RESULT_REFUSED_ACK_PENDING);
  EXPECT_EQ(fresh_state(c).program_state(), m::PROGRAM_STOPPED);
  std::uint32_t id = 0;
  for (const auto& msg : w->messages())
    if (msg.number() == 4711) id = msg.id();
  EXPECT_EQ(code(c, make_request(m::CMD_ACKNOWLEDGE, {}, 0, id + 1000)), m::RESULT_REFUSED_STATE);
  EXPECT_EQ(code(c, make_request(m::CMD_ACKNOWLEDGE, {}, 0, id)), m::RESULT_OK);
  ASSERT_TRUE(c.wait_state([](const m::CellState& s) { return !s.ack_pending(); }, kWait));
  EXPECT_EQ(code(c, make_request(m::CMD_START)), m::RESULT_OK);
  ASSERT_TRUE(c.wait_state(state_is(m::PROGRAM_RUNNING), kWait));
  // Selection is refused while the program runs.
  EXPECT_EQ(code(c, make_request(m::CMD_SELECT_PROGRAM, "OTHER")), m::RESULT_REFUSED_STATE);
  EXPECT_EQ(fresh_state(c).program(), "SERVE_T");
  EXPECT_EQ(code(c, make_request(m::CMD_STOP)), m::RESULT_OK);
  EXPECT_EQ(code(c, make_request(m::CMD_STOP)), m::RESULT_REFUSED_STATE);  // not running
  EXPECT_EQ(code(c, make_request(m::CMD_RESET)), m::RESULT_OK);
  ASSERT_TRUE(c.wait_state(state_is(m::PROGRAM_SELECTED), kWait));
  EXPECT_EQ(code(c, make_request(m::CMD_CANCEL)), m::RESULT_OK);
  ASSERT_TRUE(c.wait_state(state_is(m::PROGRAM_NONE), kWait));
  EXPECT_TRUE(
      c.wait_program([](const m::ProgramText& t) { return t.selected_module().empty(); }, kWait));
  EXPECT_EQ(code(c, make_request(m::CMD_START)), m::RESULT_REFUSED_STATE);

  // Select another program: it replaces the old one and runs to its end.
  auto rep = send(c, make_request(m::CMD_SELECT_PROGRAM, "other"));
  EXPECT_EQ(rep.code(), m::RESULT_OK) << rep.text();
  const auto other = c.wait_state(
      [](const m::CellState& s) {
        return s.program() == "OTHER" && s.program_state() == m::PROGRAM_SELECTED;
      },
      kWait);
  ASSERT_TRUE(other);
  EXPECT_EQ(other->override_percent(), 40);  // carried over
  EXPECT_TRUE(c.wait_program([](const m::ProgramText& t) { return t.selected_module() == "OTHER"; },
                             kWait));
  EXPECT_EQ(code(c, make_request(m::CMD_START)), m::RESULT_OK);
  ASSERT_TRUE(c.wait_state(state_is(m::PROGRAM_ENDED), kWait));
  EXPECT_TRUE(contains(
      wait_file(cell.dat("OTHER"), [](const std::string& t) { return contains(t, "DONE=1"); }),
      "DONE=1"));
  EXPECT_GT(fresh_state(c).robot_time_s(), other->robot_time_s());  // the cell's clock goes on

  // Not found, and a program that does not compile: the current one stays.
  rep = send(c, make_request(m::CMD_SELECT_PROGRAM, "NOSUCH"));
  EXPECT_EQ(rep.code(), m::RESULT_INVALID_ARGUMENT) << rep.text();
  fs::copy_file(fs::path(CELLS_DIR) / "broken" / "BROKEN.SRC",
                cell.dir() / "R1" / "Program" / "BROKEN.SRC");
  rep = send(c, make_request(m::CMD_SELECT_PROGRAM, "BROKEN"));
  EXPECT_EQ(rep.code(), m::RESULT_FAILED);
  EXPECT_TRUE(std::regex_search(rep.text(), std::regex(R"(BROKEN\.SRC:5:\d+: error \d{4}: )")))
      << rep.text();
  fs::remove(cell.dir() / "R1" / "Program" / "BROKEN.SRC");
  const m::CellState after = fresh_state(c);
  EXPECT_EQ(after.program(), "OTHER");
  EXPECT_EQ(after.program_state(), m::PROGRAM_ENDED);

  // Commands this cell cannot do.
  rep = send(c, make_request(m::CMD_CALIBRATE_BASE, {}, 0, 1));
  EXPECT_EQ(rep.code(), m::RESULT_NOT_SUPPORTED) << rep.text();
  EXPECT_EQ(code(c, make_request(m::CMD_DIALOG_ANSWER, {}, 0, 1, "1")), m::RESULT_REFUSED_STATE);
}

TEST(DdsServe, RemoteStartOnlyInEx) {
  ServeCell cell(193, {"--mode", "T1"});
  Participant p(cell.domain());
  CellClient c(p.p, kCell, kRobot, client_id("mode"), true);
  ASSERT_TRUE(c.wait_state(state_is(m::PROGRAM_SELECTED), kWait)) << cell.log_text();
  const auto rep = send(c, make_request(m::CMD_START));
  EXPECT_EQ(rep.code(), m::RESULT_REFUSED_MODE) << rep.text();
  const m::CellState s = fresh_state(c);
  EXPECT_EQ(s.mode(), m::MODE_T1);
  EXPECT_EQ(s.program_state(), m::PROGRAM_SELECTED);
  // Everything not moving is possible in T1.
  EXPECT_EQ(code(c, make_request(m::CMD_SET_OVERRIDE, {}, 10)), m::RESULT_OK);
}

TEST(DdsServe, MalformedAndOutOfRangeArgumentsChangeNothing) {
  ServeCell cell(194, {"--mode", "EX"});
  Participant p(cell.domain());
  CellClient c(p.p, kCell, kRobot, client_id("bad"), true);
  ASSERT_TRUE(c.wait_state(state_is(m::PROGRAM_SELECTED), kWait)) << cell.log_text();
  ASSERT_EQ(code(c, make_request(m::CMD_SET_OVERRIDE, {}, 50)), m::RESULT_OK);
  const m::CellState before = fresh_state(c);
  ASSERT_EQ(before.override_percent(), 50);

  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::pair<m::CommandRequest, m::ResultCode>> bad = {
      {make_request(m::CMD_SET_OVERRIDE, {}, 150), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_SET_OVERRIDE, {}, -1), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_SET_OVERRIDE, {}, nan), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_SELECT_PROGRAM, ""), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_SELECT_PROGRAM, "../../etc/passwd"), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_SELECT_PROGRAM, std::string(300, 'A')), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_BLOCK_SELECTION, "SERVE_T", 0, 0), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_BLOCK_SELECTION, "SERVE_T", 0, -4), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_BLOCK_SELECTION, "OTHER", 0, 3), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_BLOCK_SELECTION, "SERVE_T", 0, 100000), m::RESULT_REFUSED_STATE},
      {make_request(m::CMD_WRITE_VARIABLE, "X Y", 0, 0, "1"), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_WRITE_VARIABLE, "LIMIT", 0, 0, ""), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_WRITE_VARIABLE, "LIMIT", 0, 0, "'text'"), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_WRITE_VARIABLE, "LIMIT", 0, 0, "99999999999"),
       m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_WRITE_VARIABLE, "LIMIT", 0, 0, "12abc"), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_WRITE_VARIABLE, "NO_SUCH_VAR", 0, 0, "1"), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_SET_SIM_INPUT, {}, 0, 0, {}, true), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_SET_SIM_INPUT, {}, 0, 1025, {}, true), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_SET_SIM_INPUT, {}, 0, 1027, {}, true), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_CALIBRATE_BASE, {}, 0, 0), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_CALIBRATE_BASE, {}, 0, 33), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_ACKNOWLEDGE, {}, 0, -5), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_DIALOG_ANSWER, {}, 0, 1, "9"), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_DIALOG_ANSWER, {}, 0, 0, "1"), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_HOTEDIT, "XP1", 0, 0, "ROBOT 1,2,3,0,0,0"), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_HOTEDIT, "XP1", 0, 0, "BASE 1,2,x"), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_HOTEDIT, "XP1", 0, 0, "BASE 1,2,3,4,5,6,7"), m::RESULT_INVALID_ARGUMENT},
      {make_request(m::CMD_HOTEDIT, "XP1", 0, 0, "BASE 1,2,3,0,0,nan"), m::RESULT_INVALID_ARGUMENT},
      {make_request(static_cast<m::CommandKind>(99)), m::RESULT_UNKNOWN_COMMAND},
  };
  for (const auto& [req, want] : bad) {
    const auto rep = send(c, req);
    EXPECT_EQ(rep.code(), want) << "kind " << req.kind() << " name '" << req.name().substr(0, 20)
                                << "' value '" << req.value() << "' number " << req.number() << ": "
                                << rep.text();
    EXPECT_FALSE(rep.text().empty());
  }
  // Nothing changed: state, override, pointer, inputs; and LIMIT keeps its value in the data
  // list (a good write of another variable afterwards is flushed, LIMIT is still 10 beside it).
  const m::CellState s = fresh_state(c);
  EXPECT_EQ(s.program_state(), m::PROGRAM_SELECTED);
  EXPECT_EQ(s.program(), "SERVE_T");
  EXPECT_EQ(s.override_percent(), 50);
  EXPECT_EQ(s.advance_run().line(), before.advance_run().line());
  const auto io = c.latest_io();
  ASSERT_TRUE(io);
  for (std::size_t w = 0; w < 16; ++w) EXPECT_EQ(io->inputs()[w], 0U) << "$IN word " << w;
  ASSERT_EQ(code(c, make_request(m::CMD_WRITE_VARIABLE, "LEVEL", 0, 0, "3.5")), m::RESULT_OK);
  const std::string dat =
      wait_file(cell.dat("SERVE_T"), [](const std::string& t) { return contains(t, "LEVEL=3.5"); });
  EXPECT_TRUE(contains(dat, "LEVEL=3.5")) << dat;
  EXPECT_TRUE(contains(dat, "LIMIT=10")) << dat;
}

TEST(DdsServe, LateJoinerGetsConfigAndProgramText) {
  ServeCell cell(195, {"--mode", "EX"});
  {
    Participant early(cell.domain());
    CellClient c(early.p, kCell, kRobot, client_id("early"), false);
    ASSERT_TRUE(c.wait_state([](const m::CellState& s) { return s.seq() > 50; }, kWait))
        << cell.log_text();
  }
  Participant late(cell.domain());
  CellClient c(late.p, kCell, kRobot, client_id("late"), false);
  const auto cfg = c.wait_config(kWait);
  ASSERT_TRUE(cfg);
  EXPECT_EQ(cfg->robot_model(), "kr6-2");
  EXPECT_EQ(cfg->cell(), kCell);
  EXPECT_DOUBLE_EQ(cfg->opw().c1(), 675.0);
  const auto prog = c.wait_program([](const m::ProgramText&) { return true; }, kWait);
  ASSERT_TRUE(prog);
  EXPECT_EQ(prog->selected_module(), "SERVE_T");
  ASSERT_GE(prog->modules().size(), 2U);
  EXPECT_EQ(prog->modules()[0].name(), "SERVE_T");
  EXPECT_EQ(prog->modules()[0].source(), read_file(cell.dir() / "R1/Program/SERVE_T.SRC"));
  EXPECT_EQ(prog->modules()[1].name(), "SERVE_T.DAT");
  EXPECT_TRUE(contains(prog->modules()[1].source(), "DECL INT LIMIT=10"));
  bool other = false;
  for (const auto& mod : prog->modules()) other |= mod.name() == "OTHER";
  EXPECT_TRUE(other);
}

TEST(DdsServe, CellKeepsRunningWhileSubscriberKilledAndRestarted) {
  ServeCell cell(196, {"--mode", "EX"});
  Participant p(cell.domain());
  CellClient c(p.p, kCell, kRobot, client_id("watch"), true);
  ASSERT_TRUE(c.wait_state(state_is(m::PROGRAM_SELECTED), kWait)) << cell.log_text();
  ASSERT_EQ(code(c, make_request(m::CMD_START)), m::RESULT_OK);
  const std::vector<std::string> probe = {
      DDS_PROBE,    "--cell", kCell, "--robot", kRobot, "--domain", std::to_string(cell.domain()),
      "--localhost"};
  auto with = [&](std::vector<std::string> extra) {
    auto a = probe;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  Child sub(with({"--states", "100000000", "--timeout-ms", "60000"}));
  ASSERT_TRUE(c.wait_state([](const m::CellState& s) { return s.seq() > 20; }, kWait));
  sub.kill_now();
  const auto at_kill = c.wait_state([](const m::CellState&) { return true; }, kWait);
  ASSERT_TRUE(at_kill);
  // The cell goes on: the program keeps running and 50 more ticks arrive here.
  const auto on = c.wait_state(
      [&](const m::CellState& s) {
        return s.seq() > at_kill->seq() + 50 && s.program_state() == m::PROGRAM_RUNNING;
      },
      kWait);
  ASSERT_TRUE(on);
  Child again(with({"--states", "20"}));
  EXPECT_EQ(again.wait(kWait), 0);
  ASSERT_TRUE(c.wait_state(
      [&](const m::CellState& s) {
        return s.seq() > on->seq() + 50 && s.program_state() == m::PROGRAM_RUNNING &&
               s.robot_time_s() > on->robot_time_s();
      },
      kWait));
  EXPECT_EQ(cell.proc().wait(0ms), -1);  // still running
}

TEST(DdsServe, DatalistChangesArePublished) {
  ServeCell cell(197, {"--mode", "EX"});
  Participant p(cell.domain());
  CellClient c(p.p, kCell, kRobot, client_id("dl"), true);
  ASSERT_TRUE(c.wait_state(state_is(m::PROGRAM_SELECTED), kWait)) << cell.log_text();
  if (contains(cell.log_text(), "data-list events: off"))
    GTEST_SKIP() << "the controller has no ProgramRun::set_datalist_listener yet (contract B)";
  ASSERT_EQ(code(c, make_request(m::CMD_START)), m::RESULT_OK);
  // The program increments COUNTER once per swing; the subscriber sees it grow. Changes are
  // batched per data-list flush, so the advance run may have counted more than once in between.
  const auto three = c.wait_datalist(
      [](const m::DatalistChange& d) {
        return d.variable() == "COUNTER" && std::stoi(d.value()) >= 3;
      },
      30s);
  ASSERT_TRUE(three);
  EXPECT_EQ(three->cell(), kCell);
  EXPECT_EQ(three->robot(), kRobot);
  EXPECT_EQ(three->module_name(), "SERVE_T");
  EXPECT_GT(three->robot_time_s(), 0.0);
  // seq -> value of every COUNTER change (the predicate may run more than once per sample).
  std::map<std::uint64_t, int> seen;
  c.wait_datalist(
      [&](const m::DatalistChange& d) {
        if (d.variable() == "COUNTER") seen[d.seq()] = std::stoi(d.value());
        return false;
      },
      0ms);
  ASSERT_GE(seen.size(), 2U);
  int last = 0;
  for (const auto& [q, v] : seen) {
    EXPECT_GT(v, last) << "seq " << q;  // later changes carry larger counts
    last = v;
  }
  // An outside write shows up too.
  ASSERT_EQ(code(c, make_request(m::CMD_WRITE_VARIABLE, "LIMIT", 0, 0, "33")), m::RESULT_OK);
  EXPECT_TRUE(c.wait_datalist(
      [](const m::DatalistChange& d) { return d.variable() == "LIMIT" && d.value() == "33"; },
      kWait));
}

TEST(DdsServe, SigtermStopsCleanlyAndFlushes) {
  ServeCell cell(198, {"--mode", "EX"});
  Participant p(cell.domain());
  CellClient c(p.p, kCell, kRobot, client_id("term"), true);
  ASSERT_TRUE(c.wait_state(state_is(m::PROGRAM_SELECTED), kWait)) << cell.log_text();
  ASSERT_EQ(code(c, make_request(m::CMD_START)), m::RESULT_OK);
  ASSERT_TRUE(c.wait_state([](const m::CellState& s) { return s.axes()[0] > 5; }, kWait));
  ASSERT_EQ(code(c, make_request(m::CMD_WRITE_VARIABLE, "LIMIT", 0, 0, "55")), m::RESULT_OK);
  kill(cell.proc().pid(), SIGTERM);
  EXPECT_EQ(cell.proc().wait(kWait), 0);
  const std::string log = cell.log_text();
  EXPECT_TRUE(contains(log, "krcell serve: stopped at")) << log;
  EXPECT_TRUE(contains(read_file(cell.dat("SERVE_T")), "LIMIT=55"));
}

// CMD_CALIBRATE_BASE with the recorded drifting-workpiece set of the vision tests (rendered at
// test time by `krcell-vision render --drift`, 2 frames): the service runs on a worker thread,
// BASE_DATA[1] is assigned through the controller and its persistence writes $CONFIG.DAT.
TEST(DdsServe, CalibrateBaseAssignsBaseDataAndPublishes) {
  if (std::string(KRCELL_VISION_BIN).empty()) GTEST_SKIP() << "built without vision";
  ServeCell cell(199, {"--mode", "EX"}, [](const fs::path& dir) {
    Child render({KRCELL_VISION_BIN, "render", "--drift", "--out", dir.string(), "--duration",
                  "0.1", "--fps", "10"},
                 (dir / "render.log").string());
    ASSERT_EQ(render.wait(60s), 0) << read_file(dir / "render.log");
    // The shipped $CONFIG.DAT again (the set writes a minimal one), BASE_DATA[1] all zero.
    fs::copy_file(fs::path(KRL_SYSTEM_DIR) / "$CONFIG.DAT", dir / "R1" / "System" / "$CONFIG.DAT",
                  fs::copy_options::overwrite_existing);
    YAML::Node set = YAML::LoadFile((dir / "cell.yaml").string());
    YAML::Node cfg = YAML::LoadFile((dir / "serve.yaml").string());
    cfg["vision"] = set["vision"];
    std::ofstream((dir / "serve.yaml").string()) << cfg << "\n";
  });
  Participant p(cell.domain());
  CellClient c(p.p, kCell, kRobot, client_id("calib"), true);
  ASSERT_TRUE(c.wait_state(state_is(m::PROGRAM_SELECTED), 30s)) << cell.log_text();
  // Base 2 has no `bases` entry: refused at once, nothing written.
  auto rep = send(c, make_request(m::CMD_CALIBRATE_BASE, {}, 0, 2));
  EXPECT_EQ(rep.code(), m::RESULT_INVALID_ARGUMENT) << rep.text();
  EXPECT_TRUE(contains(rep.text(), "9605")) << rep.text();
  // The reply comes when the calibration is done; the cell ticks on meanwhile.
  const auto rep1 = c.command(make_request(m::CMD_CALIBRATE_BASE, {}, 0, 1), 60s);
  ASSERT_TRUE(rep1);
  ASSERT_EQ(rep1->code(), m::RESULT_OK) << rep1->text();
  EXPECT_TRUE(contains(rep1->text(), "status 0")) << rep1->text();
  EXPECT_TRUE(contains(rep1->text(), "BASE_DATA[1]={X 40")) << rep1->text();
  const auto cal =
      c.wait_calibration([](const m::BaseCalibration& b) { return b.base_number() == 1; }, kWait);
  ASSERT_TRUE(cal);
  // The set's nominal base {X 40,Y -25,Z 0,A 15,B 0,C 0}: 0.5 mm / 0.1 deg as the vision tests.
  EXPECT_NEAR(cal->base_in_world().x(), 40.0, 0.5);
  EXPECT_NEAR(cal->base_in_world().y(), -25.0, 0.5);
  EXPECT_NEAR(cal->base_in_world().z(), 0.0, 0.5);
  EXPECT_NEAR(cal->base_in_world().a(), 15.0, 0.1);
  EXPECT_GT(cal->rms_px(), 0.0);
  EXPECT_LT(cal->rms_px(), 1.0);
  EXPECT_GT(cal->residual_mm(), 0.0);
  // The controller's persistence writes the assignment into $CONFIG.DAT.
  const std::string dat =
      wait_file(cell.dir() / "R1" / "System" / "$CONFIG.DAT",
                [](const std::string& t) { return contains(t, "BASE_DATA[1]={X 40"); });
  EXPECT_TRUE(contains(dat, "BASE_DATA[1]={X 40")) << dat.substr(0, 2000);
  // The config topic follows the new base: a late joiner gets BASE_DATA[1] as calibrated.
  bool seen = false;
  for (int attempt = 0; attempt < 20 && !seen; ++attempt) {
    const std::string id = client_id("calib-late") + "-" + std::to_string(attempt);
    CellClient late(p.p, kCell, kRobot, id, false);
    if (const auto cfg = late.wait_config(kWait)) {
      for (const auto& b : cfg->bases()) {
        if (b.number() == 1 && std::abs(b.value().x() - 40.0) < 0.5) seen = true;
      }
    }
  }
  EXPECT_TRUE(seen) << "BASE_DATA[1] not in the config topic";
}

// HotEdit online over DDS (cell/edit/hotedit_online.h): XPH of SERVE_T.DAT is the target of a
// motion the advance run has not reached (the program is only selected).
TEST(DdsServe, HotEditCorrectsUndoesAndSaves) {
  ServeCell cell(200, {"--mode", "EX"});
  Participant p(cell.domain());
  CellClient c(p.p, kCell, kRobot, client_id("hotedit"), true);
  ASSERT_TRUE(c.wait_state(state_is(m::PROGRAM_SELECTED), kWait)) << cell.log_text();
  auto rep = send(c, make_request(m::CMD_HOTEDIT, "XPH", 0, 0, "BASE 1,2,3,0,0,0"));
  if (rep.code() == m::RESULT_NOT_SUPPORTED) GTEST_SKIP() << rep.text();
  ASSERT_EQ(rep.code(), m::RESULT_OK) << rep.text();
  rep = send(c, make_request(m::CMD_HOTEDIT_UNDO, "XPH"));
  EXPECT_EQ(rep.code(), m::RESULT_OK) << rep.text();
  // Beyond the cell's limits (10 mm): refused, nothing changes.
  rep = send(c, make_request(m::CMD_HOTEDIT, "XPH", 0, 0, "BASE 50,0,0,0,0,0"));
  EXPECT_EQ(rep.code(), m::RESULT_INVALID_ARGUMENT) << rep.text();
  rep = send(c, make_request(m::CMD_HOTEDIT, "NOT_A_POINT", 0, 0, "BASE 1,0,0"));
  EXPECT_EQ(rep.code(), m::RESULT_INVALID_ARGUMENT) << rep.text();
  rep = send(c, make_request(m::CMD_HOTEDIT, "XPH", 0, 0, "BASE 0,0,4"));
  ASSERT_EQ(rep.code(), m::RESULT_OK) << rep.text();
  rep = send(c, make_request(m::CMD_HOTEDIT_SAVE));
  ASSERT_EQ(rep.code(), m::RESULT_OK) << rep.text();
  const std::string dat = wait_file(cell.dat("SERVE_T"), [](const std::string& t) {
    return contains(t, "XPH={X 900.0,Y 0.0,Z 1204.0");
  });
  EXPECT_TRUE(contains(dat, "XPH={X 900.0,Y 0.0,Z 1204.0")) << dat;
  // The limits (10 mm) hold for the accumulated correction of the point, the saved one
  // included: +4 saved, +4 assigned is 8; +4 more would be 12 and is refused.
  rep = send(c, make_request(m::CMD_HOTEDIT, "XPH", 0, 0, "BASE 0,0,4"));
  ASSERT_EQ(rep.code(), m::RESULT_OK) << rep.text();
  rep = send(c, make_request(m::CMD_HOTEDIT, "XPH", 0, 0, "BASE 0,0,4"));
  EXPECT_EQ(rep.code(), m::RESULT_INVALID_ARGUMENT) << rep.text();
  EXPECT_TRUE(contains(rep.text(), "error 9725")) << rep.text();
  EXPECT_TRUE(contains(rep.text(), "12.0 mm accumulated")) << rep.text();
  // The CLI (`krcell edit hotedit`) sends the same command: refused the same way (exit 1).
  const std::string cli_out = (cell.dir() / "hotedit-cli.txt").string();
  const std::string cli = std::string(KRCELL_BIN) + " edit hotedit --cell " + kCell + " --robot " +
                          kRobot + " --domain " + std::to_string(cell.domain()) +
                          " --localhost --timeout-ms 20000 XPH --system BASE --offset 0,0,4 >'" +
                          cli_out + "' 2>&1";
  int status = std::system(cli.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << status << read_file(cli_out);
  EXPECT_TRUE(contains(read_file(cli_out), "error 9725")) << read_file(cli_out);
  // Undo takes the assigned 4 mm back: 6 mm more reach the limit exactly (over the CLI).
  rep = send(c, make_request(m::CMD_HOTEDIT_UNDO, "XPH"));
  ASSERT_EQ(rep.code(), m::RESULT_OK) << rep.text();
  const std::string cli6 = std::string(KRCELL_BIN) + " edit hotedit --cell " + kCell + " --robot " +
                           kRobot + " --domain " + std::to_string(cell.domain()) +
                           " --localhost --timeout-ms 20000 XPH --system BASE --offset 0,0,6 >'" +
                           cli_out + "' 2>&1";
  status = std::system(cli6.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status << read_file(cli_out);
  EXPECT_TRUE(contains(read_file(cli_out), "XPH corrected")) << read_file(cli_out);
}

// A dialog of the program (Set_KrlDlg) carries its soft keys on the messages topic and is
// answered with CMD_DIALOG_ANSWER; the program continues with the answer.
TEST(DdsServe, DialogAnsweredOverDds) {
  ServeCell cell(201, {"--mode", "EX", "--program", "DIALOG"});
  Participant p(cell.domain());
  CellClient c(p.p, kCell, kRobot, client_id("dialog"), true);
  ASSERT_TRUE(c.wait_state(state_is(m::PROGRAM_SELECTED), kWait)) << cell.log_text();
  ASSERT_EQ(code(c, make_request(m::CMD_START)), m::RESULT_OK);
  const auto w = c.wait_messages(
      [](const m::MessageWindow& x) {
        for (const auto& msg : x.messages())
          if (msg.kind() == m::MESSAGE_DIALOG) return true;
        return false;
      },
      kWait);
  ASSERT_TRUE(w);
  m::Message dlg;
  for (const auto& msg : w->messages())
    if (msg.kind() == m::MESSAGE_DIALOG) dlg = msg;
  EXPECT_EQ(dlg.text(), "Which side?");
  ASSERT_EQ(dlg.softkeys().size(), 3U);
  EXPECT_EQ(dlg.softkeys()[0], "Left");
  EXPECT_EQ(dlg.softkeys()[1], "");
  EXPECT_EQ(dlg.softkeys()[2], "Right");
  // Key 2 is not shown, and there is no dialog 9999: refused, the dialog stays open.
  auto rep = send(c, make_request(m::CMD_DIALOG_ANSWER, {}, 0, dlg.id(), "2"));
  EXPECT_EQ(rep.code(), m::RESULT_REFUSED_STATE) << rep.text();
  rep = send(c, make_request(m::CMD_DIALOG_ANSWER, {}, 0, 9999, "1"));
  EXPECT_EQ(rep.code(), m::RESULT_REFUSED_STATE) << rep.text();
  EXPECT_EQ(fresh_state(c).program_state(), m::PROGRAM_RUNNING);
  rep = send(c, make_request(m::CMD_DIALOG_ANSWER, {}, 0, dlg.id(), "3"));
  ASSERT_EQ(rep.code(), m::RESULT_OK) << rep.text();
  ASSERT_TRUE(c.wait_state(state_is(m::PROGRAM_ENDED), kWait));
  EXPECT_TRUE(contains(
      wait_file(cell.dat("DIALOG"), [](const std::string& t) { return contains(t, "SIDE=3"); }),
      "SIDE=3"));
}
