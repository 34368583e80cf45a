// Base calibration from tag boards: accuracy over many poses, outlier rejection, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "motion/frame.h"
#include "scene.h"
#include "vision/base_calibration.h"
#include "vision/pose.h"

namespace krcell::vision {
namespace {

bool soak() {
  const char* s = std::getenv("KRCELL_VISION_SOAK");
  return s && std::string(s) == "1";
}

class BaseCalibration : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    cam_ = new CameraModel(synth::test_camera());
    renderer_ = new synth::Renderer(*cam_);
  }
  static void TearDownTestSuite() {
    delete renderer_;
    delete cam_;
  }

  BaseCalibration() : fam_(create_tag_family("tag36h11")) {
    T_world_cam_ = motion::to_isometry({120, -40, 1300, 10, 0, 180});
  }

  CalibrationView view(const cv::Mat& img, const Eigen::Isometry3d& T_world_cam) {
    return {"synthetic", T_world_cam, detector_.detect(img)};
  }
  cv::Mat render(const std::vector<synth::Patch>& p, uint64_t seed) {
    return renderer_->render(p, test::standard_options(seed));
  }

  static CameraModel* cam_;
  static synth::Renderer* renderer_;
  std::unique_ptr<apriltag_family, void (*)(apriltag_family*)> fam_;
  TagDetector detector_{DetectorConfig{}};
  Board board_ = Board::grid(2, 2, 100, 250);
  Eigen::Isometry3d T_world_cam_;
  QualityLimits limits_;
};

CameraModel* BaseCalibration::cam_ = nullptr;
synth::Renderer* BaseCalibration::renderer_ = nullptr;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Accuracy targets: 4-tag board, median <= 0.5 mm and <= 0.1 deg, worst <= 2 mm and <= 0.3 deg.
TEST_F(BaseCalibration, AccuracyOverManyPosesImageBlur05pxNoise2Grey) {
  const int n = soak() ? 400 : 100;
  std::mt19937_64 rng(2024);
  std::vector<double> et, er;
  int accepted = 0, within_3_sigma = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Isometry3d T_cam_base = synth::facing_pose(
        test::uniform(rng, 600, 1400), test::uniform(rng, 0, 40), test::uniform(rng, 0, 360),
        test::uniform(rng, 0, 360), test::uniform(rng, -4, 4), test::uniform(rng, -4, 4));
    const Eigen::Isometry3d truth = T_world_cam_ * T_cam_base;
    const cv::Mat img = render(test::board_patches(fam_.get(), board_, T_cam_base), i);
    const auto r = calibrate_base(*cam_, board_, {view(img, T_world_cam_)}, limits_);
    ASSERT_TRUE(r.solved) << "pose " << i << ": " << r.reason;
    accepted += r.accepted;
    std::string tags;
    for (const auto& t : r.tags) {
      tags += " [" + std::to_string(t.id) + " " + std::to_string(t.rms_px) + " " + t.reason + "]";
    }
    // Every tag well inside the image is found and used (none falsely rejected); tags partly
    // outside may still be found.
    int visible = 0;
    for (const auto& t : board_.tags) {
      bool inside = true;
      for (const auto& c : synth::project_tag_corners(*cam_, T_cam_base * t.T_board_tag, 100)) {
        inside = inside && c.x > 10 && c.y > 10 && c.x < cam_->image_size.width - 10 &&
                 c.y < cam_->image_size.height - 10;
      }
      visible += inside;
    }
    EXPECT_GE(visible, 3) << "pose " << i;
    EXPECT_GE(r.tags_used, visible) << "pose " << i << ":" << tags;
    et.push_back(translation_error_mm(r.T_world_base, truth));
    er.push_back(rotation_error_deg(r.T_world_base, truth));
    within_3_sigma += et.back() <= 3 * r.sigma_position_norm_mm;
    // The KRL frame is the same transform.
    EXPECT_TRUE(motion::same_pose(r.frame, motion::from_isometry(r.T_world_base), 1e-6, 1e-6));
  }
  const double mt = median(et), mr = median(er);
  const double wt = *std::max_element(et.begin(), et.end());
  const double wr = *std::max_element(er.begin(), er.end());
  std::printf(
      "base from 4-tag board, %d poses: median %.3f mm %.4f deg, worst %.3f mm %.4f deg, "
      "accepted %d, error within 3 sigma %d\n",
      n, mt, mr, wt, wr, accepted, within_3_sigma);
  EXPECT_LE(mt, 0.5);
  EXPECT_LE(mr, 0.1);
  EXPECT_LE(wt, 2.0);
  EXPECT_LE(wr, 0.3);
  EXPECT_GE(accepted, n * 95 / 100);
}

