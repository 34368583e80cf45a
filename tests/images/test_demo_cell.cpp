// The demo cell's vision (configs/cells/demo.yaml `vision:` and its calibration-only vision
// plugin entry; recorded images in configs/cells/demo/vision): the checked-in images match the
// generator, the plugins load through the production loader and offer VISION_CALIB_BASE, and
// base 3 calibrates from the recorded source (what `krcell calibrate --config
// configs/cells/demo.yaml --base 3 --camera`, VISION_CALIB_BASE(3) and the DDS command do) to
// the ground truth. Runs on a temporary copy of the cell: the checked-in $CONFIG.DAT is never
// written.
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cell_rig.h"
#include "vision/calibration_service.h"
#include "vision/camera.h"
#include "vision/config.h"
#include "vision/config_dat.h"
#include "vision/synth/demo_cell.h"

namespace krcell::vision {
namespace {

using namespace test;

constexpr double kPosTolMm = 2.0;  // accuracy targets (worst case) of a 4-tag board base
constexpr double kRotTolDeg = 0.3;
constexpr double kPixelTol = 1.0;  // grey levels: PNG is lossless; rendering is deterministic

const fs::path kConfigs = fs::path(KRCELL_IMAGES_SOURCE_DIR) / ".." / ".." / "configs";

class DemoCell : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("krcell_demo_cell_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "configs");
    fs::copy(kConfigs / "cells", dir_ / "configs" / "cells", fs::copy_options::recursive);
    fs::copy(kConfigs / "cameras", dir_ / "configs" / "cameras", fs::copy_options::recursive);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static fs::path cell() { return dir_ / "configs" / "cells" / "demo.yaml"; }
  static fs::path config_dat() {
    return dir_ / "configs" / "cells" / "demo" / "R1" / "System" / "$CONFIG.DAT";
  }
  static fs::path dir_;
};
fs::path DemoCell::dir_;

TEST_F(DemoCell, CheckedInImagesMatchTheGenerator) {
  const fs::path gen = dir_ / "generated";
  synth::write_demo_cell_images(gen.string());
  const fs::path in = kConfigs / "cells" / "demo" / "vision";
  EXPECT_EQ(read_file_bytes(gen / "timestamps.txt"), read_file_bytes(in / "timestamps.txt"));
  EXPECT_EQ(read_file_bytes(gen / "truth.yaml"), read_file_bytes(in / "truth.yaml"));
  // The camera model (the cell's copy of configs/cameras/sim-1280x960.yaml).
  const CameraModel cg = CameraModel::load((gen / "camera.yaml").string());
  for (const fs::path& c : {in / "camera.yaml", kConfigs / "cameras" / "sim-1280x960.yaml"}) {
    const CameraModel ci = CameraModel::load(c.string());
    EXPECT_EQ(ci.image_size, cg.image_size) << c;
    EXPECT_LE(cv::norm(ci.camera_matrix - cg.camera_matrix), 1e-9) << c;
    ASSERT_EQ(ci.distortion.size(), cg.distortion.size()) << c;
    for (std::size_t k = 0; k < ci.distortion.size(); ++k) {
      EXPECT_NEAR(ci.distortion[k], cg.distortion[k], 1e-12) << c << " coefficient " << k;
    }
  }
  for (const char* f : {"f0000.png", "f0001.png"}) {
    const cv::Mat a = cv::imread((gen / f).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat b = cv::imread((in / f).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(b.empty()) << in / f;
    ASSERT_EQ(a.size(), b.size());
    ASSERT_EQ(a.type(), b.type());
    double maxdiff = 0;
    cv::minMaxLoc(cv::abs(a - b), nullptr, &maxdiff);
    EXPECT_LE(maxdiff, kPixelTol) << f;
  }
}

TEST_F(DemoCell, PluginsLoadAndOfferVisionCalibBase) {
  io::HostOptions ho;
  ho.plugin_dirs = {io::build_plugin_dir()};
  io::PluginHost host(ho);
  const std::string err = load_plugins(host, cell());
  ASSERT_TRUE(err.empty()) << err;
  const int v = host.find("vision");
  ASSERT_GE(v, 0);
  EXPECT_EQ(host.info(static_cast<std::size_t>(v)).library.filename(), "krcell_plugin_vision.so");
  std::vector<std::string> protos;
  for (const auto& f : host.krl_functions()) protos.push_back(f->prototype());
  EXPECT_EQ(protos, std::vector<std::string>{"EXTFCT INT VISION_CALIB_BASE(INT:IN)"});
  host.shutdown();
}

TEST_F(DemoCell, Base3CalibratesFromTheRecordedSourceToTheTruth) {
  const YAML::Node truth =
      YAML::LoadFile((kConfigs / "cells" / "demo" / "vision" / "truth.yaml").string());
  ASSERT_EQ(truth["base"].as<int>(), 3);
  const auto expected = parse_krl_frame(truth["base_world"].as<std::string>());
  ASSERT_TRUE(expected.has_value());

  const VisionConfig cfg = VisionConfig::load(cell().string());
  EXPECT_EQ(fs::weakly_canonical(cfg.config_dat), fs::weakly_canonical(config_dat()));
  const std::string before = read_file_bytes(config_dat());
  CalibrationService svc(cfg);
  const CalibrationOutcome o = svc.calibrate_base(3);
  ASSERT_EQ(o.status, 0) << o.message;
  EXPECT_TRUE(o.persisted);
  EXPECT_EQ(o.result.views, 2) << "calibration_frames: 2";
  const auto f = read_base_data(config_dat(), 3);
  ASSERT_TRUE(f.has_value());
  EXPECT_LE(std::hypot(f->x - expected->x, f->y - expected->y, f->z - expected->z), kPosTolMm)
      << krl_frame_text(*f);
  const Eigen::Matrix3d d =
      motion::to_isometry(*f).linear().transpose() * motion::to_isometry(*expected).linear();
  EXPECT_LE(Eigen::AngleAxisd(d).angle() * 180 / M_PI, kRotTolDeg) << krl_frame_text(*f);
  // The other bases are untouched.
  for (int n : {1, 2, 4}) {
    EXPECT_EQ(krl_frame_text(*read_base_data(config_dat(), n)),
              krl_frame_text(*read_base_data(
                  kConfigs / "cells" / "demo" / "R1" / "System" / "$CONFIG.DAT", n)));
  }
  EXPECT_NE(read_file_bytes(config_dat()), before);
}

}  // namespace
}  // namespace krcell::vision
