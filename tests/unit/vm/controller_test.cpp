// The controller driven tick by tick: program states (Start, Stop, Reset, Cancel, block
// selection), the robot stopping and resuming on the path, interrupts during WAIT SEC, the
// message window (WAIT FOR texts, CONFIRM, runtime errors), $CYCFLAG. All on the virtual clock.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "run_fixture.h"
#include "vm/program_run.h"

namespace {

namespace fs = std::filesystem;
using krcell::vm::ProgramRun;
using krcell::vm::ProgramState;

class Controller : public krcell::vm::testing::ProgramFixture {};

constexpr const char* kMove =
    "DEF MOVE()\n"
    "  INT N\n"
    "  BAS(#INITMOV,0)\n"
    "  N = 0\n"
    "  PTP {AXIS: A1 0,A2 -80,A3 100,A4 0,A5 30,A6 0}\n"
    "  PTP {AXIS: A1 90,A2 -80,A3 100,A4 0,A5 30,A6 0}\n"
    "  N = 1\n"
    "  PTP {AXIS: A1 0,A2 -80,A3 100,A4 0,A5 30,A6 0}\n"
    "  N = 2\n"
    "END\n";

TEST_F(Controller, StartStopResumeOnThePath) {
  auto r = load("move", kMove);
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->begin({}));
  EXPECT_EQ(r->state(), ProgramState::Selected);
  for (int i = 0; i < 10; ++i) r->step();  // nothing moves before Start
  EXPECT_NEAR(r->motion()->state().axes[0], 0.0, 1e-9);
  ASSERT_TRUE(r->start());
  // Stop in the middle of the 90 degree PTP on A1.
  ASSERT_TRUE(step_until(*r, [&] { return r->motion()->state().axes[0] > 30; }));
  ASSERT_TRUE(r->stop());
  EXPECT_EQ(r->state(), ProgramState::Stopped);
  for (int i = 0; i < 300; ++i) r->step();  // braking, then standing
  const double held = r->motion()->state().axes[0];
  EXPECT_LT(held, 90.0);
  EXPECT_GT(held, 30.0);
  r->step();
  EXPECT_NEAR(r->motion()->state().axes[0], held, 1e-9);
  // The other axes stayed on the programmed PTP (phase-synchronous: only A1 moves).
  EXPECT_NEAR(r->motion()->state().axes[1], -80.0, 1e-6);
  ASSERT_TRUE(r->start());
  ASSERT_TRUE(step_until(*r, [&] { return r->state() == ProgramState::Ended; }));
  EXPECT_NEAR(r->motion()->state().axes[0], 0.0, 1e-6);
  EXPECT_EQ(value(*r, "N"), 2);
}

// Manual "BCO": in T1/T2 the robot stops when the BCO run has reached the programmed path and
// the program goes on with the next Start; in AUT it goes on; RunOptions::bco_stop off: no stop.
TEST_F(Controller, BcoRunStopsOnThePathInT1UntilStart) {
  for (const char* mode : {"T1", "T2", "AUT"}) {
    auto r = load(std::string("bco") + mode, kMove);
    ASSERT_TRUE(r);
    krcell::vm::RunOptions o;
    o.mode_op = mode;
    o.bco_stop = true;
    ASSERT_TRUE(r->begin(o) && r->start());
    const bool stops = std::string(mode) != "AUT";
    // The BCO run: the first PTP (line 5), from the start axes {0,-90,90,0,0,0}.
    ASSERT_TRUE(step_until(*r, [&] {
      return r->state() != ProgramState::Running || r->motion()->state().axes[0] > 1.0;
    }));
    if (!stops) {
      EXPECT_EQ(r->state(), ProgramState::Running) << mode;
      EXPECT_FALSE(r->bco_stopped());
      ASSERT_TRUE(step_until(*r, [&] { return r->state() == ProgramState::Ended; }));
      continue;
    }
    ASSERT_EQ(r->state(), ProgramState::Stopped) << mode;
    EXPECT_TRUE(r->bco_stopped());
    EXPECT_NEAR(r->motion()->state().axes[1], -80.0, 1e-6);  // on the path: the BCO end point
    EXPECT_NEAR(r->motion()->state().axes[2], 100.0, 1e-6);
    ASSERT_FALSE(r->messages().empty());
    EXPECT_NE(r->messages().back().find("9050: Programmed path reached (BCO)"), std::string::npos)
        << r->messages().back();
    bool in_window = false;
    for (const auto& m : r->message_window().messages()) in_window |= m.number == 9050;
    EXPECT_TRUE(in_window);
    // Standing until Start: the next PTP (A1 to 90) does not begin.
    for (int i = 0; i < 200; ++i) r->step();
    EXPECT_EQ(r->state(), ProgramState::Stopped);
    EXPECT_NEAR(r->motion()->state().axes[0], 0.0, 1e-9);
    ASSERT_TRUE(r->start());
    EXPECT_FALSE(r->bco_stopped());
    ASSERT_TRUE(step_until(*r, [&] { return r->state() == ProgramState::Ended; }));
    EXPECT_EQ(value(*r, "N"), 2);
    // A block selection makes the next motion a BCO run again: it stops once more.
    ASSERT_TRUE(r->select_line(6));
    ASSERT_TRUE(r->start());
    ASSERT_TRUE(step_until(*r, [&] { return r->state() != ProgramState::Running; }));
    EXPECT_EQ(r->state(), ProgramState::Stopped);
    EXPECT_TRUE(r->bco_stopped());
    EXPECT_NEAR(r->motion()->state().axes[0], 90.0, 1e-6);
  }
  // Off (the default): T1 runs through.
  auto r = load("bcooff", kMove);
  ASSERT_TRUE(r && r->begin({}) && r->start());
  ASSERT_TRUE(step_until(*r, [&] { return r->state() != ProgramState::Running; }));
  EXPECT_EQ(r->state(), ProgramState::Ended);
}

