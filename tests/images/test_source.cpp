// Image sources: recorded sequence, video file, and the live-camera code path (VideoCapture)
// exercised with a video file written at test time (there is no camera in CI).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "scene.h"
#include "vision/error.h"
#include "vision/source.h"

namespace krcell::vision {
namespace {

namespace fs = std::filesystem;

class Sources : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("krcell_vision_source_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  cv::Mat frame(double x_mm, uint64_t seed) {
    auto fam = create_tag_family("tag36h11");
    Eigen::Isometry3d T = synth::facing_pose(900, 0, 0, 0);
    T.translation().x() += x_mm;
    return renderer_.render(test::board_patches(fam.get(), Board::grid(1, 1, 100, 0), T),
                            test::standard_options(seed));
  }
  // A 4-frame MJPG video; empty string if this OpenCV has no writer for it.
  std::string video() {
    const std::string path = (dir_ / "cam.avi").string();
    cv::VideoWriter w;
    if (!w.open(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 20.0, cam_.image_size, false)) {
      return "";
    }
    for (int i = 0; i < 4; ++i) w.write(frame(2.0 * i, i));
    return path;
  }
  fs::path dir_;
  CameraModel cam_ = synth::test_camera();
  synth::Renderer renderer_{cam_};
};

TEST_F(Sources, SequenceInTimestampOrder) {
  cv::imwrite((dir_ / "b.png").string(), frame(0, 1));
  cv::imwrite((dir_ / "a.png").string(), frame(1, 2));
  std::ofstream(dir_ / "timestamps.txt") << "# two frames\nb.png 0.5\na.png 0.75\n";
  SequenceSource s(dir_.string());
  EXPECT_FALSE(s.live());
  EXPECT_EQ(s.size(), 2u);
  cv::Mat img;
  double t = 0;
  ASSERT_TRUE(s.next(img, t));
  EXPECT_DOUBLE_EQ(t, 0.5);
  EXPECT_EQ(img.size(), cam_.image_size);
  ASSERT_TRUE(s.next(img, t));
  EXPECT_DOUBLE_EQ(t, 0.75);
  EXPECT_FALSE(s.next(img, t));
  // An unreadable frame is an error that still carries its time.
  std::ofstream(dir_ / "timestamps.txt") << "b.png 0.5\ngone.png 0.9\n";
  SequenceSource s2(dir_.string());
  ASSERT_TRUE(s2.next(img, t));
  try {
    s2.next(img, t);
    ADD_FAILURE() << "no error for a missing frame";
  } catch (const VisionError& e) {
    EXPECT_EQ(e.code(), VisionErrc::kImageUnreadable);
    EXPECT_DOUBLE_EQ(t, 0.9);
  }
}

TEST_F(Sources, VideoFileHasContainerTimestamps) {
  const std::string path = video();
  if (path.empty()) GTEST_SKIP() << "no MJPG/AVI writer in this OpenCV build";
  auto s = CaptureSource::open_file(path);
  EXPECT_FALSE(s->live());
  cv::Mat img;
  double t = 0;
  int n = 0;
  while (s->next(img, t)) {
    EXPECT_NEAR(t, n / 20.0, 1e-6);
    EXPECT_EQ(img.type(), CV_8UC1);
    ++n;
  }
  EXPECT_EQ(n, 4);
  EXPECT_THROW(CaptureSource::open_file(path + ".missing"), VisionError);
}

// The camera code path (VideoCapture read, steady-clock capture times, grey conversion, a read
// failure is an error) driven by a video file.
TEST_F(Sources, LiveCodePathWithAVideoFile) {
  const std::string path = video();
  if (path.empty()) GTEST_SKIP() << "no MJPG/AVI writer in this OpenCV build";
  auto s = CaptureSource::open_as_live(path);
  EXPECT_TRUE(s->live());
  EXPECT_EQ(s->describe(), "camera " + path);
  cv::Mat img;
  double t = 0, last = 0;
  for (int i = 0; i < 4; ++i) {
    const double before =
        std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    ASSERT_TRUE(s->next(img, t));
    EXPECT_GE(t, before);  // capture time on the steady clock, after the call started
    EXPECT_GE(t, last);
    last = t;
    EXPECT_EQ(img.type(), CV_8UC1);
    EXPECT_EQ(img.size(), cam_.image_size);
  }
  try {
    s->next(img, t);  // a camera that stops delivering is an error, not the end
    ADD_FAILURE() << "no error at the end of the live stream";
  } catch (const VisionError& e) {
    EXPECT_EQ(e.code(), VisionErrc::kCameraUnavailable);
  }
}

TEST_F(Sources, MissingCameraDeviceIsAClearError) {
  EXPECT_EQ(camera_device_path("3"), "/dev/video3");
  EXPECT_EQ(camera_device_path("/dev/v4l/by-id/usb-cam"), "/dev/v4l/by-id/usb-cam");
  try {
    CaptureSource::open_camera("/dev/video97", 1280, 960, 30);
    ADD_FAILURE() << "no error for a missing device";
  } catch (const VisionError& e) {
    EXPECT_EQ(e.code(), VisionErrc::kCameraUnavailable);
    EXPECT_NE(std::string(e.what()).find("/dev/video97"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("error 9618"), std::string::npos) << e.what();
  }
  SourceConfig c;
  EXPECT_THROW(open_source(c, cam_), VisionError);  // kind none: 9619
  c.kind = SourceConfig::Kind::kCamera;
  c.path = "97";
  EXPECT_THROW(open_source(c, cam_), VisionError);
}

}  // namespace
}  // namespace krcell::vision
