// Run: build/bench/vision/bench_vision   (frames are rendered once at start-up, not timed)
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <benchmark/benchmark.h>
#include <yaml-cpp/yaml.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>

#include "motion/frame.h"
#include "vision/base_calibration.h"
#include "vision/config_dat.h"
#include "vision/detector.h"
#include "vision/plugin/vision_plugin.h"
#include "vision/pose.h"
#include "vision/synth/drift.h"
#include "vision/synth/render.h"
#include "vision/tracker.h"

namespace {
using namespace krcell::vision;

struct Frames {
  CameraModel cam = synth::test_camera();
  Board board = Board::grid(2, 2, 100, 250);
  Eigen::Isometry3d T_world_cam = krcell::motion::to_isometry({0, 0, 1000, 0, 0, 180});
  std::vector<cv::Mat> images;  // 20 views of the 4-tag board at ~1 m
  Frames() {
    synth::Renderer r(cam);
    auto fam = create_tag_family("tag36h11");
    for (int i = 0; i < 20; ++i) {
      const Eigen::Isometry3d T = synth::facing_pose(900 + 10 * i, 5 + i, 18 * i, 9 * i, 1, -1);
      std::vector<synth::Patch> p;
      for (const auto& t : board.tags) {
        p.push_back({T * t.T_board_tag, std::make_shared<synth::TagTexture>(fam.get(), t.id, 100)});
      }
      synth::RenderOptions o;
      o.blur_sigma_px = 0.5;
      o.noise_sigma = 2;
      o.gradient_x = 0.3;
      o.seed = i;
      images.push_back(r.render(p, o));
    }
  }
};

Frames& frames() {
  static Frames f;
  return f;
}

// Baseline: apriltag's own detector, same settings as DetectorConfig defaults.
void BM_AprilTagOnly(benchmark::State& state) {
  auto& f = frames();
  apriltag_family_t* fam = tag36h11_create();
  apriltag_detector_t* td = apriltag_detector_create();
  apriltag_detector_add_family_bits(td, fam, 1);
  td->quad_decimate = 2.0f;
  td->quad_sigma = 0.0f;
  td->nthreads = 1;
  td->refine_edges = true;
  td->decode_sharpening = 0.25;
  size_t i = 0;
  for (auto _ : state) {
    const cv::Mat& m = f.images[i++ % f.images.size()];
    image_u8_t im{m.cols, m.rows, static_cast<int32_t>(m.step[0]), m.data};
    zarray_t* d = apriltag_detector_detect(td, &im);
    benchmark::DoNotOptimize(zarray_size(d));
    apriltag_detections_destroy(d);
  }
  apriltag_detector_destroy(td);
  tag36h11_destroy(fam);
}
BENCHMARK(BM_AprilTagOnly)->Unit(benchmark::kMillisecond);

// krcell: detection (with pixel-convention correction) + IPPE pose of every tag.
void BM_DetectAndPose(benchmark::State& state) {
  auto& f = frames();
  TagDetector det(DetectorConfig{});
  size_t i = 0;
  for (auto _ : state) {
    const auto d = det.detect(f.images[i++ % f.images.size()]);
    for (const auto& t : d) benchmark::DoNotOptimize(estimate_tag_pose(f.cam, t, 100).rms_px);
  }
}
BENCHMARK(BM_DetectAndPose)->Unit(benchmark::kMillisecond);

// Base calibration from 20 images (fixed camera), detection included.
void BM_Calibrate20Images(benchmark::State& state) {
  auto& f = frames();
  TagDetector det(DetectorConfig{});
  for (auto _ : state) {
    std::vector<CalibrationView> views;
    for (const auto& m : f.images) views.push_back({"", f.T_world_cam, det.detect(m)});
    const auto r = calibrate_base(f.cam, f.board, views, QualityLimits{});
    if (!r.solved) state.SkipWithError("calibration failed");
  }
}
BENCHMARK(BM_Calibrate20Images)->Unit(benchmark::kMillisecond);

// Solver only (RANSAC + LM over 80 tag observations of 20 views).
void BM_CalibrateSolveOnly20(benchmark::State& state) {
  auto& f = frames();
  TagDetector det(DetectorConfig{});
  std::vector<CalibrationView> views;
  for (const auto& m : f.images) views.push_back({"", f.T_world_cam, det.detect(m)});
  for (auto _ : state) {
    benchmark::DoNotOptimize(calibrate_base(f.cam, f.board, views, QualityLimits{}).rms_px);
  }
}
BENCHMARK(BM_CalibrateSolveOnly20)->Unit(benchmark::kMillisecond);

// Tracking: one 1280x960 frame in, offset out (detection + board pose + prediction).
void BM_TrackFrame(benchmark::State& state) {
  auto& f = frames();
  TrackerConfig c;
  c.board = f.board;
  c.T_world_cam = f.T_world_cam;
  c.reference_from_first = true;
  c.latency_ms = 30;
  Tracker tr(f.cam, DetectorConfig{}, c);
  size_t i = 0;
  for (auto _ : state) {
    const auto s = tr.update(f.images[i % f.images.size()], i / 30.0);
    ++i;
    benchmark::DoNotOptimize(s.offset_mm.x());
  }
}
BENCHMARK(BM_TrackFrame)->Unit(benchmark::kMillisecond);

// Persisting a calibration: BASE_DATA[9] of a copy of the shipped $CONFIG.DAT (scan, replace
// one value, atomic write with fsync of file and directory; alternating values so every
// iteration writes).
void BM_WriteBaseData(benchmark::State& state) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("krcell_bench_dat_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "$CONFIG.DAT";
  fs::copy_file(fs::path(KRCELL_KRL_SYSTEM_DIR) / "$CONFIG.DAT", file,
                fs::copy_options::overwrite_existing);
  int i = 0;
  for (auto _ : state) {
    const auto w = write_base_data(file, 9, {100.0 + (i++ % 2), 0, 0, 0, 0, 0});
    benchmark::DoNotOptimize(w.line);
  }
  fs::remove_all(dir);
}
BENCHMARK(BM_WriteBaseData)->Unit(benchmark::kMicrosecond);

// The plugin's tick (read_inputs: take the newest sample, extrapolate, write 3 channels) with a
// preloaded recording; robot time advances 12 ms per call (after the 0.5 s recording the last
// sample is held: stale_ms is large).
void BM_PluginReadInputs(benchmark::State& state) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("krcell_bench_plugin_" + std::to_string(::getpid()));
  synth::DriftSpec spec;
  spec.fps = 10;
  spec.duration_s = 0.5;
  synth::write_drift_sequence(dir.string(), spec);
  krcell::io::Ownership owns;
  krcell::io::OwnedRange r;
  r.kind = krcell::io::RangeKind::kAnin;
  r.first = 10;
  r.last = 12;
  owns.add(r);
  krcell::io::MessageQueue messages(64);
  krcell::io::PluginContext ctx;
  ctx.instance = "vision";
  ctx.messages = &messages;
  ctx.config_dir = dir;
  ctx.config_file = (dir / "cell.yaml").string();
  const YAML::Node params = YAML::Load("{channels: {x: 10, y: 11, z: 12}, stale_ms: 100000}");
  auto plugin = create_vision_plugin();
  if (!plugin->configure(ctx, params, owns).ok() || !plugin->activate().ok()) {
    state.SkipWithError("plugin did not start");
    return;
  }
  krcell::io::IoImage image(krcell::io::IoSize::k1024);
  std::int64_t k = 0;
  for (auto _ : state) {
    krcell::io::InputExchange io(image, owns);
    const auto st = plugin->read_inputs(std::chrono::milliseconds(12 * k++), io);
    benchmark::DoNotOptimize(st);
  }
  krcell::io::IoMessage m;
  while (messages.try_pop(m)) {
  }
  plugin->shutdown();
  fs::remove_all(dir);
}
BENCHMARK(BM_PluginReadInputs);

}  // namespace

BENCHMARK_MAIN();
