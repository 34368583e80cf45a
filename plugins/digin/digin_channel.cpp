#include "digin/digin_channel.h"

namespace krcell::plugins::digin {

std::int32_t interpret(std::uint32_t raw, int bits, bool is_signed) noexcept {
  const std::uint32_t mask = bits >= 32 ? 0xffffffffu : (1u << bits) - 1;
  raw &= mask;
  if (is_signed && bits < 32 && (raw >> (bits - 1)) & 1u) raw |= ~mask;
  return static_cast<std::int32_t>(raw);
}

void DiginChannel::reset() noexcept {
  phase_ = Phase::kIdle;
  t_ = io::RobotTime{0};
  valid_ = false;
  served_ = pending_ = 0;
}

void DiginChannel::sample(const io::IoImage& img) noexcept {
  const auto raw = static_cast<std::uint32_t>(img.in_bits(cfg_.first_in, cfg_.bits));
  bool all_valid = true;
  for (int i = cfg_.first_in; i < cfg_.first_in + cfg_.bits; ++i)
    all_valid = all_valid && img.in_valid(i);
  const std::int32_t v = interpret(raw, cfg_.bits, cfg_.is_signed);
  if (!all_valid) ++invalid_reads_;
  if (cfg_.strobe == 0) {
    if (v != value_ || all_valid != valid_) ++seq_;
  } else {
    ++seq_;
  }
  value_ = v;
  valid_ = all_valid;
}

bool DiginChannel::on_read(io::RobotTime now, io::InputExchange& io) noexcept {
  bool delivered = false;
  if (cfg_.strobe == 0) {
    sample(io.image());
    served_ = io.image().digin_requested(cfg_.digin);  // bits read after every request so far
    delivered = true;
  } else if (phase_ == Phase::kLatching && now >= t_ + cfg_.latch) {
    sample(io.image());
    served_ = pending_;
    delivered = true;
    phase_ = Phase::kReleasing;
    t_ = now;
  } else if (phase_ == Phase::kReleasing && now >= t_ + cfg_.release) {
    phase_ = Phase::kIdle;
  }
  io.set_digin(cfg_.digin, value_, valid_, seq_, served_);
  return delivered;
}

void DiginChannel::on_write(io::RobotTime now, io::OutputExchange& io) noexcept {
  if (cfg_.strobe == 0) return;
  if (phase_ == Phase::kIdle) {
    const std::uint32_t requested = io.image().digin_requested(cfg_.digin);
    if (!cfg_.on_request || requested != served_) {
      phase_ = Phase::kLatching;
      t_ = now;
      pending_ = requested;
    }
  }
  const bool active = phase_ == Phase::kLatching;
  io.drive_out(cfg_.strobe, active ? cfg_.level : !cfg_.level);
}

}  // namespace krcell::plugins::digin
