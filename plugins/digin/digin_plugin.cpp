#include "digin/digin_plugin.h"

#include <atomic>
#include <memory>
#include <vector>

#include "digin/digin_channel.h"
#include "io/errors.h"
#include "io/params.h"

namespace krcell::plugins::digin {

namespace {

using io::ParamError;
using io::ParamReader;
using io::RangeKind;
using io::Result;
using io::RobotTime;

RobotTime from_ms(double ms) {
  return std::chrono::duration_cast<RobotTime>(std::chrono::duration<double, std::milli>(ms));
}

class DiginPlugin final : public io::Plugin {
 public:
  io::PluginInfo info() const noexcept override {
    return {"digin", "1.0", io::PluginInfo::Role::kDerived};
  }

  Result configure(const io::PluginContext& ctx, const YAML::Node& params,
                   const io::Ownership& owns) override {
    if (state_ == io::LifecycleState::kActive) return Result::failure("", "configure while active");
    std::vector<DiginChannel> channels;
    try {
      ParamReader p(params);
      p.allow_keys(params, "", {"channels"});
      const auto list = p.list(params, "", "channels");
      if (list.empty())
        throw ParamError("channels", "at least one DIGIN channel is needed", params);
      for (const auto& [n, key] : list) {
        p.allow_keys(n, key,
                     {"digin", "inputs", "code", "strobe", "strobe_level", "latch_ms", "release_ms",
                      "trigger"});
        ChannelConfig c;
        c.digin = static_cast<int>(p.integer(n, key, "digin", std::nullopt, 1, io::kDiginChannels));
        if (!owns.owns_digin(c.digin))
          throw ParamError(ParamReader::join(key, "digin"),
                           "$DIGIN" + std::to_string(c.digin) +
                               " is not in owns.digin of this instance (owns: " + owns.describe() +
                               ")",
                           n["digin"]);
        const io::OwnedRange in = p.range(n, key, "inputs", RangeKind::kIn, ctx.io_size);
        if (in.count() > 32)
          throw ParamError(
              ParamReader::join(key, "inputs"),
              "a DIGIN signal has at most 32 inputs, not " + std::to_string(in.count()),
              n["inputs"]);
        c.first_in = in.first;
        c.bits = in.count();
        c.is_signed = p.choice(n, key, "code", {"unsigned", "signed"}, 0) == 1;
        c.strobe = static_cast<int>(p.integer(n, key, "strobe", 0, 0, io::kMaxIoBits));
        if (c.strobe != 0) {
          io::OwnedRange s;
          s.kind = RangeKind::kDriveOut;
          s.first = s.last = c.strobe;
          p.require_owned(s, owns, n, key, "strobe");
          for (const auto& other : channels)
            if (other.config().strobe == c.strobe)
              throw ParamError(
                  ParamReader::join(key, "strobe"),
                  "$OUT[" + std::to_string(c.strobe) + "] is already the strobe of $DIGIN" +
                      std::to_string(other.config().digin) + " (strobes may not share an output)",
                  n["strobe"]);
        }
        for (const auto& other : channels)
          if (other.config().digin == c.digin)
            throw ParamError(ParamReader::join(key, "digin"),
                             "$DIGIN" + std::to_string(c.digin) + " is configured twice",
                             n["digin"]);
        c.level = p.boolean(n, key, "strobe_level", true);
        const double cycle_ms = std::chrono::duration<double, std::milli>(ctx.cycle_time).count();
        c.latch = from_ms(p.number(n, key, "latch_ms", cycle_ms, 0.0, 10000.0));
        c.release = from_ms(p.number(n, key, "release_ms", 0.0, 0.0, 10000.0));
        c.on_request = p.choice(n, key, "trigger", {"continuous", "request"}, 0) == 1;
        if (c.on_request && c.strobe == 0)
          throw ParamError(ParamReader::join(key, "trigger"),
                           "'trigger: request' needs a strobe (without one the bits are read "
                           "every cycle)",
                           n["trigger"]);
        channels.emplace_back(c);
      }
    } catch (const ParamError& e) {
      return e.result();
    }
    channels_ = std::move(channels);
    was_valid_.assign(channels_.size(), true);
    instance_ = ctx.instance;
    sink_ = ctx.messages;
    state_ = io::LifecycleState::kInactive;
    return Result::success();
  }

