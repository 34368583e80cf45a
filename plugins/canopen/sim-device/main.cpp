// krcell-canopen-sim: a simulated CiA 401 I/O module on a SocketCAN interface.
//
//   krcell-canopen-sim --interface vcan0 --node 5 [--di 16 --do 16 --ai 2 --ao 2]
//                      [--no-loopback] [--script steps.txt] [--encoder 7,8,16,1000]
//                      [--transparent] [--latch-log FILE] [--duration 10]
//
// The same device runs in-process on the virtual bus (krcell::canopen::sim::Device) in the
// unit tests. The interface must exist and be up; this program never configures the link.
#include <poll.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "krcell/canopen/io/linux/socketcan.h"
#include "krcell/canopen/sim/device.h"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace krcell::canopen;
  CLI::App app{"Simulated CiA 401 CANopen I/O module"};
  std::string ifname = "vcan0";
  unsigned node = 1, di = 8, dout = 8, ai = 2, ao = 2;
  bool no_loopback = false;
  std::string script_file, encoder;
  double duration = 0;
  uint32_t serial = 1;
  app.add_option("-i,--interface", ifname, "SocketCAN interface (must be up)");
  app.add_option("-n,--node", node, "node-id 1..127")->check(CLI::Range(1, 127));
  app.add_option("--di", di, "digital inputs (multiple of 8)");
  app.add_option("--do", dout, "digital outputs (multiple of 8)");
  app.add_option("--ai", ai, "analog inputs (INTEGER16)");
  app.add_option("--ao", ao, "analog outputs (INTEGER16)");
  app.add_option("--serial", serial, "serial number in 0x1018:4");
  app.add_flag("--no-loopback", no_loopback, "do not copy outputs to inputs");
  app.add_option("--script", script_file, "script of timed input changes and faults");
  app.add_option("--encoder", encoder,
                 "strobe-latched encoder: STROBE_OUT_BIT,FIRST_IN_BIT,BITS,COUNTS_PER_SECOND");
  app.add_option("--duration", duration, "exit after this many seconds (0: run until signal)");
  bool transparent = false;
  std::string latch_log;
  app.add_flag("--transparent", transparent,
               "encoder inputs follow the running count while the strobe is low");
  app.add_option("--latch-log", latch_log, "append every latched encoder count to this file");
  CLI11_PARSE(app, argc, argv);

  try {
    sim::DeviceConfig cfg;
    cfg.node_id = static_cast<uint8_t>(node);
    cfg.channels = {di, dout, ai, ao};
    cfg.loopback = !no_loopback;
    cfg.serial = serial;
    if (!script_file.empty()) {
      std::ifstream f(script_file);
      if (!f) throw std::runtime_error(script_file + ":0: cannot open script");
      std::stringstream ss;
      ss << f.rdbuf();
      cfg.script = sim::parse_script(ss.str(), script_file);
    }
    if (!encoder.empty()) {
      unsigned s = 0, first = 0, bits = 0;
      double rate = 0;
      if (std::sscanf(encoder.c_str(), "%u,%u,%u,%lf", &s, &first, &bits, &rate) != 4)
        throw std::runtime_error("--encoder: expected STROBE,FIRST,BITS,RATE, got '" + encoder +
                                 "'");
      cfg.encoder = {true, s, first, bits, rate, transparent};
    }
    auto ch = SocketCanChannel::open(ifname);
    SteadyClock clock;
    sim::Device dev(*ch, clock, cfg);
    dev.set_error_injector([&ch](const CanFrame& f) {
      if (std::error_code ec = ch->inject_error(f))
        std::fprintf(stderr, "krcell-canopen-sim: cannot inject an error frame: %s\n",
                     ec.message().c_str());
    });
    std::FILE* log = nullptr;
    if (!latch_log.empty()) {
      log = std::fopen(latch_log.c_str(), "a");
      if (!log) throw std::runtime_error(latch_log + ":0: cannot open the latch log");
      dev.set_latch_handler([log](uint64_t v) {
        std::fprintf(log, "%llu\n", static_cast<unsigned long long>(v));
        std::fflush(log);
      });
    }
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    const TimePoint end =
        clock.now() + std::chrono::duration_cast<Duration>(std::chrono::duration<double>(duration));
    dev.start();
    std::fprintf(stderr, "krcell-canopen-sim: node %u on %s\n", node, ifname.c_str());
    while (!g_stop && (duration <= 0 || clock.now() < end)) {
      pollfd p{ch->native_handle(), POLLIN, 0};
      ::poll(&p, 1, 1);  // wake for frames or every 1 ms for the timers
      dev.poll();
    }
    if (log) std::fclose(log);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "krcell-canopen-sim: error: %s\n", e.what());
    return 1;
  }
}
