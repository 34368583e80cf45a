#include "vision/plugin/vision_plugin.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "io/params.h"
#include "vision/calibration_service.h"
#include "vision/config.h"
#include "vision/config_dat.h"
#include "vision/error.h"
#include "vision/plugin/calib_function.h"
#include "vision/source.h"
#include "vision/tracker.h"

namespace krcell::vision {
namespace {

namespace fs = std::filesystem;
using io::ParamError;
using io::ParamReader;
using io::Result;
using io::RobotTime;

constexpr std::uint16_t kMsgBoardLost = 9621;
constexpr std::uint16_t kMsgBoardFound = 9622;
constexpr std::uint16_t kMsgSourceFailed = 9623;
constexpr std::uint16_t kMsgCalibrated = 9625;

double seconds(RobotTime t) {
  return std::chrono::duration<double>(t).count();
}
double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// A node that tests false, like a missing key (a default-constructed YAML::Node is a defined
/// null node, which tests true).
YAML::Node absent() {
  return YAML::Node(YAML::NodeType::Undefined);
}

/// One tracked frame as handed from the tracking thread to the tick.
struct Sample {
  double t_capture = 0;  // recorded: s since the first frame; live: steady-clock s
  bool valid = false;
  bool has_velocity = false;
  std::array<double, 3> offset{};    // mm, reference base frame
  std::array<double, 3> velocity{};  // mm/s
};

struct Settings {
  VisionConfig vision;
  SourceConfig source;
  TrackerConfig tracker;
  std::array<int, 3> channel{0, 0, 0};  // $ANIN per x, y, z; 0 = not mapped
  double latency_s = 0;
  bool compensate = true;
  double max_predict_s = 0.1;
  double stale_s = 0.2;
  bool preload = true;
  std::size_t buffer_frames = 256;
  std::string device_name;
  int reference_base = 0;     // > 0: the reference is BASE_DATA[reference_base] of config_dat
  bool tracking = true;       // channels mapped: track the board and drive $ANIN
  bool krl_functions = true;  // offer VISION_CALIB_BASE(n)
};

/// What VISION_CALIB_BASE's outcome messages need; shared with the function object, which the
/// program may hold longer than the plugin keeps its message sink.
struct Notifier {
  std::mutex mutex;
  io::MessageSink* sink = nullptr;  // null after shutdown()
  std::string instance, device;
  std::atomic<std::int64_t> now_ns{0};  // robot time of the latest read_inputs()

  void post(const CalibrationOutcome& o) {
    std::string text;
    io::MessageKind kind = io::MessageKind::kWarning;
    std::uint16_t number = static_cast<std::uint16_t>(o.status);
    if (o.ok()) {
      kind = io::MessageKind::kInfo;
      number = kMsgCalibrated;
      char buf[96];
      std::snprintf(buf, sizeof buf, " calibrated: RMS %.2f px, %d tag(s)", o.result.rms_px,
                    o.result.tags_used);
      text = "BASE_DATA[" + std::to_string(o.base) + "]" + buf;
    } else {
      // "file:line:col: error NNNN: text" -> the text (the window shows the number).
      text = o.message;
      const std::size_t at = text.find(": error ");
      if (at != std::string::npos) {
        const std::size_t colon = text.find(": ", at + 8);
        if (colon != std::string::npos) text = text.substr(colon + 2);
      }
      text = "VISION_CALIB_BASE(" + std::to_string(o.base) + "): " + text;
    }
    std::lock_guard<std::mutex> g(mutex);
    if (!sink) return;
    sink->post(io::IoMessage::make(kind, number, RobotTime(now_ns.load(std::memory_order_relaxed)),
                                   instance, device, text));
  }
};

class VisionPlugin final : public io::Plugin {
 public:
  ~VisionPlugin() override {
    stop_worker();
    if (notifier_) {
      std::lock_guard<std::mutex> g(notifier_->mutex);
      notifier_->sink = nullptr;
    }
  }

  io::PluginInfo info() const noexcept override {
    return {"vision", "1.0", io::PluginInfo::Role::kDevice};
  }

