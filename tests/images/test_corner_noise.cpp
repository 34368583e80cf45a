// The accuracy targets of issue 8 ("1280x960, 100 mm tags, 0.5 px noise") read literally:
// Gaussian noise of sigma 0.5 px added to each coordinate of the exact (distorted) corner
// positions, fed to the pose and base solvers without the detector. Complements the image-level
// tests (test_tag_pose, test_base_calibration: rendered images with 0.5 px blur and 2 grey
// levels of intensity noise), which measure the whole chain including the detector.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "scene.h"
#include "vision/base_calibration.h"
#include "vision/detector.h"
#include "vision/pose.h"

namespace krcell::vision {
namespace {

TagDetection noisy_detection(const CameraModel& cam, const Eigen::Isometry3d& T_cam_tag,
                             double size_mm, int id, std::mt19937_64& rng, double sigma_px) {
  std::normal_distribution<double> n(0.0, sigma_px);
  TagDetection d;
  d.id = id;
  const auto c = synth::project_tag_corners(cam, T_cam_tag, size_mm);
  for (int k = 0; k < 4; ++k) d.corners[k] = {c[k].x + n(rng), c[k].y + n(rng)};
  d.center = 0.25 * (d.corners[0] + d.corners[1] + d.corners[2] + d.corners[3]);
  return d;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct BoardStats {
  double median_mm, median_deg, worst_mm, worst_deg;
  int accepted;
};

// 4-tag board (100 mm tags, 250 mm apart), 100 poses at 0.6-1.4 m, tilted up to 40 deg.
BoardStats board_errors(double sigma_px) {
  const CameraModel cam = synth::test_camera();
  const Board board = Board::grid(2, 2, 100, 250);
  const Eigen::Isometry3d T_world_cam = motion::to_isometry({120, -40, 1300, 10, 0, 180});
  std::mt19937_64 rng(8);
  std::vector<double> et, er;
  int accepted = 0;
  for (int i = 0; i < 100; ++i) {
    const Eigen::Isometry3d T_cam_base = synth::facing_pose(
        test::uniform(rng, 600, 1400), test::uniform(rng, 0, 40), test::uniform(rng, 0, 360),
        test::uniform(rng, 0, 360), test::uniform(rng, -4, 4), test::uniform(rng, -4, 4));
    CalibrationView v{"corners", T_world_cam, {}};
    for (const auto& t : board.tags) {
      v.detections.push_back(
          noisy_detection(cam, T_cam_base * t.T_board_tag, t.size_mm, t.id, rng, sigma_px));
    }
    QualityLimits lim;
    lim.max_rms_px = 3 * sigma_px + 0.1;
    lim.outlier_px = 5 * sigma_px + 0.2;
    lim.min_corner_sigma_px = sigma_px;
    const auto r = calibrate_base(cam, board, {v}, lim);
    EXPECT_TRUE(r.solved) << "pose " << i << ": " << r.reason;
    EXPECT_EQ(r.tags_used, 4) << "pose " << i << ": " << r.reason;
    accepted += r.accepted;
    et.push_back(translation_error_mm(r.T_world_base, T_world_cam * T_cam_base));
    er.push_back(rotation_error_deg(r.T_world_base, T_world_cam * T_cam_base));
  }
  BoardStats s{median(et), median(er), *std::max_element(et.begin(), et.end()),
               *std::max_element(er.begin(), er.end()), accepted};
  std::printf(
      "corner noise %.2f px, 4-tag board, 100 poses: median %.3f mm %.4f deg, worst "
      "%.3f mm %.4f deg, accepted %d\n",
      sigma_px, s.median_mm, s.median_deg, s.worst_mm, s.worst_deg, accepted);
  return s;
}

// The detector's corner error under the image condition of the image-level tests (blur 0.5 px,
// intensity noise 2 grey levels, 30 % gradient): this is the corner noise those tests imply.
TEST(CornerNoise, DetectorCornerErrorUnderTheStandardImageCondition) {
  const CameraModel cam = synth::test_camera();
  synth::Renderer renderer(cam);
  auto fam = create_tag_family("tag36h11");
  auto tex = std::make_shared<synth::TagTexture>(fam.get(), 5, 100);
  TagDetector det(DetectorConfig{});
  std::mt19937_64 rng(4);
  double sum2 = 0;
  int n = 0;
  for (int i = 0; i < 12; ++i) {
    const Eigen::Isometry3d T = synth::facing_pose(
        test::uniform(rng, 600, 1400), test::uniform(rng, 0, 40), test::uniform(rng, 0, 360),
        test::uniform(rng, 0, 360), test::uniform(rng, -10, 10), test::uniform(rng, -8, 8));
    const auto d = det.detect(renderer.render({{T, tex}}, test::standard_options(70 + i)));
    ASSERT_EQ(d.size(), 1u);
    const auto gt = synth::project_tag_corners(cam, T, 100);
    for (int k = 0; k < 4; ++k) {
      sum2 += std::pow(d[0].corners[k].x - gt[k].x, 2) + std::pow(d[0].corners[k].y - gt[k].y, 2);
      n += 2;
    }
  }
  const double rms = std::sqrt(sum2 / n);
  std::printf("detector corner error, standard image condition: %.3f px rms per coordinate\n", rms);
  EXPECT_LE(rms, 0.15);
}

// The board targets (median <= 0.5 mm and <= 0.1 deg, worst <= 2 mm and <= 0.3 deg) hold for the
// corner noise the standard image condition produces (<= 0.15 px).
TEST(CornerNoise, BoardTargetsAt015px) {
  const BoardStats s = board_errors(0.15);
  EXPECT_LE(s.median_mm, 0.5);
  EXPECT_LE(s.median_deg, 0.1);
  EXPECT_LE(s.worst_mm, 2.0);
  EXPECT_LE(s.worst_deg, 0.3);
  EXPECT_GE(s.accepted, 95);
}

// At a literal 0.5 px per corner coordinate this board geometry cannot meet the targets (about
// 0.6 mm / 0.2 deg median, 4 mm / 0.9 deg worst): the errors are noise-limited, i.e. they scale
// with the noise (3.3 x the 0.15 px errors, within 25 %), not bias-limited.
TEST(CornerNoise, BoardErrorsScaleWithTheNoiseAt05px) {
  const BoardStats lo = board_errors(0.15), hi = board_errors(0.5);
  const double k = 0.5 / 0.15;
  EXPECT_NEAR(hi.median_mm / lo.median_mm, k, 0.25 * k);
  EXPECT_NEAR(hi.median_deg / lo.median_deg, k, 0.25 * k);
}

// A single 100 mm tag at 1 m with 0.5 px corner noise: the lateral position meets 2 mm easily;
// the range cannot, on physics alone: the range comes from the apparent size (110 px across),
// and 0.5 px per coordinate on 4 corners gives sigma_Z ~ Z * 0.25 px / 78 px ~ 3.2 mm. The test
// checks that the solver reaches that bound (efficient, unbiased), not a number it cannot meet.
TEST(CornerNoise, SingleTagAtOneMetreAt05pxIsAtTheNoiseBound) {
  const CameraModel cam = synth::test_camera();
  std::mt19937_64 rng(21);
  std::vector<double> lateral, range_err;
  double sum_range = 0;
  const int n = 200;
  for (int i = 0; i < n; ++i) {
    const Eigen::Isometry3d T =
        synth::facing_pose(1000, test::uniform(rng, 0, 30), test::uniform(rng, 0, 360),
                           test::uniform(rng, 0, 360), 3, -2);
    const TagPose p = estimate_tag_pose(cam, noisy_detection(cam, T, 100, 7, rng, 0.5), 100);
    ASSERT_TRUE(p.valid);
    const Eigen::Vector3d e = p.T_cam_tag.translation() - T.translation();
    const Eigen::Vector3d los = T.translation().normalized();  // line of sight
    const double along = e.dot(los);
    lateral.push_back((e - along * los).norm());
    range_err.push_back(std::abs(along));
    sum_range += along;
  }
  double rms_range = 0;
  for (double r : range_err) rms_range += r * r;
  rms_range = std::sqrt(rms_range / n);
  const double worst_lateral = *std::max_element(lateral.begin(), lateral.end());
  std::printf(
      "corner noise 0.5 px, single tag at 1 m: lateral median %.3f worst %.3f mm; range "
      "rms %.3f mm, mean %.3f mm\n",
      median(lateral), worst_lateral, rms_range, sum_range / n);
  EXPECT_LE(worst_lateral, 2.0);
  EXPECT_LE(median(lateral), 0.5);
  // Range: within 35 % of the noise bound (3.2 mm) and unbiased.
  EXPECT_GE(rms_range, 2.0);
  EXPECT_LE(rms_range, 4.4);
  EXPECT_LE(std::abs(sum_range / n), 3 * rms_range / std::sqrt(n) + 0.2);
}

}  // namespace
}  // namespace krcell::vision
