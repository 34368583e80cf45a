// DashboardServer over real sockets on 127.0.0.1: static files, path checks, the snapshot, the
// WebSocket hello/batch/command protocol, permission and argument checks, and coalescing.
#include <gtest/gtest.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <vector>

#include "dashboard/json_value.h"
#include "dashboard/model.h"
#include "dashboard/server.h"

namespace krcell::dashboard {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

class RecordingSink : public CommandSink {
 public:
  void submit(const Command& c, std::function<void(CommandReply)> done) override {
    {
      std::lock_guard lock(mutex);
      commands.push_back(c);
    }
    done({0, "ok " + c.name});
  }
  std::mutex mutex;
  std::vector<Command> commands;
};

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root =
        std::filesystem::temp_directory_path() / ("krcell-dash-test-" + std::to_string(::getpid()));
    std::filesystem::create_directories(root);
    std::ofstream(root / "index.html") << "<html>dashboard</html>";
    std::ofstream(root / "app.js") << "export {};";
    ServerOptions o;
    o.address = "127.0.0.1";
    o.port = 0;
    o.web_root = root.string();
    o.max_rate_hz = 50;
    model.set_operator(true, "test");
    model.set_command_sink(&sink);
    server = std::make_unique<DashboardServer>(model, o);
    server->start();
    server->run_in_background();
  }
  void TearDown() override {
    server->stop();
    std::filesystem::remove_all(root);
  }

  http::response<http::string_body> get(const std::string& target) {
    asio::io_context ioc;
    beast::tcp_stream s(ioc);
    s.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), server->port()));
    http::request<http::string_body> req(http::verb::get, target, 11);
    req.set(http::field::host, "127.0.0.1");
    http::write(s, req);
    beast::flat_buffer b;
    http::response<http::string_body> res;
    http::read(s, b, res);
    return res;
  }

  struct Ws {
    asio::io_context ioc;
    websocket::stream<tcp::socket> ws{ioc};
    JsonValue read() {
      beast::flat_buffer b;
      ws.read(b);
      std::string error;
      auto v = JsonValue::parse(beast::buffers_to_string(b.data()), error);
      EXPECT_TRUE(v) << error;
      return v ? *v : JsonValue{};
    }
    void send(const std::string& text) { ws.write(asio::buffer(text)); }
    /// Reads until a message of `type` arrives (bounded by `max` messages).
    JsonValue read_type(const std::string& type, int max = 200) {
      for (int i = 0; i < max; ++i) {
        JsonValue v = read();
        if (v.find("type") && v.find("type")->as_string() == type) return v;
      }
      ADD_FAILURE() << "no '" << type << "' message";
      return {};
    }
  };
  std::unique_ptr<Ws> connect_ws(const std::string& target = "/ws") {
    auto w = std::make_unique<Ws>();
    w->ws.next_layer().connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), server->port()));
    w->ws.handshake("127.0.0.1", target);
    return w;
  }

  std::filesystem::path root;
  DashboardModel model;
  RecordingSink sink;
  std::unique_ptr<DashboardServer> server;
};

TEST_F(ServerTest, ServesStaticFilesAndRefusesPathsOutsideTheRoot) {
  auto r = get("/");
  EXPECT_EQ(r.result(), http::status::ok);
  EXPECT_EQ(r.body(), "<html>dashboard</html>");
  EXPECT_EQ(r[http::field::content_type], "text/html; charset=utf-8");
  r = get("/app.js?v=1");
  EXPECT_EQ(r.result(), http::status::ok);
  EXPECT_EQ(r[http::field::content_type], "text/javascript; charset=utf-8");
  EXPECT_EQ(get("/missing.js").result(), http::status::not_found);
  EXPECT_EQ(get("/../index.html").result(), http::status::bad_request);
  EXPECT_EQ(get("/a/..%2f/b").result(), http::status::bad_request);
  // Percent escapes are not decoded: "%2e%2e" is a literal (missing) file name.
  EXPECT_EQ(get("/%2e%2e/index.html").result(), http::status::not_found);
}