TEST_F(Controller, ResetGoesBackToTheFirstLineAndBlockSelection) {
  auto r = load("reset", kMove);
  ASSERT_TRUE(r && r->begin({}));
  ASSERT_TRUE(r->start());
  // The advance run is ahead (N is 2 at once): stop while the main run is in line 6.
  ASSERT_TRUE(step_until(*r, [&] { return r->main_pointer().line == 6; }));
  ASSERT_TRUE(r->stop());
  ASSERT_TRUE(r->reset());
  EXPECT_EQ(r->state(), ProgramState::Selected);
  EXPECT_EQ(r->advance_pointer().line, 3u);  // BAS(#INITMOV,0), the first statement
  EXPECT_FALSE(r->select_line(1000));
  ASSERT_TRUE(r->select_line(8));  // the last PTP
  EXPECT_EQ(r->advance_pointer().line, 8u);
  ASSERT_TRUE(r->start());
  ASSERT_TRUE(step_until(*r, [&] { return r->state() == ProgramState::Ended; }));
  EXPECT_EQ(value(*r, "N"), 2);
  EXPECT_NEAR(r->motion()->state().axes[0], 0.0, 1e-6);
  ASSERT_TRUE(r->cancel());
  EXPECT_EQ(r->state(), ProgramState::None);
  EXPECT_FALSE(r->start());
}

TEST_F(Controller, InterruptDuringWaitSecKeepsTheWait) {
  auto r = load("isr",
                "DEF ISR()\n"
                "  INT T\n"
                "  $FLAG[1] = FALSE\n"
                "  $TIMER[5] = 0\n"
                "  INTERRUPT DECL 10 WHEN $FLAG[1] DO COUNT()\n"
                "  INTERRUPT ON 10\n"
                "  $TIMER[1] = 0\n"
                "  $TIMER_STOP[1] = FALSE\n"
                "  WAIT SEC 1.0\n"
                "  T = $TIMER[1]\n"
                "END\n"
                "DEF COUNT()\n"
                "  $TIMER[5] = $TIMER[5] + 1\n"
                "END\n");
  ASSERT_TRUE(r && r->begin({}));
  ASSERT_TRUE(r->start());
  for (int i = 0; i < 20; ++i) r->step();  // 0.24 s into the wait
  // The flag rises (as a PLC or another program would set it).
  const auto* flag = r->image().find_static("$FLAG");
  ASSERT_NE(flag, nullptr);
  const_cast<krcell::vm::Interpreter&>(r->interpreter()).statics()[flag->first] = 1;
  ASSERT_TRUE(step_until(*r, [&] { return r->state() == ProgramState::Ended; }))
      << krcell::vm::program_state_name(r->state()) << " " << r->interpreter().error().message();
  EXPECT_EQ(value(*r, "$TIMER[5]"), 1);  // the routine ran once
  const double t = value(*r, "T");
  EXPECT_GE(t, 1000 - 12);  // and the WAIT SEC still lasted its second
  EXPECT_LE(t, 1000 + 24);
}

TEST_F(Controller, MessageWindowWaitTextConfirmAndErrors) {
  auto r = load("msg",
                "DEF MSG()\n"
                "  SIGNAL PART $IN[12]\n"
                "  WAIT FOR PART\n"
                "  WAIT FOR $OUT[4]==FALSE\n"
                "  WAIT FOR NOT $FLAG[3]\n"
                "  $FLAG[3] = TRUE\n"
                "  WAIT FOR NOT $FLAG[3]\n"
                "END\n");
  ASSERT_TRUE(r && r->begin({}));
  ASSERT_TRUE(r->start());
  for (int i = 0; i < 3; ++i) r->step();
  ASSERT_EQ(r->message_window().messages().size(), 1u);
  EXPECT_EQ(r->message_window().messages()[0].text, "Waiting for PART");
  const auto* in = r->image().find_static("$IN");
  const_cast<krcell::vm::Interpreter&>(r->interpreter()).statics()[in->first + 11] = 1;
  for (int i = 0; i < 3; ++i) r->step();
  ASSERT_EQ(r->message_window().messages().size(), 1u);
  EXPECT_EQ(r->message_window().messages()[0].text, "Waiting for not flag 3");
  EXPECT_EQ(r->message_window().messages()[0].kind, krcell::system::MessageKind::State);
}

