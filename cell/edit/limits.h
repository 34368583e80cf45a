// Software limit switches from recorded axis ranges (manual 10.7.3, "Setting the software limit
// switches"), offline part.
//
// The controller records the minimum and maximum of each axis while programs run and writes an
// axis recording file (format below, written by format_recording()). `krcell edit limits set`
// reads it and sets $SOFTN_END[i] = min - buffer and $SOFTP_END[i] = max + buffer (buffer 5 deg,
// as the manual says) in a $MACHINE.DAT-like file, never wider than the limits it had before.
// The values it replaces are saved in a backup file beside it (`<machine file>.krcell-limits`);
// `limits reset` writes them back and removes the backup.
//
// Axis recording file (text, one item per line, '#' starts a comment):
//   krcell-axis-recording 1          format name and version (first non-comment line)
//   robot kr6-2                      optional: the robot model
//   samples 12345                    optional: number of IPO cycles recorded
//   A1 -35.25 80.5                   axis name, minimum, maximum (deg; mm for linear axes)
//   ...                              A1..A6, E1..E6 ($SOFTN_END index 1..12), each at most once
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "edit/errors.h"

namespace krcell::edit {

class Report;

constexpr int kLimitAxes = 12;  ///< A1..A6, E1..E6

struct AxisRecording {
  struct Range {
    bool set = false;
    double min = 0, max = 0;  ///< deg (mm for linear axes)
  };
  std::string robot;
  long long samples = 0;
  std::array<Range, kLimitAxes> axes;

  /// Adds one sample of `n` axis values (the controller side: call once per IPO cycle).
  void add_sample(const double* values, int n);
};

/// Reads a recording; throws EditError BadRecording with the line.
AxisRecording parse_recording(const std::string& path, std::string_view text);
/// The file text of a recording.
std::string format_recording(const AxisRecording& r);

struct LimitsResult {
  std::string machine_text;  ///< the new machine data file
  std::string backup_text;   ///< the new backup file; empty: remove it
};

/// Sets the limits of the axes in `axes` (1-based; empty: every recorded axis).
/// `backup_text` is the existing backup (empty if none): values saved there are the originals.
LimitsResult set_limits(const std::string& machine_path, std::string_view machine_text,
                        std::string_view backup_text, const AxisRecording& rec,
                        const std::vector<int>& axes, double buffer_deg, Report& rep);

/// Restores the saved limits of `axes` (empty: all saved ones). Throws NoLimitBackup.
LimitsResult reset_limits(const std::string& machine_path, std::string_view machine_text,
                          std::string_view backup_text, const std::vector<int>& axes, Report& rep);

/// Backup file path of a machine data file.
std::string limits_backup_path(const std::string& machine_path);

}  // namespace krcell::edit
