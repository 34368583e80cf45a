// The synthetic renderer itself: code tables, anti-aliasing accuracy, determinism.
#include <apriltag/apriltag.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "scene.h"
#include "vision/synth/drift.h"

namespace krcell::vision {
namespace {

TEST(Render, TagCellsMatchApriltagReferenceImage) {
  auto fam = create_tag_family("tag36h11");
  for (int id : {0, 1, 7, 100, 586}) {
    synth::TagTexture tex(fam.get(), id, 80.0);
    image_u8_t* ref = apriltag_to_image(fam.get(), id);
    ASSERT_EQ(ref->width, tex.total_width());
    for (int r = 0; r < ref->height; ++r) {
      for (int c = 0; c < ref->width; ++c) {
        EXPECT_EQ(tex.cell(c, r), ref->buf[r * ref->stride + c] ? 1 : 0)
            << "id " << id << " cell " << c << "," << r;
      }
    }
    image_u8_destroy(ref);
  }
}

// A fronto-parallel black square on white through a distortion-free camera: the ink summed over
// a row equals the projected width exactly when coverage is computed correctly.
TEST(Render, AntiAliasedEdgesHaveExactCoverage) {
  CameraModel cam;
  cam.camera_matrix = cv::Matx33d(1000, 0, 320.3, 0, 1000, 240.7, 0, 0, 1);
  cam.image_size = cv::Size(640, 480);
  synth::Renderer r(cam);
  cv::Mat black(1, 1, CV_8U, cv::Scalar(0));
  auto tex = std::make_shared<synth::BitmapTexture>(black, 100.0);  // 100 mm square
  Eigen::Isometry3d T = synth::facing_pose(1000.0, 0, 0, 0);
  T.translation() += Eigen::Vector3d(3.37, -1.91, 0);
  synth::RenderOptions o;
  o.background = 1.0f;
  o.white = 1.0f;
  o.black = 0.0f;
  o.supersample = 16;
  cv::Mat img = r.render({{T, tex}}, o);
  const double expected = 100.0;  // 100 mm at 1000 mm with f = 1000 px
  for (int row : {200, 240, 280}) {
    double ink = 0;
    for (int c = 0; c < img.cols; ++c) ink += (255.0 - img.at<uint8_t>(row, c)) / 255.0;
    EXPECT_NEAR(ink, expected, 0.05) << "row " << row;  // 8-bit rounding: < 0.5/255 per pixel
  }
}

TEST(Render, DeterministicForASeed) {
  auto fam = create_tag_family("tag36h11");
  synth::Renderer r(synth::test_camera());
  const Board b = Board::grid(2, 1, 100, 200);
  const auto patches =
      test::board_patches(fam.get(), b, synth::facing_pose(900, 25, 30, 10, 2, -1));
  const cv::Mat a = r.render(patches, test::standard_options(5));
  const cv::Mat a2 = r.render(patches, test::standard_options(5));
  const cv::Mat c = r.render(patches, test::standard_options(6));
  EXPECT_EQ(cv::norm(a, a2, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0);
}

TEST(Render, GroundTruthCornersAreWhereTheTagIs) {
  // The detector (after the half-pixel correction) finds the corners where the renderer put them.
  auto fam = create_tag_family("tag36h11");
  const CameraModel cam = synth::test_camera();
  synth::Renderer r(cam);
  DetectorConfig dc;
  dc.decimate = 1;
  TagDetector det(dc);
  const Eigen::Isometry3d T = synth::facing_pose(600, 20, 45, 30, 3, 2);
  synth::RenderOptions o;
  const cv::Mat img = r.render({{T, std::make_shared<synth::TagTexture>(fam.get(), 5, 100)}}, o);
  const auto d = det.detect(img);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].id, 5);
  const auto gt = synth::project_tag_corners(cam, T, 100);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(d[0].corners[k].x, gt[k].x, 0.35) << "corner " << k;
    EXPECT_NEAR(d[0].corners[k].y, gt[k].y, 0.35) << "corner " << k;
  }
}

// tests/images/drift/truth.csv is the ground truth of the default drifting-workpiece set
// (`krcell-vision render --drift`); the generator must keep producing exactly that.
TEST(DriftSet, CheckedInTruthMatchesTheGenerator) {
  std::ifstream in(std::string(KRCELL_IMAGES_SOURCE_DIR) + "/drift/truth.csv", std::ios::binary);
  ASSERT_TRUE(in) << "tests/images/drift/truth.csv missing";
  std::ostringstream text;
  text << in.rdbuf();
  const synth::DriftSpec spec;
  EXPECT_EQ(text.str(), synth::drift_truth_csv(spec));
  EXPECT_EQ(synth::drift_frame_count(spec), 101);
  // Properties of the profile: at rest before the start, x ends at the ramp, y within 0..sway.
  EXPECT_EQ(synth::drift_offset_mm(spec, 0.4), Eigen::Vector3d::Zero());
  EXPECT_NEAR(synth::drift_offset_mm(spec, 3.9).x(), spec.ramp_mm, 1e-12);
  for (double t = 0; t < spec.duration_s; t += 0.01) {
    const double y = synth::drift_offset_mm(spec, t).y();
    EXPECT_GE(y, -1e-12);
    EXPECT_LE(y, spec.sway_mm + 1e-12);
  }
}

}  // namespace
}  // namespace krcell::vision
