// KRL functions of the host and plugins (vm/host_functions.h): linking by prototype, immediate
// and pending replies, writes into data lists, errors, cancel on reset; and variable writes
// from outside (ProgramRun::write_variable with aggregates). All on the virtual clock.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "vm/host_functions.h"
#include "vm/program_run.h"

namespace {

namespace fs = std::filesystem;
using krcell::vm::HostFunction;
using krcell::vm::HostFunctions;
using krcell::vm::HostReply;
using krcell::vm::HostValue;
using krcell::vm::ProgramRun;
using krcell::vm::ProgramState;

/// EXTFCT INT TWICE(INT:IN): done at once.
class Twice final : public HostFunction {
 public:
  std::string prototype() const override { return "EXTFCT INT Twice(INT:IN)"; }
  HostReply call(const std::vector<HostValue>& a) override {
    HostReply r;
    r.value.i = 2 * a.at(0).i;
    return r;
  }
  HostReply poll() override { return {}; }
};

/// EXTFCT INT MEASURE(REAL:IN, CHAR[]:IN): pending for `ticks` polls, then done with a FRAME
/// written into the data list. Records what it saw.
class Measure final : public HostFunction {
 public:
  int ticks = 3;
  int calls = 0, polls = 0, cancels = 0;
  double got_real = 0;
  std::string got_text;
  std::string write_path = "RESULT";
  std::string write_value = "{X 10.5,Y -2,Z 300,A 90,B 0,C 180}";
  bool fail = false;
  std::string prototype() const override { return "EXTFCT INT MEASURE(REAL:IN, CHAR[]:IN)"; }
  HostReply call(const std::vector<HostValue>& a) override {
    ++calls;
    got_real = a.at(0).r;
    got_text = a.at(1).s;
    HostReply r;
    r.status = HostReply::Status::Pending;
    return r;
  }
  HostReply poll() override {
    HostReply r;
    if (++polls < ticks) {
      r.status = HostReply::Status::Pending;
      return r;
    }
    if (fail) {
      r.status = HostReply::Status::Error;
      r.error = 9618;
      r.text = "camera missing";
      return r;
    }
    r.value.i = 7;
    r.writes.emplace_back(write_path, write_value);
    return r;
  }
  void cancel() noexcept override { ++cancels; }
};

class HostFns : public ::testing::Test {
 protected:
  std::unique_ptr<ProgramRun> load(const std::string& name, const std::string& src,
                                   const std::string& dat, const HostFunctions& fns) {
    dir_ = fs::temp_directory_path() / ("krcell-host-" + std::to_string(::getpid()) + "-" + name);
    fs::create_directories(dir_);
    std::ofstream(dir_ / (name + ".src")) << src;
    if (!dat.empty()) std::ofstream(dir_ / (name + ".dat")) << dat;
    krcell::krl::DiagnosticSink diags;
    return ProgramRun::load((dir_ / (name + ".src")).string(), {}, checked_, diags, fns);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  static bool run_until(ProgramRun& r, ProgramState s, int max_ticks = 5000) {
    for (int i = 0; i < max_ticks && r.state() != s; ++i) r.step();
    return r.state() == s;
  }
  std::string read_dat(const std::string& name) const {
    std::ifstream in(dir_ / (name + ".dat"));
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  std::unique_ptr<krcell::krl::CheckResult> checked_;
  fs::path dir_;
};

constexpr const char* kDat =
    "DEFDAT PROG\n"
    "  DECL FRAME RESULT={X 0.0,Y 0.0,Z 0.0,A 0.0,B 0.0,C 0.0}\n"
    "  DECL INT STATUS=0\n"
    "ENDDAT\n";

TEST_F(HostFns, ImmediateResult) {
  auto twice = std::make_shared<Twice>();
  auto r = load("prog", "DEF PROG()\n  INT N\n  N = TWICE(21) + twice(1)\nEND\n", "", {twice});
  ASSERT_TRUE(r);
  krcell::vm::RunOptions o;
  const auto end = r->run(o);
  (void)end;
  EXPECT_EQ(r->state(), ProgramState::Ended);
  EXPECT_EQ(r->value_json("N").value_or(""), "44");
}

TEST_F(HostFns, UnknownWithoutTheHostIsACompileError) {
  auto r = load("prog", "DEF PROG()\n  INT N\n  N = TWICE(21)\nEND\n", "", {});
  EXPECT_EQ(r, nullptr);
  ASSERT_TRUE(checked_);
  EXPECT_GT(checked_->user_error_count(), 0u);
}

TEST_F(HostFns, PendingWaitsAtStandstillThenWritesTheDataList) {
  auto m = std::make_shared<Measure>();
  m->ticks = 5;
  auto r = load("prog",
                "DEF PROG()\n"
                "  BAS(#INITMOV,0)\n"
                "  PTP {AXIS: A1 0,A2 -90,A3 90,A4 0,A5 30,A6 0}\n"
                "  PTP {AXIS: A1 40,A2 -90,A3 90,A4 0,A5 30,A6 0}\n"
                "  STATUS = MEASURE(1.5, \"cam1\")\n"
                "END\n",
                kDat, {m});
  ASSERT_TRUE(r);
  krcell::vm::RunOptions o;
  o.persist = true;
  ASSERT_TRUE(r->begin(o));
  ASSERT_TRUE(r->start());
  // Until the call, the robot moves; the call is made only when it stands at A1 40.
  for (int i = 0; i < 5000 && m->calls == 0; ++i) r->step();
  ASSERT_EQ(m->calls, 1);
  EXPECT_NEAR(r->motion()->state().axes[0], 40.0, 1e-6);
  EXPECT_NEAR(m->got_real, 1.5, 1e-6);
  EXPECT_EQ(m->got_text, "cam1");
  EXPECT_EQ(r->interpreter().status(), krcell::vm::RunStatus::Host);
  ASSERT_TRUE(run_until(*r, ProgramState::Ended));
  EXPECT_EQ(m->polls, 5);  // once per tick until done
  EXPECT_EQ(r->value_json("STATUS").value_or(""), "7");
  const std::string dat = read_dat("prog");
  EXPECT_NE(dat.find("RESULT={X 10.5"), std::string::npos) << dat;
  EXPECT_NE(dat.find("STATUS=7"), std::string::npos) << dat;
}

TEST_F(HostFns, ErrorStopsTheProgramWithItsNumber) {
  auto m = std::make_shared<Measure>();
  m->fail = true;
  auto r = load("prog", "DEF PROG()\n  STATUS = MEASURE(1.0, \"x\")\nEND\n", kDat, {m});
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->begin({}));
  ASSERT_TRUE(r->start());
  ASSERT_TRUE(run_until(*r, ProgramState::Error, 100));
  EXPECT_EQ(static_cast<int>(r->error().code), 9049);
  EXPECT_NE(r->error().detail.find("camera missing"), std::string::npos) << r->error().detail;
  EXPECT_EQ(r->error().pos.line, 2u);
}

TEST_F(HostFns, BadWriteStopsAndChangesNothing) {
  auto m = std::make_shared<Measure>();
  m->ticks = 1;
  m->write_value = "{X 1, NOPE 2}";
  auto r = load("prog", "DEF PROG()\n  STATUS = MEASURE(1.0, \"x\")\nEND\n", kDat, {m});
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->begin({}));
  ASSERT_TRUE(r->start());
  ASSERT_TRUE(run_until(*r, ProgramState::Error, 100));
  EXPECT_EQ(static_cast<int>(r->error().code), 9049);
  EXPECT_EQ(r->value_json("RESULT.X").value_or(""), "0.0");
}

TEST_F(HostFns, ResetWhilePendingCancels) {
  auto m = std::make_shared<Measure>();
  m->ticks = 1000000;
  auto r = load("prog", "DEF PROG()\n  STATUS = MEASURE(1.0, \"x\")\nEND\n", kDat, {m});
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->begin({}));
  ASSERT_TRUE(r->start());
  for (int i = 0; i < 10; ++i) r->step();
  EXPECT_EQ(m->calls, 1);
  EXPECT_GT(m->polls, 3);
  ASSERT_TRUE(r->stop() || true);
  ASSERT_TRUE(r->reset());
  EXPECT_EQ(m->cancels, 1);
  EXPECT_EQ(r->value_json("STATUS").value_or(""), "0");
}

