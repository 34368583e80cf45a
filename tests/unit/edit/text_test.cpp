#include "edit/text.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace krcell::edit {
namespace {

TEST(EditText, ApplyEditsKeepsEverythingElse) {
  const std::string t = "abc\r\ndef\xE4\n";
  EXPECT_EQ(apply_edits(t, {{1, 2, "XY"}, {5, 5, "+"}}), "aXYc\r\n+def\xE4\n");
  EXPECT_EQ(apply_edits(t, {}), t);
  EXPECT_THROW(apply_edits(t, {{1, 3, "a"}, {2, 4, "b"}}), std::logic_error);
}

TEST(EditText, FormatReal) {
  EXPECT_EQ(format_real(1000), "1000.0");
  EXPECT_EQ(format_real(-12.5), "-12.5");
  EXPECT_EQ(format_real(-0.0), "0.0");
  EXPECT_EQ(format_real(-1e-9), "0.0");
  EXPECT_EQ(format_real(0.1234567), "0.123457");
  EXPECT_EQ(format_real(1.0000004), "1.0");
}

TEST(EditText, FormatIntLikeKeepsRadix) {
  EXPECT_EQ(format_int_like(2, "'B010'"), "'B010'");
  EXPECT_EQ(format_int_like(43, "'B000010'"), "'B101011'");
  EXPECT_EQ(format_int_like(5, "'B1'"), "'B101'");
  EXPECT_EQ(format_int_like(31, "'H1'"), "'H1F'");
  EXPECT_EQ(format_int_like(35, "10"), "35");
}

TEST(EditText, ParseNumber) {
  EXPECT_DOUBLE_EQ(*parse_number("1.0E+03"), 1000);
  EXPECT_DOUBLE_EQ(*parse_number(" -5 "), -5);
  EXPECT_DOUBLE_EQ(*parse_number("10."), 10);
  EXPECT_DOUBLE_EQ(*parse_number("'B101'"), 5);
  EXPECT_DOUBLE_EQ(*parse_number("'H1F'"), 31);
  EXPECT_FALSE(parse_number("#BASE"));
  EXPECT_FALSE(parse_number("\" \""));
}

TEST(EditText, AggregateFieldsAndMinimalEdits) {
  const std::string t = "DECL E6POS XP1={X 1.0,Y  -2 ,Z 3,A 0.0,B 90.0,C 0.0,S 'B010',T 2}";
  const auto a = parse_aggregate(t, t.find('{'));
  ASSERT_TRUE(a);
  ASSERT_EQ(a->fields.size(), 8u);
  EXPECT_EQ(a->fields[1].name, "Y");
  EXPECT_EQ(t.substr(a->fields[1].value_begin, a->fields[1].value_end - a->fields[1].value_begin),
            "-2");
  AggregateEditor ed(t, *a);
  ed.set_real("X", 1.0);  // unchanged: no edit
  ed.set_real("Y", 2.0);
  ed.set_int("S", 6);
  ed.set_real("E1", 0.0);  // missing and zero: nothing appended
  ed.set_real("E2", 5.0);  // missing: appended
  EXPECT_EQ(apply_edits(t, ed.take_edits()),
            "DECL E6POS XP1={X 1.0,Y  2 ,Z 3,A 0.0,B 90.0,C 0.0,S 'B110',T 2,E2 5.0}");
}

TEST(EditText, AggregateWithTypeStringsAndNesting) {
  const std::string t = "{FDAT: TOOL_NO 1,POINT2[] \"P,3}\",X {A 1,B 2}}";
  const auto a = parse_aggregate(t, 0);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->type, "FDAT");
  ASSERT_EQ(a->fields.size(), 3u);
  EXPECT_EQ(a->fields[1].name, "POINT2");
  EXPECT_EQ(a->end, t.size());
  std::string why;
  EXPECT_FALSE(parse_aggregate("{X 1,Y", 0, &why));
  EXPECT_FALSE(why.empty());
}

TEST(EditText, UnifiedDiffHunks) {
  std::string t;
  for (int i = 1; i <= 20; ++i) t += "line" + std::to_string(i) + "\n";
  const std::size_t at = t.find("line10");
  const std::string d = unified_diff("a/f", "b/f", t, {{at, at + 6, "LINE10"}});
  EXPECT_EQ(d,
            "--- a/f\n+++ b/f\n@@ -7,7 +7,7 @@\n line7\n line8\n line9\n-line10\n+LINE10\n line11\n"
            " line12\n line13\n");
  EXPECT_EQ(unified_diff("a", "b", t, {}), "");
  // An inserted line: one '+' line, counts differ.
  const std::size_t l3 = t.find("line3");
  const std::string d2 = unified_diff("a", "b", t, {{l3, l3, "new\n"}});
  EXPECT_NE(d2.find("@@ -1,5 +1,6 @@\n line1\n line2\n+new\n line3\n"), std::string::npos) << d2;
}

TEST(EditText, LineIndex) {
  const std::string t = "ab\r\ncd\nef";
  const LineIndex li(t);
  EXPECT_EQ(li.line_count(), 3u);
  EXPECT_EQ(li.line_of(5), 2u);
  EXPECT_EQ(li.col_of(5), 2u);
  EXPECT_EQ(li.line_content_end(1), 2u);
  EXPECT_EQ(li.line_next(1), 4u);
  EXPECT_EQ(li.line_content_end(3), t.size());
  EXPECT_EQ(line_end_of(t), "\r\n");
}

}  // namespace
}  // namespace krcell::edit
