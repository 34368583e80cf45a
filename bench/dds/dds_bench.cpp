// DDS face benchmarks (domain 230, unicast on 127.0.0.1):
//  BM_TickPublishCall  cost of Bridge::publish() on the tick side (copy + wake-up)
//  BM_Latency/bridge   tick -> subscriber sample latency through the Bridge (p50/p99 counters)
//  BM_Latency/raw      the same CellState sample written directly with a Fast DDS DataWriter
//  BM_Cpu83Hz          process CPU of a cell publishing state/io/mirrors at 83 Hz (12 ms IPO)
// Both latency runs use the same type, content, QoS and subscriber, in the same run.
#include <benchmark/benchmark.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <ctime>
#include <mutex>
#include <thread>
#include <vector>

#include "bridge.h"
#include "convert.h"
#include "krcellPubSubTypes.h"
#include "qos.h"

using namespace krcell::dds;
namespace fdds = eprosima::fastdds::dds;
namespace m = krcell::msg;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kDomain = 230;

ParticipantOptions options(const char* name) {
  ParticipantOptions o;
  o.name = name;
  o.domain_id = kDomain;
  o.localhost_only = true;
  return o;
}

CellSnapshot sample_snapshot() {
  CellSnapshot s;
  s.program = "DEMO";
  s.program_state = ProgramState::Running;
  s.mode = Mode::EX;
  s.main_run = {Name("DEMO"), 12};
  s.advance_run = {Name("DEMO"), 14};
  s.call_depth = 2;
  s.call_stack[0] = {Name("DEMO"), Name("DEMO"), 12};
  s.call_stack[1] = {Name("PICK"), Name("DEMO"), 40};
  return s;
}

// Receives CellState samples and records the receive time per seq.
struct Receiver : public fdds::DataReaderListener {
  std::mutex mutex;
  std::condition_variable cv;
  std::uint64_t last_seq = 0;
  Clock::time_point last_time;
  void on_data_available(fdds::DataReader* r) override {
    m::CellState s;
    fdds::SampleInfo info;
    while (r->take_next_sample(&s, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const auto now = Clock::now();
      std::lock_guard<std::mutex> lock(mutex);
      last_seq = s.seq();
      last_time = now;
    }
    cv.notify_all();
  }
  // Waits for seq; returns its receive time (or a time_point{} on timeout).
  Clock::time_point wait(std::uint64_t seq,
                         std::chrono::milliseconds timeout = std::chrono::seconds(2)) {
    std::unique_lock<std::mutex> lock(mutex);
    if (!cv.wait_for(lock, timeout, [&] { return last_seq >= seq; })) return {};
    return last_time;
  }
};

struct Rig {
  fdds::DomainParticipant* sub_p = nullptr;
  fdds::DomainParticipant* raw_p = nullptr;
  std::unique_ptr<Bridge> bridge;     // normal scheduling
  std::unique_ptr<Bridge> bridge_rt;  // publisher thread SCHED_FIFO 10 (if permitted)
  fdds::TypeSupport sub_type{new m::CellStatePubSubType()};
  fdds::TypeSupport raw_type{new m::CellStatePubSubType()};
  Receiver bridge_rx, raw_rx, rt_rx;
  fdds::DataReader *bridge_reader = nullptr, *raw_reader = nullptr, *rt_reader = nullptr;
  fdds::DataWriter* raw_writer = nullptr;