  Result configure(const io::PluginContext& ctx, const YAML::Node& params,
                   const io::Ownership& owns) override {
    if (state_ == io::LifecycleState::kActive) {
      return Result::failure("", "configure while active");
    }
    Settings s;
    try {
      ParamReader p(params);
      p.allow_keys(params, "",
                   {"vision", "source", "base", "reference", "channels", "full_scale_mm",
                    "latency_ms", "compensate", "max_predict_ms", "max_gap_s", "stale_ms",
                    "preload", "buffer_frames", "krl_functions"});
      s.tracking = params.IsMap() && params["channels"];
      s.krl_functions = p.boolean(params, "", "krl_functions", true);
      if (!s.tracking) {
        // Calibration only (VISION_CALIB_BASE): the tracking parameters have no meaning.
        for (const char* k :
             {"base", "reference", "full_scale_mm", "latency_ms", "compensate", "max_predict_ms",
              "max_gap_s", "stale_ms", "preload", "buffer_frames"}) {
          if (params[k]) {
            throw ParamError(k,
                             std::string("tracking parameter '") + k +
                                 "' without 'channels' (map the offsets to $ANIN channels: "
                                 "{x: 10, y: 11, z: 12}, or drop it for a calibration-only "
                                 "instance)",
                             params[k]);
          }
        }
        if (!s.krl_functions) {
          throw ParamError("channels",
                           "nothing to do: no 'channels' (tracking) and krl_functions: false",
                           params);
        }
      }
      cycle_ = ctx.cycle_time;
      load_vision(ctx, params, s);
      const VisionConfig& v = s.vision;
      s.source = v.source;
      if (params.IsMap() && params["source"]) {
        // Same keys as vision.source. (Never assign params nodes into nodes made here: yaml-cpp
        // would merge their memory with code of this shared object, which the host unloads.)
        try {
          s.source = source_from_yaml(params["source"], ctx.config_file, ctx.config_dir.string());
        } catch (const VisionError& e) {
          throw ParamError("source", e.message(), params["source"]);
        }
      }
      if (s.source.kind == SourceConfig::Kind::kNone) {
        throw ParamError("source",
                         "no image source: give params.source or vision.source "
                         "({sequence: DIR} | {video: FILE} | {camera: /dev/videoN})",
                         params);
      }
      if (s.tracking) configure_tracking(p, params, ctx, owns, s);
      // Open the source now: a missing camera or folder is a configuration error.
      try {
        source_ = open_source(s.source, v.camera);
      } catch (const VisionError& e) {
        throw ParamError("source", e.what(),
                         params.IsMap() && params["source"] ? params["source"] : params);
      }
      s.device_name = source_->describe();
      if (!s.tracking) source_.reset();  // the calibration opens its own
    } catch (const ParamError& e) {
      return e.result();
    } catch (const YAML::Exception& e) {
      return Result::failure("", std::string("YAML: ") + e.what());
    }
    settings_ = std::move(s);
    messages_ = ctx.messages;
    instance_ = ctx.instance;
    source_used_ = false;
    make_krl_functions();
    state_ = io::LifecycleState::kInactive;
    return Result::success();
  }

  std::vector<std::shared_ptr<vm::HostFunction>> krl_functions() override {
    if (!calib_) return {};
    return {calib_};
  }

  Result activate() override {
    if (state_ != io::LifecycleState::kInactive) return Result::failure("", "not configured");
    cycles_.store(0);
    if (!settings_.tracking) {
      // Calibration only: nothing runs between calls of VISION_CALIB_BASE.
      state_ = io::LifecycleState::kActive;
      return Result::success();
    }
    try {
      if (source_used_ || !source_)
        source_ = open_source(settings_.source, settings_.vision.camera);
    } catch (const VisionError& e) {
      return Result::failure("source", e.what());
    }
    source_used_ = true;
    if (settings_.reference_base > 0) {
      try {
        const auto f = read_base_data(settings_.vision.config_dat, settings_.reference_base);
        if (!f) {
          return Result::failure("reference",
                                 "BASE_DATA[" + std::to_string(settings_.reference_base) +
                                     "] has no value in " + settings_.vision.config_dat);
        }
        settings_.tracker.T_world_ref = motion::to_isometry(*f);
      } catch (const VisionError& e) {
        return Result::failure("reference", e.what());
      }
    }
    // Reset the exchange state.
    const std::size_t cap = settings_.preload ? 0 : settings_.buffer_frames;
    ring_.assign(cap, Sample{});
    cap_ = cap;
    head_.store(0, std::memory_order_relaxed);
    tail_ = 0;
    have_current_ = false;
    anchored_ = false;
    was_valid_ = false;
    ever_valid_ = false;
    fault_posted_ = false;
    stop_.store(false);
    done_.store(false);
    failed_.store(false);
    cycles_.store(0);
    worker_ = std::thread([this] { run_worker(); });
    if (settings_.preload) {
      std::unique_lock<std::mutex> lk(done_mutex_);
      done_cv_.wait(lk, [this] { return done_.load(); });
      if (failed_.load()) {
        stop_worker();
        std::lock_guard<std::mutex> g(health_mutex_);
        return Result::failure("source", last_error_);
      }
      cap_ = ring_.size();
      head_.store(ring_.size(), std::memory_order_release);
    }
    state_ = io::LifecycleState::kActive;
    return Result::success();
  }

