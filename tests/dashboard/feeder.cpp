// Test feeder for the dashboard: a simulated cell that feeds a DashboardModel directly and serves
// it with the real DashboardServer, without DDS. Used by the browser test (e2e.mjs) and the load
// benchmark (bench/dashboard).
//
//   krcell_dashboard_feeder [--port N] [--web-root DIR] [--rate HZ] [--auto] [--cells N]
//                           [--read-only] [--max-rate HZ]
//
// Prints "listening http://127.0.0.1:PORT/" once serving. Then reads commands from stdin, one a
// line (the test drives the cell with them):
//   line N          main-run pointer to line N of DEMO (advance run two lines ahead)
//   out N 0|1       set $OUT[N]
//   msg ID TEXT     add an acknowledgement message with handle ID
//   mode T1|T2|AUT|EX
//   offline / online   the cell disappears / comes back (presence)
//   quit
// and prints what the page asked for: "command <name> <args json>" for every command that
// reaches its CommandSink, "acked <id>" when an acknowledgement cleared a message.
// With --auto the program pointer walks through the demo loop by itself (for demos and load).
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "dashboard/json_value.h"
#include "dashboard/model.h"
#include "dashboard/server.h"
#include "system/json.h"

namespace {

using krcell::dashboard::Command;
using krcell::dashboard::CommandReply;
using krcell::dashboard::DashboardModel;
using krcell::system::JsonWriter;

constexpr const char* kDemoProgram =
    "DEF DEMO( )\n"
    ";FOLD INI;%{PE}%V3.2.0,%MKUKATPBASIS,%CINIT,%VINI,%P\n"
    "  ;FOLD BASISTECH INI\n"
    "    BAS (#INITMOV,0 )\n"
    "  ;ENDFOLD (BASISTECH INI)\n"
    ";ENDFOLD (INI)\n"
    ";FOLD PTP HOME  Vel= 100 % DEFAULT;%{PE}%R 5.2.0,%MKUKATPBASIS,%CMOVE,%VPTP,%P 1:PTP\n"
    "$BWDSTART = FALSE\n"
    "PTP XHOME\n"
    ";ENDFOLD\n"
    "LOOP\n"
    "  PTP {A1 30,A2 -80,A3 80,A4 0,A5 30,A6 0}\n"
    "  $OUT[3] = TRUE\n"
    "  LIN {X 900,Y 200,Z 1200,A 0,B 90,C 0}\n"
    "  $OUT[3] = FALSE\n"
    "  WAIT SEC 0.5\n"
    "ENDLOOP\n"
    "END\n";

struct Message {
  unsigned id;
  std::string text;
  bool acknowledged = false;
};

void frame(JsonWriter& w, std::string_view key, double x, double y, double z, double a, double b,
           double c) {
  w.key(key).begin_object();
  w.field("x", x).field("y", y).field("z", z).field("a", a).field("b", b).field("c", c);
  w.end_object();
}

class SimCell : public krcell::dashboard::CommandSink {
 public:
  SimCell(DashboardModel& model, std::string cell) : model_(model), cell_(std::move(cell)) {}

