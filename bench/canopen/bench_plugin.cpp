// Plugin-level benchmarks (CanopenPlugin linked statically, virtual bus, bus thread):
//   BM_PluginTpdoToImage_VirtualThread: a TPDO frame put on the virtual bus until the tick
//     thread sees the bit in the I/O image (read_inputs spinning). Real time.
//   BM_PluginReadInputs10Nodes: cost of one read_inputs() with 10 nodes x (64 DI + 8 AI).
#include <benchmark/benchmark.h>
#include <yaml-cpp/yaml.h>

#include <poll.h>

#include <cstdio>
#include <cstdlib>
#include <thread>

#include "canopen_plugin.h"
#include "io/exchange.h"
#include "io/messages.h"
#include "krcell/canopen/io/linux/socketcan.h"

namespace {

using namespace std::chrono_literals;
namespace io = krcell::io;
namespace co = krcell::canopen;

struct PluginRig {
  io::MessageQueue messages{1024};
  io::Ownership owns;
  io::IoImage img{io::IoSize::k1024};
  krcell::plugins::canopen::CanopenPlugin plugin;

  bool start(int nodes, bool simulate_inputs, const std::string& ifname = "virtual") {
    const bool virt = ifname == "virtual";
    std::string yaml = "interface: " + ifname + "\nclock: thread\nsync_period_ms: 0\nnodes:\n";
    for (int i = 1; i <= nodes; ++i) {
      const int first = 1 + 64 * (i - 1);
      yaml += "  - {id: " + std::to_string(i) +
              ", transmission: event, in: {first: " + std::to_string(first) +
              ", count: 64}, anin: [";
      for (int c = 0; c < 8 && i <= 4; ++c)
        yaml +=
            (c ? ", " : "") + std::string("{anin: ") + std::to_string(8 * (i - 1) + c + 1) + "}";
      yaml += "]";
      if (virt) {
        yaml += ", simulate: {loopback: false";
        if (simulate_inputs) yaml += ", script: \"0 in 0 1\"";
        yaml += "}";
      }
      yaml += "}\n";
    }
    owns.add(io::OwnedRange{io::RangeKind::kIn, 1, 64 * nodes});
    owns.add(io::OwnedRange{io::RangeKind::kAnin, 1, 32});
    io::PluginContext ctx;
    ctx.instance = "bench";
    ctx.messages = &messages;
    if (!plugin.configure(ctx, YAML::Load(yaml), owns).ok()) return false;
    if (!plugin.activate().ok()) return false;
    // Wait (bounded) until every node delivered inputs.
    const auto end = std::chrono::steady_clock::now() + 10s;
    while (std::chrono::steady_clock::now() < end) {
      io::InputExchange x(img, owns);
      if (plugin.read_inputs(io::RobotTime{0}, x) == io::CycleStatus::kOk) {
        bool valid = true;
        for (int i = 1; i <= nodes; ++i) valid = valid && img.in_valid(1 + 64 * (i - 1));
        if (valid) return true;
      }
    }
    // Say why (bounded: the queue holds what the plugin posted).
    io::IoMessage m;
    while (messages.try_pop(m))
      std::fprintf(stderr, "bench: plugin message %u %s: %s\n", m.number, m.device.data(),
                   m.text.data());
    return false;
  }
};

void BM_PluginTpdoToImage_VirtualThread(benchmark::State& state) {
  PluginRig rig;
  if (!rig.start(1, false)) {
    state.SkipWithError("plugin did not start");
    return;
  }
  auto ep = rig.plugin.virtual_bus()->open();
  bool v = false;
  for (auto _ : state) {
    v = !v;
    (void)ep->send(co::CanFrame::make(0x181, {static_cast<uint8_t>(v), 0, 0, 0, 0, 0, 0, 0}));
    for (long spin = 0;; ++spin) {
      io::InputExchange x(rig.img, rig.owns);
      rig.plugin.read_inputs(io::RobotTime{0}, x);
      if (rig.img.in(1) == v) break;
      std::this_thread::yield();  // let the bus thread run (a controller sleeps between ticks)
      if (spin > 100000000) {
        state.SkipWithError("bit never became visible");
        return;
      }
    }
  }
  ep.reset();  // the endpoint must go before the plugin's bus
  rig.plugin.shutdown();
}
BENCHMARK(BM_PluginTpdoToImage_VirtualThread)->UseRealTime()->Unit(benchmark::kMicrosecond);

void BM_PluginReadInputs10Nodes(benchmark::State& state) {
  PluginRig rig;
  if (!rig.start(10, true)) {
    state.SkipWithError("plugin did not start");
    return;
  }
  for (auto _ : state) {
    io::InputExchange x(rig.img, rig.owns);
    benchmark::DoNotOptimize(rig.plugin.read_inputs(io::RobotTime{0}, x));
  }
  rig.plugin.shutdown();
}
BENCHMARK(BM_PluginReadInputs10Nodes);

// The same latency over SocketCAN: the plugin's bus thread on one socket, a simulated device
// (own thread, own socket) for the boot, a third socket sending the TPDOs.
void BM_PluginTpdoToImage_SocketCan(benchmark::State& state, const char* ifname) {
  co::SteadyClock clock;
  std::error_code ec;
  auto dev_ch = co::SocketCanChannel::open(ifname, ec);
  auto tx = co::SocketCanChannel::open(ifname, ec);
  if (!dev_ch || !tx) {
    state.SkipWithError("cannot open SocketCAN");
    return;
  }
  co::sim::DeviceConfig dc;
  dc.node_id = 1;
  dc.channels = {64, 0, 8, 0};  // as the plugin maps node 1: 64 DI, 8 AI
  dc.loopback = false;
  co::sim::Device dev(*dev_ch, clock, dc);
  std::atomic<bool> stop{false};
  std::thread devthread([&] {
    dev.start();
    while (!stop) {
      pollfd p{dev_ch->native_handle(), POLLIN, 0};
      ::poll(&p, 1, 1);
      dev.poll();
    }
  });
  {
    PluginRig rig;
    if (!rig.start(1, false, ifname)) {
      state.SkipWithError("plugin did not start");
    } else {
      bool v = false;
      for (auto _ : state) {
        v = !v;
        (void)tx->send(co::CanFrame::make(0x181, {static_cast<uint8_t>(v), 0, 0, 0, 0, 0, 0, 0}));
        for (long spin = 0;; ++spin) {
          io::InputExchange x(rig.img, rig.owns);
          rig.plugin.read_inputs(io::RobotTime{0}, x);
          if (rig.img.in(1) == v) break;
          std::this_thread::yield();
          if (spin > 100000000) {
            state.SkipWithError("bit never became visible");
            break;
          }
        }
      }
    }
    rig.plugin.shutdown();
  }
  stop = true;
  devthread.join();
}

[[maybe_unused]] const bool registered = [] {
  if (const char* ifname = std::getenv("KRCELL_BENCH_CAN_IF")) {
    benchmark::RegisterBenchmark("BM_PluginTpdoToImage_SocketCan", BM_PluginTpdoToImage_SocketCan,
                                 ifname)
        ->UseRealTime()
        ->Unit(benchmark::kMicrosecond);
  }
  return true;
}();

}  // namespace
