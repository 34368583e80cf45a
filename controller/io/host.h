// The plugin host: loads plugin shared objects (dlopen), configures them from the `plugins:`
// section of a cell config, runs the lifecycle and the cyclic exchange of the I/O image.
//
// Tick usage (controller tick thread):
//   host.exchange_inputs(now, image);   // step 1: device plugins, then derived plugins
//   ...                                  // steps 2..5
//   host.exchange_outputs(now, image);  // step 6: derived plugins, then device plugins
//   while (host.messages().try_pop(m)) message_window.add(m);
//   if (!host.status().all_ok()) ...     // per-tick status (InstanceStatus / HostStatus)
// exchange_*(), messages().try_pop(), status() and digin_available() are noexcept,
// allocation-free and never block (each plugin's part is the plugin's contract). Everything
// else is start-up/shut-down or monitoring: not real-time safe.
//
// Fault handling done by the host (on top of what a plugin does itself):
// * a plugin returning CycleStatus::kFault, or one that is not ACTIVE: all its inputs are
//   marked invalid and its outputs are handed their safe state; 7152 is posted once; when it
//   returns kOk again 7153 is posted (automatic recovery).
// * a write outside the owned ranges: dropped, 7150 posted once per instance.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "io/cell_config.h"
#include "io/image.h"
#include "io/messages.h"
#include "io/plugin.h"

namespace krcell::io {

struct HostOptions {
  /// Searched in order for krcell_plugin_<type>.so. Use default_plugin_dirs() for the usual set.
  std::vector<std::filesystem::path> plugin_dirs;
  IoSize io_size = IoSize::k1024;
  RobotTime cycle_time{std::chrono::milliseconds(12)};
  std::size_t message_capacity = 256;
};

/// $KRCELL_PLUGIN_PATH (colon-separated), then the build tree's plugin directory
/// (<build>/plugins, compiled in), then the install directory (<prefix>/lib/krcell/plugins).
std::vector<std::filesystem::path> default_plugin_dirs();

/// Directory where this build puts plugin shared objects (<build>/plugins).
std::filesystem::path build_plugin_dir();

/// File name of a plugin type: "sim" -> "krcell_plugin_sim.so".
std::string plugin_file_name(const std::string& type);

using BuiltinFactory = std::function<std::unique_ptr<Plugin>()>;

/// Status of one instance, for monitoring.
struct InstanceInfo {
  std::string name;
  std::string type;
  std::filesystem::path library;  ///< resolved .so path, empty for builtins/injected
  PluginInfo::Role role = PluginInfo::Role::kDevice;
  LifecycleState state = LifecycleState::kUnconfigured;
  CycleStatus last_status = CycleStatus::kOk;
  std::string owns;  ///< Ownership::describe()
};

/// Per-tick status of one instance: plain data, read without allocation or locking (tick
/// thread, e.g. to show a "plugin faulted" lamp or to stop the program on a lost device).
struct InstanceStatus {
  LifecycleState state = LifecycleState::kUnconfigured;  ///< kFault while the host faults it
  CycleStatus last_status = CycleStatus::kOk;            ///< what read_inputs returned last tick
  bool faulted = false;  ///< kFault returned and not recovered yet (inputs invalid, outputs safe)
  PluginInfo::Role role = PluginInfo::Role::kDevice;
};

/// Summary over all instances for one tick (allocation-free).
struct HostStatus {
  std::size_t instances = 0, active = 0;
  std::size_t degraded = 0;  ///< active instances whose last read_inputs returned kDegraded
  std::size_t faulted = 0;   ///< instances the host currently treats as faulted
  std::uint64_t messages_dropped = 0;  ///< total messages lost because the queue was full
  bool all_ok() const noexcept { return active == instances && degraded == 0 && faulted == 0; }
};

class PluginHost {
 public:
  explicit PluginHost(HostOptions options);
  ~PluginHost();  ///< shutdown() then unload
  PluginHost(const PluginHost&) = delete;
  PluginHost& operator=(const PluginHost&) = delete;

