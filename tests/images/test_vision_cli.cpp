// The CLI entry points end to end on a rendered demo set (exit codes, reports, diagnostics).
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <unistd.h>
#include <algorithm>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "motion/frame.h"
#include "scene.h"
#include "vision/cli.h"
#include "vision/config_dat.h"
#include "vision/pose.h"

namespace krcell::vision {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int rc;
  std::string out, err;
};

CliRun run(int (*fn)(int, char**), std::vector<std::string> args) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  const int rc = fn(static_cast<int>(argv.size()), argv.data());
  CliRun r{rc, ::testing::internal::GetCapturedStdout(), ::testing::internal::GetCapturedStderr()};
  return r;
}

class Cli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = (fs::temp_directory_path() / ("krcell_vision_cli_test_" + std::to_string(::getpid())))
               .string();
    fs::remove_all(dir_);
    const CliRun r = run(vision_render_main, {"--out", dir_, "--images", "2", "--frames", "8"});
    ASSERT_EQ(r.rc, 0) << r.err;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string p(const std::string& name) { return (fs::path(dir_) / name).string(); }
  static std::string dir_;
};
std::string Cli::dir_;

TEST_F(Cli, CalibrateAcceptsAndWritesAnnotatedImage) {
  const CliRun r = run(calibrate_main, {"--config", p("cell.yaml"), "--base", "1", p("board-0.png"),
                                        p("board-1.png"), "--annotate", p("annot.png")});
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("\"accepted\": true"), std::string::npos) << r.out;
  // The demo set's cell names robot_dir R1: BASE_DATA[1] of R1/System/$CONFIG.DAT is written.
  EXPECT_NE(r.out.find("\"persisted\": true"), std::string::npos) << r.out;
  const auto written = read_base_data(p("R1/System/$CONFIG.DAT"), 1);
  ASSERT_TRUE(written);
  EXPECT_NEAR(written->x, 40.0, 0.5);  // truth.yaml: base_1 x 40
  EXPECT_NEAR(written->a, 15.0, 0.1);
  EXPECT_FALSE(cv::imread(p("annot.png")).empty());
  // The frame in the report is the truth of the demo set.
  const YAML::Node truth = YAML::LoadFile(p("truth.yaml"))["base_1"];
  const auto x = r.out.find("\"x\": ");
  ASSERT_NE(x, std::string::npos);
  EXPECT_NEAR(std::stod(r.out.substr(x + 5)), truth["x"].as<double>(), 0.5);
}

TEST_F(Cli, CalibrateUnknownBaseIsAConfigError) {
  const CliRun r =
      run(calibrate_main, {"--config", p("cell.yaml"), "--base", "7", p("board-0.png")});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("error 9605"), std::string::npos) << r.err;
}