  io::CycleStatus read_inputs(RobotTime now, io::InputExchange& io) noexcept override {
    cycles_.fetch_add(1, std::memory_order_relaxed);
    if (notifier_) notifier_->now_ns.store(now.count(), std::memory_order_relaxed);
    if (!settings_.tracking) return io::CycleStatus::kOk;
    const bool live = source_ && source_->live();
    double t_now;  // in the samples' time domain
    if (live) {
      t_now = steady_seconds();
    } else {
      if (!anchored_) {
        anchor_ = now;
        anchored_ = true;
      }
      t_now = seconds(now - anchor_);
    }
    const std::size_t head = head_.load(std::memory_order_acquire);
    while (tail_ < head) {
      const Sample& s = ring_[cap_ ? tail_ % cap_ : tail_];
      const double visible = live ? s.t_capture : s.t_capture + settings_.latency_s;
      if (!live && visible > t_now + 1e-9) break;
      if (!live && anchored_ && t_now - visible >= seconds(cycle_) && !settings_.preload) {
        overruns_.fetch_add(1, std::memory_order_relaxed);  // arrived after it was due
      }
      current_ = s;
      have_current_ = true;
      ++tail_;
      tail_pub_.store(tail_, std::memory_order_release);
    }
    const double age = have_current_ ? t_now - current_.t_capture : 0;
    const bool valid = have_current_ && current_.valid && age <= settings_.stale_s;
    for (int k = 0; k < 3; ++k) {
      const int ch = settings_.channel[k];
      if (!ch) continue;
      double mm = 0;
      if (valid) {
        mm = current_.offset[k];
        if (settings_.compensate && current_.has_velocity) {
          mm += current_.velocity[k] * std::clamp(age, 0.0, settings_.max_predict_s);
        }
      }
      const double a = std::clamp(mm / settings_.tracker.full_scale_mm, -1.0, 1.0);
      io.set_anin(ch, static_cast<float>(a));
      io.set_anin_valid(ch, valid);
    }
    if (was_valid_ && !valid) {
      lost_.fetch_add(1, std::memory_order_relaxed);
      post(io::MessageKind::kDeviceLost, kMsgBoardLost, now, "board lost: offsets invalid");
    } else if (!was_valid_ && valid && ever_valid_) {
      post(io::MessageKind::kDeviceRecovered, kMsgBoardFound, now, "board found again");
    }
    ever_valid_ = ever_valid_ || valid;
    was_valid_ = valid;
    device_state_.store(
        static_cast<std::uint8_t>(
            valid ? io::DeviceState::kOk
                  : (ever_valid_ ? io::DeviceState::kLost : io::DeviceState::kUnknown)),
        std::memory_order_relaxed);
    if (failed_.load(std::memory_order_acquire) && tail_ >= head) {
      if (!fault_posted_) {
        post(io::MessageKind::kError, kMsgSourceFailed, now, "image source failed");
        fault_posted_ = true;
      }
      return io::CycleStatus::kFault;
    }
    return valid ? io::CycleStatus::kOk : io::CycleStatus::kDegraded;
  }

  io::CycleStatus write_outputs(RobotTime, io::OutputExchange&) noexcept override {
    return io::CycleStatus::kOk;  // no outputs
  }

  Result deactivate() override {
    stop_worker();
    state_ = io::LifecycleState::kInactive;
    return Result::success();
  }

  void shutdown() noexcept override {
    stop_worker();
    if (notifier_) {
      std::lock_guard<std::mutex> g(notifier_->mutex);
      notifier_->sink = nullptr;  // a program may still hold VISION_CALIB_BASE
    }
    source_.reset();
    state_ = io::LifecycleState::kFinalized;
  }

