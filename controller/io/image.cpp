#include "io/image.h"

#include <type_traits>

namespace krcell::io {

// Observers (tick step 7) take snapshots with a plain copy.
static_assert(std::is_trivially_copyable_v<IoImage>);

std::optional<IoSize> io_size_from_int(int v) noexcept {
  switch (v) {
    case 1:
    case 1024:
      return IoSize::k1024;
    case 2:
    case 2048:
      return IoSize::k2048;
    case 4:
    case 4096:
      return IoSize::k4096;
    default:
      return std::nullopt;
  }
}

void IoImage::reset(IoSize size) noexcept {
  size_ = size;
  in_.clear();
  in_valid_.clear();
  in_prev_.clear();
  in_changed_.clear();
  out_.clear();
  out_valid_.clear();
  changed_words_ = 0;
  anin_.fill(0.0f);
  anout_.fill(0.0f);
  anin_prev_.fill(0.0f);
  anin_valid_ = anout_valid_ = anin_changed_ = 0;
  digin_.fill(DiginWord{});
  digin_prev_seq_.fill(0);
  digin_requested_.fill(0);
  digin_served_.fill(0);
  digin_changed_ = 0;
  apply_constants();
  in_prev_ = in_;
}

int IoImage::in_count() const noexcept {
  const int n = static_cast<int>(size_);
  return n < kInAlwaysFalse ? kInAlwaysFalse : n;
}

void IoImage::apply_constants() noexcept {
  in_.set(kInAlwaysTrue - 1, true);
  in_.set(kInAlwaysFalse - 1, false);
  in_valid_.set(kInAlwaysTrue - 1, true);
  in_valid_.set(kInAlwaysFalse - 1, true);
}

std::uint64_t IoImage::in_bits(int first, int count) const noexcept {
  if (count < 1 || count > 64 || first < 1 || first + count - 1 > in_count()) return 0;
  return in_.get_bits(first - 1, count);
}

std::uint64_t IoImage::out_bits(int first, int count) const noexcept {
  if (count < 1 || count > 64 || first < 1 || first + count - 1 > out_count()) return 0;
  return out_.get_bits(first - 1, count);
}

void IoImage::set_out_bits(int first, int count, std::uint64_t bits) noexcept {
  if (count < 1 || count > 64 || first < 1 || first + count - 1 > out_count()) return;
  out_.set_bits(first - 1, count, bits);
}

void IoImage::set_anout(int ch, float v) noexcept {
  if (analog_index_ok(ch)) anout_[ch - 1] = clamp_normalized(v);
}

void IoImage::begin_input_cycle() noexcept {
  in_prev_ = in_;
  anin_prev_ = anin_;
  for (int i = 0; i < kDiginChannels; ++i) digin_prev_seq_[i] = digin_[i].sequence;
}

void IoImage::end_input_cycle() noexcept {
  apply_constants();
  std::uint64_t summary = 0;
  for (int w = 0; w < IoBits::kWords; ++w) {
    const std::uint64_t c = in_.word(w) ^ in_prev_.word(w);
    in_changed_.set_word(w, c);
    summary |= std::uint64_t{c != 0} << w;
  }
  changed_words_ = summary;
  std::uint32_t a = 0;
  for (int ch = 0; ch < kAnalogChannels; ++ch)
    a |= std::uint32_t{anin_[ch] != anin_prev_[ch]} << ch;
  anin_changed_ = a;
  std::uint32_t d = 0;
  for (int ch = 0; ch < kDiginChannels; ++ch)
    d |= std::uint32_t{digin_[ch].sequence != digin_prev_seq_[ch]} << ch;
  digin_changed_ = d;
}

}  // namespace krcell::io
