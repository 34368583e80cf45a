// DdsSource against the real cell bridge (cell/dds) in one process, over DDS on 127.0.0.1:
// discovery by topic name, IDL -> JSON conversion, presence, and a command round trip.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <memory>
#include <string>
#include <thread>

#include "bridge.h"
#include "dashboard/dds_source.h"
#include "dashboard/json_value.h"
#include "dashboard/model.h"

namespace krcell::dashboard {
namespace {

namespace kd = krcell::dds;

// The model's current document of a topic, or nullopt.
std::optional<JsonValue> doc(const DashboardModel& m, const std::string& topic) {
  std::string error;
  const auto all = JsonValue::parse(m.snapshot_json(), error);
  EXPECT_TRUE(all) << error;
  for (const JsonValue& e : all->items()) {
    if (e.find("topic") && e.find("topic")->as_string() == topic) return *e.find("data");
  }
  return std::nullopt;
}

std::optional<bool> online(const DashboardModel& m) {
  std::string error;
  const auto all = JsonValue::parse(m.snapshot_json(), error);
  for (const JsonValue& e : all->items()) {
    if (e.find("type")->as_string() == "presence") return e.find("online")->as_bool();
  }
  return std::nullopt;
}

// Runs `step` (the cell's tick) until `done` holds or the deadline passes.
bool tick_until(const std::function<void()>& step, const std::function<bool()>& done,
                std::chrono::seconds deadline = std::chrono::seconds(20)) {
  const auto end = std::chrono::steady_clock::now() + deadline;
  while (std::chrono::steady_clock::now() < end) {
    step();
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(12));  // one IPO cycle of the cell
  }
  return false;
}

class AckHandler : public kd::CommandHandler {
 public:
  std::uint32_t acked = 0;
  kd::CommandResult select_program(std::string_view) override { return no(); }
  kd::CommandResult start() override { return no(); }
  kd::CommandResult stop() override { return no(); }
  kd::CommandResult reset() override { return no(); }
  kd::CommandResult cancel() override { return no(); }
  kd::CommandResult set_override(double) override { return no(); }
  kd::CommandResult acknowledge(std::uint32_t id) override {
    acked = id;
    kd::CommandResult r;
    r.text = std::string_view("acknowledged");
    return r;
  }
  kd::CommandResult block_selection(std::string_view, std::int32_t) override { return no(); }
  kd::CommandResult write_variable(std::string_view, std::string_view) override { return no(); }
  kd::CommandResult set_sim_input(std::uint32_t, bool) override { return no(); }
  kd::CommandResult calibrate_base(std::int32_t) override { return no(); }

