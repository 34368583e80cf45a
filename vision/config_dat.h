// BASE_DATA[n] in a cell's $CONFIG.DAT: read the current FRAME, write a calibrated one.
//
// The write replaces only the initial value of the element line `BASE_DATA[n]={X ..,...}`:
// comments, folds, spacing, line endings and every other line stay byte for byte
// (vm::DatalistText). A missing element line is inserted after the nearest element line with a
// smaller index (or after the `DECL FRAME BASE_DATA[32]` declaration when there is none), with
// that line's indentation and line ending. The file is replaced with
// system::write_file_atomically(): a killed process leaves the old or the new complete file.
//
// Recognised forms (case-insensitive, leading blanks, `;` comments, LF or CRLF):
//   DECL FRAME BASE_DATA[32]            DECL GLOBAL FRAME BASE_DATA[32]     FRAME BASE_DATA[32]
//   BASE_DATA[3]={X 10.0,Y 0.0,Z 0.0,A 0.0,B 0.0,C 0.0} ; comment
// Refused with 9616: no declaration, an index outside the declared size, an initial value that
// continues on another line, an element line with a computed index (BASE_DATA[I]=...) for n.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "motion/frame.h"

namespace krcell::vision {

/// KRL text of a FRAME: {X 12.3456,Y -0.5,Z 0.0,A 15.0,B 0.0,C 180.0} (mm, deg; 4 decimals,
/// trailing zeros dropped; -0 written as 0.0).
std::string krl_frame_text(const motion::Frame& f);

/// Parses a FRAME aggregate `{X 1,Y 2,...}` (components in any order, missing ones 0).
/// Returns nothing if the text is not a FRAME aggregate.
std::optional<motion::Frame> parse_krl_frame(const std::string& text);

struct BaseDataWrite {
  std::filesystem::path file;
  int index = 0;
  int line = 0;           // 1-based line of the element in the new file
  bool inserted = false;  // the element line did not exist and was added
  bool changed = false;   // the file content changed (false: same text already there)
  std::string old_value;  // previous initial-value text ("" when inserted)
  std::string new_value;  // written text
};

/// Current value of BASE_DATA[n] (nothing if the element has no line). Throws VisionError 9615
/// (file missing/unreadable) or 9616 (not declared / index out of range / not a FRAME).
std::optional<motion::Frame> read_base_data(const std::filesystem::path& config_dat, int n);

/// Writes BASE_DATA[n] = f. Throws VisionError 9615 (unreadable), 9616 (not declared, index out
/// of range, value not persistable) or 9617 (the atomic write failed; the file is unchanged).
BaseDataWrite write_base_data(const std::filesystem::path& config_dat, int n,
                              const motion::Frame& f);

}  // namespace krcell::vision
