// CalibrationService (VISION_CALIB_BASE / DDS / `krcell calibrate`): status codes, and
// BASE_DATA[n] in the cell's $CONFIG.DAT written only for an accepted calibration.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <thread>

#include "scene.h"
#include "vision/calibration_service.h"
#include "vision/cli.h"
#include "vision/config_dat.h"
#include "vision/detector.h"
#include "vision/error.h"
#include "vision/synth/drift.h"

namespace krcell::vision {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
std::vector<std::string> lines(const std::string& t) {
  std::vector<std::string> v;
  std::istringstream in(t);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

class Service : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("krcell_calib_service_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    synth::DriftSpec s;  // frames before t_start: the workpiece at its nominal base
    s.fps = 10;
    s.duration_s = 0.2;
    synth::write_drift_sequence(dir_.string(), s);
    synth::Renderer r(synth::test_camera());
    cv::imwrite((dir_ / "blank.png").string(), r.render({}, test::standard_options(3)));
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  void SetUp() override {
    // A real-style data list: the shipped $CONFIG.DAT.
    fs::copy_file(fs::path(KRCELL_KRL_SYSTEM_DIR) / "$CONFIG.DAT", dat(),
                  fs::copy_options::overwrite_existing);
    old_ = read(dat());
  }
  static fs::path dat() { return dir_ / "R1" / "System" / "$CONFIG.DAT"; }
  static std::string frame(int i) {
    char n[32];
    std::snprintf(n, sizeof n, "seq/f%04d.png", i);
    return (dir_ / n).string();
  }
  static VisionConfig config() { return VisionConfig::load((dir_ / "cell.yaml").string()); }

  static fs::path dir_;
  std::string old_;
  const motion::Frame truth_{40, -25, 0, 15, 0, 0};  // DriftSpec::base
};
fs::path Service::dir_;

TEST_F(Service, AcceptedCalibrationChangesOnlyThatLine) {
  const VisionConfig cfg = config();
  EXPECT_EQ(fs::path(cfg.config_dat), dat());  // from robot_dir: R1
  CalibrationService svc(cfg);
  const auto o = svc.calibrate_base(1, std::vector<std::string>{frame(0), frame(1)});
  ASSERT_EQ(o.status, 0) << o.message;
  ASSERT_TRUE(o.persisted);
  EXPECT_TRUE(o.result.accepted);
  EXPECT_TRUE(motion::same_pose(o.result.frame, truth_, 0.5, 0.1))
      << krl_frame_text(o.result.frame);
  const auto a = lines(old_), b = lines(read(dat()));
  ASSERT_EQ(a.size(), b.size());
  int differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] == b[i]) continue;
    ++differing;
    EXPECT_EQ(b[i], "BASE_DATA[1]=" + krl_frame_text(o.result.frame));
    EXPECT_EQ(static_cast<int>(i + 1), o.write->line);
  }
  EXPECT_EQ(differing, 1);
  const auto back = read_base_data(dat(), 1);
  ASSERT_TRUE(back);
  EXPECT_TRUE(motion::same_pose(*back, o.result.frame, 1e-4, 1e-4));
  EXPECT_NE(o.report_json.find("\"persisted\": true"), std::string::npos) << o.report_json;
  EXPECT_NE(o.report_json.find("\"status\": 0"), std::string::npos);
}

TEST_F(Service, FromTheConfiguredSource) {
  VisionConfig cfg = config();
  cfg.source.calibration_frames = 2;
  CalibrationService svc(cfg);
  const auto o = svc.calibrate_base(1);
  ASSERT_EQ(o.status, 0) << o.message;
  EXPECT_EQ(o.result.views, 2);
  EXPECT_NE(read(dat()), old_);
}

TEST_F(Service, FailedCalibrationsLeaveTheFileByteIdentical) {
  struct Case {
    const char* what;
    VisionErrc code;
    std::string image;
    int base;
  };
  for (const Case& c :
       {Case{"no tags", VisionErrc::kNoTags, (dir_ / "blank.png").string(), 1},
        Case{"unknown base", VisionErrc::kConfigInvalid, frame(0), 5},
        Case{"unreadable", VisionErrc::kImageUnreadable, (dir_ / "nothing.png").string(), 1}}) {
    CalibrationService svc(config());
    const auto o = svc.calibrate_base(c.base, std::vector<std::string>{c.image});
    EXPECT_EQ(o.status, static_cast<int>(c.code)) << c.what << ": " << o.message;
    EXPECT_FALSE(o.persisted);
    EXPECT_NE(o.message.find("error " + std::to_string(o.status)), std::string::npos);
    EXPECT_EQ(read(dat()), old_) << c.what;
  }
  // Solved, but outside the quality limits: rejected with the failed check, file unchanged.
  VisionConfig cfg = config();
  cfg.bases[0].limits.max_position_sigma_mm = 1e-4;
  CalibrationService svc(cfg);
  const auto o = svc.calibrate_base(1, std::vector<std::string>{frame(0)});
  EXPECT_EQ(o.status, static_cast<int>(VisionErrc::kCalibrationRejected)) << o.message;
  EXPECT_TRUE(o.result.solved);
  EXPECT_NE(o.message.find("position uncertainty"), std::string::npos) << o.message;
  EXPECT_NE(o.message.find("BASE_DATA[1] unchanged"), std::string::npos) << o.message;
  EXPECT_NE(o.report_json.find("\"persisted\": false"), std::string::npos);
  EXPECT_EQ(read(dat()), old_);
}

