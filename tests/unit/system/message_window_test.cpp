// The message window's dialogs (contract E): soft keys by position, answer_dialog, the answer
// kept for the program after the dialog left the window, one open dialog at a time, and the
// program reset removing program messages.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "system/message_window.h"

namespace {

using krcell::system::DialogState;
using krcell::system::MessageKind;
using krcell::system::MessageWindow;

TEST(MessageWindow, DialogKeepsSoftkeyPositionsAndDropsTrailingEmptyOnes) {
  MessageWindow w;
  const std::int32_t h = w.add_dialog(5, "Appl", 1000, "Which?", {"", "A", "", "B", "", ""});
  ASSERT_GT(h, 0);
  const auto* m = w.find(h);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->kind, MessageKind::Dialog);
  EXPECT_EQ(m->number, 5);
  EXPECT_EQ(m->time, 1000);
  EXPECT_EQ(m->answer, 0);
  EXPECT_EQ(m->softkeys, (std::vector<std::string>{"", "A", "", "B"}));
  EXPECT_EQ(w.open_dialog(), m);
  EXPECT_EQ(w.dialog_state(h), DialogState::Open);
}

TEST(MessageWindow, DialogWithoutKeysTooManyKeysOrASecondOneIsRefused) {
  MessageWindow w;
  EXPECT_EQ(w.add_dialog(0, "", 0, "none", {}), -1);
  EXPECT_EQ(w.add_dialog(0, "", 0, "blank", {"", "", ""}), -1);
  EXPECT_EQ(w.add_dialog(0, "", 0, "eight", {"1", "2", "3", "4", "5", "6", "7", "8"}), -1);
  EXPECT_TRUE(w.messages().empty());
  const std::int32_t h = w.add_dialog(0, "", 0, "first", {"OK"});
  ASSERT_GT(h, 0);
  EXPECT_EQ(w.add_dialog(0, "", 0, "second", {"OK"}), -1);
  EXPECT_EQ(w.messages().size(), 1u);
  // Other messages are not held back by an open dialog.
  EXPECT_GT(w.add(MessageKind::Notify, 1, "", 0, "note"), 0);
  ASSERT_TRUE(w.answer_dialog(h, 1));
  EXPECT_GT(w.add_dialog(0, "", 0, "second", {"OK"}), 0);
}

TEST(MessageWindow, AnswerOnlyWithAShownKeyOfAnOpenDialog) {
  MessageWindow w;
  const std::int32_t note = w.add(MessageKind::Notify, 1, "", 0, "note");
  const std::int32_t h = w.add_dialog(0, "", 0, "Q", {"Yes", "", "No"});
  const std::uint64_t rev = w.revision();
  EXPECT_FALSE(w.answer_dialog(h, 0));
  EXPECT_FALSE(w.answer_dialog(h, 2));  // not shown
  EXPECT_FALSE(w.answer_dialog(h, 4));  // beyond the last shown key
  EXPECT_FALSE(w.answer_dialog(h, 8));
  EXPECT_FALSE(w.answer_dialog(h, -1));
  EXPECT_FALSE(w.answer_dialog(note, 1));  // not a dialog
  EXPECT_FALSE(w.answer_dialog(h + 100, 1));
  EXPECT_EQ(w.revision(), rev);  // refused answers change nothing
  EXPECT_FALSE(w.confirm(h));    // a dialog is answered, not acknowledged
  ASSERT_TRUE(w.answer_dialog(h, 3));
  EXPECT_GT(w.revision(), rev);
  EXPECT_EQ(w.find(h), nullptr);  // left the window
  EXPECT_EQ(w.open_dialog(), nullptr);
  std::int32_t key = 0;
  EXPECT_EQ(w.dialog_state(h, &key), DialogState::Answered);
  EXPECT_EQ(key, 3);
  EXPECT_FALSE(w.answer_dialog(h, 1));  // once only
  key = 0;
  EXPECT_EQ(w.dialog_state(h, &key), DialogState::Answered);
  EXPECT_EQ(key, 3);
}

TEST(MessageWindow, ClearedDialogIsUnknown) {
  MessageWindow w;
  const std::int32_t h = w.add_dialog(0, "", 0, "Q", {"OK"});
  ASSERT_TRUE(w.remove(h));
  std::int32_t key = 42;
  EXPECT_EQ(w.dialog_state(h, &key), DialogState::Unknown);
  EXPECT_EQ(key, 42);  // untouched
  EXPECT_FALSE(w.answer_dialog(h, 1));
}

TEST(MessageWindow, AnswersAreKeptForTheLastSixteenDialogs) {
  MessageWindow w;
  std::vector<std::int32_t> handles;
  for (int i = 0; i < 20; ++i) {
    const std::int32_t h = w.add_dialog(i, "", 0, "Q", {"1", "2", "3", "4", "5", "6", "7"});
    ASSERT_GT(h, 0);
    ASSERT_TRUE(w.answer_dialog(h, 1 + i % 7));
    handles.push_back(h);
  }
  for (int i = 0; i < 20; ++i) {
    std::int32_t key = 0;
    const DialogState st = w.dialog_state(handles[static_cast<std::size_t>(i)], &key);
    if (i < 4) {
      EXPECT_EQ(st, DialogState::Unknown) << i;
    } else {
      EXPECT_EQ(st, DialogState::Answered) << i;
      EXPECT_EQ(key, 1 + i % 7) << i;
    }
  }
}

TEST(MessageWindow, ProgramResetRemovesMarkedMessagesAndAnswers) {
  MessageWindow w;
  const std::int32_t note = w.add(MessageKind::Notify, 1, "", 0, "stays");
  const std::int32_t quit = w.add(MessageKind::Ack, 2, "", 0, "goes");
  const std::int32_t keep = w.add(MessageKind::Ack, 3, "", 0, "stays too");
  const std::int32_t answered = w.add_dialog(0, "", 0, "Q", {"OK"});
  ASSERT_TRUE(w.set_clear_on_reset(quit));
  ASSERT_TRUE(w.set_clear_on_reset(answered));
  EXPECT_FALSE(w.set_clear_on_reset(9999));
  ASSERT_TRUE(w.answer_dialog(answered, 1));
  const std::int32_t open = w.add_dialog(0, "", 0, "Q2", {"OK"});
  ASSERT_TRUE(w.set_clear_on_reset(open));
  EXPECT_EQ(w.clear_program_messages(), 2u);
  EXPECT_NE(w.find(note), nullptr);
  EXPECT_NE(w.find(keep), nullptr);
  EXPECT_EQ(w.find(quit), nullptr);
  EXPECT_EQ(w.dialog_state(open), DialogState::Unknown);
  EXPECT_EQ(w.dialog_state(answered), DialogState::Unknown);
  EXPECT_EQ(w.clear_program_messages(), 0u);
}

}  // namespace
