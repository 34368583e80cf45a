// krcell serve on DDS: the controller's CommandHandler (every command of cell/idl/krcell.idl,
// executed on the tick thread), the base calibration worker, and the tick-side feeding of the
// bridge (snapshots, message window, plugin health, data-list changes, program text).
#pragma once

#ifdef KRCELL_WITH_DDS

#include <yaml-cpp/yaml.h>

#include <atomic>
#include <iosfwd>
#include <memory>
#include <string>
#include <thread>

#include "dds/bridge.h"
#include "motion/robot_model.h"
#include "serve_cell.h"

namespace krcell::vision {
class CalibrationService;
struct CalibrationOutcome;
}  // namespace krcell::vision

namespace krcell::cli::serve {

class Handler;

/// Everything DDS of a serving cell. All calls on the tick thread.
class DdsFace {
 public:
  /// `root`: the whole cell config (its `dds:` and `vision:` sections are read). Throws
  /// DdsError / VisionError / YAML::Exception with file, line and column.
  DdsFace(Cell& cell, io::PluginHost& host, bool sim, const YAML::Node& root,
          const std::string& config_file, const std::string& cell_name,
          const std::string& robot_name, const motion::RobotModel& model);
  ~DdsFace();  // waits for a running calibration, then deletes every DDS entity

  /// Once per tick after run().tick(): publish the snapshot (and messages, plugins when they
  /// changed), execute queued commands, finish a calibration whose worker is done.
  void tick();
  /// After a program was selected or deselected (also at start): attach the data-list listener
  /// and publish the program text. Not real-time. Returns whether data-list change events are
  /// available (the controller has ProgramRun::set_datalist_listener).
  bool program_changed();
  const dds::Bridge& bridge() const { return *bridge_; }
  /// The config topic (model, limits, TOOL_DATA/BASE_DATA of the running controller); again
  /// after a tool or base changed.
  void publish_config();

 private:
  Cell& cell_;
  io::PluginHost& host_;
  std::unique_ptr<dds::Bridge> bridge_;
  std::unique_ptr<Handler> handler_;
  std::unique_ptr<dds::CellSnapshot> snapshot_;
  std::unique_ptr<dds::IoSnapshot> io_;
  std::unique_ptr<dds::MessageList> messages_;
  std::unique_ptr<dds::PluginHealthList> plugins_;
  std::uint64_t message_rev_ = ~0ull;
  std::uint64_t message_generation_ = 0;  // Cell::generation() of the window published last
  std::uint64_t seq_ = 0;
  std::unique_ptr<dds::CellConfig> config_;
  bool config_dirty_ = false;
};

}  // namespace krcell::cli::serve

#endif