  void publish_static() {
    JsonWriter c;
    c.begin_object().field("robot_model", "kr6-2");
    c.key("opw").begin_object();
    c.field("a1", 260.0).field("a2", -125.0).field("b", 0.0).field("c1", 675.0);
    c.field("c2", 680.0).field("c3", 670.0).field("c4", 95.0);
    c.key("offsets").numbers({0, 90, 0, 0, 0, 0});
    c.key("signs").numbers({-1, 1, 1, -1, 1, -1});
    c.end_object();
    c.key("tools").begin_array().begin_object().field("number", 1).field("name", "gripper");
    frame(c, "value", 0, 0, 150, 0, 0, 0);
    c.end_object().end_array();
    c.key("bases").begin_array().begin_object().field("number", 1).field("name", "table");
    frame(c, "value", 800, -300, 400, 0, 0, 0);
    c.end_object().end_array();
    c.field("ipo_period_us", 12000).field("io_size", 4096).field("version", "feeder");
    c.end_object();
    model_.publish(cell_, "R1", "config", c.str());

    JsonWriter p;
    p.begin_object().key("modules").begin_array().begin_object();
    p.field("name", "DEMO").field("text", kDemoProgram).end_object().end_array().end_object();
    model_.publish(cell_, "R1", "program", p.str());

    JsonWriter pl;
    pl.begin_object().key("plugins").begin_array();
    pl.begin_object().field("name", "sim").field("kind", "sim").field("state", "active");
    pl.field("error_count", 0).field("timeout_count", 0).field("last_error", "");
    pl.key("devices").begin_array().end_array().end_object();
    pl.begin_object().field("name", "can0").field("kind", "canopen").field("state", "active");
    pl.field("error_count", 1).field("timeout_count", 2).field("last_error", "");
    pl.key("devices").begin_array();
    pl.begin_object().field("name", "io-coupler").field("node_id", 5);
    pl.field("state", "operational").field("error_count", 0).field("last_error", "").end_object();
    pl.begin_object().field("name", "valve-island").field("node_id", 6);
    pl.field("state", "lost").field("error_count", 1).field("last_error", "heartbeat timeout");
    pl.end_object().end_array().end_object();
    pl.end_array().end_object();
    model_.publish(cell_, "R1", "plugins", pl.str());

    JsonWriter cal;
    cal.begin_object().key("bases").begin_array().begin_object().field("base_number", 1);
    frame(cal, "base_in_world", 801.2, -299.4, 400.3, 0.4, -0.1, 0.05);
    cal.field("residual_mm", 0.21).field("residual_deg", 0.03).field("stamp", 1.7e9);
    cal.field("image_url", "").end_object().end_array().end_object();
    model_.publish(cell_, "R1", "calibration", cal.str());

    JsonWriter dl;
    dl.begin_object().key("changes").begin_array().begin_object().field("robot_time_s", 0.0);
    dl.field("module", "$CONFIG").field("variable", "COUNTER").field("value", "0");
    dl.end_object().end_array().end_object();
    model_.publish(cell_, "R1", "datalists", dl.str());
    publish_messages();
  }

  void tick(double t) {
    std::lock_guard lock(mutex_);
    if (!online_) return;
    ++seq_;
    double axes[6];
    for (int i = 0; i < 6; ++i) {
      const double base[6] = {0, -90, 90, 0, 30, 0};
      axes[i] = base[i] + (i == 1 ? 10 : 25) * std::sin(0.6 * t + i);
    }
    JsonWriter s;
    s.begin_object().field("seq", static_cast<unsigned long>(seq_)).field("robot_time_s", t);
    s.key("axes").numbers(std::vector<double>(axes, axes + 6));
    frame(s, "tcp_world", 900 + 100 * std::sin(0.6 * t), 200 * std::cos(0.6 * t), 1300, 0, 90, 0);
    frame(s, "tcp_base", 100 + 100 * std::sin(0.6 * t), 200 * std::cos(0.6 * t) + 300, 900, 0, 90,
          0);
    s.field("path_velocity_m_s", 0.06 * std::abs(std::cos(0.6 * t)));
    s.field("override_percent", override_).field("mode", mode_);
    s.field("program_state", "running").field("program", "DEMO");
    s.key("main_run").begin_object().field("module", "DEMO").field("line", line_).end_object();
    s.key("advance_run").begin_object().field("module", "DEMO").field("line", line_ + 2);
    s.end_object();
    s.key("call_stack").begin_array().begin_object().field("routine", "DEMO");
    s.field("module", "DEMO").field("line", line_).end_object().end_array();
    s.field("tool_number", 1);
    frame(s, "tool", 0, 0, 150, 0, 0, 0);
    s.field("base_number", 1);
    frame(s, "base", 800, -300, 400, 0, 0, 0);
    bool pending = false;
    for (const Message& m : messages_) pending = pending || !m.acknowledged;
    s.field("ack_pending", pending).end_object();
    model_.publish(cell_, "R1", "state", s.str());

    JsonWriter io;
    io.begin_object().field("seq", static_cast<unsigned long>(seq_)).field("robot_time_s", t);
    io.field("input_count", 4096).field("output_count", 4096);
    io.key("in_true").begin_array().value(1025);
    for (int i = 1; i <= 64; ++i) {
      if (outputs_[i] && i <= 16) io.value(i + 16);  // loopback $OUT[1..16] -> $IN[17..32]
    }
    io.end_array();
    io.key("out_true").begin_array();
    for (int i = 1; i <= 64; ++i) {
      if (outputs_[i]) io.value(i);
    }
    io.end_array();
    std::vector<double> anin(32, 0.0), anout(32, 0.0);
    anin[0] = 0.5 * std::sin(M_PI * t);
    anin[1] = std::fmod(t / 5.0, 2.0) - 1.0;
    anin[3] = 0.25;
    anout[0] = -0.4;
    io.key("analog_inputs").numbers(anin).key("analog_outputs").numbers(anout);
    io.key("validity").begin_array();
    io.begin_object().field("kind", "in").field("first", 1).field("last", 1024);
    io.field("valid", true).field("owner", "sim").end_object();
    io.begin_object().field("kind", "out").field("first", 33).field("last", 48);
    io.field("valid", false).field("owner", "can0").end_object();
    io.begin_object().field("kind", "anin").field("first", 1).field("last", 32);
    io.field("valid", true).field("owner", "sim").end_object();
    io.end_array().end_object();
    model_.publish(cell_, "R1", "io", io.str());
  }

