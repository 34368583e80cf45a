// The demo cell's recorded calibration images (configs/cells/demo/vision/): the simulated
// camera (configs/cameras/sim-1280x960.yaml) fixed 1 m above the workpiece table, looking
// straight down, and a 2 x 2 board of 100 mm tag36h11 tags (ids 0..3, 250 mm apart) fixed to
// the workpiece whose base is BASE_DATA[3]. The images are rendered without noise (a few kB
// each as PNG) but with optical blur and a lighting gradient; the ground truth is exact.
//
// `krcell-vision render --demo-cell --out configs/cells/demo/vision` rewrites them; the test
// DemoCell.* (tests/images/test_demo_cell.cpp) calibrates base 3 from the checked-in files.
#pragma once

#include <string>

#include "motion/frame.h"

namespace krcell::vision::synth {

struct DemoCellSpec {
  int base = 3;                                           // BASE_DATA index of the workpiece
  motion::Frame base_world{850, 320, 0, 20, 0, 0};        // the workpiece base in $WORLD (mm, deg)
  motion::Frame camera_world{850, 320, 1000, 0, 0, 180};  // camera placement in $WORLD
  int frames = 2;                                         // images of the recorded sequence
};

/// Writes camera.yaml (the simulated camera, = configs/cameras/sim-1280x960.yaml), f0000.png ...
/// and timestamps.txt (30 fps) into dir (created), and truth.yaml with the base. Throws
/// VisionError 9605 on I/O errors.
void write_demo_cell_images(const std::string& dir, const DemoCellSpec& spec = {});

}  // namespace krcell::vision::synth
