// Image sources behind one interface: a recorded sequence (image folder with timestamps), a
// video file, or a live camera (OpenCV VideoCapture, V4L2). Used by the tracking thread of the
// vision plugin and by the CalibrationService.
//
// Timestamps are seconds. Recorded sources give the recorded times (timestamps.txt, or the
// container's frame times); a live camera gives the capture time on the steady clock
// (std::chrono::steady_clock, seconds since its epoch), taken right after the frame was grabbed.
// Not thread-safe: one thread reads a source. Not real-time: next() blocks for I/O.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "vision/config.h"
#include "vision/tracker.h"

namespace krcell::vision {

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// Next frame as 8-bit grey and its timestamp. false at the end of a recording; a live
  /// camera that stops delivering throws VisionError 9618. Unreadable frames of a recording
  /// throw 9601.
  virtual bool next(cv::Mat& grey, double& t_s) = 0;
  /// True for live cameras (timestamps on the steady clock), false for recordings.
  virtual bool live() const = 0;
  /// "sequence /path", "video /path", "camera /dev/video0".
  virtual std::string describe() const = 0;
};

/// Images of a folder, read lazily in the order of read_sequence() (timestamps.txt or name
/// order at fps). Throws VisionError 9612 at construction.
class SequenceSource final : public FrameSource {
 public:
  explicit SequenceSource(const std::string& folder, double fps = 30.0);
  bool next(cv::Mat& grey, double& t_s) override;
  bool live() const override { return false; }
  std::string describe() const override { return "sequence " + folder_; }
  std::size_t size() const { return frames_.size(); }

 private:
  std::string folder_;
  std::vector<SequenceFrame> frames_;
  std::size_t pos_ = 0;
};

/// OpenCV VideoCapture: a video file (timestamps from the container, CAP_PROP_POS_MSEC) or a
/// V4L2 device (timestamps on the steady clock at capture).
class CaptureSource final : public FrameSource {
 public:
  /// A video file. Throws VisionError 9612 if it cannot be opened.
  static std::unique_ptr<CaptureSource> open_file(const std::string& path);
  /// A V4L2 camera: "/dev/videoN" or "N". width/height/fps 0 = leave the camera's default.
  /// Throws VisionError 9618 when the device node does not exist or cannot be opened, or the
  /// delivered size differs from the requested one.
  static std::unique_ptr<CaptureSource> open_camera(const std::string& device, int width,
                                                    int height, double fps);
  /// Test hook for the live code path without a camera: any file VideoCapture opens, treated
  /// like a camera (steady-clock timestamps, a read failure is an error rather than the end).
  static std::unique_ptr<CaptureSource> open_as_live(const std::string& path);

  ~CaptureSource() override;
  bool next(cv::Mat& grey, double& t_s) override;
  bool live() const override { return live_; }
  std::string describe() const override { return (live_ ? "camera " : "video ") + name_; }

 private:
  CaptureSource();
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string name_;
  bool live_ = false;
};

/// The device path for a camera spec: "3" -> "/dev/video3"; a path is kept.
std::string camera_device_path(const std::string& spec);

/// Opens the configured source. Throws VisionError 9619 for SourceConfig::Kind::kNone.
std::unique_ptr<FrameSource> open_source(const SourceConfig& config, const CameraModel& camera);

}  // namespace krcell::vision