  Result activate() override {
    if (state_ != io::LifecycleState::kInactive)
      return Result::failure("",
                             std::string("activate in state ") + io::lifecycle_state_name(state_));
    for (auto& c : channels_) c.reset();
    was_valid_.assign(channels_.size(), true);
    snap_ = std::make_unique<Snapshot[]>(channels_.size());
    cycles_ = 0;
    state_ = io::LifecycleState::kActive;
    return Result::success();
  }

  io::CycleStatus read_inputs(RobotTime now, io::InputExchange& io) noexcept override {
    cycles_.fetch_add(1, std::memory_order_relaxed);
    bool degraded = false;
    for (std::size_t i = 0; i < channels_.size(); ++i) {
      DiginChannel& c = channels_[i];
      if (!c.on_read(now, io)) continue;
      snap_[i].sequence.store(c.sequence(), std::memory_order_relaxed);
      snap_[i].valid.store(c.valid(), std::memory_order_relaxed);
      snap_[i].invalid_reads.store(c.invalid_reads(), std::memory_order_relaxed);
      if (c.valid() != was_valid_[i]) {
        was_valid_[i] = c.valid();
        report(now, c, c.valid());
      }
      degraded = degraded || !c.valid();
    }
    return degraded ? io::CycleStatus::kDegraded : io::CycleStatus::kOk;
  }

  io::CycleStatus write_outputs(RobotTime now, io::OutputExchange& io) noexcept override {
    for (auto& c : channels_) c.on_write(now, io);
    return io::CycleStatus::kOk;
  }

  Result deactivate() override {
    if (state_ != io::LifecycleState::kActive)
      return Result::failure("", "deactivate while not active");
    state_ = io::LifecycleState::kInactive;
    return Result::success();
  }

  void shutdown() noexcept override { state_ = io::LifecycleState::kFinalized; }

  io::PluginHealth health() const override {
    io::PluginHealth h;
    h.state = state_;
    h.cycles = cycles_.load(std::memory_order_relaxed);
    for (std::size_t i = 0; i < channels_.size(); ++i) {
      const DiginChannel& c = channels_[i];
      const std::uint32_t seq = snap_ ? snap_[i].sequence.load(std::memory_order_relaxed) : 0;
      const bool valid = snap_ && snap_[i].valid.load(std::memory_order_relaxed);
      io::DeviceHealth d;
      d.name = "$DIGIN" + std::to_string(c.config().digin);
      d.state = state_ != io::LifecycleState::kActive ? io::DeviceState::kUnknown
                : valid                               ? io::DeviceState::kOk
                                                      : io::DeviceState::kLost;
      d.samples = seq;
      d.error_count = snap_ ? snap_[i].invalid_reads.load(std::memory_order_relaxed) : 0;
      if (!valid && seq != 0) d.last_error = "input bits invalid";
      h.devices.push_back(d);
    }
    return h;
  }

 private:
  void report(RobotTime now, const DiginChannel& c, bool valid) noexcept {
    if (sink_ == nullptr) return;
    char dev[16] = "$DIGIN0";
    dev[6] = static_cast<char>('0' + c.config().digin);
    sink_->post(io::IoMessage::make(
        valid ? io::MessageKind::kDeviceRecovered : io::MessageKind::kDeviceLost,
        io::number(valid ? io::IoError::kDeviceRecovered : io::IoError::kDiginTimeout), now,
        instance_, dev,
        valid ? "DIGIN inputs valid again" : "DIGIN input bits invalid: word marked invalid"));
  }

  std::atomic<io::LifecycleState> state_{io::LifecycleState::kUnconfigured};
  std::vector<DiginChannel> channels_;
  std::vector<bool> was_valid_;
  std::string instance_;
  io::MessageSink* sink_ = nullptr;
  // Per-channel snapshot for health() (other threads): sequence, valid, invalid reads.
  struct Snapshot {
    std::atomic<std::uint32_t> sequence{0};
    std::atomic<bool> valid{false};
    std::atomic<std::uint64_t> invalid_reads{0};
  };
  std::unique_ptr<Snapshot[]> snap_;
  std::atomic<std::uint64_t> cycles_{0};
};

}  // namespace

std::unique_ptr<io::Plugin> create_digin_plugin() {
  return std::make_unique<DiginPlugin>();
}

}  // namespace krcell::plugins::digin
