// The controller's I/O image: $IN/$OUT, $ANIN/$ANOUT, $DIGIN1..6, validity and change detection.
//
// Contract
// --------
// * One IoImage lives in the controller. Only the controller tick thread touches it; plugins see
//   it exclusively through InputExchange/OutputExchange (io/exchange.h) during the tick's step 1
//   (read_inputs) and step 6 (write_outputs). No locking, no allocation: fixed-size storage.
// * Indices are KRL indices, 1-based: $IN[1..in_count()], $OUT[1..out_count()],
//   $ANIN/$ANOUT[1..32], $DIGIN1..6 -> digin(1..6). Accessors take a precondition on the index
//   (check with in_index_ok() etc. where the index comes from a program); out-of-range indices
//   are ignored by setters and read as FALSE/0.0 by getters, never UB.
// * Size follows $SET_IO_SIZE: 1024, 2048 or 4096 inputs/outputs. $IN[1025] is always TRUE and
//   $IN[1026] always FALSE (manual 5.1, "dummy" inputs for machine data). With 1024 they extend
//   the input range (in_count() == 1026); with 2048/4096 they stay reserved inside it. No plugin
//   may own them, nothing can change them, and they are always valid.
// * Analog values are REAL (binary32) normalised to -1.0..+1.0 (KRL convention: +-10 V == +-1.0).
//   Setters clamp; NaN is stored as 0.0 and marks the channel invalid.
// * Validity: each input bit / analog input channel / DIGIN word has a valid flag, set by the
//   owning plugin for its ranges (a lost device marks its inputs invalid). Invalid inputs keep
//   their last value (a program reading them gets that value; the controller decides whether to
//   stop). Output validity (out_valid) means "this output reaches its device"; while FALSE the
//   owning plugin is handed the configured safe state instead of the image value.
//   Unowned inputs read FALSE/0.0 and are invalid.
// * Change detection: the host calls begin_input_cycle() before step 1 and end_input_cycle()
//   after it. Between end_input_cycle() calls, in_changed()/in_rose()/in_fell() and
//   anin_changed() report what changed during the last step 1, in O(1); changed_in_words()
//   gives a summary mask of which 64-bit words changed, so a scan of all 4096 bits costs one
//   64-bit test when nothing changed.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "io/bits.h"

namespace krcell::io {

inline constexpr int kMaxIoBits = 4096;      ///< largest $SET_IO_SIZE
inline constexpr int kAnalogChannels = 32;   ///< $ANIN[1..32], $ANOUT[1..32]
inline constexpr int kDiginChannels = 6;     ///< $DIGIN1..$DIGIN6
inline constexpr int kInAlwaysTrue = 1025;   ///< $IN[1025] is always TRUE
inline constexpr int kInAlwaysFalse = 1026;  ///< $IN[1026] is always FALSE

using IoBits = BitArray<kMaxIoBits>;

/// Number of $IN/$OUT per $SET_IO_SIZE.
enum class IoSize : int { k1024 = 1024, k2048 = 2048, k4096 = 4096 };

/// Maps a bit count (1024/2048/4096) or the $SET_IO_SIZE code (1, 2, 4) to IoSize.
std::optional<IoSize> io_size_from_int(int v) noexcept;

/// One $DIGINn value as delivered by a digin plugin.
struct DiginWord {
  std::int32_t value = 0;  ///< already sign-interpreted (#SIGNED/#UNSIGNED)
  bool valid = false;
  std::uint32_t sequence = 0;  ///< increments with each new coherent latch
};

class IoImage {
 public:
  explicit IoImage(IoSize size = IoSize::k1024) noexcept { reset(size); }

  /// Clears everything (all FALSE/0.0/invalid), then applies the constant inputs.
  void reset(IoSize size) noexcept;

  IoSize size() const noexcept { return size_; }
  int in_count() const noexcept;  ///< highest valid $IN index (1026 for 1024, else 2048/4096)
  int out_count() const noexcept { return static_cast<int>(size_); }
  bool in_index_ok(int i) const noexcept { return i >= 1 && i <= in_count(); }
  bool out_index_ok(int i) const noexcept { return i >= 1 && i <= out_count(); }
  static constexpr bool analog_index_ok(int ch) noexcept {
    return ch >= 1 && ch <= kAnalogChannels;
  }
  static constexpr bool digin_index_ok(int ch) noexcept { return ch >= 1 && ch <= kDiginChannels; }
  static constexpr bool is_constant_input(int i) noexcept {
    return i == kInAlwaysTrue || i == kInAlwaysFalse;
  }

  // ---- reads (any step of the tick) ---------------------------------------------------------
  bool in(int i) const noexcept { return in_index_ok(i) && in_.get(i - 1); }
  bool in_valid(int i) const noexcept { return in_index_ok(i) && in_valid_.get(i - 1); }
  bool out(int i) const noexcept { return out_index_ok(i) && out_.get(i - 1); }
  bool out_valid(int i) const noexcept { return out_index_ok(i) && out_valid_.get(i - 1); }
  float anin(int ch) const noexcept { return analog_index_ok(ch) ? anin_[ch - 1] : 0.0f; }
  bool anin_valid(int ch) const noexcept {
    return analog_index_ok(ch) && (anin_valid_ >> (ch - 1)) & 1u;
  }
  float anout(int ch) const noexcept { return analog_index_ok(ch) ? anout_[ch - 1] : 0.0f; }
  bool anout_valid(int ch) const noexcept {
    return analog_index_ok(ch) && (anout_valid_ >> (ch - 1)) & 1u;
  }
  DiginWord digin(int ch) const noexcept {
    return digin_index_ok(ch) ? digin_[ch - 1] : DiginWord{};
  }

