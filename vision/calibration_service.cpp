#include "vision/calibration_service.h"

#include <opencv2/core.hpp>

#include "vision/detector.h"
#include "vision/error.h"
#include "vision/json.h"
#include "vision/source.h"

namespace krcell::vision {

CalibrationService::CalibrationService(VisionConfig config) : config_(std::move(config)) {}

template <typename F>
CalibrationOutcome CalibrationService::guarded(int n, F&& f) {
  std::unique_lock<std::mutex> lock(busy_, std::try_to_lock);
  CalibrationOutcome o;
  o.base = n;
  if (!lock.owns_lock()) {
    o.status = static_cast<int>(VisionErrc::kBusy);
    o.message = VisionError(VisionErrc::kBusy, config_.file,
                            "a base calibration is already running; try again when it is done")
                    .what();
  } else {
    try {
      o = f();
    } catch (const VisionError& e) {
      o.status = e.number();
      o.message = e.what();
    } catch (const cv::Exception& e) {
      o.status = static_cast<int>(VisionErrc::kPoseFailed);
      o.message =
          VisionError(VisionErrc::kPoseFailed, e.file, e.line, 0, "OpenCV: " + e.msg).what();
    }
    o.base = n;
    if (o.report_json.empty()) {
      JsonWriter j;
      j.begin_object().field("base", n).field("status", o.status).field("message", o.message);
      j.field("persisted", false).end_object();
      o.report_json = j.str();
    }
  }
  if (on_result_) on_result_(o);
  return o;
}

CalibrationOutcome CalibrationService::calibrate_base(int n) {
  return guarded(n, [&] {
    auto src = open_source(config_.source, config_.camera);
    std::vector<cv::Mat> imgs;
    std::vector<std::string> names;
    cv::Mat img;
    double t = 0;
    while (static_cast<int>(imgs.size()) < config_.source.calibration_frames && src->next(img, t)) {
      imgs.push_back(img.clone());
      names.push_back(src->describe() + " t=" + std::to_string(t));
    }
    if (imgs.empty()) {
      throw VisionError(VisionErrc::kNoImageSource, src->describe(), "the source has no frames");
    }
    return run(n, imgs, names);
  });
}

CalibrationOutcome CalibrationService::calibrate_base(int n,
                                                      const std::vector<std::string>& images) {
  return guarded(n, [&] {
    if (images.empty()) {
      throw VisionError(VisionErrc::kNoImageSource, config_.file, "no images given");
    }
    std::vector<cv::Mat> imgs;
    for (const auto& p : images) imgs.push_back(load_grey_image(p));
    return run(n, imgs, images);
  });
}

CalibrationOutcome CalibrationService::calibrate_base(int n, const std::vector<cv::Mat>& images,
                                                      const std::vector<std::string>& names) {
  return guarded(n, [&] {
    if (images.empty()) {
      throw VisionError(VisionErrc::kNoImageSource, config_.file, "no images given");
    }
    return run(n, images, names);
  });
}

CalibrationOutcome CalibrationService::run(int n, const std::vector<cv::Mat>& images,
                                           const std::vector<std::string>& names) {
  const BaseConfig* bc = config_.find_base(n);
  if (!bc) {
    throw VisionError(VisionErrc::kConfigInvalid, config_.file,
                      "no 'bases' entry for base " + std::to_string(n));
  }
  if (!config_.has_placement) {
    throw VisionError(VisionErrc::kConfigInvalid, config_.file,
                      "vision: 'placement' (camera pose in $WORLD) is required for a base "
                      "calibration");
  }
  DetectorConfig dc = config_.detector;
  dc.family = bc->board.family;
  TagDetector det(dc);
  views_.clear();
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::string name = i < names.size() ? names[i] : "image " + std::to_string(i);
    const cv::Mat& img = images[i];
    if (img.empty()) throw VisionError(VisionErrc::kImageEmpty, name, "image has no pixels");
    const cv::Size cs = config_.camera.image_size;
    if (cs.area() > 0 && img.size() != cs) {
      throw VisionError(VisionErrc::kImageSizeMismatch, name,
                        "image is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                            ", camera calibration is for " + std::to_string(cs.width) + "x" +
                            std::to_string(cs.height));
    }
    views_.push_back({name, config_.T_world_cam, det.detect(img)});
  }
  last_image_ = images[0];

  CalibrationOutcome o;
  o.base = n;
  o.result = vision::calibrate_base(config_.camera, bc->board, views_, bc->limits);
  const std::string first = views_[0].name;
  if (!o.result.accepted) {
    o.status = static_cast<int>(o.result.error);
    o.message = VisionError(o.result.error, first,
                            "base " + std::to_string(n) + " " + o.result.reason + "; BASE_DATA[" +
                                std::to_string(n) + "] unchanged")
                    .what();
  } else if (persist_) {
    try {
      if (config_.config_dat.empty()) {
        throw VisionError(VisionErrc::kConfigDatUnreadable, config_.file,
                          "no $CONFIG.DAT to write: give the cell's `robot_dir` (top level) or "
                          "`vision.config_dat`");
      }
      o.write = write_base_data(config_.config_dat, n, o.result.frame);
      o.persisted = true;
    } catch (const VisionError& e) {
      o.status = e.number();
      o.message = e.what();
    }
  }
  o.report_json = base_result_to_json(o.result, n, [&](system::JsonWriter& j) {
    j.field("status", o.status);
    if (!o.message.empty()) j.field("message", o.message);
    j.field("persisted", o.persisted);
    if (!config_.config_dat.empty()) j.field("config_dat", config_.config_dat);
    if (o.write) {
      j.field("line", o.write->line).field("inserted", o.write->inserted);
      j.field("changed", o.write->changed);
      j.field("old_value", o.write->old_value).field("new_value", o.write->new_value);
    } else if (!persist_ && o.result.accepted) {
      j.field("not_persisted", std::string("persistence off (--no-persist)"));
    }
  });
  return o;
}

}  // namespace krcell::vision