 private:
  static kd::CommandResult no() {
    kd::CommandResult r;
    r.code = kd::Result::NotSupported;
    return r;
  }
};

TEST(DdsSource, FollowsACellAndRoundTripsACommand) {
  const int domain = 60 + getpid() % 40;
  DashboardModel model;
  model.set_operator(true, "test");
  DdsSourceOptions o;
  o.domain = domain;
  o.localhost_only = true;
  // --programs fallback: this cell publishes no program text.
  const std::filesystem::path programs =
      std::filesystem::temp_directory_path() / ("dash-programs-" + std::to_string(getpid()));
  std::filesystem::create_directories(programs / "sub");
  std::ofstream(programs / "sub" / "Demo.src") << "DEF DEMO( )\nEND\n";
  o.programs_dir = programs.string();
  DdsSource source(model, o);
  source.start();
  model.set_command_sink(&source);

  kd::BridgeConfig cfg;
  cfg.cell = "t1";
  cfg.robot = "R7";
  cfg.participant.domain_id = domain;
  cfg.participant.localhost_only = true;
  cfg.ros2_mirrors = false;
  auto bridge = std::make_unique<kd::Bridge>(cfg);
  kd::CellConfig config;
  config.robot_model = "kr6-2";
  config.a1 = 260;
  config.c4 = 95;
  bridge->publish_config(config);
  kd::MessageList messages;
  messages.count = 1;
  messages.entries[0].id = 42;
  messages.entries[0].kind = kd::MessageKind::Ack;
  messages.entries[0].text = std::string_view("fence open");
  bridge->publish_messages(messages);

  kd::CellSnapshot s;
  s.mode = kd::Mode::EX;
  s.program_state = kd::ProgramState::Running;
  s.main_run.module = std::string_view("DEMO");
  s.main_run.line = 12;
  s.axes_deg = {1, -90, 90, 4, 5, 6};
  kd::IoSnapshot io;
  io.output_count = 4096;
  io.set_output(5, true);
  io.set_output(4000, true);
  AckHandler handler;
  const auto tick = [&] {
    ++s.seq;
    bridge->publish(s, io);
    bridge->poll_commands(handler);
  };

  ASSERT_TRUE(tick_until(tick, [&] {
    return doc(model, "state") && doc(model, "io") && doc(model, "config") && doc(model, "program");
  })) << "the dashboard did not receive the cell's topics";
  const JsonValue st = *doc(model, "state");
  EXPECT_EQ(st.find("mode")->as_string(), "EX");
  EXPECT_EQ(st.find("program_state")->as_string(), "running");
  EXPECT_EQ(st.find("main_run")->find("module")->as_string(), "DEMO");
  EXPECT_EQ(st.find("main_run")->find("line")->as_number(), 12);
  EXPECT_EQ(st.find("axes")->items()[5].as_number(), 6);
  const JsonValue outs = *doc(model, "io")->find("out_true");
  ASSERT_EQ(outs.items().size(), 2u);
  EXPECT_EQ(outs.items()[0].as_number(), 5);
  EXPECT_EQ(outs.items()[1].as_number(), 4000);
  EXPECT_EQ(doc(model, "config")->find("opw")->find("c4")->as_number(), 95);
  EXPECT_EQ(doc(model, "messages")->find("messages")->items()[0].find("kind")->as_string(), "ack");
  EXPECT_EQ(online(model), true);
  ASSERT_TRUE(doc(model, "program"));
  const JsonValue prog = *doc(model, "program");
  EXPECT_EQ(prog.find("origin"), nullptr);  // from the dashboard's --programs folder
  ASSERT_EQ(prog.find("modules")->items().size(), 1u);
  EXPECT_EQ(prog.find("modules")->items()[0].find("text")->as_string(), "DEF DEMO( )\nEND\n");
  std::filesystem::remove_all(programs);

  // The robot is known with its command writer before its first topic arrives: no "no robot"
  // once the dashboard shows it. The cell's command reader may match the writer a moment after
  // the state reader matched the cell's writer: a submission answered at once with "the cell
  // does not take commands" is repeated.
  std::shared_future<CommandReply> got;
  int no_robot = 0;
  ASSERT_TRUE(tick_until(tick, [&] {
    auto reply = std::make_shared<std::promise<CommandReply>>();
    got = reply->get_future().share();
    source.submit(Command{"t1", "R7", "ack", R"({"message":42})"},
                  [reply](CommandReply r) { reply->set_value(std::move(r)); });
    if (got.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return true;
    if (got.get().text.rfind("no robot", 0) == 0) ++no_robot;
    return got.get().code != CommandReply::kRefusedUnknown;
  })) << "the cell never took the command";
  EXPECT_EQ(no_robot, 0) << "a command found no robot after its topics had arrived";
  ASSERT_TRUE(tick_until(tick, [&] {
    return got.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
  })) << "no reply to the acknowledgement";
  const CommandReply r = got.get();
  EXPECT_EQ(r.code, 0) << r.text;
  EXPECT_EQ(r.text, "acknowledged");
  EXPECT_EQ(handler.acked, 42u);

  std::promise<CommandReply> unknown;
  source.submit(Command{"nope", "R1", "stop", "{}"},
                [&](CommandReply x) { unknown.set_value(std::move(x)); });
  EXPECT_EQ(unknown.get_future().get().code, CommandReply::kRefusedUnknown);

  // The cell goes away (all its entities deleted): the robot turns offline, then back online.
  bridge.reset();
  ASSERT_TRUE(tick_until([] {}, [&] { return online(model) == false; })) << "still online";
  bridge = std::make_unique<kd::Bridge>(cfg);
  ASSERT_TRUE(tick_until(tick, [&] { return online(model) == true; })) << "not back online";
  source.stop();
}

class DialogHandler : public AckHandler {
 public:
  std::uint32_t answered_id = 0;
  int answered_key = 0;
  kd::CommandResult dialog_answer(std::uint32_t id, int key) override {
    answered_id = id;
    answered_key = key;
    kd::CommandResult r;
    r.text = std::string_view("answered");
    return r;
  }
};

// Contract D (program text on DDS), contract E (dialog soft keys, CMD_DIALOG_ANSWER) and a cell
// that falls silent while its writers stay matched (what a killed process looks like until its
// participant lease expires).
TEST(DdsSource, ProgramTextDialogAnswerAndSilentCell) {
  const int domain = 20 + getpid() % 40;
  DashboardModel model;
  model.set_operator(true, "test");
  DdsSourceOptions o;
  o.domain = domain;
  o.localhost_only = true;
  o.stale_after_s = 0.5;
  DdsSource source(model, o);
  source.start();
  model.set_command_sink(&source);

  kd::BridgeConfig cfg;
  cfg.cell = "t2";
  cfg.robot = "R1";
  cfg.participant.domain_id = domain;
  cfg.participant.localhost_only = true;
  cfg.ros2_mirrors = false;
  auto bridge = std::make_unique<kd::Bridge>(cfg);
  kd::ProgramSource program;
  program.selected_module = "MAIN";
  program.modules.push_back(
      {"MAIN", "/cell/R1/Program/MAIN.SRC", "DEF MAIN( )\n  WAIT SEC 1\nEND\n"});
  program.modules.push_back({"MAIN.DAT", "/cell/R1/Program/MAIN.DAT", "DEFDAT MAIN\nENDDAT\n"});
  bridge->publish_program(program);
  kd::MessageList messages;
  messages.count = 1;
  kd::MessageEntry& dlg = messages.entries[0];
  dlg.id = 9;
  dlg.kind = kd::MessageKind::Dialog;
  dlg.text = std::string_view("Which part?");
  dlg.softkeys[0] = std::string_view("Left");
  dlg.softkeys[2] = std::string_view("Right");  // key 2 not shown
  dlg.softkey_count = 3;
  bridge->publish_messages(messages);

  kd::CellSnapshot s;
  s.mode = kd::Mode::EX;
  kd::IoSnapshot io;
  DialogHandler handler;
  const auto tick = [&] {
    ++s.seq;
    bridge->publish(s, io);
    bridge->poll_commands(handler);
  };
  ASSERT_TRUE(tick_until(tick, [&] { return doc(model, "program") && doc(model, "messages"); }))
      << "no program text or messages from the cell";
  const JsonValue prog = *doc(model, "program");
  EXPECT_EQ(prog.find("origin")->as_string(), "dds");
  EXPECT_EQ(prog.find("selected_module")->as_string(), "MAIN");
  ASSERT_EQ(prog.find("modules")->items().size(), 2u);
  EXPECT_EQ(prog.find("modules")->items()[0].find("name")->as_string(), "MAIN");
  EXPECT_EQ(prog.find("modules")->items()[0].find("text")->as_string(),
            "DEF MAIN( )\n  WAIT SEC 1\nEND\n");
  EXPECT_EQ(prog.find("modules")->items()[1].find("name")->as_string(), "MAIN.DAT");
  const JsonValue m = doc(model, "messages")->find("messages")->items()[0];
  EXPECT_EQ(m.find("kind")->as_string(), "dialog");
  const auto& keys = m.find("softkeys")->items();
  ASSERT_EQ(keys.size(), 3u);
  EXPECT_EQ(keys[0].as_string(), "Left");
  EXPECT_EQ(keys[1].as_string(), "");
  EXPECT_EQ(keys[2].as_string(), "Right");

  std::promise<CommandReply> reply;
  source.submit(Command{"t2", "R1", "answer", R"({"message":9,"key":3})"},
                [&](CommandReply r) { reply.set_value(std::move(r)); });
  auto got = reply.get_future();
  ASSERT_TRUE(tick_until(tick, [&] {
    return got.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
  })) << "no reply to the dialog answer";
  const CommandReply r = got.get();
  EXPECT_EQ(r.code, 0) << r.text;
  EXPECT_EQ(handler.answered_id, 9u);
  EXPECT_EQ(handler.answered_key, 3);

  // The cell stops publishing but its entities stay: offline after stale_after_s, and online
  // again with the next state sample.
  ASSERT_EQ(online(model), true);
  const auto silent_from = std::chrono::steady_clock::now();
  ASSERT_TRUE(tick_until([] {}, [&] { return online(model) == false; }, std::chrono::seconds(5)))
      << "a silent cell stays online";
  EXPECT_GE(std::chrono::steady_clock::now() - silent_from, std::chrono::milliseconds(400))
      << "offline before stale_after_s (0.5 s) passed";
  ASSERT_TRUE(tick_until(
      tick, [&] { return online(model) == true; }, std::chrono::seconds(5)))
      << "not back online when samples resume";
  source.stop();
}

}  // namespace
}  // namespace krcell::dashboard
