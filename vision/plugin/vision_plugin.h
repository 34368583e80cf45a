// The vision I/O plugin (krcell_plugin_vision.so): tracked board offsets as $ANIN channels and
// the KRL function VISION_CALIB_BASE(n).
//
// Cell config:
//
//   plugins:
//     - name: vision
//       type: vision
//       owns: {anin: ["10-12"]}
//       params:
//         vision: vision.yaml        # vision config file (relative to the cell file); default:
//                                    # the `vision:` section of the cell file itself
//         source: {sequence: seq/}   # optional, replaces vision.source (sequence|video|camera)
//         base: 1                    # the board of this `bases` entry is tracked
//                                    # (default vision.tracking.base)
//         reference: base_data       # base_data: BASE_DATA[base] of the cell's $CONFIG.DAT
//                                    # (read at configure and again at every activate());
//                                    # first_frame; or a FRAME {x, y, z, a, b, c} in $WORLD
//         channels: {x: 10, y: 11, z: 12}   # $ANIN per offset component (any subset)
//         full_scale_mm: 10          # offset giving 1.0 (default vision.tracking.full_scale_mm)
//         latency_ms: 40             # recorded sources: a frame's sample becomes visible this
//                                    # long after its capture time (the replayed camera latency)
//         compensate: true           # extrapolate each sample from its capture time to the tick
//         max_predict_ms: 100        # no extrapolation further than this
//         max_gap_s: 0.5             # velocity only from valid samples closer than this
//         stale_ms: 200              # no new valid sample for this long: channels invalid
//         preload: true              # recorded: track the whole recording in activate()
//         buffer_frames: 256         # ring between the tracking thread and the tick
//         krl_functions: true        # offer VISION_CALIB_BASE(n) (calib_function.h); false in
//                                    # all but one instance when a cell has several
//
// Calibration only: without `channels` (and then without `owns` and the tracking keys above,
// which are errors there) the instance tracks nothing and only offers VISION_CALIB_BASE(n):
//
//   plugins:
//     - name: vision
//       type: vision                 # the `vision:` section of the cell file
//
// VISION_CALIB_BASE(n) grabs vision.source.calibration_frames frames from the instance's
// source (params.source, else vision.source); results are posted as plugin messages (9625
// accepted, else the status number with the reason).
//
// Offsets: offset = R_refᵀ (p_now − p_ref), mm, in the reference base frame (the board's pose
// from tracker.h); analog = offset / full_scale_mm, clamped to ±1. With `compensate` the value
// handed at tick time `now` is offset + velocity · min(now − t_capture, max_predict).
//
// Timing: a recorded sequence starts at the robot time of the first read_inputs() after
// activate() (frame times relative to the first frame); a frame captured at t becomes visible
// at t + latency_ms. Live cameras: capture times from the steady clock are mapped to robot time
// with the offset steady − robot measured at each tick; samples are visible when ready.
// With `preload` (the default for recordings) the whole recording is tracked by the tracking
// thread while activate() waits, so virtual-time runs are deterministic; without it the thread
// streams through `buffer_frames`, and a sample that arrives after its visibility time counts
// as an overrun in health.
//
// Validity: a channel is valid while the latest visible sample is valid and younger than
// stale_ms; a lost board marks it invalid at once (message 9621 "board lost", 9622 when the
// board is seen again). read_inputs returns kDegraded while invalid, kFault after the source
// failed (camera gone; message 9623).
// Health: one device (the source): samples = frames tracked, error_count = frames that could
// not be read or tracked, lost_count = board losses; overruns = late or dropped samples.
#pragma once

#include <memory>

#include "io/plugin.h"

namespace krcell::vision {

std::unique_ptr<io::Plugin> create_vision_plugin();

}  // namespace krcell::vision