// The bad inputs through the service: each is a status code and BASE_DATA unchanged.
TEST_F(Service, BadImagesAreRejectedAndBaseDataUnchanged) {
  const VisionConfig cfg = config();
  const Board& board = cfg.bases[0].board;
  const Eigen::Isometry3d T_cam_base = cfg.T_world_cam.inverse() * motion::to_isometry(truth_);
  synth::Renderer r(cfg.camera);
  auto fam = create_tag_family("tag36h11");
  auto fam25 = create_tag_family("tag25h9");
  Board b25 = board;
  b25.family = "tag25h9";
  auto blurred = test::standard_options(11);
  blurred.blur_sigma_px = 6.0;
  struct Case {
    const char* what;
    cv::Mat image;
    VisionErrc code;
  };
  const Case cases[] = {
      {"wrong family",
       r.render(test::board_patches(fam25.get(), b25, T_cam_base), test::standard_options(12)),
       VisionErrc::kNoTags},
      {"tags printed at 80 %",
       r.render(test::board_patches(fam.get(), board, T_cam_base, 0.8), test::standard_options(13)),
       VisionErrc::kCalibrationRejected},
      {"heavy blur", r.render(test::board_patches(fam.get(), board, T_cam_base), blurred),
       VisionErrc::kNoTags},
      {"empty image", cv::Mat(), VisionErrc::kImageEmpty},
      {"wrong size", cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)), VisionErrc::kImageSizeMismatch},
  };
  for (const Case& c : cases) {
    CalibrationService svc(cfg);
    const auto o = svc.calibrate_base(1, std::vector<cv::Mat>{c.image}, {c.what});
    EXPECT_NE(o.status, 0) << c.what;
    if (c.code == VisionErrc::kNoTags) {
      // Blur may leave no decodable tag or a few badly placed ones: either way no write.
      EXPECT_TRUE(o.status == static_cast<int>(VisionErrc::kNoTags) ||
                  o.status == static_cast<int>(VisionErrc::kCalibrationRejected) ||
                  o.status == static_cast<int>(VisionErrc::kNoBoardTags))
          << c.what << ": " << o.message;
    } else {
      EXPECT_EQ(o.status, static_cast<int>(c.code)) << c.what << ": " << o.message;
    }
    EXPECT_FALSE(o.persisted) << c.what;
    EXPECT_EQ(read(dat()), old_) << c.what;
  }
}

TEST_F(Service, PersistOffNeverWrites) {
  CalibrationService svc(config());
  svc.set_persist(false);
  const auto o = svc.calibrate_base(1, std::vector<std::string>{frame(0)});
  EXPECT_EQ(o.status, 0) << o.message;
  EXPECT_FALSE(o.persisted);
  EXPECT_EQ(read(dat()), old_);
}

TEST_F(Service, MissingSourceOrDataListAreStatusCodes) {
  VisionConfig cfg = config();
  cfg.source = SourceConfig{};
  EXPECT_EQ(CalibrationService(cfg).calibrate_base(1).status,
            static_cast<int>(VisionErrc::kNoImageSource));
  cfg.source.kind = SourceConfig::Kind::kCamera;
  cfg.source.path = "/dev/video97";
  const auto cam = CalibrationService(cfg).calibrate_base(1);
  EXPECT_EQ(cam.status, static_cast<int>(VisionErrc::kCameraUnavailable));
  EXPECT_NE(cam.message.find("/dev/video97"), std::string::npos) << cam.message;
  // Accepted, but the cell names no $CONFIG.DAT: not persisted, 9615.
  VisionConfig nodat = config();
  nodat.config_dat.clear();
  const auto o = CalibrationService(nodat).calibrate_base(1, std::vector<std::string>{frame(0)});
  EXPECT_TRUE(o.result.accepted);
  EXPECT_EQ(o.status, static_cast<int>(VisionErrc::kConfigDatUnreadable)) << o.message;
  EXPECT_NE(o.message.find("robot_dir"), std::string::npos);
  EXPECT_EQ(read(dat()), old_);
}

TEST_F(Service, SecondCallWhileBusyReturns9620) {
  CalibrationService svc(config());
  svc.set_persist(false);
  int inner = -1;
  bool once = true;
  svc.on_result([&](const CalibrationOutcome&) {
    if (!once) return;
    once = false;
    // Still inside the first calibration: another thread's call is refused at once.
    std::thread t(
        [&] { inner = svc.calibrate_base(1, std::vector<std::string>{frame(0)}).status; });
    t.join();
  });
  EXPECT_EQ(svc.calibrate_base(1, std::vector<std::string>{frame(0)}).status, 0);
  EXPECT_EQ(inner, static_cast<int>(VisionErrc::kBusy));
}

struct CliRun {
  int rc;
  std::string out, err;
};
CliRun run_calibrate(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  const int rc = calibrate_main(static_cast<int>(argv.size()), argv.data());
  return {rc, ::testing::internal::GetCapturedStdout(), ::testing::internal::GetCapturedStderr()};
}

TEST_F(Service, CalibrateCommandPersists) {
  const std::string cell = (dir_ / "cell.yaml").string();
  CliRun r = run_calibrate(
      {"--config", cell, "--base", "1", frame(0), "--no-persist", "--annotate", "none"});
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(read(dat()), old_);
  r = run_calibrate(
      {"--config", cell, "--base", "1", (dir_ / "blank.png").string(), "--annotate", "none"});
  EXPECT_EQ(r.rc, 3) << r.err;
  EXPECT_NE(r.err.find("error 9606"), std::string::npos) << r.err;
  EXPECT_EQ(read(dat()), old_);
  r = run_calibrate({"--config", cell, "--base", "1", "--camera", "--annotate", "none"});
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("BASE_DATA[1]={X "), std::string::npos) << r.err;
  EXPECT_NE(read(dat()), old_);
  r = run_calibrate({"--config", cell, "--base", "1"});  // neither images nor --camera
  EXPECT_EQ(r.rc, 2);
}

}  // namespace
}  // namespace krcell::vision
