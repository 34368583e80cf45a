// Base calibration: the pose of a tag board (a workpiece base) in $WORLD from one or more views.
//
// Pipeline: per view and tag, the two IPPE solutions give hypotheses of the board pose; each is
// scored by the per-tag reprojection residuals of all observed tags (RANSAC over tags, exhaustive
// because boards are small); the best consensus is refined by Levenberg-Marquardt over all inlier
// corners of all views, outliers are re-classified with the refined pose until stable, and the
// quality is judged against QualityLimits.
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <string>
#include <vector>

#include "motion/frame.h"
#include "system/json.h"
#include "vision/board.h"
#include "vision/camera.h"
#include "vision/detector.h"
#include "vision/error.h"

namespace krcell::vision {

struct QualityLimits {
  double max_rms_px = 1.0;              // RMS reprojection error over all used corners
  double outlier_px = 2.0;              // per-tag RMS above which a tag is rejected
  double hypothesis_px = 10.0;          // looser per-tag threshold while scoring hypotheses
  int min_tags = 1;                     // tag observations that must survive
  double max_position_sigma_mm = 1.0;   // 1-sigma position uncertainty (norm over x, y, z)
  double max_rotation_sigma_deg = 0.2;  // 1-sigma orientation uncertainty (norm over 3 axes)
  double max_ambiguity = 0.7;           // single-tag solve: rms(best)/rms(flipped) above = reject
  int max_rejected = -1;                // rejected tag observations allowed (-1 = any)
  bool require_majority = true;         // used tag observations must outnumber rejected ones
  /// Floor for the corner noise used in the uncertainty estimate (px): residuals alone miss the
  /// detector's systematic corner bias (~0.1 px), which would make the estimate optimistic.
  double min_corner_sigma_px = 0.15;
};

/// One image of the board with the camera pose in $WORLD at that moment.
struct CalibrationView {
  std::string name;                                               // image path, for reports
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();  // mm
  std::vector<TagDetection> detections;
};

struct TagResidual {
  int view = 0;
  int id = -1;
  double rms_px = 0;  // per-tag reprojection RMS with the final pose (NaN if not computable)
  bool used = false;
  std::string reason;  // why rejected ("" when used)
};

struct BaseCalibrationResult {
  bool solved = false;                                  // a pose was computed
  bool accepted = false;                                // and it meets the quality limits
  VisionErrc error = VisionErrc::kCalibrationRejected;  // meaningful when !accepted
  std::string reason;                                   // human-readable decision
  Eigen::Isometry3d T_world_base = Eigen::Isometry3d::Identity();
  motion::Frame frame;  // KRL FRAME of T_world_base (mm, deg)
  double rms_px = 0;
  double max_tag_rms_px = 0;
  Eigen::Vector3d sigma_position_mm = Eigen::Vector3d::Zero();  // 1-sigma along $WORLD x, y, z
  double sigma_position_norm_mm = 0;
  Eigen::Vector3d sigma_rotation_deg = Eigen::Vector3d::Zero();  // 1-sigma about base x, y, z
  double sigma_rotation_norm_deg = 0;
  int views = 0;
  int tags_used = 0;
  int tags_rejected = 0;
  int tags_ignored = 0;  // detections whose id is not on the board
  double ambiguity = 0;  // single-tag solve only, else 0
  std::vector<TagResidual> tags;
};

/// Pure function; never throws for bad data (status in the result).
BaseCalibrationResult calibrate_base(const CameraModel& camera, const Board& board,
                                     const std::vector<CalibrationView>& views,
                                     const QualityLimits& limits);

/// JSON report. base_index > 0 adds the target BASE_DATA index; `extra` appends fields to the
/// top-level object (persistence: CalibrationService).
std::string base_result_to_json(const BaseCalibrationResult& r, int base_index = 0,
                                const std::function<void(system::JsonWriter&)>& extra = {});

}  // namespace krcell::vision
