// Vision configuration (YAML), either a file of its own or the `vision:` section of a cell file.
//
//   vision:
//     camera: ../cameras/sim-1280x960.yaml   # OpenCV calibration file, relative to this file
//     detector: {family: tag36h11, decimate: 2, sigma: 0, threads: 1, refine_edges: true}
//     placement:                             # camera pose in $WORLD
//       mode: fixed                          # fixed | handeye (pose from `krcell camera handeye`)
//       pose: {x: 0, y: 0, z: 1500, a: 0, b: 0, c: 180}
//     bases:
//       - base: 1                            # BASE_DATA index
//         board: {family: tag36h11, tags: [{id: 0, size: 100, pose: {x: 0, y: 0}}]}
//         limits: {max_rms_px: 1.0, outlier_px: 2.0, min_tags: 1,
//                  max_position_sigma_mm: 1.0, max_rotation_sigma_deg: 0.2}
//     tracking: {base: 1, full_scale_mm: 10, latency_ms: 0, max_gap_s: 0.5}
//     source: {sequence: seq/}                # or {video: FILE} or {camera: /dev/video0}
//     config_dat: R1/System/$CONFIG.DAT      # optional; default from the cell's robot_dir
//   robot_dir: demo/R1                       # top level of the cell file: the robot's KRL tree
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "vision/base_calibration.h"
#include "vision/board.h"
#include "vision/camera.h"
#include "vision/detector.h"

namespace YAML {
class Node;
}

namespace krcell::vision {

struct BaseConfig {
  int base = 0;
  Board board;
  QualityLimits limits;
};

struct TrackingSettings {
  int base = 0;               // board of this base entry is tracked
  double full_scale_mm = 10;  // offset giving analog value 1.0
  double latency_ms = 0;      // capture-to-use latency compensated by prediction
  double max_gap_s = 0.5;     // longer without detection: invalid
};

/// Where images come from when the controller (not the command line) asks for them.
struct SourceConfig {
  enum class Kind { kNone, kSequence, kVideo, kCamera };
  Kind kind = Kind::kNone;
  std::string path;            // folder / video file (absolute or relative to the config) /
                               // camera device (/dev/videoN, or a number N for /dev/videoN)
  double fps = 30;             // sequence folder without timestamps.txt; camera request
  int width = 0, height = 0;   // camera request (0: the camera model's image size)
  int calibration_frames = 1;  // frames grabbed per base calibration
};

struct VisionConfig {
  std::string file;
  std::string camera_file;
  CameraModel camera;
  DetectorConfig detector;
  std::string placement_mode = "fixed";
  bool has_placement = false;  // false: no `placement` section (T_world_cam is the identity)
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
  std::vector<BaseConfig> bases;
  TrackingSettings tracking;
  SourceConfig source;
  /// The cell's $CONFIG.DAT for BASE_DATA[n]: `vision.config_dat`, else from the top-level
  /// `robot_dir` of the cell file (<robot_dir>/System/$CONFIG.DAT if it exists, else
  /// <robot_dir>/$CONFIG.DAT if it exists, else the System path). Empty: neither key given.
  std::string config_dat;

  const BaseConfig* find_base(int n) const;
  /// Throws VisionError 9605 (with YAML line/column) or 9603 for the camera file.
  static VisionConfig load(const std::string& path);
  /// From a parsed document: `root` is the whole file (a cell file with a `vision:` section, or
  /// a vision file); relative paths resolve against `dir`; `file` names it in diagnostics.
  static VisionConfig from_yaml(const YAML::Node& root, const std::string& file,
                                const std::string& dir);
  /// `node` is the vision section itself (plugin params); robot_dir as given (may be empty).
  static VisionConfig from_section(const YAML::Node& node, const std::string& file,
                                   const std::string& dir, const std::string& robot_dir);
};

/// `source:` map ({sequence: DIR} | {video: FILE} | {camera: DEV}, fps, width, height,
/// calibration_frames); relative paths against `dir`. Throws VisionError 9605.
SourceConfig source_from_yaml(const YAML::Node& node, const std::string& file,
                              const std::string& dir);
DetectorConfig detector_from_yaml(const YAML::Node& node, const std::string& file);
QualityLimits limits_from_yaml(const YAML::Node& node, const std::string& file);

}  // namespace krcell::vision
