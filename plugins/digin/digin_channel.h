// One $DIGINn channel of the digin plugin: the strobe/latch state machine (manual 5.6).
//
// Cycle (robot time, across ticks, never sleeping):
//   IDLE --(write_outputs: strobe -> active level)--> LATCHING
//   LATCHING --(read_inputs, now >= strobe time + latch)--> read all bits in one go, deliver one
//              word (sequence + 1) --> RELEASING (write_outputs: strobe -> inactive level)
//   RELEASING --(read_inputs, now >= release time + release)--> IDLE
// The word is read from the image in a single read_inputs call after the device plugins have
// updated their inputs for the tick, so it never mixes bits of two latches. Without a strobe
// the bits are read every tick (no coherence guarantee; like a plain SIGNAL).
// Read requests: when the strobe is raised the channel notes the latest requested ticket
// (IoImage::digin_requested); the word delivered for that latch answers it (served), so a
// static read waits for a word latched after the read started.
#pragma once

#include <cstdint>

#include "io/exchange.h"

namespace krcell::plugins::digin {

struct ChannelConfig {
  int digin = 1;               ///< n of $DIGINn, 1..6
  int first_in = 1, bits = 1;  ///< SIGNAL $DIGINn $IN[first_in] TO $IN[first_in+bits-1], 1..32
  bool is_signed = false;      ///< $DIGINnCODE: #SIGNED (true) or #UNSIGNED
  int strobe = 0;              ///< $STROBEn output index, 0 = none
  bool level = true;           ///< $STROBEnLEV: TRUE = high pulse
  io::RobotTime latch{0};      ///< strobe active -> read (device latch + bus delay)
  io::RobotTime release{0};    ///< minimum strobe-inactive time between two reads
  /// false (`trigger: continuous`): latch back to back. true (`trigger: request`): start a
  /// latch only while a read request (IoImage::request_digin) is outstanding.
  bool on_request = false;
};

/// Interprets `bits` raw bits as $DIGINnCODE says (two's complement for #SIGNED).
std::int32_t interpret(std::uint32_t raw, int bits, bool is_signed) noexcept;

class DiginChannel {
 public:
  enum class Phase : std::uint8_t { kIdle, kLatching, kReleasing };

  DiginChannel() = default;
  explicit DiginChannel(const ChannelConfig& c) noexcept : cfg_(c) {}
  const ChannelConfig& config() const noexcept { return cfg_; }
  void reset() noexcept;

  /// Tick step 1. Returns true if a new word was delivered in this call.
  bool on_read(io::RobotTime now, io::InputExchange& io) noexcept;
  /// Tick step 6: drives the strobe.
  void on_write(io::RobotTime now, io::OutputExchange& io) noexcept;

  Phase phase() const noexcept { return phase_; }
  std::int32_t value() const noexcept { return value_; }
  bool valid() const noexcept { return valid_; }
  std::uint32_t sequence() const noexcept { return seq_; }
  /// Ticket answered by the current word (0: none yet).
  std::uint32_t served() const noexcept { return served_; }
  std::uint64_t invalid_reads() const noexcept { return invalid_reads_; }

 private:
  void sample(const io::IoImage& img) noexcept;
  ChannelConfig cfg_;
  Phase phase_ = Phase::kIdle;
  io::RobotTime t_{0};
  std::int32_t value_ = 0;
  bool valid_ = false;
  std::uint32_t seq_ = 0;
  std::uint32_t served_ = 0;   // ticket the delivered word answers
  std::uint32_t pending_ = 0;  // ticket noted when the strobe was raised
  std::uint64_t invalid_reads_ = 0;
};

}  // namespace krcell::plugins::digin
