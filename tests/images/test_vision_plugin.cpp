// The vision plugin through the production loader (io/host.h, krcell_plugin_vision.so) against a
// recorded drifting-workpiece sequence: $ANIN values and validity against the ground truth.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "io/cell_config.h"
#include "io/host.h"
#include "io/image.h"
#include "vision/config_dat.h"
#include "vision/synth/drift.h"

namespace krcell::vision {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

constexpr double kFullScaleMm = 10.0;

synth::DriftSpec spec() {
  synth::DriftSpec s;
  s.fps = 25;
  s.duration_s = 1.6;
  s.t_start_s = 0.3;
  s.ramp_mm = 8.0;
  s.ramp_s = 1.0;
  s.sway_mm = 3.0;
  s.sway_hz = 0.5;
  s.lost_from_s = 1.0;  // frames 1.00 .. 1.16 covered
  s.lost_to_s = 1.2;
  s.latency_ms = 45;  // visibility times never coincide with a 12 ms tick
  return s;
}

io::HostOptions options() {
  io::HostOptions o;
  o.plugin_dirs = {io::build_plugin_dir()};  // the production plugin directory of this build
  o.cycle_time = 12ms;
  return o;
}

std::string format(const std::vector<io::Diagnostic>& d) {
  std::string s;
  for (const auto& x : d) s += x.format() + "\n";
  return s;
}

class VisionPluginTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("krcell_vision_plugin_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    synth::write_drift_sequence(dir_.string(), spec());
    // The first three frames alone, for tests that need no full run.
    fs::create_directories(dir_ / "seq_short");
    std::ofstream ts(dir_ / "seq_short" / "timestamps.txt");
    for (int i = 0; i < 3; ++i) {
      char n[32];
      std::snprintf(n, sizeof n, "f%04d.png", i);
      fs::copy_file(dir_ / "seq" / n, dir_ / "seq_short" / n);
      ts << n << " " << i / spec().fps << "\n";
    }
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string cell() { return (dir_ / "cell.yaml").string(); }

  // Loads `root` (a whole cell config document, named as the drift set's cell.yaml so relative
  // paths and the `vision:` section resolve there) through the production loader.
  std::vector<io::Diagnostic> load(io::PluginHost& host, const YAML::Node& root) {
    io::CellPluginConfig cfg;
    auto d = io::parse_plugins_section(root, cell(), io::IoSize::k1024, cfg);
    if (!d.empty()) return d;
    return host.load(cfg);
  }
  static YAML::Node with_params(const std::string& params_yaml) {
    YAML::Node root = YAML::LoadFile(cell());
    // 210 ms: staleness deadlines never coincide with a tick either.
    root["plugins"][0]["params"]["stale_ms"] = 210;
    YAML::Node p = YAML::Load(params_yaml);
    for (auto it = p.begin(); it != p.end(); ++it) {
      root["plugins"][0]["params"][it->first.as<std::string>()] = it->second;
    }
    return root;
  }

  static fs::path dir_;
};
fs::path VisionPluginTest::dir_;

// Index of the newest frame visible at robot time t (captured at i/fps, visible latency later).
int visible_frame(const synth::DriftSpec& s, double t) {
  const int i = static_cast<int>(std::floor((t - s.latency_ms / 1e3) * s.fps + 1e-9));
  return std::min(i, synth::drift_frame_count(s) - 1);
}

TEST_F(VisionPluginTest, ChannelsFollowTheRecordedDriftWithValidity) {
  const synth::DriftSpec s = spec();
  // Two instances: the generated one (no compensation: each value is the last frame's offset)
  // and one with latency compensation on $ANIN[13..15].
  YAML::Node root = with_params("{compensate: false}");
  YAML::Node second = YAML::Clone(root["plugins"][0]);
  second["name"] = "vision_comp";
  second["owns"]["anin"][0] = "13-15";
  second["params"]["compensate"] = true;
  second["params"]["channels"] = YAML::Load("{x: 13, y: 14, z: 15}");
  root["plugins"].push_back(second);

  io::PluginHost host(options());
  auto d = load(host, root);
  ASSERT_TRUE(d.empty()) << format(d);
  ASSERT_EQ(host.info(0).library.filename(), "krcell_plugin_vision.so");
  d = host.activate();
  ASSERT_TRUE(d.empty()) << format(d);

  io::IoImage image(io::IoSize::k1024);
  const int frames = synth::drift_frame_count(s);
  double worst_hold = 0, worst_comp = 0, worst_comp_t = 0, sum_hold = 0, sum_comp = 0;
  int n_moving = 0, invalid_ticks = 0, expected_invalid = 0;
  std::vector<io::IoMessage> msgs;
  for (int k = 0; k * 0.012 < 2.0; ++k) {
    const double t = k * 0.012;
    host.exchange_inputs(std::chrono::milliseconds(12 * k), image);
    io::IoMessage m;
    while (host.messages().try_pop(m)) msgs.push_back(m);
    const int i = visible_frame(s, t);
    const double ti = i / s.fps;
    const bool expect_valid = i >= 0 && synth::drift_visible(s, ti) && t - ti <= 0.21;
    expected_invalid += !expect_valid;
    for (int ch : {10, 11, 12, 13, 14, 15}) {
      ASSERT_EQ(image.anin_valid(ch), expect_valid) << "t " << t << " $ANIN[" << ch << "]";
    }
    if (!expect_valid) {
      ++invalid_ticks;
      continue;
    }
    const Eigen::Vector3d held = synth::drift_offset_mm(s, ti);  // truth of the shown frame
    const Eigen::Vector3d now = synth::drift_offset_mm(s, t);    // truth at the tick
    for (int a = 0; a < 3; ++a) {
      const double v_hold = image.anin(10 + a) * kFullScaleMm;
      const double v_comp = image.anin(13 + a) * kFullScaleMm;
      // Without compensation: the offset of the frame on display, to the tracking accuracy.
      EXPECT_NEAR(v_hold, held[a], 0.35) << "t " << t << " axis " << a;
      // Following accuracy while frames arrive (not in the stale window after the recording).
      if (t - ti > s.latency_ms / 1e3 + 1 / s.fps + 1e-9) continue;
      worst_hold = std::max(worst_hold, std::abs(v_hold - now[a]));
      if (std::abs(v_comp - now[a]) > worst_comp) {
        worst_comp = std::abs(v_comp - now[a]);
        worst_comp_t = t;
      }
      if (t > s.t_start_s + 0.15 && a < 2) {
        sum_hold += (v_hold - now[a]) * (v_hold - now[a]);
        sum_comp += (v_comp - now[a]) * (v_comp - now[a]);
        ++n_moving;
      }
    }
  }
  const double rms_hold = std::sqrt(sum_hold / n_moving), rms_comp = std::sqrt(sum_comp / n_moving);
  std::printf(
      "vision plugin vs truth at the tick: held rms %.3f mm worst %.3f mm; compensated rms %.3f "
      "mm worst %.3f mm (at %.3f s); %d invalid ticks\n",
      rms_hold, worst_hold, rms_comp, worst_comp, worst_comp_t, invalid_ticks);
  // Latency compensation brings the value close to the truth at the tick, not at the capture.
  EXPECT_LT(rms_comp, 0.5 * rms_hold);
  EXPECT_LE(worst_comp, 0.5);       // the $TECHIN end-to-end tolerance of issue 8
  EXPECT_GT(expected_invalid, 10);  // the occlusion and the end of the recording were exercised

  // Board lost twice (occlusion, end of recording), found again once; per instance.
  int lost = 0, found = 0;
  for (const auto& m : msgs) {
    lost += m.number == 9621 && m.kind == io::MessageKind::kDeviceLost;
    found += m.number == 9622 && m.kind == io::MessageKind::kDeviceRecovered;
  }
  EXPECT_EQ(lost, 4);
  EXPECT_EQ(found, 2);
  const io::PluginHealth h = host.health(0);
  EXPECT_EQ(h.state, io::LifecycleState::kActive);
  ASSERT_EQ(h.devices.size(), 1u);
  EXPECT_EQ(h.devices[0].samples, static_cast<std::uint64_t>(frames));
  EXPECT_EQ(h.devices[0].lost_count, 2u);
  EXPECT_EQ(h.devices[0].error_count, 0u);
  EXPECT_EQ(h.devices[0].state, io::DeviceState::kLost);  // after the end of the recording
  EXPECT_EQ(h.overruns, 0u);
  EXPECT_GT(h.cycles, 150u);
  EXPECT_NE(h.devices[0].name.find("sequence"), std::string::npos);
  host.deactivate();
  host.shutdown();
}

TEST_F(VisionPluginTest, ConfigurationErrorsNameTheKey) {
  struct Case {
    const char* params;
    const char* fragment;
  };
  for (const Case& c : {
           Case{"{channels: {x: 20}}", "channels.x"},         // not owned
           Case{"{channels: {q: 10}}", "q"},                  // unknown axis
           Case{"{source: {sequence: nowhere}}", "9612"},     // missing folder
           Case{"{source: {camera: /dev/video97}}", "9618"},  // missing camera
           Case{"{base: 3}", "base"},                         // no board for base 3
           Case{"{reference: sideways}", "reference"},        // bad reference
           Case{"{frobnicate: 1}", "frobnicate"},             // unknown key
       }) {
    io::PluginHost host(options());
    const auto d = load(host, with_params(c.params));
    ASSERT_FALSE(d.empty()) << c.params;
    EXPECT_NE(format(d).find(c.fragment), std::string::npos) << c.params << "\n" << format(d);
  }
}

TEST_F(VisionPluginTest, ReferenceFromTheFirstFrameStartsAtZero) {
  io::PluginHost host(options());
  auto d = load(
      host,
      with_params("{reference: first_frame, compensate: false, source: {sequence: seq_short}}"));
  ASSERT_TRUE(d.empty()) << format(d);
  d = host.activate();
  ASSERT_TRUE(d.empty()) << format(d);
  io::IoImage image(io::IoSize::k1024);
  // First frame visible at 45 ms: the offset from itself is exactly zero.
  for (int k = 0; k <= 4; ++k) host.exchange_inputs(std::chrono::milliseconds(12 * k), image);
  ASSERT_TRUE(image.anin_valid(10));
  EXPECT_EQ(image.anin(10), 0.0f);
  EXPECT_EQ(image.anin(11), 0.0f);
  EXPECT_EQ(image.anin(12), 0.0f);
}

// reference: base_data is read again at every activate(): a recalibration between two runs
// moves the zero of the channels.
TEST_F(VisionPluginTest, ReferenceIsReadAgainAtActivate) {
  io::PluginHost host(options());
  auto d = load(host, with_params("{compensate: false, source: {sequence: seq_short}}"));
  ASSERT_TRUE(d.empty()) << format(d);
  io::IoImage image(io::IoSize::k1024);
  auto run = [&] {
    auto a = host.activate();
    EXPECT_TRUE(a.empty()) << format(a);
    for (int k = 0; k <= 4; ++k) host.exchange_inputs(std::chrono::milliseconds(12 * k), image);
    EXPECT_TRUE(image.anin_valid(10));
    const double x = image.anin(10) * kFullScaleMm;
    host.deactivate();
    return x;
  };
  // Frame 0 shows the workpiece at its nominal base = BASE_DATA[1]: offset ~0.
  EXPECT_NEAR(run(), 0.0, 0.3);
  // "Recalibrate": BASE_DATA[1] 5 mm further along its own x.
  const fs::path dat = dir_ / "R1" / "System" / "$CONFIG.DAT";
  const motion::Frame nominal = spec().base;
  Eigen::Isometry3d moved = motion::to_isometry(nominal);
  moved.translation() += moved.linear() * Eigen::Vector3d(5, 0, 0);
  write_base_data(dat, 1, motion::from_isometry(moved));
  EXPECT_NEAR(run(), -5.0, 0.3);
  write_base_data(dat, 1, nominal);
}

}  // namespace
}  // namespace krcell::vision
