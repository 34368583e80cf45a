// Single-tag detection and pose accuracy over distance (0.3-2 m) and angle (0-60 deg).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "scene.h"
#include "vision/error.h"
#include "vision/pose.h"

namespace krcell::vision {
namespace {

struct Fixture {
  CameraModel cam = synth::test_camera();
  synth::Renderer renderer{cam};
  std::unique_ptr<apriltag_family, void (*)(apriltag_family*)> fam = create_tag_family("tag36h11");
};

Fixture& fx() {
  static Fixture f;
  return f;
}

// Mean corner offset against ground truth over many poses: the half-pixel convention between
// apriltag and OpenCV is handled (a wrong sign shows up as a 0.5 or 1.0 px bias).
TEST(TagPose, NoHalfPixelBias) {
  DetectorConfig dc;
  TagDetector det(dc);
  auto tex = std::make_shared<synth::TagTexture>(fx().fam.get(), 3, 100);
  double sx = 0, sy = 0;
  int n = 0;
  std::mt19937_64 rng(11);
  for (int i = 0; i < 24; ++i) {
    const Eigen::Isometry3d T = synth::facing_pose(
        test::uniform(rng, 400, 1200), test::uniform(rng, 0, 45), test::uniform(rng, 0, 360),
        test::uniform(rng, 0, 360), test::uniform(rng, -15, 15), test::uniform(rng, -12, 12));
    const auto d = det.detect(fx().renderer.render({{T, tex}}, test::standard_options(i)));
    ASSERT_EQ(d.size(), 1u) << "pose " << i;
    const auto gt = synth::project_tag_corners(fx().cam, T, 100);
    for (int k = 0; k < 4; ++k) {
      sx += d[0].corners[k].x - gt[k].x;
      sy += d[0].corners[k].y - gt[k].y;
      ++n;
    }
  }
  std::printf("mean corner bias x %.4f px, y %.4f px over %d corners\n", sx / n, sy / n, n);
  EXPECT_LT(std::abs(sx / n), 0.05);
  EXPECT_LT(std::abs(sy / n), 0.05);
}

// Accuracy target: single-tag pose <= 2 mm at 1 m (100 mm tag, 1280x960, standard noise).
TEST(TagPose, AccuracyAtOneMetreImageBlur05pxNoise2Grey) {
  TagDetector det(DetectorConfig{});
  auto tex = std::make_shared<synth::TagTexture>(fx().fam.get(), 42, 100);
  double worst = 0;
  for (int angle : {0, 15, 30, 45, 60}) {
    for (int roll : {0, 37, 110}) {
      const Eigen::Isometry3d T = synth::facing_pose(1000, angle, roll, roll, 4, -3);
      const auto d =
          det.detect(fx().renderer.render({{T, tex}}, test::standard_options(angle + roll)));
      ASSERT_EQ(d.size(), 1u) << angle << " deg";
      const TagPose p = estimate_tag_pose(fx().cam, d[0], 100);
      ASSERT_TRUE(p.valid);
      const double e = translation_error_mm(p.T_cam_tag, T);
      worst = std::max(worst, e);
      EXPECT_LE(e, 2.0) << "angle " << angle << " roll " << roll;
      EXPECT_LT(p.rms_px, 0.3);
    }
  }
  std::printf("single tag at 1 m: worst position error %.3f mm\n", worst);
}

// Over the whole range: detected everywhere, error within 0.8 mm + 1.2 mm * (d / 1 m)^2 (depth
// from apparent size grows with d^2; the constant covers the detector's corner bias up close).
TEST(TagPose, RangeSweep) {
  TagDetector det(DetectorConfig{});
  auto tex = std::make_shared<synth::TagTexture>(fx().fam.get(), 9, 100);
  for (double dist : {300.0, 500.0, 750.0, 1000.0, 1500.0, 2000.0}) {
    double worst = 0, worst_rot = 0;
    for (int angle : {0, 20, 40, 60}) {
      const Eigen::Isometry3d T = synth::facing_pose(dist, angle, 60, 15, -2, 1);
      const auto d = det.detect(
          fx().renderer.render({{T, tex}}, test::standard_options(static_cast<int>(dist) + angle)));
      ASSERT_EQ(d.size(), 1u) << dist << " mm, " << angle << " deg";
      const TagPose p = estimate_tag_pose(fx().cam, d[0], 100);
      ASSERT_TRUE(p.valid);
      const double e = translation_error_mm(p.T_cam_tag, T);
      worst = std::max(worst, e);
      if (angle >= 20) worst_rot = std::max(worst_rot, rotation_error_deg(p.T_cam_tag, T));
      const double bound = 0.8 + 1.2 * (dist / 1000.0) * (dist / 1000.0);  // 2 mm at 1 m
      EXPECT_LE(e, bound) << dist << " mm, " << angle << " deg";
    }
    std::printf("distance %4.0f mm: worst position error %.3f mm, rotation (tilted) %.3f deg\n",
                dist, worst, worst_rot);
  }
}

// Decimation with edge refinement must not bias the range (the Debian-build fact: 0.79 m instead
// of 0.80 m at decimate 2 without refinement).
TEST(TagPose, DecimationWithRefinementKeepsRange) {
  auto tex = std::make_shared<synth::TagTexture>(fx().fam.get(), 1, 100);
  const Eigen::Isometry3d T = synth::facing_pose(800, 25, 10, 5, 1, 1);
  const cv::Mat img = fx().renderer.render({{T, tex}}, test::standard_options(3));
  for (double dec : {1.0, 2.0, 3.0}) {
    DetectorConfig dc;
    dc.decimate = dec;
    TagDetector det(dc);
    const auto d = det.detect(img);
    ASSERT_EQ(d.size(), 1u);
    const TagPose p = estimate_tag_pose(fx().cam, d[0], 100);
    EXPECT_NEAR(p.T_cam_tag.translation().norm(), 800.0, 1.0) << "decimate " << dec;
  }
}

TEST(TagPose, UnknownFamilyIsAnError) {
  DetectorConfig dc;
  dc.family = "tag99h1";
  try {
    TagDetector det(dc);
    FAIL() << "expected VisionError";
  } catch (const VisionError& e) {
    EXPECT_EQ(e.code(), VisionErrc::kUnknownFamily);
    EXPECT_NE(std::string(e.what()).find("tag36h11"), std::string::npos);  // lists known ones
  }
}

TEST(TagPose, WrongFamilyFindsNothing) {
  auto fam25 = create_tag_family("tag25h9");
  auto tex = std::make_shared<synth::TagTexture>(fam25.get(), 4, 100);
  const cv::Mat img =
      fx().renderer.render({{synth::facing_pose(700, 10, 0, 0), tex}}, test::standard_options(1));
  EXPECT_TRUE(TagDetector(DetectorConfig{}).detect(img).empty());
  DetectorConfig dc;
  dc.family = "tag25h9";
  const auto d = TagDetector(dc).detect(img);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].id, 4);
}

}  // namespace
}  // namespace krcell::vision
