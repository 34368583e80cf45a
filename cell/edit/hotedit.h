// Point correction for HotEdit (manual 10.6.1), as a pure function on data-list text.
//
// The online part (only blocks the advance and main run have not reached, assign/undo, DDS
// commands) belongs to the running controller; it calls correct_point() on the text of the
// program's data list (the runtime's DatalistText holds it) and writes the result back the
// way data-list persistence does. Offline, `krcell edit shift` uses the same geometry.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "edit/errors.h"
#include "edit/geometry.h"

namespace krcell::edit {

/// HotEdit limits per coordinate (HOTEDIT.INI "Limits - Base/World"): |X|,|Y|,|Z| <= max_mm,
/// |A|,|B|,|C| <= max_deg. A correction beyond them is refused (ValueRange).
struct HotEditLimits {
  double max_mm = 0;   ///< mm; <= 0: no limit
  double max_deg = 0;  ///< degrees; <= 0: no limit
};

struct PointCorrection {
  std::string point;                       ///< data-list variable, e.g. "XP3" (any case)
  ShiftSystem system = ShiftSystem::Base;  ///< Base, World or Tcp (Joint is not offered)
  Frame offset;                            ///< X, Y, Z mm; A, B, C deg
  Frame base_in_world;                     ///< $BASE of the point (World corrections)
  std::optional<HotEditLimits> limits;
};

/// Returns the data-list text with only the value of `c.point` changed (its Cartesian
/// components; S and T stay). Throws EditError: PointNotFound, NotAPoint, BadPoint, ValueRange,
/// Unsupported (Joint). `dat_path` only names the file in diagnostics.
std::string correct_point(const std::string& dat_path, std::string_view dat_text,
                          const PointCorrection& c);

}  // namespace krcell::edit