  void set_line(int line) {
    std::lock_guard lock(mutex_);
    line_ = line;
  }
  void set_out(int n, bool v) {
    std::lock_guard lock(mutex_);
    if (n >= 1 && n <= 64) outputs_[n] = v;
  }
  void set_mode(std::string m) {
    std::lock_guard lock(mutex_);
    mode_ = std::move(m);
  }
  void add_message(unsigned id, std::string text) {
    {
      std::lock_guard lock(mutex_);
      messages_.push_back({id, std::move(text)});
    }
    publish_messages();
  }
  void set_online(bool on) {
    {
      std::lock_guard lock(mutex_);
      online_ = on;
    }
    model_.set_online(cell_, "R1", on);
  }

  void submit(const Command& cmd, std::function<void(CommandReply)> done) override {
    std::cout << "command " << cmd.cell << "/" << cmd.robot << " " << cmd.name << " "
              << cmd.args_json << std::endl;
    std::string error;
    const auto args = krcell::dashboard::JsonValue::parse(cmd.args_json, error);
    if (cmd.name == "ack") {
      const unsigned id = static_cast<unsigned>(args->find("message")->as_number());
      bool found = false;
      {
        std::lock_guard lock(mutex_);
        for (auto it = messages_.begin(); it != messages_.end(); ++it) {
          if (it->id == id) {
            messages_.erase(it);
            found = true;
            break;
          }
        }
      }
      if (!found) return done({1, "no message with handle " + std::to_string(id)});
      std::cout << "acked " << id << std::endl;
      publish_messages();
      return done({0, "acknowledged"});
    }
    if (cmd.name == "override") {
      std::lock_guard lock(mutex_);
      override_ = args->find("percent")->as_number();
    }
    done({0, "done"});
  }

 private:
  void publish_messages() {
    JsonWriter w;
    {
      std::lock_guard lock(mutex_);
      w.begin_object().key("messages").begin_array();
      for (const Message& m : messages_) {
        w.begin_object().field("id", m.id).field("number", 1376).field("source", "feeder");
        w.field("stamp", 1.7e9).field("text", m.text).field("kind", "ack");
        w.field("acknowledged", m.acknowledged).end_object();
      }
      w.end_array().end_object();
    }
    model_.publish(cell_, "R1", "messages", w.str());
  }

  DashboardModel& model_;
  std::string cell_;
  std::mutex mutex_;
  std::uint64_t seq_ = 0;
  int line_ = 11;
  bool outputs_[65] = {};
  std::string mode_ = "EX";
  double override_ = 100;
  bool online_ = true;
  std::vector<Message> messages_;
};

}  // namespace

