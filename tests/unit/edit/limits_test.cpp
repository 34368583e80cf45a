#include "edit/limits.h"

#include <gtest/gtest.h>

#include "edit/commands.h"
#include "edit/text.h"
#include "test_support.h"

namespace krcell::edit {
namespace {

std::string machine() {
  return testing::read(testing::samples() + "/limits/$MACHINE.DAT");
}
AxisRecording recording() {
  const std::string p = testing::samples() + "/limits/RUN.REC";
  return parse_recording(p, testing::read(p));
}

std::string value_of(const std::string& text, const std::string& key) {
  const std::size_t at = text.find(key + "=");
  EXPECT_NE(at, std::string::npos) << key;
  const std::size_t b = at + key.size() + 1;
  return text.substr(b, text.find('\n', b) - b);
}

TEST(EditLimits, RecordingRoundTrip) {
  const AxisRecording r = recording();
  EXPECT_EQ(r.robot, "kr6-2");
  EXPECT_EQ(r.samples, 48213);
  EXPECT_TRUE(r.axes[0].set);
  EXPECT_DOUBLE_EQ(r.axes[0].min, -42.5);
  EXPECT_FALSE(r.axes[6].set);
  const AxisRecording back = parse_recording("x", format_recording(r));
  for (int i = 0; i < kLimitAxes; ++i) {
    EXPECT_EQ(back.axes[i].set, r.axes[i].set);
    EXPECT_DOUBLE_EQ(back.axes[i].min, r.axes[i].min);
    EXPECT_DOUBLE_EQ(back.axes[i].max, r.axes[i].max);
  }
  AxisRecording live;
  const double s1[6] = {1, 2, 3, 4, 5, 6}, s2[6] = {-1, 5, 0, 4, 9, -6};
  live.add_sample(s1, 6);
  live.add_sample(s2, 6);
  EXPECT_EQ(live.samples, 2);
  EXPECT_DOUBLE_EQ(live.axes[0].min, -1);
  EXPECT_DOUBLE_EQ(live.axes[0].max, 1);
  EXPECT_DOUBLE_EQ(live.axes[5].min, -6);
}

TEST(EditLimits, BadRecordingsNameTheLine) {
  for (const char* text :
       {"A1 1 2\n", "krcell-axis-recording 2\n", "krcell-axis-recording 1\nA1 5 1\n",
        "krcell-axis-recording 1\nA7 1 2\n", "krcell-axis-recording 1\nA1 1 2\nA1 1 2\n",
        "krcell-axis-recording 1\nA1 1\n"}) {
    try {
      parse_recording("R.REC", text);
      ADD_FAILURE() << text;
    } catch (const EditError& e) {
      EXPECT_EQ(e.number(), 9714);
      EXPECT_GE(e.where().line, 1u) << text;
    }
  }
}

TEST(EditLimits, SetAddsTheFiveDegreeBufferAndResetRestores) {
  const std::string m = machine();
  Report rep;
  const LimitsResult set = set_limits("$MACHINE.DAT", m, "", recording(), {}, 5.0, rep);
  EXPECT_EQ(value_of(set.machine_text, "$SOFTN_END[1]"), "-47.5");
  EXPECT_EQ(value_of(set.machine_text, "$SOFTP_END[1]"), "42.25");
  EXPECT_EQ(value_of(set.machine_text, "$SOFTN_END[2]"), "-101.0");
  EXPECT_EQ(value_of(set.machine_text, "$SOFTP_END[2]"), "-50.5");
  EXPECT_EQ(value_of(set.machine_text, "$SOFTP_END[3]"), "133.0");
  EXPECT_EQ(value_of(set.machine_text, "$SOFTN_END[5]"), "-49.0");
  EXPECT_EQ(rep.changes(), 12);
  // Nothing else changes.
  EXPECT_EQ(set.machine_text.substr(set.machine_text.find(";ENDFOLD")),
            m.substr(m.find(";ENDFOLD")));
  EXPECT_NE(set.backup_text.find("$SOFTN_END[1]=-185.0\n"), std::string::npos);
  // Setting again (with the backup) keeps the originals in the backup.
  Report rep2;
  const LimitsResult again =
      set_limits("$MACHINE.DAT", set.machine_text, set.backup_text, recording(), {1}, 2.0, rep2);
  EXPECT_EQ(value_of(again.machine_text, "$SOFTN_END[1]"), "-44.5");
  EXPECT_EQ(again.backup_text, set.backup_text);
  Report rep3;
  const LimitsResult reset =
      reset_limits("$MACHINE.DAT", again.machine_text, again.backup_text, {}, rep3);
  EXPECT_EQ(reset.machine_text, m);
  EXPECT_TRUE(reset.backup_text.empty());
}

TEST(EditLimits, NeverWiderThanTheOriginalLimits) {
  AxisRecording r;
  r.axes[1] = {true, -153, 34};  // A2 limits are -155 .. 35
  Report rep;
  const LimitsResult set = set_limits("$MACHINE.DAT", machine(), "", r, {2}, 5.0, rep);
  EXPECT_EQ(value_of(set.machine_text, "$SOFTN_END[2]"), "-155.0");
  EXPECT_EQ(value_of(set.machine_text, "$SOFTP_END[2]"), "35.0");
  EXPECT_EQ(rep.warnings(), 2);
}

TEST(EditLimits, Errors) {
  Report rep;
  AxisRecording r;
  r.axes[7] = {true, 0, 100};  // E2: not in the machine file
  try {
    set_limits("$MACHINE.DAT", machine(), "", r, {8}, 5.0, rep);
    FAIL();
  } catch (const EditError& e) {
    EXPECT_EQ(e.number(), 9715);
  }
  try {
    set_limits("$MACHINE.DAT", machine(), "", recording(), {8}, 5.0, rep);
    FAIL();
  } catch (const EditError& e) {
    EXPECT_EQ(e.number(), 9714);
  }
  try {
    reset_limits("$MACHINE.DAT", machine(), "", {}, rep);
    FAIL();
  } catch (const EditError& e) {
    EXPECT_EQ(e.number(), 9716);
  }
}

}  // namespace
}  // namespace krcell::edit