  io::PluginHealth health() const override {
    io::PluginHealth h;
    h.state = state_;
    h.cycles = cycles_.load(std::memory_order_relaxed);
    h.overruns = overruns_.load(std::memory_order_relaxed);
    io::DeviceHealth d;
    d.name = settings_.device_name;
    d.state = static_cast<io::DeviceState>(device_state_.load(std::memory_order_relaxed));
    d.samples = samples_.load(std::memory_order_relaxed);
    d.error_count = frame_errors_.load(std::memory_order_relaxed);
    d.lost_count = lost_.load(std::memory_order_relaxed);
    {
      std::lock_guard<std::mutex> g(health_mutex_);
      d.last_error = last_error_;
      h.last_error = failed_.load() ? last_error_ : std::string();
    }
    h.error_count = failed_.load() ? 1 : 0;
    h.devices.push_back(std::move(d));
    return h;
  }

 private:
  void configure_tracking(const ParamReader& p, const YAML::Node& params,
                          const io::PluginContext& ctx, const io::Ownership& owns, Settings& s) {
    const VisionConfig& v = s.vision;
    const int base = static_cast<int>(p.integer(
        params, "", "base",
        v.tracking.base > 0 ? std::optional<long long>(v.tracking.base) : std::nullopt, 1, 32));
    const BaseConfig* bc = v.find_base(base);
    if (!bc) {
      throw ParamError(
          "base", "vision config has no 'bases' entry (board) for base " + std::to_string(base),
          params.IsMap() ? params["base"] : params);
    }
    s.tracker.board = bc->board;
    s.tracker.limits = bc->limits;
    s.tracker.T_world_cam = v.T_world_cam;
    s.tracker.full_scale_mm =
        p.number(params, "", "full_scale_mm", v.tracking.full_scale_mm, 1e-6, 1e6);
    s.tracker.max_gap_s = p.number(params, "", "max_gap_s", v.tracking.max_gap_s, 0.0, 3600.0);
    s.tracker.latency_ms = 0;  // prediction is done per tick here
    read_reference(p, params, base, s);
    s.latency_s = p.number(params, "", "latency_ms", v.tracking.latency_ms, 0.0, 10000.0) / 1e3;
    s.compensate = p.boolean(params, "", "compensate", true);
    s.max_predict_s = p.number(params, "", "max_predict_ms", 100.0, 0.0, 10000.0) / 1e3;
    s.stale_s = p.number(params, "", "stale_ms", 200.0, 1.0, 600000.0) / 1e3;
    const bool live = s.source.kind == SourceConfig::Kind::kCamera;
    s.preload = p.boolean(params, "", "preload", !live);
    if (live && s.preload) {
      throw ParamError("preload", "a live camera cannot be preloaded", params["preload"]);
    }
    s.buffer_frames =
        static_cast<std::size_t>(p.integer(params, "", "buffer_frames", 256, 2, 1 << 20));
    read_channels(p, params, ctx, owns, s);
  }

  /// VISION_CALIB_BASE(n) on a CalibrationService over this instance's vision config and
  /// image source (persistence off: the controller writes BASE_DATA[n]).
  void make_krl_functions() {
    if (notifier_) {
      std::lock_guard<std::mutex> g(notifier_->mutex);
      notifier_->sink = nullptr;  // the previous configuration's function keeps its own
    }
    calib_.reset();
    notifier_.reset();
    if (!settings_.krl_functions) return;
    notifier_ = std::make_shared<Notifier>();
    notifier_->sink = messages_;
    notifier_->instance = instance_;
    notifier_->device = settings_.device_name;
    VisionConfig vc = settings_.vision;
    vc.source = settings_.source;
    auto svc = std::make_shared<CalibrationService>(std::move(vc));
    std::shared_ptr<Notifier> n = notifier_;
    calib_ = std::make_shared<CalibBaseFunction>(std::move(svc),
                                                 [n](const CalibrationOutcome& o) { n->post(o); });
  }

  void load_vision(const io::PluginContext& ctx, const YAML::Node& params, Settings& s) {
    const YAML::Node vn = params.IsMap() ? params["vision"] : absent();
    try {
      if (vn && vn.IsScalar()) {
        fs::path f = vn.as<std::string>();
        if (f.is_relative()) f = ctx.config_dir / f;
        s.vision = VisionConfig::load(f.string());
      } else if (vn && vn.IsMap()) {
        s.vision = VisionConfig::from_section(vn, ctx.config_file, ctx.config_dir.string(), "");
      } else if (vn) {
        throw ParamError("vision", "a vision config file name or a map", vn);
      } else {
        fs::path f = ctx.config_file;
        if (!fs::exists(f)) f = ctx.config_dir / f.filename();
        if (ctx.config_file.empty() || !fs::exists(f)) {
          throw ParamError("vision",
                           "no vision config: give params.vision (file or map), or a `vision:` "
                           "section in the cell file",
                           params);
        }
        s.vision = VisionConfig::load(f.string());
      }
    } catch (const VisionError& e) {
      throw ParamError("vision", e.what(), vn ? vn : params);
    }
  }

