// The `canopen` I/O plugin: a CANopen master (krcell_canopen) mapping CiA 401 nodes into the
// I/O image. See docs/canopen.md for the `params:` reference.
//
// Threads and real-time safety
// ----------------------------
// clock: thread (default on SocketCAN) - a bus thread owns the Master and the channel; it
//   polls the socket (1 ms timeout), runs the protocol on the steady clock and publishes every
//   TPDO payload into one std::atomic<uint64_t> per PDO. read_inputs()/write_outputs() only
//   load/store those atomics: lock-free, no allocation, no system call.
// clock: tick (default on the virtual bus) - no thread: read_inputs() advances the master (and
//   the simulated devices) to the tick's robot time in 1 ms steps, so runs under the virtual
//   clock are deterministic. This mode is for simulation and tests: during boot it allocates
//   (SDO, messages), so it is NOT real-time safe and must not be used with hardware.
#pragma once

#include <array>
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "io/analog_scaling.h"
#include "io/plugin.h"
#include "krcell/canopen/co/cia401.h"
#include "krcell/canopen/co/master.h"
#include "krcell/canopen/io/virtual_bus.h"
#include "krcell/canopen/sim/device.h"

namespace krcell::plugins::canopen {

namespace co = ::krcell::canopen;

/// A run of consecutive image bits that sit at consecutive bits of one PDO.
struct BitRun {
  int8_t pdo = 0;
  uint8_t bit = 0;  ///< first bit in the PDO payload
  uint8_t count = 0;
  int first = 0;  ///< first $IN / $OUT index
};

struct AnalogMap {
  int8_t pdo = 0;
  uint8_t bit = 0;
  int channel = 0;  ///< $ANIN / $ANOUT index
  io::AnalogCalibration cal;
};

struct NodeMap {
  uint8_t id = 0;
  std::string name;  ///< "node 5" or the configured name
  std::vector<BitRun> in_runs, out_runs;
  std::vector<AnalogMap> anin, anout;
  int in_first = 0, in_count = 0, out_first = 0, out_count = 0;
};

class CanopenPlugin final : public io::Plugin {
 public:
  CanopenPlugin();
  ~CanopenPlugin() override;

  io::PluginInfo info() const noexcept override;
  io::Result configure(const io::PluginContext& ctx, const YAML::Node& params,
                       const io::Ownership& owns) override;
  io::Result activate() override;
  io::CycleStatus read_inputs(io::RobotTime now, io::InputExchange& io) noexcept override;
  io::CycleStatus write_outputs(io::RobotTime now, io::OutputExchange& io) noexcept override;
  io::Result deactivate() override;
  void shutdown() noexcept override;
  io::PluginHealth health() const override;

  /// For benchmarks and tests: the virtual bus (nullptr on SocketCAN).
  co::VirtualBus* virtual_bus() noexcept { return vbus_.get(); }

 private:
  struct Shared {  // bus side -> tick side, one slot per node
    std::array<std::atomic<uint64_t>, 4> tpdo{};
    std::array<std::atomic<uint64_t>, 4> rpdo{};
    std::atomic<uint32_t> valid_mask{0};  ///< bit p: TPDO p valid (node operational + received)
    std::atomic<bool> operational{false};
    std::atomic<uint64_t> samples{0};  ///< TPDOs received from this node
  };
  struct Health {
    io::DeviceState state = io::DeviceState::kUnknown;
    uint64_t errors = 0, lost = 0, samples = 0;
    std::string last_error;
    io::RobotTime since{0};
  };

  void on_event(const co::MasterEvent& e);
  void bus_loop();
  void bus_step();  // one poll of everything on the bus side, then publish
  void publish();
  void post(io::MessageKind kind, uint16_t number, const std::string& device,
            const std::string& text, uint32_t code = 0) noexcept;
  io::RobotTime robot_time() const noexcept;

  io::PluginContext ctx_;
  bool tick_mode_ = false;
  std::string ifname_;
  co::MasterConfig master_cfg_;
  std::vector<NodeMap> maps_;
  std::vector<co::sim::DeviceConfig> sims_;
  std::vector<uint8_t> out_valid_sent_;  // last output validity handed to the host, per node

  // Bus side.
  std::unique_ptr<co::VirtualBus> vbus_;
  std::unique_ptr<co::Channel> channel_;
  std::vector<std::unique_ptr<co::VirtualBus::Endpoint>> sim_eps_;
  std::vector<std::unique_ptr<co::sim::Device>> devices_;
  std::unique_ptr<co::Clock> clock_;
  co::VirtualClock* vclock_ = nullptr;  // tick mode
  std::unique_ptr<co::Master> master_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> thread_failed_{false};
  std::atomic<int64_t> last_robot_time_{0};
  bool started_ = false;

  std::unique_ptr<Shared[]> shared_;
  io::LifecycleState state_ = io::LifecycleState::kUnconfigured;
  std::atomic<uint64_t> cycles_{0};
  mutable std::mutex health_mu_;
  std::vector<Health> health_;
  uint64_t plugin_errors_ = 0;
  std::string plugin_last_error_;
  struct RateLimit {
    bool posted = false;
    int64_t last_ns = 0;
    uint64_t suppressed = 0;
  };
  std::array<RateLimit, 3> rate_{};    // bus problems, lost frames, channel errors
  std::atomic<uint8_t> bus_state_{0};  // co::BusState, for health()
};

}  // namespace krcell::plugins::canopen
