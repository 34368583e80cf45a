// DashboardModel and JsonValue: storage, sequence numbers, presence, fan-out by sequence.
#include <gtest/gtest.h>

#include <string>
#include <thread>
#include <vector>

#include "dashboard/json_value.h"
#include "dashboard/model.h"

namespace krcell::dashboard {
namespace {

std::vector<JsonValue> parse_all(const std::vector<Entry>& entries) {
  std::vector<JsonValue> out;
  for (const Entry& e : entries) {
    std::string error;
    auto v = JsonValue::parse(*e.envelope, error);
    EXPECT_TRUE(v) << error << " in " << *e.envelope;
    if (v) out.push_back(*v);
  }
  return out;
}

TEST(DashboardModel, PublishStoresLatestAndMarksOnline) {
  DashboardModel m;
  EXPECT_EQ(m.seq(), 0u);
  m.publish("c1", "R1", "state", R"({"v":1})");
  m.publish("c1", "R1", "state", R"({"v":2})");
  std::vector<Entry> all;
  const auto newest = m.collect_since(0, all);
  EXPECT_EQ(newest, m.seq());
  const auto docs = parse_all(all);
  ASSERT_EQ(docs.size(), 2u);  // presence + the latest state only
  EXPECT_EQ(docs[0].find("type")->as_string(), "presence");
  EXPECT_TRUE(docs[0].find("online")->as_bool());
  EXPECT_EQ(docs[1].find("topic")->as_string(), "state");
  EXPECT_EQ(docs[1].find("data")->find("v")->as_number(), 2);
}

TEST(DashboardModel, CollectSinceReturnsOnlyNewerEntries) {
  DashboardModel m;
  m.publish("c1", "R1", "state", "1");
  m.publish("c1", "R1", "io", "2");
  const auto s = m.seq();
  m.publish("c2", "R1", "state", "3");
  std::vector<Entry> newer;
  EXPECT_EQ(m.collect_since(s, newer), m.seq());
  const auto docs = parse_all(newer);
  ASSERT_EQ(docs.size(), 2u);  // presence of c2 and its state
  for (const auto& d : docs) EXPECT_EQ(d.find("cell")->as_string(), "c2");
  std::vector<Entry> none;
  EXPECT_EQ(m.collect_since(m.seq(), none), m.seq());
  EXPECT_TRUE(none.empty());
}

TEST(DashboardModel, OfflineOnlineAndRemove) {
  DashboardModel m;
  m.publish("c1", "R1", "state", "{}");
  m.set_online("c1", "R1", false);
  std::vector<Entry> e;
  m.collect_since(0, e);
  auto docs = parse_all(e);
  ASSERT_EQ(docs.size(), 2u);
  EXPECT_FALSE(docs[0].find("online")->as_bool());
  // Data from the robot again brings it back online.
  m.publish("c1", "R1", "state", "{}");
  e.clear();
  m.collect_since(0, e);
  docs = parse_all(e);
  EXPECT_TRUE(docs[0].find("online")->as_bool());
  m.remove("c1", "R1");
  e.clear();
  m.collect_since(0, e);
  docs = parse_all(e);
  ASSERT_EQ(docs.size(), 1u);
  EXPECT_TRUE(docs[0].find("removed")->as_bool());
}

TEST(DashboardModel, NamesAreQuotedAsJson) {
  DashboardModel m;
  m.publish("cell \"A\"\n", "R\\1", "state", "{}");
  std::vector<Entry> e;
  m.collect_since(0, e);
  const auto docs = parse_all(e);
  ASSERT_EQ(docs.size(), 2u);
  EXPECT_EQ(docs[1].find("cell")->as_string(), "cell \"A\"\n");
  EXPECT_EQ(docs[1].find("robot")->as_string(), "R\\1");
}

TEST(DashboardModel, ConcurrentProducersAndReaderSeeMonotonicSequence) {
  DashboardModel m;
  constexpr int kPerThread = 5000;
  std::vector<std::thread> producers;
  for (int t = 0; t < 3; ++t) {
    producers.emplace_back([&m, t] {
      for (int i = 0; i < kPerThread; ++i) {
        m.publish("c" + std::to_string(t), "R1", "state", std::to_string(i));
      }
    });
  }
  std::uint64_t last = 0;
  int rounds = 0;
  while (rounds < 100000) {
    std::vector<Entry> e;
    const auto s = m.collect_since(last, e);
    ASSERT_GE(s, last);
    for (const Entry& x : e) ASSERT_GT(x.seq, last);
    last = s;
    ++rounds;
    if (m.seq() == 3u * kPerThread + 3u && last == m.seq()) break;
  }
  for (auto& p : producers) p.join();
  std::vector<Entry> all;
  m.collect_since(0, all);
  const auto docs = parse_all(all);
  ASSERT_EQ(docs.size(), 6u);
  for (const auto& d : docs) {
    if (d.find("topic")) {
      EXPECT_EQ(d.find("data")->as_number(), kPerThread - 1);
    }
  }
}

TEST(JsonValue, ParsesCommandsAndRejectsMalformedText) {
  std::string error;
  auto v = JsonValue::parse(
      R"({"type":"command","id":3,"args":{"percent":55.5},"s":"a\u00e9\"\n","l":[1,true,null]})",
      error);
  ASSERT_TRUE(v) << error;
  EXPECT_EQ(v->find("id")->as_number(), 3);
  EXPECT_EQ(v->find("args")->find("percent")->as_number(), 55.5);
  EXPECT_EQ(v->find("s")->as_string(), "a\xc3\xa9\"\n");
  EXPECT_EQ(v->find("l")->items().size(), 3u);
  EXPECT_EQ(v->find("args")->dump(), R"({"percent":55.5})");
  for (const char* bad : {"", "{", R"({"a":})", R"({"a":1,})", "[1 2]", R"({"a":1} x)",
                          R"("\ud800")", R"({"a":1,"a":2})", "01x", "nul"}) {
    std::string e;
    EXPECT_FALSE(JsonValue::parse(bad, e)) << bad;
    EXPECT_NE(e.find("offset"), std::string::npos) << e;
  }
  std::string deep(100, '[');
  EXPECT_FALSE(JsonValue::parse(deep, error));
  EXPECT_NE(error.find("too deep"), std::string::npos);
}

}  // namespace
}  // namespace krcell::dashboard
