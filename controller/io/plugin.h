// The I/O plugin interface and ABI.
//
// A plugin connects part of the I/O image to devices (or to a simulation). Each plugin type is a
// shared object exporting exactly the two symbols that KRCELL_IO_PLUGIN(Class) defines:
//
//   extern "C" const std::uint32_t krcell_io_plugin_abi;          // == kPluginAbiVersion
//   extern "C" krcell::io::Plugin* krcell_io_plugin_create();    // new Class(), nullptr on error
//
// The host (io/host.h) checks the ABI constant BEFORE calling the factory; a mismatch is a
// start-up error naming the instance. Objects are destroyed by `delete` through the virtual
// destructor while the shared object is still loaded (the host guarantees the order).
// Bump kPluginAbiVersion whenever anything in io/plugin.h, io/exchange.h, io/image.h,
// io/ownership.h or io/messages.h changes layout or virtual functions.
//
// Lifecycle (modelled on ros2_control's SystemInterface)
// ------------------------------------------------------
//
//       create          configure()           activate()
//   ----------> UNCONFIGURED ----------> INACTIVE ----------> ACTIVE
//                    ^        <----------    |   <----------    |
//                    |        (cleanup: a     |   deactivate()   |  read_inputs()/write_outputs()
//                    |     new configure()    |                  |  once per tick
//                    |     is allowed from    |                  |
//                    |      INACTIVE)         v                  v
//                    +------------------ shutdown() (from any state) -----> FINALIZED
//
// * UNCONFIGURED: freshly created; nothing opened, no threads.
// * configure(ctx, params, owns): parse and validate `params` (the YAML node of the instance's
//   `params:` key; may be Null) against the owned ranges; open files/sockets; create but do not
//   start bus traffic. Returns Result::ok() -> INACTIVE. A Result with status kFailure (bad
//   parameter, missing device file) leaves the plugin UNCONFIGURED; the host reports it with the
//   key and position and refuses to start. NOT real-time safe (may allocate and block). Do not
//   let exceptions escape: return a Result instead.
// * activate(): start bus threads/traffic; from now on read_inputs/write_outputs are called
//   every tick. ok -> ACTIVE; kFailure -> stays INACTIVE (the host reports and refuses to start);
//   kError -> the plugin is in FAULT. NOT real-time safe.
// * read_inputs(now, io) [tick step 1] and write_outputs(now, io) [tick step 6]: MUST be
//   real-time safe and MUST be non-blocking: no allocation, no system calls that can block
//   (file, socket, sleep), no untimed locks; copy from/to buffers that the plugin's own threads
//   fill/drain (lock-free, or try_lock and keep last value). Both are noexcept.
//   `now` is robot time at the start of this tick (virtual or real clock; monotonic). Any timing
//   the plugin needs in the image domain (delays, latch times, stale detection) uses `now`,
//   never the wall clock, so virtual-time runs are deterministic.
//   Return CycleStatus::kOk normally; kDegraded when some device is lost/stale (the plugin has
//   marked those inputs invalid and those outputs invalid -> safe state itself); kFault when the
//   whole plugin cannot work any more: the host then marks all its inputs invalid, hands its
//   outputs their safe state, posts message 7152 once, and keeps calling it (so it can recover
//   by returning kOk again; the host posts 7153 on recovery).
// * deactivate(): bring the devices' outputs to their safe state (owns.ranges()[i].safe) where
//   the device allows it, then stop bus traffic (threads may stay); ok -> INACTIVE. Afterwards
//   the host no longer calls the cyclic functions and marks the instance's inputs and outputs
//   invalid in the image. NOT real-time safe.
// * shutdown(): release everything (join threads, close sockets); from any state, idempotent,
//   noexcept -> FINALIZED. The destructor must also be safe without a prior shutdown().
// * health(): any state, any non-tick thread (monitoring, DDS); may take a short internal lock;
//   NOT required to be real-time safe. Never called concurrently with itself by the host.
//
// Validity: everything the plugin owns starts invalid. The plugin sets the validity of its inputs
// and outputs in read_inputs (InputExchange::set_owned_valid / set_in_valid / set_out_valid ...),
// per device; an output whose validity is FALSE is handed to write_outputs in its safe state.
// After a kFault period or a deactivation the host has cleared all of it: set it again.
//
// Messages: ctx.messages->post() (io/messages.h) is non-blocking and may be called from any
// thread at any time between configure() and shutdown(): device lost / recovered / EMCY, etc.
//
// Threading: the host calls configure/activate/deactivate/shutdown from one control thread, never
// concurrently with read_inputs/write_outputs (which come from the tick thread).
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "io/exchange.h"
#include "io/image.h"
#include "io/messages.h"
#include "io/ownership.h"
#include "vm/host_functions.h"