TEST_F(BaseCalibration, SeveralViewsCombine) {
  // Eye-in-hand style: three camera poses looking at the same base.
  const Eigen::Isometry3d truth = motion::to_isometry({300, 150, 20, -30, 2, -1});
  std::vector<CalibrationView> views;
  double single_sigma = 0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Isometry3d T_base_cam =
        synth::facing_pose(900 + 100 * k, 15 + 10 * k, 120 * k, 40 * k).inverse();
    const Eigen::Isometry3d T_world_cam = truth * T_base_cam;
    const cv::Mat img =
        render(test::board_patches(fam_.get(), board_, T_base_cam.inverse()), 50 + k);
    views.push_back(view(img, T_world_cam));
    if (k == 0)
      single_sigma = calibrate_base(*cam_, board_, {views[0]}, limits_).sigma_position_norm_mm;
  }
  const auto r = calibrate_base(*cam_, board_, views, limits_);
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_EQ(r.views, 3);
  EXPECT_EQ(r.tags_used, 12);
  EXPECT_LE(translation_error_mm(r.T_world_base, truth), 0.5);
  EXPECT_LE(rotation_error_deg(r.T_world_base, truth), 0.1);
  EXPECT_LT(r.sigma_position_norm_mm, single_sigma);
}

TEST_F(BaseCalibration, DisplacedTagIsRejectedAsOutlier) {
  // Tag 2 was glued 12 mm away from where the config says: RANSAC over tags rejects it.
  Board actual = board_;
  actual.tags[2].T_board_tag.translation() += Eigen::Vector3d(12, -5, 0);
  const Eigen::Isometry3d T_cam_base = synth::facing_pose(1000, 20, 70, 15, 1, -2);
  const cv::Mat img = render(test::board_patches(fam_.get(), actual, T_cam_base), 7);
  const auto r = calibrate_base(*cam_, board_, {view(img, T_world_cam_)}, limits_);
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_EQ(r.tags_used, 3);
  EXPECT_EQ(r.tags_rejected, 1);
  for (const auto& t : r.tags) {
    EXPECT_EQ(t.used, t.id != 2) << "tag " << t.id;
    if (t.id == 2) {
      EXPECT_GT(t.rms_px, limits_.outlier_px);
      EXPECT_NE(t.reason.find("outlier"), std::string::npos);
    }
  }
  EXPECT_LE(translation_error_mm(r.T_world_base, T_world_cam_ * T_cam_base), 0.8);
}

TEST_F(BaseCalibration, OccludedTagOfBoardStillCalibrates) {
  const Eigen::Isometry3d T_cam_base = synth::facing_pose(900, 10, 0, 5, 0, 0);
  auto opt = test::standard_options(9);
  const auto gt = synth::project_tag_corners(*cam_, T_cam_base * board_.tags[1].T_board_tag, 100);
  opt.occluders.push_back({{gt[0], gt[1], gt[2], (gt[2] + gt[0]) * 0.5}, 0.35f});
  const cv::Mat img = renderer_->render(test::board_patches(fam_.get(), board_, T_cam_base), opt);
  const auto r = calibrate_base(*cam_, board_, {view(img, T_world_cam_)}, limits_);
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_EQ(r.tags_used, 3);
  EXPECT_LE(translation_error_mm(r.T_world_base, T_world_cam_ * T_cam_base), 0.8);
}

TEST_F(BaseCalibration, ForeignTagsAreIgnored) {
  const Eigen::Isometry3d T_cam_base = synth::facing_pose(1000, 15, 30, 0, 0, 0);
  auto patches = test::board_patches(fam_.get(), board_, T_cam_base);
  Eigen::Isometry3d T_extra = T_cam_base;
  T_extra.translation() += T_cam_base.linear() * Eigen::Vector3d(0, 0, 0);  // board centre
  patches.push_back({T_extra, std::make_shared<synth::TagTexture>(fam_.get(), 50, 60)});
  const auto r = calibrate_base(*cam_, board_, {view(render(patches, 4), T_world_cam_)}, limits_);
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_EQ(r.tags_ignored, 1);
  EXPECT_EQ(r.tags_used, 4);
}

// --- bad input: each a clear error or a rejected calibration -------------------------------

TEST_F(BaseCalibration, NoTagsIsAnError) {
  const cv::Mat img = render({}, 1);
  const auto r = calibrate_base(*cam_, board_, {view(img, T_world_cam_)}, limits_);
  EXPECT_FALSE(r.solved);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.error, VisionErrc::kNoTags);
  EXPECT_NE(r.reason.find("no tags"), std::string::npos);
}