TEST_F(ServerTest, ServesOnlyRegisteredFilesUnderFiles) {
  std::ofstream(root / "calib.png") << "PNGDATA";
  model.set_file("/files/calibration/demo/R1/1.png", (root / "calib.png").string());
  auto r = get("/files/calibration/demo/R1/1.png?t=5");
  EXPECT_EQ(r.result(), http::status::ok);
  EXPECT_EQ(r.body(), "PNGDATA");
  EXPECT_EQ(r[http::field::content_type], "image/png");
  EXPECT_EQ(get("/files/calibration/demo/R1/2.png").result(), http::status::not_found);
  EXPECT_EQ(get("/files/../index.html").result(), http::status::not_found);
}

TEST_F(ServerTest, SnapshotHasThePublishedData) {
  model.publish("demo", "R1", "state", R"({"axes":[1,2,3,4,5,6]})");
  const auto r = get("/api/snapshot");
  ASSERT_EQ(r.result(), http::status::ok);
  std::string error;
  const auto v = JsonValue::parse(r.body(), error);
  ASSERT_TRUE(v) << error;
  ASSERT_EQ(v->items().size(), 2u);
  EXPECT_EQ(v->items()[1].find("data")->find("axes")->items()[5].as_number(), 6);
}

TEST_F(ServerTest, WebSocketHelloThenFullPictureThenUpdates) {
  model.publish("demo", "R1", "config", R"({"robot_model":"kr6-2"})");
  auto w = connect_ws();
  const JsonValue hello = w->read();
  EXPECT_EQ(hello.find("type")->as_string(), "hello");
  EXPECT_TRUE(hello.find("operator")->as_bool());
  EXPECT_TRUE(hello.find("commands_enabled")->as_bool());
  const JsonValue first = w->read_type("batch");
  ASSERT_EQ(first.find("items")->items().size(), 2u);  // presence, config
  model.publish("demo", "R1", "state", R"({"n":1})");
  const JsonValue next = w->read_type("batch");
  ASSERT_EQ(next.find("items")->items().size(), 1u);
  EXPECT_EQ(next.find("items")->items()[0].find("topic")->as_string(), "state");
}

TEST_F(ServerTest, FastProducerIsCoalescedAndTheClientEndsOnTheNewestValue) {
  auto w = connect_ws("/ws?rate=10");
  w->read_type("hello");
  constexpr int kUpdates = 20000;
  for (int i = 1; i <= kUpdates; ++i) {
    model.publish("demo", "R1", "state", "{\"n\":" + std::to_string(i) + "}");
  }
  int batches = 0;
  double n = 0;
  while (n < kUpdates && batches < kUpdates) {
    const JsonValue b = w->read_type("batch");
    ++batches;
    for (const JsonValue& item : b.find("items")->items()) {
      if (item.find("topic")) n = item.find("data")->find("n")->as_number();
    }
  }
  EXPECT_EQ(n, kUpdates);
  // Each batch carries only the newest state: far fewer messages than updates.
  EXPECT_LT(batches, kUpdates / 10);
}

TEST_F(ServerTest, CommandsReachTheSinkWithCanonicalArgumentsAndGetAReply) {
  auto w = connect_ws();
  w->read_type("hello");
  w->send(R"({"type":"command","id":41,"cell":"demo","robot":"R1","command":"ack",)"
          R"("args":{"message":7}})");
  const JsonValue r = w->read_type("reply");
  EXPECT_EQ(r.find("id")->as_number(), 41);
  EXPECT_EQ(r.find("code")->as_number(), 0);
  EXPECT_EQ(r.find("text")->as_string(), "ok ack");
  std::lock_guard lock(sink.mutex);
  ASSERT_EQ(sink.commands.size(), 1u);
  EXPECT_EQ(sink.commands[0].cell, "demo");
  EXPECT_EQ(sink.commands[0].robot, "R1");
  EXPECT_EQ(sink.commands[0].name, "ack");
  EXPECT_EQ(sink.commands[0].args_json, R"({"message":7})");
}