namespace krcell::io {

/// Version of the binary interface between the host and plugin shared objects.
// 2: DIGIN read requests in IoImage; 3: Plugin::krl_functions()
inline constexpr std::uint32_t kPluginAbiVersion = 3;

/// Names of the exported symbols.
inline constexpr const char* kPluginAbiSymbol = "krcell_io_plugin_abi";
inline constexpr const char* kPluginFactorySymbol = "krcell_io_plugin_create";

enum class LifecycleState : std::uint8_t {
  kUnconfigured,
  kInactive,
  kActive,
  kFault,  ///< activate() returned kError, or the plugin reported kFault; see last_error
  kFinalized,
};
const char* lifecycle_state_name(LifecycleState s) noexcept;

/// Result of a lifecycle call (configure/activate/deactivate). Not used on the hot path.
struct Result {
  enum class Status : std::uint8_t {
    kOk,       ///< transition done
    kFailure,  ///< transition refused, state unchanged (bad params, device not there)
    kError,    ///< unrecoverable: the plugin is now in FAULT
  };
  Status status = Status::kOk;
  /// For configure(): path of the offending key relative to the instance's `params:` node,
  /// e.g. "loopback[0].delay_ms". Empty if not about a key. The host prefixes it with
  /// "plugins[<i>].params." when it reports.
  std::string key;
  std::string message;  ///< what is wrong, with the bad value
  /// Position of the offending node in the config file (1-based, 0 = unknown). Fill with at().
  int line = 0, column = 0;

  bool ok() const noexcept { return status == Status::kOk; }
  static Result success() { return {}; }
  static Result failure(std::string key, std::string message) {
    return {Status::kFailure, std::move(key), std::move(message)};
  }
  static Result error(std::string message) { return {Status::kError, {}, std::move(message)}; }
  /// Position from a YAML node (yaml-cpp marks are 0-based).
  Result& at(const YAML::Node& n) {
    if (n.IsDefined() && n.Mark().line >= 0) {
      line = n.Mark().line + 1;
      column = n.Mark().column + 1;
    }
    return *this;
  }
};

/// Cyclic exchange outcome. See the lifecycle comment.
enum class CycleStatus : std::uint8_t { kOk, kDegraded, kFault };

/// State of one device behind a plugin (a CANopen node, an IIO device, a sim wiring).
enum class DeviceState : std::uint8_t {
  kUnknown,     ///< not yet seen (booting)
  kOk,          ///< exchanging data
  kDegraded,    ///< working with errors (e.g. EMCY active, some channels stale)
  kLost,        ///< not answering: inputs invalid, outputs in safe state
  kRecovering,  ///< answering again, being re-initialised
  kDisabled,    ///< configured off
};
const char* device_state_name(DeviceState s) noexcept;

struct DeviceHealth {
  std::string name;  ///< e.g. "node 5", "iio:device0"
  DeviceState state = DeviceState::kUnknown;
  std::uint64_t error_count = 0;  ///< errors since activate (timeouts, EMCY, read failures)
  std::uint64_t lost_count = 0;   ///< how many times it was lost
  std::uint64_t samples = 0;      ///< successful exchanges (progress counter)
  std::string last_error;         ///< empty if none
  RobotTime since{0};             ///< robot time of the last state change
};

struct PluginHealth {
  LifecycleState state = LifecycleState::kUnconfigured;
  std::uint64_t cycles = 0;       ///< read_inputs calls since activate
  std::uint64_t error_count = 0;  ///< plugin-level errors (sum over devices is separate)
  std::uint64_t overruns = 0;     ///< bus thread could not keep up (e.g. PDO missed), if known
  std::string last_error;
  std::vector<DeviceHealth> devices;
};

/// Static facts about a plugin type.
struct PluginInfo {
  enum class Role : std::uint8_t {
    kDevice,   ///< talks to devices/simulation; owns in/out/anin/anout ranges
    kDerived,  ///< works on bits owned by others (digin): inputs after, outputs before devices
  };
  const char* type = "";     ///< type name as used in `type:` ("sim", "canopen", ...)
  const char* version = "";  ///< plugin version string
  Role role = Role::kDevice;
};

/// What the host tells a plugin at configure().
struct PluginContext {
  std::string instance;              ///< instance name from the cell config (`name:`)
  MessageSink* messages = nullptr;   ///< never null when called by the host
  std::filesystem::path config_dir;  ///< directory of the cell config (resolve relative paths)
  std::string config_file;           ///< cell config file name, for diagnostics
  IoSize io_size = IoSize::k1024;    ///< $SET_IO_SIZE
  RobotTime cycle_time{std::chrono::milliseconds(12)};  ///< IPO cycle
};

class Plugin {
 public:
  virtual ~Plugin() = default;