TEST_F(BaseCalibration, WrongFamilyIsAnError) {
  auto fam25 = create_tag_family("tag25h9");
  Board b25 = board_;
  b25.family = "tag25h9";
  const cv::Mat img =
      render(test::board_patches(fam25.get(), b25, synth::facing_pose(900, 10, 0, 0)), 2);
  const auto r = calibrate_base(*cam_, board_, {view(img, T_world_cam_)}, limits_);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.error, VisionErrc::kNoTags);
}

TEST_F(BaseCalibration, WrongTagSizeIsRejected) {
  // Printed at 80 % of the configured size, at the configured positions.
  const Eigen::Isometry3d T_cam_base = synth::facing_pose(900, 20, 45, 10, 0, 0);
  const cv::Mat img = render(test::board_patches(fam_.get(), board_, T_cam_base, 0.8), 3);
  const auto r = calibrate_base(*cam_, board_, {view(img, T_world_cam_)}, limits_);
  EXPECT_FALSE(r.accepted) << r.reason;
  EXPECT_EQ(r.error, VisionErrc::kCalibrationRejected);
  std::printf("wrong size: %s\n", r.reason.c_str());
}

TEST_F(BaseCalibration, HeavyBlurIsRejected) {
  auto opt = test::standard_options(4);
  opt.blur_sigma_px = 6.0;
  const cv::Mat img = renderer_->render(
      test::board_patches(fam_.get(), board_, synth::facing_pose(1200, 20, 0, 0)), opt);
  const auto r = calibrate_base(*cam_, board_, {view(img, T_world_cam_)}, limits_);
  EXPECT_FALSE(r.accepted);
  std::printf("heavy blur: %s\n", r.reason.c_str());
}

TEST_F(BaseCalibration, SingleOccludedTagIsAnError) {
  Board one;
  one.tags.push_back({0, 100, Eigen::Isometry3d::Identity()});
  const Eigen::Isometry3d T = synth::facing_pose(800, 25, 30, 0, 0, 0);
  auto opt = test::standard_options(8);
  const auto gt = synth::project_tag_corners(*cam_, T, 100);
  // A finger over one corner of the only tag.
  const cv::Point2d c = gt[2], in = (gt[0] - gt[2]) * 0.25;
  opt.occluders.push_back({{c - in, c + cv::Point2d(-in.y, in.x) * 2.0 + in, c + in * 2.0,
                            c + cv::Point2d(in.y, -in.x) * 2.0 + in},
                           0.3f});
  const cv::Mat img = renderer_->render(test::board_patches(fam_.get(), one, T), opt);
  const auto r = calibrate_base(*cam_, one, {view(img, T_world_cam_)}, limits_);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.error, VisionErrc::kNoTags);
}

TEST_F(BaseCalibration, SingleTagAmbiguityDecides) {
  Board one;
  one.tags.push_back({0, 100, Eigen::Isometry3d::Identity()});
  QualityLimits lim;
  lim.max_position_sigma_mm = 5;  // a single far tag is never this good; test the ambiguity
  lim.max_rotation_sigma_deg = 2;
  // Far and fronto-parallel: the two IPPE solutions are indistinguishable -> rejected.
  const cv::Mat far =
      render(test::board_patches(fam_.get(), one, synth::facing_pose(1800, 0, 0, 0)), 1);
  const auto rf = calibrate_base(*cam_, one, {view(far, T_world_cam_)}, lim);
  EXPECT_FALSE(rf.accepted);
  EXPECT_NE(rf.reason.find("ambiguity"), std::string::npos) << rf.reason;
  // Close and tilted: unambiguous -> accepted and accurate.
  const Eigen::Isometry3d T = synth::facing_pose(500, 35, 20, 0, 0, 0);
  const cv::Mat near = render(test::board_patches(fam_.get(), one, T), 2);
  const auto rn = calibrate_base(*cam_, one, {view(near, T_world_cam_)}, lim);
  EXPECT_TRUE(rn.accepted) << rn.reason;
  EXPECT_LE(translation_error_mm(rn.T_world_base, T_world_cam_ * T), 1.0);
}

TEST_F(BaseCalibration, JsonReportCarriesDecisionAndExtraFields) {
  const cv::Mat img =
      render(test::board_patches(fam_.get(), board_, synth::facing_pose(900, 10, 0, 0)), 5);
  const auto r = calibrate_base(*cam_, board_, {view(img, T_world_cam_)}, limits_);
  const std::string js =
      base_result_to_json(r, 3, [](system::JsonWriter& j) { j.field("persisted", true); });
  EXPECT_NE(js.find("\"accepted\": true"), std::string::npos);
  EXPECT_NE(js.find("\"base\": 3"), std::string::npos);
  EXPECT_NE(js.find("\"persisted\": true"), std::string::npos);
  EXPECT_NE(js.find("\"sigma_position_norm_mm\""), std::string::npos);
}

}  // namespace
}  // namespace krcell::vision