  void read_reference(const ParamReader& p, const YAML::Node& params, int base, Settings& s) {
    const YAML::Node r = params.IsMap() ? params["reference"] : absent();
    const std::string kind = !r ? "base_data" : (r.IsScalar() ? r.as<std::string>() : "frame");
    if (kind == "first_frame") {
      s.tracker.reference_from_first = true;
    } else if (kind == "frame") {
      try {
        s.tracker.T_world_ref = motion::to_isometry(frame_from_yaml(r, s.vision.file));
      } catch (const VisionError& e) {
        throw ParamError("reference", e.message(), r);
      }
    } else if (kind == "base_data") {
      if (s.vision.config_dat.empty()) {
        throw ParamError("reference",
                         "reference base_data needs the cell's $CONFIG.DAT (robot_dir or "
                         "vision.config_dat); or use first_frame or a FRAME",
                         r ? r : params);
      }
      try {
        const auto f = read_base_data(s.vision.config_dat, base);
        if (!f) {
          throw ParamError("reference",
                           "BASE_DATA[" + std::to_string(base) + "] has no value in " +
                               s.vision.config_dat + " (calibrate it first)",
                           r ? r : params);
        }
        s.tracker.T_world_ref = motion::to_isometry(*f);
        s.reference_base = base;  // read again at every activate(): a recalibration counts
      } catch (const VisionError& e) {
        throw ParamError("reference", e.what(), r ? r : params);
      }
    } else {
      throw ParamError("reference", "base_data, first_frame or a FRAME {x,y,z,a,b,c}", r);
    }
    (void)p;
  }

  void read_channels(const ParamReader& p, const YAML::Node& params, const io::PluginContext& ctx,
                     const io::Ownership& owns, Settings& s) {
    const YAML::Node c = params.IsMap() ? params["channels"] : absent();
    if (!c || !c.IsMap()) {
      throw ParamError("channels", "map the offsets to $ANIN channels: {x: 10, y: 11, z: 12}",
                       c ? c : params);
    }
    p.allow_keys(c, "channels", {"x", "y", "z"});
    const char* names[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      if (!c[names[k]]) continue;
      const io::OwnedRange r = p.range(c, "channels", names[k], io::RangeKind::kAnin, ctx.io_size);
      if (r.count() != 1) {
        throw ParamError(ParamReader::join("channels", names[k]), "one channel", c[names[k]]);
      }
      p.require_owned(r, owns, c, "channels", names[k]);
      for (int j = 0; j < k; ++j) {
        if (s.channel[j] == r.first) {
          throw ParamError(ParamReader::join("channels", names[k]),
                           "$ANIN[" + std::to_string(r.first) + "] mapped twice", c[names[k]]);
        }
      }
      s.channel[k] = r.first;
    }
    if (!s.channel[0] && !s.channel[1] && !s.channel[2]) {
      throw ParamError("channels", "no channel mapped", c);
    }
    cycle_ = ctx.cycle_time;
  }

  void set_error(const std::string& e) {
    std::lock_guard<std::mutex> g(health_mutex_);
    last_error_ = e;
  }