TEST_F(Cli, CalibrateWithoutTagsIsRejected) {
  synth::Renderer rr(synth::test_camera());
  cv::imwrite(p("blank.png"), rr.render({}, test::standard_options(1)));
  const CliRun r = run(calibrate_main, {"--config", p("cell.yaml"), "--base", "1", p("blank.png"),
                                        "--annotate", "none"});
  EXPECT_EQ(r.rc, 3);
  EXPECT_NE(r.err.find("error 9606"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("\"accepted\": false"), std::string::npos);
}

TEST_F(Cli, DetectPrintsCornersAndPose) {
  const CliRun r =
      run(vision_detect_main, {p("board-0.png"), "--camera", p("camera.yaml"), "--size", "100"});
  EXPECT_EQ(r.rc, 0) << r.err;
  const YAML::Node report = YAML::Load(r.out);
  EXPECT_EQ(report["images"][0]["detections"].size(), 4u);
  EXPECT_EQ(report["images"][0]["detections"][0]["corners_px"].size(), 4u);
  for (const char* k : {"\"id\": 3", "\"hamming\"", "\"decision_margin\"", "\"corners_px\"",
                        "\"pose\"", "\"reprojection_error_px\""}) {
    EXPECT_NE(r.out.find(k), std::string::npos) << k;
  }
  const CliRun t = run(vision_detect_main, {p("board-0.png"), "--camera", p("camera.yaml"),
                                            "--size", "100", "--format", "text"});
  EXPECT_EQ(t.rc, 0);
  EXPECT_NE(t.out.find("pose {X"), std::string::npos) << t.out;
}

TEST_F(Cli, DetectBadInputsAreClearErrors) {
  std::ofstream(p("empty.png")).close();
  std::ofstream(p("text.png")) << "not an image\n";
  CliRun r = run(vision_detect_main, {p("empty.png"), "--camera", p("camera.yaml")});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("empty.png:0:0: error 9602"), std::string::npos) << r.err;
  r = run(vision_detect_main, {p("text.png"), "--camera", p("camera.yaml")});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("error 9601"), std::string::npos) << r.err;
  r = run(vision_detect_main, {p("nope.png"), "--camera", p("camera.yaml")});
  EXPECT_NE(r.err.find("error 9601"), std::string::npos) << r.err;
  r = run(vision_detect_main, {p("board-0.png"), "--camera", p("nope.yaml")});
  EXPECT_NE(r.err.find("error 9603"), std::string::npos) << r.err;
  r = run(vision_detect_main,
          {p("board-0.png"), "--camera", p("camera.yaml"), "--family", "tag25h9"});
  EXPECT_EQ(r.rc, 3);
  EXPECT_NE(r.err.find("error 9606"), std::string::npos) << r.err;
  r = run(vision_detect_main, {p("board-0.png"), "--camera", p("camera.yaml"), "--family", "qr"});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("error 9604"), std::string::npos) << r.err;
  cv::Mat small;
  cv::resize(cv::imread(p("board-0.png")), small, cv::Size(640, 480));
  cv::imwrite(p("small.png"), small);
  r = run(vision_detect_main, {p("small.png"), "--camera", p("camera.yaml")});
  EXPECT_NE(r.err.find("error 9613"), std::string::npos) << r.err;
}

TEST_F(Cli, ConfigErrorsCarryLineAndColumn) {
  std::ofstream(p("bad.yaml")) << "vision:\n  camera: camera.yaml\n  bases:\n    - base: 1\n"
                                  "      board: {tags: [{id: 0, size: 100}]}\n"
                                  "      limits: {max_rms: 1}\n";
  CliRun r = run(calibrate_main, {"--config", p("bad.yaml"), "--base", "1", p("board-0.png")});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("bad.yaml:6:16: error 9605: unknown key 'max_rms'"), std::string::npos)
      << r.err;
  std::ofstream(p("bad2.yaml")) << "vision:\n  camera: camera.yaml\n  bases:\n    - base: 1\n"
                                   "      board: {tags: [{id: 0}]}\n";
  r = run(calibrate_main, {"--config", p("bad2.yaml"), "--base", "1", p("board-0.png")});
  EXPECT_NE(r.err.find("bad2.yaml:5:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("needs 'size'"), std::string::npos) << r.err;
}

TEST_F(Cli, HelpAndUsage) {
  CliRun r = run(vision_detect_main, {"--help"});
  EXPECT_EQ(r.rc, 0);
  EXPECT_NE(r.out.find("--camera"), std::string::npos);
  for (auto fn : {camera_calibrate_main, camera_handeye_main, calibrate_main, vision_track_main}) {
    EXPECT_EQ(run(fn, {"--help"}).rc, 0);
  }
  r = run(vision_detect_main, {p("board-0.png")});  // --camera missing
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("error 9614"), std::string::npos);
}

TEST_F(Cli, TrackFromAMissingCameraIsError9618) {
  CliRun r = run(vision_track_main,
                 {"--config", p("cell.yaml"), "--camera", "/dev/video97", "--frames", "3"});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("/dev/video97:0:0: error 9618: camera device does not exist"),
            std::string::npos)
      << r.err;
  r = run(vision_track_main, {"--config", p("cell.yaml"), "--camera", "0"});  // no --frames
  EXPECT_EQ(r.rc, 2);
  r = run(vision_track_main, {"--config", p("cell.yaml"), "--sequence", p("seq"), "--frames", "2"});
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("2 of 2 frames valid"), std::string::npos) << r.err;
}

TEST_F(Cli, TrackPrintsOneLinePerFrame) {
  const CliRun r = run(vision_track_main, {"--config", p("cell.yaml"), "--sequence", p("seq")});
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 9);  // header + 8 frames
  EXPECT_NE(r.err.find("8 of 8 frames valid"), std::string::npos);
}

