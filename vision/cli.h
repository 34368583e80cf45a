// Command-line entry points of the vision commands, wired into `krcell` by the cell program.
//
// Each function takes the arguments AFTER the subcommand name: argv[0] is the first argument
// (not a program name), argc may be 0. They print to stdout (reports) and stderr (diagnostics
// as `file:line:col: error NNNN: text`) and return the process exit status:
//   0 success, 1 error (unreadable input, bad config), 2 usage error,
//   3 ran but failed: no tags found / calibration rejected / hand-eye failed.
#pragma once

namespace krcell::vision {

/// krcell vision detect IMAGE... --camera FILE [--family tag36h11] [--size MM] [--format json]
int vision_detect_main(int argc, char** argv);
/// krcell camera calibrate IMAGES... --pattern checkerboard|charuco --cols N --rows N
///     --square MM [--marker MM] [--dictionary DICT_5X5_100] [--output FILE]
int camera_calibrate_main(int argc, char** argv);
/// krcell camera handeye --samples FILE [--output FILE]
int camera_handeye_main(int argc, char** argv);
/// krcell calibrate --config CELL --base N IMAGES... [--annotate FILE]
int calibrate_main(int argc, char** argv);
/// krcell vision track --config CELL (--sequence DIR | --video FILE | --camera DEV --frames N)
///     [--format csv|json]
int vision_track_main(int argc, char** argv);
/// krcell-vision render --out DIR: writes a synthetic demo set (camera file, cell config, board
/// images, a tracking sequence) with exact ground truth (driver and tests only).
int vision_render_main(int argc, char** argv);

}  // namespace krcell::vision