TEST_F(Controller, RuntimeErrorIsAnAcknowledgementMessage) {
  auto r = load("err", "DEF ERR()\n  INT A, B\n  A = B\nEND\n");
  ASSERT_TRUE(r && r->begin({}));
  ASSERT_TRUE(r->start());
  r->step();
  EXPECT_EQ(r->state(), ProgramState::Error);
  ASSERT_EQ(r->message_window().messages().size(), 1u);
  EXPECT_EQ(r->message_window().messages()[0].number, 9001);
  EXPECT_TRUE(r->message_window().ack_pending());
}

TEST_F(Controller, SetKrlMsgWritesTheWindowWithItsParameter) {
  auto r = load("kmsg",
                "DEF KMSG()\n"
                "  DECL KRLMSG_T MSG\n"
                "  DECL KRLMSGPAR_T PAR[3]\n"
                "  DECL KRLMSGOPT_T OPT\n"
                "  INT H\n"
                "  MSG.MODUL[] = \"Appl\"\n"
                "  MSG.NR = 42\n"
                "  MSG.MSG_TXT[] = \"Part %1 of %2 done\"\n"
                "  PAR[1].PAR_TYPE = #VALUE\n"
                "  PAR[1].PAR_INT = 7\n"
                "  PAR[2].PAR_TYPE = #VALUE\n"
                "  PAR[2].PAR_TXT[] = \"ten\"\n"
                "  OPT.VL_STOP = FALSE\n"
                "  H = SET_KRLMSG(#QUIT, MSG, PAR[], OPT)\n"
                "END\n");
  ASSERT_TRUE(r && r->begin({}));
  ASSERT_TRUE(r->start());
  ASSERT_TRUE(step_until(*r, [&] { return r->state() == ProgramState::Ended; }));
  ASSERT_EQ(r->message_window().messages().size(), 1u);
  const auto& m = r->message_window().messages()[0];
  EXPECT_EQ(m.text, "Part 7 of ten done");
  EXPECT_EQ(m.number, 42);
  EXPECT_EQ(m.source, "Appl");
  EXPECT_EQ(m.kind, krcell::system::MessageKind::Ack);
  EXPECT_EQ(value(*r, "H"), m.handle);
}

TEST_F(Controller, MsgQuitWaitsForTheAcknowledgement) {
  // KR C4 programs call the MsgLib helpers with only the text.
  auto r = load("mq",
                "DEF MQ()\n"
                "  INT N\n"
                "  MsgNotify(\"Hello from KRL\")\n"
                "  MsgQuit(\"Please acknowledge\")\n"
                "  N = 1\n"
                "END\n");
  ASSERT_TRUE(r && r->begin({}));
  ASSERT_TRUE(r->start());
  for (int i = 0; i < 50; ++i) r->step();
  EXPECT_EQ(r->state(), ProgramState::Running);  // waiting in MsgQuit
  ASSERT_EQ(r->message_window().messages().size(), 2u);
  EXPECT_EQ(r->message_window().messages()[0].text, "Hello from KRL");
  const auto& q = r->message_window().messages()[1];
  EXPECT_EQ(q.text, "Please acknowledge");
  EXPECT_EQ(q.kind, krcell::system::MessageKind::Ack);
  ASSERT_TRUE(r->message_window_mut().confirm(q.handle));
  ASSERT_TRUE(step_until(*r, [&] { return r->state() == ProgramState::Ended; }));
  EXPECT_EQ(value(*r, "N"), 1);
}

}  // namespace

// The tick's budget counts jumps, calls and returns (docs/runtime.md): an endless LOOP of one
// statement runs exactly budget_per_tick iterations per tick, and the interpreter's count of
// dispatches grows by the budget.
TEST_F(Controller, BudgetEndsEveryTickAfterItsJumps) {
  auto r = load("budget",
                "DEF BUDGET()\n"
                "  INT N\n"
                "  N = 0\n"
                "  LOOP\n"
                "    N = N + 1\n"
                "  ENDLOOP\n"
                "END\n");
  ASSERT_TRUE(r);
  krcell::vm::RunOptions o;
  o.budget_per_tick = 1000;
  ASSERT_TRUE(r->begin(o) && r->start());
  ASSERT_TRUE(step_until(*r, [&] { return value(*r, "N") > 0; }));
  for (int k = 0; k < 3; ++k) {
    const double n0 = value(*r, "N");
    const std::uint64_t i0 = r->interpreter().instructions();
    r->step();
    EXPECT_EQ(value(*r, "N") - n0, 1000.0) << "tick " << k;
    EXPECT_EQ(r->interpreter().instructions() - i0, 1000u) << "tick " << k;
    EXPECT_EQ(r->state(), ProgramState::Running);
  }
}