  /// A plugin type linked into the program (the embedded sim). Used when no shared object for
  /// the type is found in the plugin directories.
  void register_builtin(std::string type, BuiltinFactory factory);

  /// Loads (dlopen, ABI check, factory) and configures every enabled instance of `cfg`.
  /// Keeps going to report as many problems as possible; returns all diagnostics (empty = ok).
  /// If there is any diagnostic, every instance loaded by this call is shut down and removed.
  std::vector<Diagnostic> load(const CellPluginConfig& cfg);
  /// load(), throwing ConfigError with all diagnostics.
  void load_or_throw(const CellPluginConfig& cfg);

  /// Adds an already created plugin (builtin or test double) and configures it.
  std::vector<Diagnostic> add(std::unique_ptr<Plugin> plugin, PluginSpec spec,
                              const CellPluginConfig& cfg = {});

  /// The embedded default when no cell config is given: one instance "sim" of the registered
  /// builtin "sim" owning $IN/$OUT[1..size] (without 1025/1026) and all analog channels.
  std::vector<Diagnostic> load_default_sim();

  /// Activates all instances (config order). Returns diagnostics (7111) for failures; on
  /// failure the ones already active are deactivated again.
  std::vector<Diagnostic> activate();
  void activate_or_throw();
  /// Deactivates all active instances (reverse order); their inputs become invalid and their
  /// outputs are handed the safe state no more (not called). Returns failures (7111).
  std::vector<Diagnostic> deactivate();
  /// Shuts every instance down and unloads the shared objects. Idempotent.
  void shutdown();

  // ---- tick (real-time safe, noexcept, non-blocking) ----------------------------------------
  void exchange_inputs(RobotTime now, IoImage& image) noexcept;   ///< step 1
  void exchange_outputs(RobotTime now, IoImage& image) noexcept;  ///< step 6

  /// Messages from plugins and from the host (non-blocking producers, drained by the tick).
  /// Each IoMessage is plain data: kind, number (io/errors.h), robot time, source (instance),
  /// device, text, code (EMCY error code, SDO abort code, errno, frame count ...).
  MessageQueue& messages() noexcept { return messages_; }

  // ---- per-tick status (tick thread; noexcept, no allocation, no lock) ----------------------
  /// Status of instance i (0 <= i < size()); a default InstanceStatus for a bad index.
  InstanceStatus status(std::size_t i) const noexcept;
  HostStatus status() const noexcept;
  /// True if an active, not faulted instance owns $DIGINch, i.e. a read request
  /// (IoImage::request_digin) will be answered. The interpreter should refuse a static read
  /// of an unserved $DIGIN (or time out) instead of waiting forever.
  bool digin_available(int ch) const noexcept;

  // ---- monitoring (any non-tick thread; not concurrently with load/shutdown) ----------------
  std::size_t size() const noexcept;
  InstanceInfo info(std::size_t i) const;
  PluginHealth health(std::size_t i) const;
  /// Index of an instance by name, or -1.
  int find(const std::string& name) const noexcept;
  const HostOptions& options() const noexcept { return options_; }
  /// The KRL functions of every configured instance (Plugin::krl_functions), config order.
  vm::HostFunctions krl_functions() const;

 private:
  struct Instance;
  struct Library;
  std::shared_ptr<Library> open_library(const PluginSpec& spec, const CellPluginConfig& cfg,
                                        std::vector<Diagnostic>& diags);
  bool configure_instance(Instance& inst, const CellPluginConfig& cfg,
                          std::vector<Diagnostic>& diags);
  void rebuild_order();
  void post(IoError e, MessageKind k, RobotTime t, const std::string& source,
            const char* text) noexcept;

  HostOptions options_;
  MessageQueue messages_;
  std::vector<std::pair<std::string, BuiltinFactory>> builtins_;
  std::vector<std::unique_ptr<Instance>> instances_;
  std::vector<Instance*> input_order_, output_order_;
  std::uint64_t last_dropped_ = 0;
};

}  // namespace krcell::io
