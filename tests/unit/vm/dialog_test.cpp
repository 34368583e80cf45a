// KSS 8 dialogs (Set_KrlDlg, Exists_KrlDlg, MsgLib's MsgDialog) driven tick by tick on the
// virtual clock: the program opens a dialog, waits in `WHILE EXISTS_KRLDLG(H, ANSWER)`, the
// test answers it through the message window (as the pendant or CMD_DIALOG_ANSWER does) and the
// program continues with the soft key number.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "run_fixture.h"
#include "vm/program_run.h"

namespace {

namespace fs = std::filesystem;
using krcell::system::DialogState;
using krcell::system::Message;
using krcell::system::MessageKind;
using krcell::vm::ProgramRun;
using krcell::vm::ProgramState;

class Dialog : public krcell::vm::testing::ProgramFixture {
 protected:
  static const Message* dialog(const ProgramRun& r) { return r.message_window().open_dialog(); }
};

// Soft keys 1 and 3 shown, 2 empty; the answer picks a branch.
constexpr const char* kDlg =
    "DEF DLG()\n"
    "  DECL KRLMSG_T MSG\n"
    "  DECL KRLMSGPAR_T PAR[3]\n"
    "  DECL KRLMSGDLGSK_T SK[7]\n"
    "  DECL KRLMSGOPT_T OPT\n"
    "  INT H, ANSWER, POLLS, SIDE\n"
    "  REAL T_ANSWER\n"
    "  MSG.MODUL[] = \"Cell\"\n"
    "  MSG.NR = 17\n"
    "  MSG.MSG_TXT[] = \"Take part %1 from which side?\"\n"
    "  PAR[1].PAR_TYPE = #VALUE\n"
    "  PAR[1].PAR_INT = 4\n"
    "  SK[1].SK_TYPE = #VALUE\n"
    "  SK[1].SK_TXT[] = \"Left\"\n"
    "  SK[2].SK_TYPE = #EMPTY\n"
    "  SK[3].SK_TYPE = #VALUE\n"
    "  SK[3].SK_TXT[] = \"Right\"\n"
    "  $TIMER[1] = 0\n"
    "  $TIMER_STOP[1] = FALSE\n"
    "  H = SET_KRLDLG(MSG, PAR[], SK[], OPT)\n"
    "  POLLS = 0\n"
    "  WHILE EXISTS_KRLDLG(H, ANSWER)\n"
    "    POLLS = POLLS + 1\n"
    "    WAIT SEC 0.1\n"
    "  ENDWHILE\n"
    "  T_ANSWER = $TIMER[1] / 1000.0\n"
    "  SWITCH ANSWER\n"
    "  CASE 1\n"
    "    SIDE = -1\n"
    "  CASE 3\n"
    "    SIDE = 1\n"
    "  DEFAULT\n"
    "    SIDE = 0\n"
    "  ENDSWITCH\n"
    "END\n";

TEST_F(Dialog, ProgramWaitsForTheAnswerAndContinuesWithIt) {
  auto r = load("dlg", kDlg);
  ASSERT_TRUE(r && r->begin({}));
  ASSERT_TRUE(r->start());
  ASSERT_TRUE(step_until(*r, [&] { return dialog(*r) != nullptr; }));
  const Message d = *dialog(*r);
  EXPECT_EQ(d.kind, MessageKind::Dialog);
  EXPECT_EQ(d.text, "Take part 4 from which side?");
  EXPECT_EQ(d.number, 17);
  EXPECT_EQ(d.source, "Cell");
  EXPECT_EQ(d.answer, 0);
  ASSERT_EQ(d.softkeys.size(), 3u);  // trailing empty keys dropped, positions kept
  EXPECT_EQ(d.softkeys[0], "Left");
  EXPECT_EQ(d.softkeys[1], "");
  EXPECT_EQ(d.softkeys[2], "Right");
  EXPECT_EQ(value(*r, "H"), d.handle);
  {
    krcell::system::JsonWriter w;
    r->write_dump(w, krcell::vm::RunEnd::Stopped);  // `krcell run --dump json` lists the keys
    EXPECT_NE(w.str().find(R"("kind":"dialog")"), std::string::npos) << w.str();
    EXPECT_NE(w.str().find(R"("softkeys":["Left","","Right"])"), std::string::npos) << w.str();
  }

  // Two seconds of robot time: the program keeps polling, nothing else happens.
  const double t0 = r->robot_time_s();
  ASSERT_TRUE(step_until(*r, [&] { return r->robot_time_s() >= t0 + 2.0; }));
  EXPECT_EQ(r->state(), ProgramState::Running);
  ASSERT_NE(dialog(*r), nullptr);
  EXPECT_GE(value(*r, "POLLS"), 19);  // a poll every 0.1 s (+ the first)

  // Keys that are not shown or do not exist are refused; the dialog stays open.
  auto& w = r->message_window_mut();
  EXPECT_FALSE(w.answer_dialog(d.handle, 2));
  EXPECT_FALSE(w.answer_dialog(d.handle, 0));
  EXPECT_FALSE(w.answer_dialog(d.handle, 8));
  EXPECT_FALSE(w.answer_dialog(d.handle + 1000, 3));
  EXPECT_EQ(w.dialog_state(d.handle), DialogState::Open);

  const double t_answer = r->robot_time_s();
  ASSERT_TRUE(w.answer_dialog(d.handle, 3));
  EXPECT_EQ(dialog(*r), nullptr);              // gone from the window at once
  EXPECT_FALSE(w.answer_dialog(d.handle, 1));  // answered once only
  ASSERT_TRUE(step_until(*r, [&] { return r->state() == ProgramState::Ended; }))
      << r->interpreter().error().message();
  EXPECT_EQ(value(*r, "ANSWER"), 3);
  EXPECT_EQ(value(*r, "SIDE"), 1);
  // The loop saw the answer at its next poll: within one WAIT SEC 0.1 (+ a tick) of it.
  const double t_seen = value(*r, "T_ANSWER");
  EXPECT_GE(t_seen, t_answer - 0.013);
  EXPECT_LE(t_seen, t_answer + 0.1 + 0.025);
}

TEST_F(Dialog, BusyLoopWithoutWaitIsAnsweredToo) {
  auto r = load("busy",
                "DEF BUSY()\n"
                "  DECL KRLMSG_T MSG\n"
                "  DECL KRLMSGPAR_T PAR[3]\n"
                "  DECL KRLMSGDLGSK_T SK[7]\n"
                "  DECL KRLMSGOPT_T OPT\n"
                "  INT H, A\n"
                "  MSG.MSG_TXT[] = \"Continue?\"\n"
                "  SK[7].SK_TYPE = #VALUE\n"
                "  SK[7].SK_TXT[] = \"Yes\"\n"
                "  H = SET_KRLDLG(MSG, PAR[], SK[], OPT)\n"
                "  WHILE EXISTS_KRLDLG(H, A)\n"
                "  ENDWHILE\n"
                "END\n");
  ASSERT_TRUE(r && r->begin({}));
  ASSERT_TRUE(r->start());
  ASSERT_TRUE(step_until(*r, [&] { return dialog(*r) != nullptr; }));
  for (int i = 0; i < 10; ++i) r->step();  // the instruction budget ends each tick
  EXPECT_EQ(r->state(), ProgramState::Running);
  const Message d = *dialog(*r);
  ASSERT_EQ(d.softkeys.size(), 7u);
  EXPECT_EQ(d.softkeys[6], "Yes");
  ASSERT_TRUE(r->message_window_mut().answer_dialog(d.handle, 7));
  ASSERT_TRUE(step_until(*r, [&] { return r->state() == ProgramState::Ended; }));
  EXPECT_EQ(value(*r, "A"), 7);
}

TEST_F(Dialog, RefusedWithoutSoftkeysOrWhileAnotherIsOpen) {
  auto r = load("two",
                "DEF TWO()\n"
                "  DECL KRLMSG_T MSG\n"
                "  DECL KRLMSGPAR_T PAR[3]\n"
                "  DECL KRLMSGDLGSK_T SK[7], NONE[7]\n"
                "  DECL KRLMSGOPT_T OPT\n"
                "  INT H1, H2, H3, H4, A\n"
                "  BOOL THERE\n"
                "  MSG.MSG_TXT[] = \"First\"\n"
                "  SK[1].SK_TYPE = #VALUE\n"
                "  SK[1].SK_TXT[] = \"OK\"\n"
                "  H3 = SET_KRLDLG(MSG, PAR[], NONE[], OPT)\n"
                "  H4 = SET_KRLMSG(#DIALOG, MSG, PAR[], OPT)\n"
                "  H1 = SET_KRLDLG(MSG, PAR[], SK[], OPT)\n"
                "  H2 = SET_KRLDLG(MSG, PAR[], SK[], OPT)\n"
                "  THERE = CLEAR_KRLMSG(H1)\n"
                "  THERE = EXISTS_KRLDLG(H1, A)\n"
                "END\n");
  ASSERT_TRUE(r && r->begin({}));
  ASSERT_TRUE(r->start());
  ASSERT_TRUE(step_until(*r, [&] { return r->state() == ProgramState::Ended; }))
      << r->interpreter().error().message();
  EXPECT_EQ(value(*r, "H3"), -1);  // no soft key
  EXPECT_EQ(value(*r, "H4"), -1);  // a dialog is shown by SET_KRLDLG
  EXPECT_GT(value(*r, "H1"), 0);
  EXPECT_EQ(value(*r, "H2"), -1);  // one dialog at a time
  // Cleared unanswered: Exists_KrlDlg is FALSE and the answer 0.
  EXPECT_EQ(*r->value_json("THERE"), "false");
  EXPECT_EQ(value(*r, "A"), 0);
  EXPECT_EQ(r->message_window().open_dialog(), nullptr);
}

TEST_F(Dialog, ResetRemovesTheOpenDialog) {
  auto r = load("rst", kDlg);
  ASSERT_TRUE(r && r->begin({}));
  ASSERT_TRUE(r->start());
  ASSERT_TRUE(step_until(*r, [&] { return dialog(*r) != nullptr; }));
  const std::int32_t h = dialog(*r)->handle;
  ASSERT_TRUE(r->stop());
  ASSERT_TRUE(r->reset());
  EXPECT_EQ(dialog(*r), nullptr);
  EXPECT_EQ(r->message_window().dialog_state(h), DialogState::Unknown);
  // Started again, the program shows a new dialog.
  ASSERT_TRUE(r->start());
  ASSERT_TRUE(step_until(*r, [&] { return dialog(*r) != nullptr; }));
  EXPECT_NE(dialog(*r)->handle, h);
}

TEST_F(Dialog, MsgLibMsgDialogWithOmittedArguments) {
  // KR C4 programs call MsgLib's MsgDialog with the answer, the text, the module, the text
  // parameter and as many soft keys as they need.
  auto r = load("md",
                "DEF MD()\n"
                "  INT ANS, N\n"
                "  MsgDialog(ANS, \"Gripper %1 closed?\", \"Grip\", \"2\", \"Yes\", \"No\")\n"
                "  N = ANS * 10\n"
                "END\n");
  ASSERT_TRUE(r && r->begin({}));
  ASSERT_TRUE(r->start());
  ASSERT_TRUE(step_until(*r, [&] { return dialog(*r) != nullptr; }))
      << krcell::vm::program_state_name(r->state()) << " " << r->interpreter().error().message();
  const Message d = *dialog(*r);
  EXPECT_EQ(d.text, "Gripper 2 closed?");
  EXPECT_EQ(d.source, "Grip");
  ASSERT_EQ(d.softkeys.size(), 2u);
  EXPECT_EQ(d.softkeys[0], "Yes");
  EXPECT_EQ(d.softkeys[1], "No");
  for (int i = 0; i < 30; ++i) r->step();
  EXPECT_EQ(r->state(), ProgramState::Running);
  ASSERT_TRUE(r->message_window_mut().answer_dialog(d.handle, 2));
  ASSERT_TRUE(step_until(*r, [&] { return r->state() == ProgramState::Ended; }))
      << r->interpreter().error().message();
  EXPECT_EQ(value(*r, "N"), 20);
}

TEST_F(Dialog, MsgDialogWithoutSoftkeysReturnsAtOnce) {
  auto r = load("mdn",
                "DEF MDN()\n"
                "  INT ANS\n"
                "  MsgDialog(ANS, \"No keys\")\n"
                "END\n");
  ASSERT_TRUE(r && r->begin({}));
  ASSERT_TRUE(r->start());
  ASSERT_TRUE(step_until(
      *r, [&] { return r->state() == ProgramState::Ended; }, 100))
      << r->interpreter().error().message();
  EXPECT_EQ(value(*r, "ANS"), 0);
  EXPECT_EQ(dialog(*r), nullptr);
}

}  // namespace
