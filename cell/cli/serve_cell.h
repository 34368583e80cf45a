// krcell serve: the controller side of the cell — the selected program (a vm::ProgramRun with
// its I/O link to the plugin host), program selection at run time, and the program text for
// DDS. No DDS types here (serve_dds.h has the DDS side).
#pragma once

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/host.h"
#include "io/image.h"
#include "vm/program_run.h"

namespace krcell::cli::serve {

namespace fs = std::filesystem;

/// DESIGN.md steps 1 and 6: the plugin host's image <-> the VM's $IN/$OUT/$ANIN/$ANOUT cells.
/// The plugins see the cell's robot time (time_offset + the run's clock), which keeps counting
/// across program selections.
class HostIo final : public vm::IoLink {
 public:
  /// `forced`: per $IN index (0 unused) -1, or 0/1 for an input set by CMD_SET_SIM_INPUT; it
  /// replaces the plugin's value every tick (the vector outlives the link).
  HostIo(io::PluginHost& host, const vm::Image& image, system::RobotTimeNs time_offset,
         const std::vector<std::int8_t>& forced);
  void inputs(vm::ProgramRun& run) override;
  void outputs(vm::ProgramRun& run) override;
  /// Static $DIGINn reads through the digin plugin's request tickets (lead, session 3).
  bool digin_request(int ch, std::uint32_t& ticket) override;
  bool digin_poll(int ch, std::uint32_t ticket, std::int32_t& value, bool& valid) override;
  const io::IoImage& image() const { return image_; }

 private:
  io::PluginHost& host_;
  io::IoImage image_;
  system::RobotTimeNs offset_ = 0;
  const std::vector<std::int8_t>& forced_;
  const vm::StaticVar* in_ = nullptr;
  const vm::StaticVar* out_ = nullptr;
  const vm::StaticVar* anin_ = nullptr;
  const vm::StaticVar* anout_ = nullptr;
};

/// The program file NAME.SRC (any case) in DIR/Program or DIR.
std::optional<fs::path> find_program(const fs::path& robot_dir, const std::string& name);

/// One file of the selected program's text (the DDS program topic).
struct ModuleFile {
  std::string name;  ///< module name; a data list's entry ends in ".DAT"
  std::string file;
  std::string source;
};

/// The cell's controller: the selected program and everything that is replaced when another
/// program is selected. All calls on the tick thread.
class Cell {
 public:
  /// `options`: the template for every program's begin() (fast, persist, shutdown, robot, mode
  /// at start, start axes); io is set per program.
  Cell(fs::path robot_dir, vm::RunOptions options, io::PluginHost& host);
  ~Cell();

  /// Loads, compiles and begins `main_file` (every KRL file of the robot directory is linked
  /// with it). On compile errors returns false with the first diagnostic
  /// ("file:line:col: error NNNN: text") in `error`; every diagnostic goes to `diag` if given.
  /// The current program (if any) is unchanged then. On success the old program is cancelled
  /// and its data lists are flushed before the new one takes over; the operating mode,
  /// override, unacknowledged acknowledgement messages and the axis position carry over.
  bool select(const fs::path& main_file, std::string& error, std::ostream* diag);

  bool has_program() const { return run_ != nullptr; }
  /// +1 on every successful select (the ProgramRun object is a new one).
  std::uint64_t generation() const { return generation_; }
  vm::ProgramRun& run() { return *run_; }
  const vm::ProgramRun& run() const { return *run_; }
  const HostIo& io() const { return *io_; }
  /// Module name of the selected program ("" after a cancel).
  const std::string& program() const { return program_; }
  void deselect() { program_.clear(); }
  const fs::path& main_file() const { return main_file_; }
  const fs::path& robot_dir() const { return robot_dir_; }
  /// Robot time of the cell: time of earlier programs plus the current run's clock.
  system::RobotTimeNs now() const;
  double robot_time_s() const { return static_cast<double>(now()) / 1e9; }
  system::RobotTimeNs time_offset() const { return offset_; }
  /// Text of the selected program: its .SRC and .DAT first, then the other modules of the
  /// same folder tree (Program/), each at most 1 MiB. Empty after a cancel.
  std::vector<ModuleFile> program_text() const;
  /// Clean shutdown: the robot stops on the path, the data lists are flushed.
  void shutdown();
  /// Destroys the program (after shutdown(), before the plugin host unloads its shared objects:
  /// the program holds the plugins' KRL functions).
  void unload();

  /// $IN indices owned by a sim plugin instance (set once at start-up).
  void set_sim_inputs(std::vector<bool> owned) { sim_in_ = std::move(owned); }
  bool sim_owns_input(std::uint32_t index) const {
    return index < sim_in_.size() && sim_in_[index];
  }
  /// A simulated input (CMD_SET_SIM_INPUT): $IN[index] keeps `value` until set again, over
  /// program selections. Only for sim-owned inputs (checked by the caller).
  void force_input(std::uint32_t index, bool value);

 private:
  struct Loaded;
  fs::path robot_dir_;
  vm::RunOptions options_;
  io::PluginHost& host_;
  std::unique_ptr<Loaded> loaded_;
  vm::ProgramRun* run_ = nullptr;
  HostIo* io_ = nullptr;
  std::string program_;
  fs::path main_file_;
  system::RobotTimeNs offset_ = 0;
  std::uint64_t generation_ = 0;
  std::vector<bool> sim_in_;
  std::vector<std::int8_t> forced_in_ = std::vector<std::int8_t>(4097, -1);
};

}  // namespace krcell::cli::serve
