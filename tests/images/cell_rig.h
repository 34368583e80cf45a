// A small controller rig for the vision end-to-end tests: a KRL program run through
// vm::ProgramRun with an io::PluginHost (the production plugin loader) in the I/O steps of the
// tick, on the virtual clock, with the motion state recorded each tick.
#pragma once

#include <gtest/gtest.h>

#include <bit>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "io/cell_config.h"
#include "io/host.h"
#include "io/image.h"
#include "vm/program_run.h"

namespace krcell::vision::test {

namespace fs = std::filesystem;

/// The plugin host's image in the KRL statics: $IN/$ANIN in (step 1), $OUT/$ANOUT out (step 6),
/// the same copy the cell's `krcell serve` does.
class HostIoLink final : public vm::IoLink {
 public:
  HostIoLink(io::PluginHost& host, const vm::Image& image) : host_(host) {
    in_ = image.find_static("$IN");
    out_ = image.find_static("$OUT");
    anin_ = image.find_static("$ANIN");
    anout_ = image.find_static("$ANOUT");
  }
  void inputs(vm::ProgramRun& run) override {
    host_.exchange_inputs(io::RobotTime(run.now()), image_);
    auto& cells = run.interpreter_mut().statics();
    auto& valid = run.interpreter_mut().statics_valid();
    const int n = std::min<int>(image_.in_count(), static_cast<int>(in_->count));
    for (int i = 1; i <= n; ++i) {
      cells[in_->first + static_cast<std::uint32_t>(i) - 1] = image_.in(i) ? 1 : 0;
      valid[in_->first + static_cast<std::uint32_t>(i) - 1] = image_.in_valid(i) ? 1 : 0;
    }
    for (int ch = 1; ch <= static_cast<int>(anin_->count); ++ch) {
      const std::uint32_t c = anin_->first + static_cast<std::uint32_t>(ch) - 1;
      cells[c] = std::bit_cast<std::uint32_t>(image_.anin(ch));
      valid[c] = image_.anin_valid(ch) ? 1 : 0;
    }
  }
  void outputs(vm::ProgramRun& run) override {
    const auto& cells = run.interpreter().statics();
    const int n = std::min<int>(image_.out_count(), static_cast<int>(out_->count));
    for (int i = 1; i <= n; ++i) {
      image_.set_out(i, cells[out_->first + static_cast<std::uint32_t>(i) - 1] != 0);
    }
    for (int ch = 1; ch <= static_cast<int>(anout_->count); ++ch) {
      image_.set_anout(
          ch, std::bit_cast<float>(cells[anout_->first + static_cast<std::uint32_t>(ch) - 1]));
    }
    host_.exchange_outputs(io::RobotTime(run.now()), image_);
  }

 private:
  io::PluginHost& host_;
  io::IoImage image_;
  const vm::StaticVar* in_ = nullptr;
  const vm::StaticVar* out_ = nullptr;
  const vm::StaticVar* anin_ = nullptr;
  const vm::StaticVar* anout_ = nullptr;
};

/// One row per tick: robot time, $POS_ACT (TCP in the executing block's $BASE), main-run line.
struct TickRow {
  double t = 0;
  double x = 0, y = 0, z = 0;
  std::uint32_t line = 0;
  bool moving = false;
};

class Recorder final : public vm::TickObserver {
 public:
  void tick(const vm::ProgramRun& run) override {
    TickRow r;
    r.t = run.robot_time_s();
    if (const vm::MotionLink* m = run.motion()) {
      const auto& st = m->state();
      r.x = st.tcp_base.x;
      r.y = st.tcp_base.y;
      r.z = st.tcp_base.z;
      r.moving = st.moving;
    }
    r.line = run.main_pointer().line;
    rows.push_back(r);
  }
  std::vector<TickRow> rows;
};

inline std::string read_file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

inline void write_file_bytes(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << "cannot write " << p;
}

/// Loads the cell's `plugins:` section through the production loader and activates it.
inline std::string load_plugins(io::PluginHost& host, const fs::path& cell_file) {
  std::string err;
  try {
    const io::CellPluginConfig cfg = io::load_cell_plugins(cell_file, io::IoSize::k1024);
    auto d = host.load(cfg);
    if (d.empty()) d = host.activate();
    for (const auto& x : d) err += x.format() + "\n";
  } catch (const io::ConfigError& e) {
    for (const auto& x : e.diagnostics()) err += x.format() + "\n";
  }
  return err;
}

/// The line number (1-based) of the first line of `src` containing `needle`; 0 if none.
inline std::uint32_t line_of(const std::string& src, const std::string& needle) {
  std::istringstream in(src);
  std::string l;
  for (std::uint32_t n = 1; std::getline(in, l); ++n) {
    if (l.find(needle) != std::string::npos) return n;
  }
  return 0;
}

}  // namespace krcell::vision::test
