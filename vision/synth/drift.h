// A recorded drifting-workpiece sequence with exact ground truth: the input of the vision
// plugin tests and of the $TECHIN end-to-end test (a LIN following a drifting workpiece).
//
// The scene: the simulated camera (synth::test_camera) 1 m above the table looking down
// (placement {x 0,y 0,z 1000,a 0,b 0,c 180}), a 2 x 2 board of 100 mm tag36h11 tags (ids 0..3,
// 250 mm apart) on the workpiece whose nominal base is `base` (BASE_DATA[1]). The workpiece
// drifts in its own base frame by drift_offset_mm(spec, t):
//   x: 0 until t_start, then a smooth ramp (smoothstep) to ramp_mm over ramp_s seconds
//   y: sway_mm * (1 - cos(2 pi sway_hz (t - t_start))) / 2 after t_start (0..sway_mm, from rest)
//   z: 0
// During [lost_from_s, lost_to_s) a dark occluder covers the board (tracking lost).
//
// write_drift_sequence(dir, spec) writes:
//   seq/f0000.png ... + seq/timestamps.txt   frames at fps, "<file> <seconds>"
//   truth.csv            t_s,dx_mm,dy_mm,dz_mm,visible  (one line per frame, 6 decimals)
//   camera.yaml          the camera model
//   R1/System/$CONFIG.DAT a data list with BASE_DATA[1] = the nominal base
//   cell.yaml            robot_dir R1, the vision section, and a `plugins:` entry of type
//                        vision owning $ANIN[10..12] (x, y, z; full scale 10 mm, reference
//                        base_data, latency latency_ms)
// Deterministic: the same spec gives byte-identical files.
#pragma once

#include <Eigen/Core>
#include <string>

#include "motion/frame.h"

namespace krcell::vision::synth {

struct DriftSpec {
  double fps = 25;
  double duration_s = 4.0;
  double t_start_s = 0.5;
  double ramp_mm = 8.0;
  double ramp_s = 2.0;
  double sway_mm = 3.0;
  double sway_hz = 0.25;
  double lost_from_s = -1, lost_to_s = -1;   // no loss by default
  double latency_ms = 40;                    // written into the plugin params of cell.yaml
  motion::Frame base{40, -25, 0, 15, 0, 0};  // nominal base in $WORLD (mm, deg)
};

/// Ground-truth offset of the workpiece in its nominal base frame at time t (mm).
Eigen::Vector3d drift_offset_mm(const DriftSpec& spec, double t_s);
/// Whether the board is visible (not occluded) at time t.
bool drift_visible(const DriftSpec& spec, double t_s);
/// Number of frames: floor(duration * fps) + 1.
int drift_frame_count(const DriftSpec& spec);

/// The truth.csv text for the spec.
std::string drift_truth_csv(const DriftSpec& spec);

/// Writes the whole set (see above) into dir (created). Throws VisionError 9605 on I/O errors.
void write_drift_sequence(const std::string& dir, const DriftSpec& spec);

}  // namespace krcell::vision::synth