  void push(const Sample& s) {
    if (settings_.preload) {
      ring_.push_back(s);  // no consumer yet: activate() waits until done
      return;
    }
    const bool live = source_->live();
    for (;;) {
      const std::size_t head = head_.load(std::memory_order_relaxed);
      if (head - tail_pub_.load(std::memory_order_acquire) < cap_) {
        ring_[head % cap_] = s;
        head_.store(head + 1, std::memory_order_release);
        return;
      }
      if (live || stop_.load()) {
        overruns_.fetch_add(1, std::memory_order_relaxed);  // dropped: the tick is not reading
        return;
      }
      // Recording ahead of robot time: wait on this thread until the tick has consumed some.
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }

  void run_worker() {
    try {
      Tracker tracker(settings_.vision.camera, detector_config(), settings_.tracker);
      const cv::Size size = settings_.vision.camera.image_size;
      std::optional<std::pair<double, std::array<double, 3>>> last;
      bool first = true;
      double t0 = 0;
      while (!stop_.load()) {
        cv::Mat img;
        double t = 0;
        bool got = false;
        std::string frame_error;
        try {
          got = source_->next(img, t);
        } catch (const VisionError& e) {
          if (source_->live() || e.code() == VisionErrc::kSequenceInvalid) throw;
          frame_error = e.what();  // one unreadable frame of a recording
          got = true;
        }
        if (!got) break;
        if (first) {
          t0 = source_->live() ? 0 : t;
          first = false;
        }
        Sample s;
        s.t_capture = t - t0;
        if (frame_error.empty() && size.area() > 0 && img.size() != size) {
          frame_error = source_->describe() + ": frame is " + std::to_string(img.cols) + "x" +
                        std::to_string(img.rows) + ", camera calibration " +
                        std::to_string(size.width) + "x" + std::to_string(size.height);
        }
        if (!frame_error.empty()) {
          frame_errors_.fetch_add(1, std::memory_order_relaxed);
          set_error(frame_error);
        } else {
          const TrackSample ts = tracker.update(img, t);
          s.valid = ts.valid;
          for (int k = 0; k < 3; ++k) s.offset[k] = ts.offset_mm[k];
          if (s.valid) {
            if (last && t > last->first && t - last->first <= settings_.tracker.max_gap_s) {
              for (int k = 0; k < 3; ++k) {
                s.velocity[k] = (s.offset[k] - last->second[k]) / (t - last->first);
              }
              s.has_velocity = true;
            }
            last = std::make_pair(t, s.offset);
          }
        }
        samples_.fetch_add(1, std::memory_order_relaxed);
        push(s);
      }
    } catch (const VisionError& e) {
      set_error(e.what());
      failed_.store(true, std::memory_order_release);
    } catch (const cv::Exception& e) {
      set_error(std::string("OpenCV: ") + e.what());
      failed_.store(true, std::memory_order_release);
    }
    {
      std::lock_guard<std::mutex> lk(done_mutex_);
      done_.store(true);
    }
    done_cv_.notify_all();
  }

  DetectorConfig detector_config() const {
    DetectorConfig dc = settings_.vision.detector;
    dc.family = settings_.tracker.board.family;
    return dc;
  }

  void stop_worker() noexcept {
    stop_.store(true);
    if (worker_.joinable()) worker_.join();
  }

  void post(io::MessageKind kind, std::uint16_t number, RobotTime now, const char* text) noexcept {
    if (messages_) {
      messages_->post(
          io::IoMessage::make(kind, number, now, instance_, settings_.device_name, text));
    }
  }

  Settings settings_;
  std::shared_ptr<Notifier> notifier_;
  std::shared_ptr<CalibBaseFunction> calib_;
  std::atomic<io::LifecycleState> state_{io::LifecycleState::kUnconfigured};
  io::MessageSink* messages_ = nullptr;
  std::string instance_;
  RobotTime cycle_{std::chrono::milliseconds(12)};
  std::unique_ptr<FrameSource> source_;
  bool source_used_ = false;

  // Tracking thread -> tick: single-producer single-consumer ring (preload: a filled vector).
  std::vector<Sample> ring_;
  std::size_t cap_ = 0;
  std::atomic<std::size_t> head_{0};      // written by the tracking thread
  std::atomic<std::size_t> tail_pub_{0};  // tail as seen by the tracking thread
  std::size_t tail_ = 0;                  // tick thread only
  std::thread worker_;
  std::atomic<bool> stop_{false}, done_{false}, failed_{false};
  std::mutex done_mutex_;
  std::condition_variable done_cv_;

  // Tick-thread state.
  Sample current_;
  bool have_current_ = false;
  bool anchored_ = false;
  RobotTime anchor_{0};
  bool was_valid_ = false, ever_valid_ = false, fault_posted_ = false;

  // Health (read from any thread).
  std::atomic<std::uint64_t> cycles_{0}, samples_{0}, frame_errors_{0}, lost_{0}, overruns_{0};
  std::atomic<std::uint8_t> device_state_{static_cast<std::uint8_t>(io::DeviceState::kUnknown)};
  mutable std::mutex health_mutex_;
  std::string last_error_;
};

}  // namespace

std::unique_ptr<io::Plugin> create_vision_plugin() {
  return std::make_unique<VisionPlugin>();
}

}  // namespace krcell::vision