TEST_F(ServerTest, DialogAnswerReachesTheSinkWithMessageAndKey) {
  auto w = connect_ws();
  w->read_type("hello");
  w->send(R"({"type":"command","id":42,"cell":"demo","robot":"R1","command":"answer",)"
          R"("args":{"key":3,"message":12}})");
  const JsonValue r = w->read_type("reply");
  EXPECT_EQ(r.find("id")->as_number(), 42);
  EXPECT_EQ(r.find("code")->as_number(), 0);
  std::lock_guard lock(sink.mutex);
  ASSERT_EQ(sink.commands.size(), 1u);
  EXPECT_EQ(sink.commands[0].name, "answer");
  EXPECT_EQ(sink.commands[0].args_json, R"({"message":12,"key":3})");
}

TEST_F(ServerTest, MalformedOrOutOfRangeCommandsAreRefusedAndNeverReachTheSink) {
  auto w = connect_ws();
  w->read_type("hello");
  const struct {
    const char* text;
    int code;
  } cases[] = {
      {"not json", CommandReply::kRefusedBadArgs},
      {R"({"type":"command","id":1,"cell":"demo","robot":"R1","command":"format_disk"})",
       CommandReply::kRefusedUnknown},
      {R"({"type":"command","id":2,"cell":"demo","robot":"R1","command":"override",)"
       R"("args":{"percent":101}})",
       CommandReply::kRefusedBadArgs},
      {R"({"type":"command","id":3,"cell":"demo","robot":"R1","command":"ack",)"
       R"("args":{"message":1.5}})",
       CommandReply::kRefusedBadArgs},
      {R"({"type":"command","id":4,"cell":"demo","robot":"R1","command":"start",)"
       R"("args":{"x":1}})",
       CommandReply::kRefusedBadArgs},
      {R"({"type":"command","id":5,"robot":"R1","command":"stop"})", CommandReply::kRefusedBadArgs},
      {R"({"type":"command","id":6,"cell":"demo","robot":"R1","command":"answer",)"
       R"("args":{"message":12,"key":8}})",
       CommandReply::kRefusedBadArgs},
      {R"({"type":"command","id":7,"cell":"demo","robot":"R1","command":"answer",)"
       R"("args":{"message":12}})",
       CommandReply::kRefusedBadArgs},
      {R"({"type":"command","id":8,"cell":"demo","robot":"R1","command":"answer",)"
       R"("args":{"message":0,"key":1}})",
       CommandReply::kRefusedBadArgs},
  };
  for (const auto& c : cases) {
    w->send(c.text);
    const JsonValue r = w->read_type("reply");
    EXPECT_EQ(r.find("code")->as_number(), c.code) << c.text;
  }
  std::lock_guard lock(sink.mutex);
  EXPECT_TRUE(sink.commands.empty());
}

TEST_F(ServerTest, MonitorIdentityIsRefusedAndToldSo) {
  model.set_operator(false, "monitor");
  auto w = connect_ws();
  const JsonValue hello = w->read_type("hello");
  EXPECT_FALSE(hello.find("operator")->as_bool());
  w->send(R"({"type":"command","id":9,"cell":"demo","robot":"R1","command":"stop"})");
  const JsonValue r = w->read_type("reply");
  EXPECT_EQ(r.find("code")->as_number(), CommandReply::kRefusedPermission);
  std::lock_guard lock(sink.mutex);
  EXPECT_TRUE(sink.commands.empty());
}

TEST_F(ServerTest, ManyClientsAllGetTheData) {
  std::vector<std::unique_ptr<Ws>> clients;
  for (int i = 0; i < 20; ++i) clients.push_back(connect_ws());
  model.publish("demo", "R1", "state", R"({"n":5})");
  for (auto& c : clients) {
    c->read_type("hello");
    double n = 0;
    for (int k = 0; k < 50 && n != 5; ++k) {
      const JsonValue b = c->read_type("batch");
      for (const JsonValue& item : b.find("items")->items()) {
        if (item.find("topic")) n = item.find("data")->find("n")->as_number();
      }
    }
    EXPECT_EQ(n, 5);
  }
  EXPECT_EQ(server->client_count(), 20u);
}

}  // namespace
}  // namespace krcell::dashboard
