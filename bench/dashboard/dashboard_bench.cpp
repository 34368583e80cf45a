// Dashboard benchmarks.
//
// BM_Load_<mode>/<max rate>: N WebSocket clients (like N open pages) on a dashboard whose cell
// publishes state at 83 Hz, for a fixed wall time; reports the CPU of the dashboard process in
// percent of one core, the messages and bytes each client received per second. Modes:
//   direct - the test feeder (tests/dashboard/feeder.cpp): model fed in-process, no DDS;
//   dds    - the real dashboard process (dashboard_main) subscribed over DDS to a simulated cell
//            that publishes through the real bridge (cell/dds); only the dashboard's CPU counts;
//   serve  - the real cell (`krcell serve`, real time, the KRL program of tests/dashboard/cell,
//            state every 12 ms IPO tick = 83 Hz) and the real `krcell dashboard`; the cell's CPU
//            is reported beside the dashboard's (cell_cpu_percent).
// BM_ModelFanOut: in-process cost of one state publish plus one collect per client.
//
// Run: krcell_dashboard_bench [--benchmark_filter=...]; environment KRCELL_BENCH_LOAD_S (default
// 10) sets the measured wall time, KRCELL_BENCH_CLIENTS (default 20) the number of clients.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "dashboard/model.h"

extern char** environ;

namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

double env_or(const char* name, double fallback) {
  const char* v = std::getenv(name);
  return v ? std::atof(v) : fallback;
}

// A child process with a pipe to its stdin (kept open) and one from its stdout.
struct Child {
  pid_t pid = -1;
  int in = -1;
  FILE* out = nullptr;

  Child(const std::vector<std::string>& argv) {
    int to_child[2], from_child[2];
    if (pipe(to_child) != 0 || pipe(from_child) != 0) throw std::runtime_error("pipe failed");
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, to_child[0], 0);
    posix_spawn_file_actions_adddup2(&fa, from_child[1], 1);
    posix_spawn_file_actions_addclose(&fa, to_child[1]);
    posix_spawn_file_actions_addclose(&fa, from_child[0]);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    if (posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ) != 0) {
      throw std::runtime_error("cannot start " + argv[0]);
    }
    posix_spawn_file_actions_destroy(&fa);
    close(to_child[0]);
    close(from_child[1]);
    in = to_child[1];
    out = fdopen(from_child[0], "r");
  }
  // Reads stdout lines until one matches; returns the first capture group.
  std::string wait_for(const std::regex& re) {
    char line[512];
    while (std::fgets(line, sizeof line, out) != nullptr) {
      std::cmatch m;
      if (std::regex_search(line, m, re)) return m[1].str();
    }
    throw std::runtime_error("child ended before printing the expected line");
  }
  // user + system CPU seconds so far.
  double cpu_s() const {
    std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
    std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    std::istringstream rest(s.substr(s.rfind(')') + 2));
    std::string field;
    unsigned long long utime = 0, stime = 0;
    for (int i = 3; i <= 15; ++i) {
      rest >> field;
      if (i == 14) utime = std::stoull(field);
      if (i == 15) stime = std::stoull(field);
    }
    return static_cast<double>(utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
  }
  ~Child() {
    if (pid > 0) {
      kill(pid, SIGTERM);
      int status = 0;
      waitpid(pid, &status, 0);
    }
    if (in >= 0) close(in);
    if (out) std::fclose(out);
  }
};

struct Client {
  explicit Client(asio::io_context& ioc) : ws(ioc) {}
  websocket::stream<tcp::socket> ws;
  beast::flat_buffer buf;
  std::uint64_t messages = 0, bytes = 0;
  void read() {
    ws.async_read(buf, [this](beast::error_code ec, std::size_t n) {
      if (ec) return;
      ++messages;
      bytes += n;
      buf.consume(buf.size());
      read();
    });
  }
};

enum class Mode { Direct, Dds, Serve };