  /// Bits [first, first+count) of $IN / $OUT, count 1..64, bit 0 of the result = $IN[first].
  std::uint64_t in_bits(int first, int count) const noexcept;
  std::uint64_t out_bits(int first, int count) const noexcept;

  // ---- controller-side writes (KRL program, steps 2..5) -------------------------------------
  void set_out(int i, bool v) noexcept {
    if (out_index_ok(i)) out_.set(i - 1, v);
  }
  void set_out_bits(int first, int count, std::uint64_t bits) noexcept;
  void set_anout(int ch, float v) noexcept;  ///< clamps to -1..1; NaN -> 0.0

  // ---- DIGIN read requests (static read `N = $DIGIN2`, manual 5.6) ---------------------------
  // The interpreter asks for a fresh latch and waits (like WAIT FOR) until it is delivered:
  //   const auto t = image.request_digin(2);          // step 5, tick k
  //   ... later ticks: if (image.digin_done(2, t)) value = image.digin(2).value;
  // The digin plugin raises the strobe in step 6 of tick k at the earliest, waits the latch
  // time and delivers the word in a step 1 with served() >= t: the word was latched after the
  // request (never a word whose strobe was raised before it). Tickets wrap (modular compare).
  // A DIGIN ON cycle needs no request: with `trigger: continuous` (default) the plugin latches
  // back to back; with `trigger: request` only on request (then request every cycle).
  // Whether anything serves $DIGINn at all: PluginHost::digin_available(n).
  /// Registers a read request for $DIGINch; returns its ticket (0 for a bad channel).
  std::uint32_t request_digin(int ch) noexcept {
    return digin_index_ok(ch) ? ++digin_requested_[ch - 1] : 0;
  }
  /// Latest ticket requested for $DIGINch (for the digin plugin).
  std::uint32_t digin_requested(int ch) const noexcept {
    return digin_index_ok(ch) ? digin_requested_[ch - 1] : 0;
  }
  /// Latest ticket served: the word in digin(ch) was latched after request `digin_served(ch)`.
  std::uint32_t digin_served(int ch) const noexcept {
    return digin_index_ok(ch) ? digin_served_[ch - 1] : 0;
  }
  /// True once the word answering `ticket` (or a later one) is in digin(ch).
  bool digin_done(int ch, std::uint32_t ticket) const noexcept {
    return digin_index_ok(ch) && static_cast<std::int32_t>(digin_served_[ch - 1] - ticket) >= 0;
  }

  // ---- change detection (host calls these around step 1) ------------------------------------
  void begin_input_cycle() noexcept;
  void end_input_cycle() noexcept;
  bool in_changed(int i) const noexcept { return in_index_ok(i) && in_changed_.get(i - 1); }
  bool in_rose(int i) const noexcept { return in_changed(i) && in_.get(i - 1); }
  bool in_fell(int i) const noexcept { return in_changed(i) && !in_.get(i - 1); }
  /// Bit w set <=> some bit in $IN word w (bits 64w+1 .. 64w+64) changed in the last step 1.
  std::uint64_t changed_in_words() const noexcept { return changed_words_; }
  const IoBits& in_changed_bits() const noexcept { return in_changed_; }
  bool anin_changed(int ch) const noexcept {
    return analog_index_ok(ch) && (anin_changed_ >> (ch - 1)) & 1u;
  }
  std::uint32_t anin_changed_mask() const noexcept { return anin_changed_; }
  bool digin_changed(int ch) const noexcept {
    return digin_index_ok(ch) && (digin_changed_ >> (ch - 1)) & 1u;
  }

  // ---- raw storage (bit i-1 holds index i). For the host, snapshots and benchmarks ---------
  const IoBits& in_raw() const noexcept { return in_; }
  const IoBits& out_raw() const noexcept { return out_; }
  const IoBits& in_valid_raw() const noexcept { return in_valid_; }
  const IoBits& out_valid_raw() const noexcept { return out_valid_; }
  const std::array<float, kAnalogChannels>& anin_raw() const noexcept { return anin_; }
  const std::array<float, kAnalogChannels>& anout_raw() const noexcept { return anout_; }
  std::uint32_t anin_valid_mask() const noexcept { return anin_valid_; }
  std::uint32_t anout_valid_mask() const noexcept { return anout_valid_; }

 private:
  friend class InputExchange;   // plugin writes to owned inputs (step 1)
  friend class OutputExchange;  // derived plugins drive owned outputs (strobes, step 6)
  friend class PluginHost;      // validity of outputs, fault handling

  void apply_constants() noexcept;

  IoSize size_ = IoSize::k1024;
  IoBits in_, in_valid_, in_prev_, in_changed_;
  IoBits out_, out_valid_;
  std::uint64_t changed_words_ = 0;
  std::array<float, kAnalogChannels> anin_{}, anout_{}, anin_prev_{};
  std::uint32_t anin_valid_ = 0, anout_valid_ = 0, anin_changed_ = 0;
  std::array<DiginWord, kDiginChannels> digin_{};
  std::array<std::uint32_t, kDiginChannels> digin_prev_seq_{};
  std::array<std::uint32_t, kDiginChannels> digin_requested_{}, digin_served_{};
  std::uint32_t digin_changed_ = 0;
};

/// Clamps to -1..1 and maps NaN to 0 (the normalised REAL convention for $ANIN/$ANOUT).
inline float clamp_normalized(float v) noexcept {
  if (!(v == v)) return 0.0f;
  return v < -1.0f ? -1.0f : (v > 1.0f ? 1.0f : v);
}

}  // namespace krcell::io
