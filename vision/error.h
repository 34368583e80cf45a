// Vision diagnostics: every error carries a number, a file, a line and a column.
//
// Numbers 9600..9699 belong to the vision plugin (see docs/vision.md for the table). For errors
// about an image the file is the image path and line/column are 0; for configuration errors the
// line and column come from the YAML parser (1-based).
#pragma once

#include <stdexcept>
#include <string>

namespace krcell::vision {

enum class VisionErrc : int {
  kImageUnreadable = 9601,      // image file missing or not decodable
  kImageEmpty = 9602,           // image decodes to zero pixels
  kCameraInvalid = 9603,        // camera calibration file missing or malformed
  kUnknownFamily = 9604,        // tag family name not known to apriltag
  kConfigInvalid = 9605,        // vision / board / limits configuration malformed
  kNoTags = 9606,               // no tag of the configured family found in an image
  kNoBoardTags = 9607,          // tags found, but none of the board's ids (or all rejected)
  kCalibrationRejected = 9608,  // result computed but outside the configured quality limits
  kPoseFailed = 9609,           // pose solver did not converge / degenerate geometry
  kHandEyeData = 9610,          // not enough or inconsistent hand-eye samples
  kPatternNotFound = 9611,      // camera calibration: too few images with the pattern
  kSequenceInvalid = 9612,      // tracking sequence folder / timestamps / video unreadable
  kImageSizeMismatch = 9613,    // image size differs from the camera calibration's size
  kUsage = 9614,                // command line usage error
  kConfigDatUnreadable = 9615,  // the cell's $CONFIG.DAT missing / unreadable / not configured
  kBaseDataInvalid = 9616,      // BASE_DATA not declared, index out of range, not persistable
  kBaseDataWriteFailed = 9617,  // the atomic write of $CONFIG.DAT failed (file unchanged)
  kCameraUnavailable = 9618,    // live camera device missing or cannot be opened / read
  kNoImageSource = 9619,        // calibration requested without images or a configured source
  kBusy = 9620,                 // a calibration is already running (CalibrationService)
  // 9621..9623: messages of the tracking plugin (board lost / found again / source failed)
  kKrlCallInvalid = 9624,  // VISION_CALIB_BASE called wrongly (arguments, poll without call)
};

/// Exception thrown at the edges (loading files, CLI). Hot paths return status values instead.
class VisionError : public std::runtime_error {
 public:
  VisionError(VisionErrc code, std::string file, int line, int column, std::string message);
  VisionError(VisionErrc code, std::string file, std::string message)
      : VisionError(code, std::move(file), 0, 0, std::move(message)) {}

  VisionErrc code() const { return code_; }
  int number() const { return static_cast<int>(code_); }
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  int column() const { return column_; }
  const std::string& message() const { return message_; }

 private:
  VisionErrc code_;
  std::string file_;
  int line_;
  int column_;
  std::string message_;
};

}  // namespace krcell::vision