// The test cell copied to a temporary directory with its own DDS domain (the cell's data-list
// persistence writes there). Returns the config file.
std::string cell_copy(const std::string& domain, std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  dir = fs::temp_directory_path() / ("krcell-dash-bench-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::copy(KRCELL_TEST_CELL_DIR, dir, fs::copy_options::recursive);
  const fs::path cfg = dir / "dashtest.yaml";
  std::ifstream in(cfg);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "domain: 0 ";
  const auto at = text.find(from);
  if (at == std::string::npos) throw std::runtime_error(cfg.string() + ": no 'domain: 0'");
  text.replace(at, from.size(), "domain: " + domain + " ");
  std::ofstream(cfg) << text;
  return cfg.string();
}

void run_load(benchmark::State& state, Mode mode) {
  const double seconds = env_or("KRCELL_BENCH_LOAD_S", 10);
  const int clients = static_cast<int>(env_or("KRCELL_BENCH_CLIENTS", 20));
  const std::string max_rate = std::to_string(state.range(0));  // updates/s per page
  for (auto _ : state) {
    std::unique_ptr<Child> cell, dash;
    std::string port;
    std::filesystem::path cell_dir;
    if (mode == Mode::Serve) {
#ifdef KRCELL_BIN
      const std::string domain = std::to_string(200 + getpid() % 30);
      const std::string cfg = cell_copy(domain, cell_dir);
      cell = std::make_unique<Child>(std::vector<std::string>{KRCELL_BIN, "serve", "--config", cfg,
                                                              "--start", "--mode", "EX"});
      cell->wait_for(std::regex("(on DDS as)"));
      dash = std::make_unique<Child>(std::vector<std::string>{
          KRCELL_BIN, "dashboard", "--port", "0", "--address", "127.0.0.1", "--domain", domain,
          "--localhost-only", "--web-root", KRCELL_WEB_ROOT, "--max-rate", max_rate});
      port = dash->wait_for(std::regex(R"(http://127\.0\.0\.1:(\d+)/)"));
#endif
    } else if (mode == Mode::Dds) {
      const std::string domain = std::to_string(150 + getpid() % 50);
      cell = std::make_unique<Child>(std::vector<std::string>{
          KRCELL_DDS_FEEDER, "--domain", domain, "--localhost-only", "--rate", "83.3"});
      cell->wait_for(std::regex("^(publishing)"));
      dash = std::make_unique<Child>(std::vector<std::string>{
          KRCELL_DASHBOARD_BIN, "--port", "0", "--address", "127.0.0.1", "--domain", domain,
          "--localhost-only", "--web-root", KRCELL_WEB_ROOT, "--max-rate", max_rate});
      port = dash->wait_for(std::regex(R"(http://127\.0\.0\.1:(\d+)/)"));
    } else {
      dash = std::make_unique<Child>(std::vector<std::string>{KRCELL_FEEDER, "--auto", "--rate",
                                                              "83.3", "--web-root", KRCELL_WEB_ROOT,
                                                              "--max-rate", max_rate});
      port = dash->wait_for(std::regex(R"(listening http://127\.0\.0\.1:(\d+)/)"));
    }
    asio::io_context ioc;
    std::vector<std::unique_ptr<Client>> cs;
    for (int i = 0; i < clients; ++i) {
      auto c = std::make_unique<Client>(ioc);
      c->ws.next_layer().connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"),
                                               static_cast<unsigned short>(std::stoi(port))));
      c->ws.handshake("127.0.0.1", "/ws");
      c->read();
      cs.push_back(std::move(c));
    }
    // Warm-up second (full pictures, DDS matching), then the measured window.
    asio::steady_timer t(ioc);
    t.expires_after(std::chrono::seconds(1));
    t.async_wait([&](beast::error_code) { ioc.stop(); });
    ioc.run();
    ioc.restart();
    std::uint64_t m0 = 0, b0 = 0;
    for (auto& c : cs) {
      m0 += c->messages;
      b0 += c->bytes;
    }
    const double cpu0 = dash->cpu_s();
    const double cell_cpu0 = mode == Mode::Serve ? cell->cpu_s() : 0;
    const auto w0 = std::chrono::steady_clock::now();
    t.expires_after(std::chrono::milliseconds(static_cast<long>(seconds * 1e3)));
    t.async_wait([&](beast::error_code) { ioc.stop(); });
    ioc.run();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    const double cpu = dash->cpu_s() - cpu0;
    const double cell_cpu = mode == Mode::Serve ? cell->cpu_s() - cell_cpu0 : 0;
    std::uint64_t m1 = 0, b1 = 0;
    for (auto& c : cs) {
      m1 += c->messages;
      b1 += c->bytes;
    }
    state.SetIterationTime(wall);
    state.counters["clients"] = clients;
    state.counters["cpu_percent"] = 100.0 * cpu / wall;
    if (mode == Mode::Serve) state.counters["cell_cpu_percent"] = 100.0 * cell_cpu / wall;
    state.counters["msgs_per_client_s"] = static_cast<double>(m1 - m0) / wall / clients;
    state.counters["kB_per_client_s"] = static_cast<double>(b1 - b0) / wall / clients / 1e3;
    for (auto& c : cs) {
      beast::error_code ec;
      c->ws.next_layer().close(ec);
    }
    dash.reset();
    cell.reset();
    if (!cell_dir.empty()) std::filesystem::remove_all(cell_dir);
  }
}

void BM_Load_Direct(benchmark::State& state) {
  run_load(state, Mode::Direct);
}
// Argument: the dashboard's per-page rate limit (30 = default; 100 = every 83 Hz sample).
BENCHMARK(BM_Load_Direct)
    ->Arg(30)
    ->Arg(100)
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kSecond);

#ifdef KRCELL_DDS_FEEDER
void BM_Load_Dds(benchmark::State& state) {
  run_load(state, Mode::Dds);
}
BENCHMARK(BM_Load_Dds)->Arg(30)->Arg(100)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);
#endif

#ifdef KRCELL_BIN
void BM_Load_Serve(benchmark::State& state) {
  run_load(state, Mode::Serve);
}
BENCHMARK(BM_Load_Serve)
    ->Arg(30)
    ->Arg(100)
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kSecond);
#endif

// One state document of realistic size published, then collected by each of N clients.
void BM_ModelFanOut(benchmark::State& state) {
  krcell::dashboard::DashboardModel model;
  const std::string doc(1500, ' ');
  const std::string data = "\"" + doc + "\"";
  std::vector<std::uint64_t> seen(static_cast<std::size_t>(state.range(0)), 0);
  std::vector<krcell::dashboard::Entry> out;
  for (auto _ : state) {
    model.publish("demo", "R1", "state", data);
    for (auto& s : seen) {
      out.clear();
      s = model.collect_since(s, out);
      benchmark::DoNotOptimize(out.data());
    }
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ModelFanOut)->Arg(1)->Arg(20);

}  // namespace

BENCHMARK_MAIN();