TEST_F(HostFns, WriteVariableAggregates) {
  auto r = load("prog", "DEF PROG()\n  WAIT SEC 1\nEND\n", kDat, {});
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->begin({}));
  std::string err;
  ASSERT_TRUE(r->write_variable("RESULT", "{X 1.5,Y 2,Z 3}", err)) << err;
  EXPECT_EQ(r->value_json("RESULT.X").value_or(""), "1.5");
  EXPECT_EQ(r->value_json("RESULT.Z").value_or(""), "3.0");
  EXPECT_EQ(r->value_json("RESULT.C").value_or(""), "0.0");  // not named: kept
  ASSERT_TRUE(r->write_variable("result", "{frame: a 90}", err)) << err;
  EXPECT_EQ(r->value_json("RESULT.A").value_or(""), "90.0");
  EXPECT_EQ(r->value_json("RESULT.X").value_or(""), "1.5");
  // Malformed: nothing changes.
  for (const char* bad : {"{X 1,Y}", "{X 1,Q 2}", "{X 1", "X 1", "{X 1}}", "{X abc}"}) {
    EXPECT_FALSE(r->write_variable("RESULT", bad, err)) << bad;
    EXPECT_FALSE(err.empty());
    EXPECT_EQ(r->value_json("RESULT.X").value_or(""), "1.5") << bad;
  }
  EXPECT_FALSE(r->write_variable("STATUS", "2147483648", err));
  EXPECT_TRUE(r->write_variable("STATUS", "-2147483648", err)) << err;
  EXPECT_FALSE(r->write_variable("$IN[3]", "TRUE", err));
}

TEST_F(HostFns, DatalistChangesReachTheListener) {
  auto r = load("prog",
                "DEF PROG()\n"
                "  INT I\n"
                "  FOR I = 1 TO 5\n"
                "    STATUS = STATUS + 1\n"
                "    WAIT SEC 0.5\n"
                "  ENDFOR\n"
                "  RESULT.X = 2.5\n"
                "END\n",
                kDat, {});
  ASSERT_TRUE(r);
  std::vector<krcell::vm::DatalistChangeEvent> seen;
  r->set_datalist_listener([&](const krcell::vm::DatalistChangeEvent& e) { seen.push_back(e); });
  ASSERT_TRUE(r->begin({}));  // persistence off: the listener still hears the changes
  ASSERT_TRUE(r->start());
  ASSERT_TRUE(run_until(*r, ProgramState::Ended));
  std::vector<std::string> status;
  for (const auto& e : seen) {
    EXPECT_EQ(e.module, "PROG");
    if (e.variable == "STATUS") status.push_back(e.value);
  }
  EXPECT_EQ(status, (std::vector<std::string>{"1", "2", "3", "4", "5"}));
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back().variable, "RESULT");
  EXPECT_NE(seen.back().value.find("X 2.5"), std::string::npos) << seen.back().value;
  for (std::size_t i = 1; i < seen.size(); ++i) {
    EXPECT_GE(seen[i].robot_time_s, seen[i - 1].robot_time_s);
  }
}

}  // namespace
