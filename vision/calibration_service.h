// Base calibration as a service the controller calls: the KRL function VISION_CALIB_BASE(n), the
// DDS command and `krcell calibrate` all end here.
//
//   vision::CalibrationService svc(vision::VisionConfig::load("cells/demo.yaml"));
//   vision::CalibrationOutcome o = svc.calibrate_base(3);   // images from vision.source
//   if (o.status == 0) ...  // BASE_DATA[3] of the cell's $CONFIG.DAT now holds o.result.frame
//
// Contract
// * calibrate_base() never throws: every failure is a status code (below) with a diagnostic
//   `file:line:col: error NNNN: text` in `message` and a JSON report in `report_json`.
// * Only an accepted result (quality within the base's `limits`) is written, into BASE_DATA[n]
//   of `VisionConfig::config_dat` (vision/config_dat.h: one line changes, atomic replace).
//   Any other outcome leaves the file byte for byte unchanged.
// * It BLOCKS (grabs frames, detects, solves, writes a file: tens of ms to seconds). It is NOT
//   real-time safe: never call it from the tick thread. Bind VISION_CALIB_BASE(n) so that the
//   interpreter waits (advance-run stop) while a worker thread runs the call.
// * Thread-safe: one calibration at a time; a call while another runs returns 9620 at once.
//
// Status codes (CalibrationOutcome::status, the INT VISION_CALIB_BASE returns):
//   0     accepted and written to BASE_DATA[n] (or accepted, persist off)
//   9601  image unreadable             9602 image empty          9613 image size != camera
//   9605  no `bases` entry for n, or no `placement` in the vision config
//   9606  no tag of the board's family found
//   9607  tags found but none of the board's (or all rejected)
//   9608  computed but rejected by the quality limits (the reason lists every failed check)
//   9609  pose solver failed
//   9612  recorded source unreadable   9618 camera missing / not delivering
//   9619  no image source configured and no images given
//   9615  $CONFIG.DAT not configured / unreadable
//   9616  BASE_DATA not declared / n outside its size / not persistable
//   9617  atomic write failed (file unchanged)
//   9620  busy: another calibration is running
#pragma once

#include <functional>
#include <mutex>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vision/base_calibration.h"
#include "vision/config.h"
#include "vision/config_dat.h"

namespace krcell::vision {

struct CalibrationOutcome {
  int status = 0;                      // 0 ok, else a VisionErrc number (see above)
  bool persisted = false;              // BASE_DATA[n] was written (changed or already equal)
  int base = 0;                        // n
  BaseCalibrationResult result;        // meaningful when result.solved
  std::optional<BaseDataWrite> write;  // set when persisted
  std::string message;                 // "" on success, else the diagnostic line
  std::string report_json;             // full report (the `krcell calibrate` output)
  bool ok() const { return status == 0; }
};

class CalibrationService {
 public:
  explicit CalibrationService(VisionConfig config);

  /// Off: compute and report, never write (dry run, `krcell calibrate --no-persist`).
  void set_persist(bool on) { persist_ = on; }
  bool persist() const { return persist_; }

  /// Called after every calibration (on the calling thread), e.g. to publish it over DDS.
  void on_result(std::function<void(const CalibrationOutcome&)> cb) { on_result_ = std::move(cb); }

  /// Grabs source.calibration_frames frames from the configured source (vision.source).
  CalibrationOutcome calibrate_base(int n);
  /// From image files (the command line).
  CalibrationOutcome calibrate_base(int n, const std::vector<std::string>& images);
  /// From images in memory (grey, 8-bit); names for the report.
  CalibrationOutcome calibrate_base(int n, const std::vector<cv::Mat>& images,
                                    const std::vector<std::string>& names);

  const VisionConfig& config() const { return config_; }
  /// The first image and view of the last calibration (for the annotated image).
  const cv::Mat& last_image() const { return last_image_; }
  const CalibrationView* last_view() const { return views_.empty() ? nullptr : &views_[0]; }

 private:
  template <typename F>
  CalibrationOutcome guarded(int n, F&& f);
  CalibrationOutcome run(int n, const std::vector<cv::Mat>& images,
                         const std::vector<std::string>& names);

  VisionConfig config_;
  bool persist_ = true;
  std::function<void(const CalibrationOutcome&)> on_result_;
  std::mutex busy_;
  cv::Mat last_image_;
  std::vector<CalibrationView> views_;
};

}  // namespace krcell::vision