  Rig() {
    BridgeConfig cfg;
    cfg.cell = "bench";
    cfg.robot = "robot";
    cfg.participant = options("bench-cell");
    bridge = std::make_unique<Bridge>(cfg);
    cfg.cell = "benchrt";
    cfg.participant.name = "bench-cell-rt";
    cfg.publisher_rt_priority = 10;
    bridge_rt = std::make_unique<Bridge>(cfg);
    sub_p = create_participant(options("bench-sub"));
    raw_p = create_participant(options("bench-raw"));
    register_type(sub_p, sub_type);
    register_type(raw_p, raw_type);
    auto* sub = sub_p->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    auto* t1 = sub_p->create_topic(topic_name("bench", "robot", "state"), sub_type.get_type_name(),
                                   fdds::TOPIC_QOS_DEFAULT);
    auto* t2 =
        sub_p->create_topic("bench/raw/state", sub_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    bridge_reader = sub->create_datareader(t1, reader_qos(TopicKind::State), &bridge_rx,
                                           fdds::StatusMask::data_available());
    raw_reader = sub->create_datareader(t2, reader_qos(TopicKind::State), &raw_rx,
                                        fdds::StatusMask::data_available());
    auto* t3 = sub_p->create_topic(topic_name("benchrt", "robot", "state"),
                                   sub_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    rt_reader = sub->create_datareader(t3, reader_qos(TopicKind::State), &rt_rx,
                                       fdds::StatusMask::data_available());
    auto* pub = raw_p->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    auto* rt =
        raw_p->create_topic("bench/raw/state", raw_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    raw_writer = pub->create_datawriter(rt, writer_qos(TopicKind::State));
    warm_up();
  }

  // Until every path has delivered a sample (discovery and matching done), at most 20 s.
  void warm_up() {
    CellSnapshot snap;
    m::CellState msg;
    bool raw_ok = false, bridge_ok = false, rt_ok = false;
    for (int i = 0; i < 400 && !(raw_ok && bridge_ok && rt_ok); ++i) {
      snap.seq = ++seq;
      to_msg(snap, false, msg);
      raw_writer->write(&msg);
      bridge->publish(snap, io);
      bridge_rt->publish(snap, io);
      const auto t = std::chrono::milliseconds(50);
      raw_ok = raw_ok || raw_rx.wait(snap.seq, t) != Clock::time_point{};
      bridge_ok = bridge_ok || bridge_rx.wait(snap.seq, t) != Clock::time_point{};
      rt_ok = rt_ok || rt_rx.wait(snap.seq, t) != Clock::time_point{};
    }
    if (!(raw_ok && bridge_ok && rt_ok)) throw DdsError("benchmark rig: samples do not arrive");
  }
  std::uint64_t seq = 1;
  IoSnapshot io;
  ~Rig() {
    bridge_reader->set_listener(nullptr);
    raw_reader->set_listener(nullptr);
    rt_reader->set_listener(nullptr);
    bridge.reset();
    bridge_rt.reset();
    delete_participant(raw_p);
    delete_participant(sub_p);
  }
};

Rig& rig() {
  static Rig r;
  return r;
}

std::uint64_t g_seq = 1000;
IoSnapshot g_io;

void report(benchmark::State& state, std::vector<double>& us, std::size_t bytes) {
  std::sort(us.begin(), us.end());
  if (us.empty()) return;
  state.counters["p50_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[us.size() * 99 / 100];
  state.counters["max_us"] = us.back();
  state.counters["bytes"] = static_cast<double>(bytes);
}

// range(0): 0 raw Fast DDS writer, 1 bridge with a normally scheduled publisher thread,
// 2 bridge with a SCHED_FIFO 10 publisher thread (a cell's default, dds.publisher_rt_priority).
void BM_Latency(benchmark::State& state) {
  Rig& r = rig();
  const bool raw = state.range(0) == 0;
  Bridge& bridge = state.range(0) == 2 ? *r.bridge_rt : *r.bridge;
  Receiver& rx = raw ? r.raw_rx : (state.range(0) == 2 ? r.rt_rx : r.bridge_rx);
  if (state.range(0) == 2) state.counters["realtime"] = bridge.stats().publisher_realtime;
  CellSnapshot snap = sample_snapshot();
  m::CellState msg;
  msg.cell("bench");
  msg.robot("robot");
  std::vector<double> us;
  // Warm up: wait until the sample path works (matching done).
  for (int i = 0; i < 200; ++i) {
    snap.seq = ++g_seq;
    if (raw) {
      to_msg(snap, false, msg);
      r.raw_writer->write(&msg);
    } else {
      bridge.publish(snap, g_io);
    }
    if (rx.wait(snap.seq) != Clock::time_point{}) break;
  }
  for (auto _ : state) {
    snap.seq = ++g_seq;
    for (std::size_t i = 0; i < 6; ++i) snap.axes_deg[i] = static_cast<double>(snap.seq % 360);
    const auto t0 = Clock::now();
    if (raw) {  // what a tick would do without the bridge: convert and write in place
      to_msg(snap, false, msg);
      r.raw_writer->write(&msg);
    } else {
      bridge.publish(snap, g_io);
    }
    const auto t1 = rx.wait(snap.seq);
    if (t1 == Clock::time_point{}) {
      state.SkipWithError("sample not received within 2 s");
      break;
    }
    const double d = std::chrono::duration<double>(t1 - t0).count();
    state.SetIterationTime(d);
    us.push_back(d * 1e6);
    std::this_thread::sleep_for(std::chrono::microseconds(500));  // pacing between samples
  }
  to_msg(snap, false, msg);
  m::CellStatePubSubType t;
  report(state, us, t.getSerializedSizeProvider(&msg)());
}
BENCHMARK(BM_Latency)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->ArgNames({"path"})
    ->Iterations(3000)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);

// Raw, bridge and bridge-with-SCHED_FIFO-publisher samples alternate, so machine load hits all
// alike (this box is shared). within_target compares the plain bridge with raw.
void BM_LatencyInterleaved(benchmark::State& state) {
  Rig& r = rig();
  CellSnapshot snap = sample_snapshot();
  m::CellState msg;
  msg.cell("bench");
  msg.robot("robot");
  std::vector<double> raw_us, bridge_us, rt_us;
  for (auto _ : state) {
    double total = 0;
    for (int path = 0; path < 3; ++path) {
      snap.seq = ++g_seq;
      const auto t0 = Clock::now();
      if (path == 0) {
        to_msg(snap, false, msg);
        r.raw_writer->write(&msg);
      } else {
        (path == 1 ? r.bridge : r.bridge_rt)->publish(snap, g_io);
      }
      const auto t1 = (path == 0 ? r.raw_rx : path == 1 ? r.bridge_rx : r.rt_rx).wait(snap.seq);
      if (t1 == Clock::time_point{}) {
        state.SkipWithError("sample not received within 2 s");
        return;
      }
      const double d = std::chrono::duration<double>(t1 - t0).count();
      total += d;
      (path == 0 ? raw_us : path == 1 ? bridge_us : rt_us).push_back(d * 1e6);
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
    state.SetIterationTime(total);
  }
  std::sort(raw_us.begin(), raw_us.end());
  std::sort(bridge_us.begin(), bridge_us.end());
  std::sort(rt_us.begin(), rt_us.end());
  const auto pct = [](const std::vector<double>& v, std::size_t p) {
    return v[v.size() * p / 100];
  };
  state.counters["raw_p50_us"] = pct(raw_us, 50);
  state.counters["raw_p99_us"] = pct(raw_us, 99);
  state.counters["bridge_p50_us"] = pct(bridge_us, 50);
  state.counters["bridge_p99_us"] = pct(bridge_us, 99);
  state.counters["rt_p50_us"] = pct(rt_us, 50);
  state.counters["rt_p99_us"] = pct(rt_us, 99);
  // Target from issue 7: bridge within 1.2x raw + 100 us at p50 and p99.
  state.counters["within_target"] = pct(bridge_us, 50) <= 1.2 * pct(raw_us, 50) + 100 &&
                                    pct(bridge_us, 99) <= 1.2 * pct(raw_us, 99) + 100;
}
BENCHMARK(BM_LatencyInterleaved)->Iterations(3000)->UseManualTime()->Unit(benchmark::kMicrosecond);

void BM_TickPublishCall(benchmark::State& state) {
  BridgeConfig cfg;
  cfg.cell = "benchcall";
  cfg.robot = "robot";
  cfg.participant = options("bench-call");
  cfg.publish_rate_hz = 83.3;
  Bridge b(cfg);
  CellSnapshot snap = sample_snapshot();
  for (auto _ : state) {
    ++snap.seq;
    b.publish(snap, g_io);
    benchmark::ClobberMemory();
  }
  state.counters["snapshot_bytes"] = sizeof(CellSnapshot) + sizeof(IoSnapshot);
}
BENCHMARK(BM_TickPublishCall)->Unit(benchmark::kNanosecond);

double process_cpu_s() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// A cell publishing every 12 ms for 5 s with one subscriber (in this process; its CPU is
// included, so this is an upper bound for the cell alone).
void BM_Cpu83Hz(benchmark::State& state) {
  Rig& r = rig();
  CellSnapshot snap = sample_snapshot();
  for (auto _ : state) {
    const double c0 = process_cpu_s();
    const auto w0 = Clock::now();
    auto next = w0;
    for (int i = 0; i < 416; ++i) {  // 416 ticks x 12 ms = 5 s
      snap.seq = ++g_seq;
      r.bridge->publish(snap, g_io);
      next += std::chrono::milliseconds(12);
      std::this_thread::sleep_until(next);  // the IPO clock
    }
    const double wall = std::chrono::duration<double>(Clock::now() - w0).count();
    state.counters["cpu_percent_of_one_core"] = 100.0 * (process_cpu_s() - c0) / wall;
  }
}
BENCHMARK(BM_Cpu83Hz)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