TEST_F(Cli, CameraCalibrateWritesALoadableFile) {
  synth::Renderer rr(synth::test_camera());
  auto tex = std::make_shared<synth::CheckerTexture>(10, 7, 30.0);
  std::vector<std::string> args = {"--pattern", "checkerboard", "--cols", "9",  "--rows",
                                   "6",         "--square",     "30",     "-o", p("calib.yaml")};
  for (int i = 0; i < 6; ++i) {
    const std::string f = p("chk" + std::to_string(i) + ".png");
    cv::imwrite(
        f, rr.render({{synth::facing_pose(600, 20 + 4 * i, 60 * i, 15 * i, 3 - i, i % 2), tex}},
                     test::standard_options(i)));
    args.push_back(f);
  }
  const CliRun r = run(camera_calibrate_main, args);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("\"rms_px\""), std::string::npos);
  const CameraModel c = CameraModel::load(p("calib.yaml"));
  EXPECT_NEAR(c.fx(), 1100, 11);
}

TEST_F(Cli, HandEyeEyeToHandFromImages) {
  // Camera fixed in the world, the demo board carried by the flange.
  const CameraModel cam = synth::test_camera();
  synth::Renderer rr(cam);
  auto fam = create_tag_family("tag36h11");
  const Board board = Board::grid(2, 2, 100, 250);
  const Eigen::Isometry3d T_world_cam = motion::to_isometry({0, 0, 1000, 0, 0, 180});
  const Eigen::Isometry3d T_flange_board = motion::to_isometry({0, 0, 30, 0, 0, 0});
  std::ofstream y(p("handeye.yaml"));
  y << "mode: eye_to_hand\ncamera: camera.yaml\nboard:\n  family: tag36h11\n  tags:\n";
  for (const auto& t : board.tags) {
    y << "    - {id: " << t.id << ", size: 100, pose: {x: " << t.T_board_tag.translation().x()
      << ", y: " << t.T_board_tag.translation().y() << "}}\n";
  }
  y << "samples:\n";
  const double poses[][6] = {{0, 0, 0, 0, 0, 180},          {50, 20, 30, 20, 10, 175},
                             {-40, 30, -20, -25, -8, 170},  {30, -50, 40, 40, 12, -172},
                             {-20, -30, 10, -10, -15, 168}, {10, 40, -30, 60, 5, -175}};
  int i = 0;
  for (const auto& q : poses) {
    // Flange pointing down at ~0.2 m above the table, board facing up towards the camera.
    const motion::Frame f{q[0], q[1], 200 + q[2], q[3], q[4], q[5]};
    const Eigen::Isometry3d T_cam_board = T_world_cam.inverse() * motion::to_isometry(f) *
                                          T_flange_board *
                                          motion::to_isometry({0, 0, 0, 0, 180, 0});
    const std::string name = "he" + std::to_string(i++) + ".png";
    cv::imwrite(p(name), rr.render(test::board_patches(fam.get(), board, T_cam_board),
                                   test::standard_options(i)));
    y << "  - {image: " << name << ", flange: {x: " << f.x << ", y: " << f.y << ", z: " << f.z
      << ", a: " << f.a << ", b: " << f.b << ", c: " << f.c << "}}\n";
  }
  y.close();
  const CliRun r =
      run(camera_handeye_main, {"--samples", p("handeye.yaml"), "-o", p("place.yaml")});
  ASSERT_EQ(r.rc, 0) << r.err << r.out;
  const YAML::Node report = YAML::Load(r.out);  // valid JSON (a YAML subset)
  EXPECT_TRUE(report["ok"].as<bool>()) << r.out;
  EXPECT_EQ(report["samples_used"].as<int>(), 6);
  EXPECT_LT(report["residual"]["rms_mm"].as<double>(), 2.0);
  const YAML::Node pose = YAML::LoadFile(p("place.yaml"))["placement"]["pose"];
  const motion::Frame got{pose["x"].as<double>(), pose["y"].as<double>(), pose["z"].as<double>(),
                          pose["a"].as<double>(), pose["b"].as<double>(), pose["c"].as<double>()};
  EXPECT_LE(translation_error_mm(motion::to_isometry(got), T_world_cam), 3.0) << r.out;
  EXPECT_LE(rotation_error_deg(motion::to_isometry(got), T_world_cam), 0.3) << r.out;
}

}  // namespace
}  // namespace krcell::vision
