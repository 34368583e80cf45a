// The vision plugin's tick path allocates nothing: operator new is counted on the tick thread
// while the host exchanges inputs with krcell_plugin_vision.so through a recording with a lost
// board, its recovery and the stale end. (A separate binary: it replaces the global operator new.)
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <new>

#include "io/cell_config.h"
#include "io/host.h"
#include "vision/synth/drift.h"

namespace {
thread_local bool g_counting = false;
thread_local std::size_t g_allocations = 0;
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

namespace krcell::vision {
namespace {

namespace fs = std::filesystem;

TEST(VisionPluginRealTime, ReadInputsAllocatesNothing) {
  const fs::path dir =
      fs::temp_directory_path() / ("krcell_vision_rt_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  synth::DriftSpec s;
  s.fps = 10;
  s.duration_s = 0.6;
  s.t_start_s = 0.1;
  s.lost_from_s = 0.25;  // frame 0.3 covered
  s.lost_to_s = 0.35;
  synth::write_drift_sequence(dir.string(), s);
  const std::string cell = (dir / "cell.yaml").string();
  io::CellPluginConfig cfg;
  auto d = io::parse_plugins_section(YAML::LoadFile(cell), cell, io::IoSize::k1024, cfg);
  ASSERT_TRUE(d.empty());
  io::HostOptions o;
  o.plugin_dirs = {io::build_plugin_dir()};
  io::PluginHost host(o);
  d = host.load(cfg);
  ASSERT_TRUE(d.empty()) << (d.empty() ? "" : d[0].format());
  ASSERT_TRUE(host.activate().empty());
  io::IoImage image(io::IoSize::k1024);
  int valid = 0, invalid_after_valid = 0;
  std::size_t allocations = 0;
  for (int k = 0; k < 100; ++k) {  // 1.2 s: valid, lost, found, stale after the recording
    g_allocations = 0;
    g_counting = true;
    host.exchange_inputs(std::chrono::milliseconds(12 * k), image);
    g_counting = false;
    allocations += g_allocations;
    valid += image.anin_valid(10);
    invalid_after_valid += valid > 0 && !image.anin_valid(10);
    io::IoMessage m;
    while (host.messages().try_pop(m)) {
    }
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(valid, 20);                // the path with values ran
  EXPECT_GT(invalid_after_valid, 10);  // and the lost/stale paths (messages posted)
  host.shutdown();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace krcell::vision
