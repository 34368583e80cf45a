// The views a plugin gets of the I/O image during the cyclic exchange.
//
// Contract
// --------
// * InputExchange is handed to Plugin::read_inputs() (tick step 1), OutputExchange to
//   Plugin::write_outputs() (tick step 6). Both are valid only for the duration of that call and
//   only on the tick thread; do not keep pointers to them.
// * Every member is noexcept, O(1) (or O(count/64)), allocation-free and lock-free: real-time safe.
// * Writes are checked against the instance's Ownership. A write outside it is dropped, counted
//   in violations() and returns false: it is a plugin bug, reported by the host once per instance
//   (message 7150) and visible in health. Reads of the whole image are always allowed (a digin
//   plugin reads $IN bits that a sim or canopen instance owns).
// * Device (kDevice) plugins run read_inputs before derived (kDerived) plugins, and
//   write_outputs after them; so a derived plugin sees this tick's inputs and its strobe outputs
//   reach the device in the same tick. Within a role, the order is the order in the cell config.
#pragma once

#include <cstdint>

#include "io/image.h"
#include "io/ownership.h"
#include "io/time.h"

namespace krcell::io {

class InputExchange {
 public:
  InputExchange(IoImage& image, const Ownership& own) noexcept : img_(image), own_(own) {}

  /// The whole image (inputs written earlier in this step 1 included, outputs of the last tick).
  const IoImage& image() const noexcept { return img_; }
  const Ownership& ownership() const noexcept { return own_; }

  /// $IN[i] = v. Owned bits only.
  bool set_in(int i, bool v) noexcept;
  /// $IN[first .. first+count-1] from the low bits of `bits` (count 1..64; bit 0 -> $IN[first]).
  /// All bits must be owned, otherwise nothing is written.
  bool set_in_bits(int first, int count, std::uint64_t bits) noexcept;
  /// Validity of owned input bits (a lost device: set_in_valid(first, count, false)).
  bool set_in_valid(int first, int count, bool valid) noexcept;
  /// $ANIN[ch] = v, clamped to -1..1. NaN stores 0.0 and marks the channel invalid.
  bool set_anin(int ch, float v) noexcept;
  bool set_anin_valid(int ch, bool valid) noexcept;
  /// Whether owned outputs reach their device. While FALSE, write_outputs() is handed the
  /// range's safe state for them (OwnedRange::safe) instead of the program's values; setting it
  /// TRUE again (recovery) resumes the program's values.
  bool set_out_valid(int first, int count, bool valid) noexcept;
  bool set_anout_valid(int ch, bool valid) noexcept;
  /// $DIGINch word. Pass a new `sequence` for each new coherent latch (change detection).
  bool set_digin(int ch, std::int32_t value, bool valid, std::uint32_t sequence) noexcept;
  /// Same, and marks read requests up to ticket `served` as answered by this word (the word was
  /// latched after request `served`, see IoImage::request_digin). `served` never goes back.
  bool set_digin(int ch, std::int32_t value, bool valid, std::uint32_t sequence,
                 std::uint32_t served) noexcept;
  /// Marks every owned input, analog input and DIGIN word invalid (plugin-level fault).
  void invalidate_all_inputs() noexcept;

  // Bulk forms for plugins that keep a full shadow image (one pass over 64 words).
  /// Copies every owned $IN bit from `src` (bit i-1 of src = $IN[i]); unowned bits untouched.
  void copy_owned_in(const IoBits& src) noexcept;
  /// Copies every owned $ANIN channel from values[ch-1] (clamped).
  void copy_owned_anin(const float* values) noexcept;
  /// Sets the validity of everything owned: in, out, anin, anout and digin.
  void set_owned_valid(bool valid) noexcept;

  std::uint32_t violations() const noexcept { return violations_; }

 private:
  bool reject() noexcept {
    ++violations_;
    return false;
  }
  IoImage& img_;
  const Ownership& own_;
  std::uint32_t violations_ = 0;
};

class OutputExchange {
 public:
  /// Built by the host. `effective_out`/`effective_anout` hold, for owned outputs, the value the
  /// device must get (program value, or safe state while invalid); `prev_out`/`prev_anout` what
  /// this instance was handed on the previous call. `full_update` is true on the first call
  /// after activate() (and after a plugin fault): send every owned output, not only changes.
  OutputExchange(IoImage& image, const Ownership& own, const IoBits& effective_out,
                 const IoBits& prev_out, const float* effective_anout, const float* prev_anout,
                 bool full_update) noexcept
      : img_(image),
        own_(own),
        eff_(effective_out),
        prev_(prev_out),
        eff_an_(effective_anout),
        prev_an_(prev_anout),
        full_(full_update) {}

  const IoImage& image() const noexcept { return img_; }
  const Ownership& ownership() const noexcept { return own_; }
  /// True on the first call after activate()/recovery from kFault: send everything.
  bool full_update() const noexcept { return full_; }

  /// Value to send for owned $OUT[i] (safe state applied); for unowned bits the image value.
  bool out(int i) const noexcept;
  /// Bits [first, first+count) (count 1..64) as out() would give them.
  std::uint64_t out_bits(int first, int count) const noexcept;
  /// True if out(i) differs from what this instance was handed on the previous call.
  bool out_changed(int i) const noexcept;
  /// Mask of 64-bit words (word w = $OUT[64w+1..64w+64]) with an owned bit that changed.
  std::uint64_t changed_out_words() const noexcept;
  /// Value to send for owned $ANOUT[ch] (safe state applied), for unowned the image value.
  float anout(int ch) const noexcept;
  bool anout_changed(int ch) const noexcept;

  /// Derived plugins: write $OUT[i] (strobe). Only bits in owns.drive_out; the value is in the
  /// image for the device plugins called after this one in the same step 6.
  bool drive_out(int i, bool v) noexcept;

  std::uint32_t violations() const noexcept { return violations_; }

 private:
  IoImage& img_;
  const Ownership& own_;
  const IoBits& eff_;
  const IoBits& prev_;
  const float* eff_an_;
  const float* prev_an_;
  bool full_;
  std::uint32_t violations_ = 0;
};

}  // namespace krcell::io