  virtual PluginInfo info() const noexcept = 0;

  /// UNCONFIGURED/INACTIVE -> INACTIVE. `params` may be a Null node. `owns` outlives the plugin.
  virtual Result configure(const PluginContext& ctx, const YAML::Node& params,
                           const Ownership& owns) = 0;
  /// INACTIVE -> ACTIVE.
  virtual Result activate() = 0;
  /// Tick step 1. Real-time safe, MUST be non-blocking.
  virtual CycleStatus read_inputs(RobotTime now, InputExchange& io) noexcept = 0;
  /// Tick step 6. Real-time safe, MUST be non-blocking.
  virtual CycleStatus write_outputs(RobotTime now, OutputExchange& io) noexcept = 0;
  /// ACTIVE -> INACTIVE.
  virtual Result deactivate() = 0;
  /// any -> FINALIZED. Idempotent.
  virtual void shutdown() noexcept = 0;
  /// Any non-tick thread.
  virtual PluginHealth health() const = 0;
  /// KRL functions this plugin offers to programs (vm/host_functions.h), e.g. the vision
  /// plugin's VISION_CALIB_BASE(n). Asked once after configure(); their call()/poll() run on
  /// the tick thread and must not block.
  virtual std::vector<std::shared_ptr<vm::HostFunction>> krl_functions() { return {}; }
};

/// Type of the exported factory.
using PluginFactoryFn = Plugin* (*)();

}  // namespace krcell::io

/// Defines the two exported symbols for plugin class `Class` (default-constructible).
/// Use once per shared object, at namespace scope.
#define KRCELL_IO_PLUGIN(Class) KRCELL_IO_PLUGIN_FACTORY(new Class())

/// Same with any expression yielding a `krcell::io::Plugin*` (ownership passes to the host),
/// e.g. KRCELL_IO_PLUGIN_FACTORY(my::create_plugin().release()).
#define KRCELL_IO_PLUGIN_FACTORY(create_expr) \
  KRCELL_IO_PLUGIN_FACTORY_WITH_ABI(create_expr, ::krcell::io::kPluginAbiVersion)

/// With an explicit ABI number (tests use this to build a mismatching plugin).
/// An exception escaping the factory (std::bad_alloc) makes it return nullptr (error 7109).
#define KRCELL_IO_PLUGIN_FACTORY_WITH_ABI(create_expr, abi)                                    \
  extern "C" __attribute__((visibility("default"))) const std::uint32_t krcell_io_plugin_abi = \
      (abi);                                                                                   \
  extern "C" __attribute__((visibility("default"))) ::krcell::io::Plugin*                      \
  krcell_io_plugin_create() {                                                                  \
    try {                                                                                      \
      return (create_expr);                                                                    \
    } catch (const std::exception&) {                                                          \
      return nullptr;                                                                          \
    }                                                                                          \
  }