int main(int argc, char** argv) {
  krcell::dashboard::ServerOptions opt;
  opt.address = "127.0.0.1";
  opt.port = 0;
  double rate = 83.3;
  bool autorun = false;
  bool read_only = false;
  int cells = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "feeder: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--port") {
      opt.port = static_cast<unsigned short>(std::stoi(next()));
    } else if (a == "--web-root") {
      opt.web_root = next();
    } else if (a == "--rate") {
      rate = std::stod(next());
    } else if (a == "--max-rate") {
      opt.max_rate_hz = std::stod(next());
    } else if (a == "--cells") {
      cells = std::stoi(next());
    } else if (a == "--auto") {
      autorun = true;
    } else if (a == "--read-only") {
      read_only = true;
    } else {
      std::cerr << "feeder: unknown option " << a << "\n";
      return 2;
    }
  }
  DashboardModel model;
  model.set_operator(!read_only, read_only ? "feeder-monitor" : "feeder-operator");
  std::vector<std::unique_ptr<SimCell>> sims;
  for (int c = 0; c < cells; ++c) {
    sims.push_back(std::make_unique<SimCell>(model, c == 0 ? "demo" : "cell" + std::to_string(c)));
    sims.back()->publish_static();
  }
  // Commands go to the cell they name.
  struct Router : krcell::dashboard::CommandSink {
    std::vector<std::unique_ptr<SimCell>>* sims;
    void submit(const Command& cmd, std::function<void(CommandReply)> done) override {
      const std::size_t i =
          cmd.cell == "demo" ? 0 : std::strtoul(cmd.cell.c_str() + 4, nullptr, 10);
      if (i >= sims->size() || cmd.robot != "R1") {
        return done({CommandReply::kRefusedUnknown, "no such cell/robot"});
      }
      (*sims)[i]->submit(cmd, std::move(done));
    }
  } router;
  router.sims = &sims;
  model.set_command_sink(&router);

  krcell::dashboard::DashboardServer server(model, opt);
  try {
    server.start();
  } catch (const std::exception& e) {
    std::cerr << "feeder: " << e.what() << "\n";
    return 1;
  }
  server.run_in_background();
  std::cout << "listening http://127.0.0.1:" << server.port() << "/" << std::endl;

  std::atomic<bool> stop{false};
  std::thread producer([&] {
    const auto t0 = std::chrono::steady_clock::now();
    const auto period = std::chrono::nanoseconds(static_cast<long long>(1e9 / rate));
    auto next = t0;
    const int loop[] = {12, 13, 14, 15, 16};
    while (!stop.load()) {
      next += period;
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      for (auto& s : sims) {
        if (autorun) {
          const int step = static_cast<int>(t / 0.5) % 5;
          s->set_line(loop[step]);
          s->set_out(3, step >= 1 && step <= 2);
        }
        s->tick(t);
      }
      std::this_thread::sleep_until(next);
    }
  });

  for (std::string line; std::getline(std::cin, line);) {
    std::istringstream in(line);
    std::string cmd;
    in >> cmd;
    SimCell& s = *sims[0];
    if (cmd == "line") {
      int n = 0;
      in >> n;
      s.set_line(n);
    } else if (cmd == "out") {
      int n = 0, v = 0;
      in >> n >> v;
      s.set_out(n, v != 0);
    } else if (cmd == "msg") {
      unsigned id = 0;
      in >> id;
      std::string text;
      std::getline(in >> std::ws, text);
      s.add_message(id, text);
    } else if (cmd == "mode") {
      std::string m;
      in >> m;
      s.set_mode(m);
    } else if (cmd == "offline") {
      s.set_online(false);
    } else if (cmd == "online") {
      s.set_online(true);
    } else if (cmd == "quit") {
      break;
    } else if (!cmd.empty()) {
      std::cerr << "feeder: unknown input '" << line << "'\n";
    }
    std::cout << "ok " << cmd << std::endl;
  }
  // stdin closed or quit; with --auto and no stdin keep serving until killed.
  if (autorun && std::cin.eof()) {
    while (true) std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  stop.store(true);
  producer.join();
  server.stop();
  return 0;
}
