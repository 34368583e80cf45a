#include "io/exchange.h"

#include <cmath>

namespace krcell::io {

namespace {
constexpr std::uint64_t low_mask(int count) noexcept {
  return count >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << count) - 1;
}
}  // namespace

// ---- InputExchange -----------------------------------------------------------------------------

bool InputExchange::set_in(int i, bool v) noexcept {
  if (!own_.owns_in(i) || !img_.in_index_ok(i) || IoImage::is_constant_input(i)) return reject();
  img_.in_.set(i - 1, v);
  return true;
}

bool InputExchange::set_in_bits(int first, int count, std::uint64_t bits) noexcept {
  if (count < 1 || count > 64 || first < 1 || first + count - 1 > img_.in_count()) return reject();
  if ((own_.in_mask().get_bits(first - 1, count) & low_mask(count)) != low_mask(count))
    return reject();
  img_.in_.set_bits(first - 1, count, bits);
  return true;
}

bool InputExchange::set_in_valid(int first, int count, bool valid) noexcept {
  if (count < 1 || first < 1 || first + count - 1 > img_.in_count()) return reject();
  for (int f = first, n = count; n > 0;) {
    const int c = n > 64 ? 64 : n;
    if ((own_.in_mask().get_bits(f - 1, c) & low_mask(c)) != low_mask(c)) return reject();
    f += c;
    n -= c;
  }
  img_.in_valid_.fill(first - 1, count, valid);
  return true;
}

bool InputExchange::set_anin(int ch, float v) noexcept {
  if (!own_.owns_anin(ch)) return reject();
  if (std::isnan(v)) {
    img_.anin_[ch - 1] = 0.0f;
    img_.anin_valid_ &= ~(1u << (ch - 1));
    return true;
  }
  img_.anin_[ch - 1] = clamp_normalized(v);
  return true;
}

bool InputExchange::set_anin_valid(int ch, bool valid) noexcept {
  if (!own_.owns_anin(ch)) return reject();
  if (valid)
    img_.anin_valid_ |= 1u << (ch - 1);
  else
    img_.anin_valid_ &= ~(1u << (ch - 1));
  return true;
}

bool InputExchange::set_out_valid(int first, int count, bool valid) noexcept {
  if (count < 1 || first < 1 || first + count - 1 > img_.out_count()) return reject();
  for (int f = first, n = count; n > 0;) {
    const int c = n > 64 ? 64 : n;
    if ((own_.out_mask().get_bits(f - 1, c) & low_mask(c)) != low_mask(c)) return reject();
    f += c;
    n -= c;
  }
  img_.out_valid_.fill(first - 1, count, valid);
  return true;
}

bool InputExchange::set_anout_valid(int ch, bool valid) noexcept {
  if (!own_.owns_anout(ch)) return reject();
  if (valid)
    img_.anout_valid_ |= 1u << (ch - 1);
  else
    img_.anout_valid_ &= ~(1u << (ch - 1));
  return true;
}

bool InputExchange::set_digin(int ch, std::int32_t value, bool valid,
                              std::uint32_t sequence) noexcept {
  if (!own_.owns_digin(ch)) return reject();
  img_.digin_[ch - 1] = DiginWord{value, valid, sequence};
  return true;
}

bool InputExchange::set_digin(int ch, std::int32_t value, bool valid, std::uint32_t sequence,
                              std::uint32_t served) noexcept {
  if (!set_digin(ch, value, valid, sequence)) return false;
  std::uint32_t& s = img_.digin_served_[ch - 1];
  if (static_cast<std::int32_t>(served - s) > 0) s = served;
  return true;
}

void InputExchange::invalidate_all_inputs() noexcept {
  for (int w = 0; w < IoBits::kWords; ++w)
    img_.in_valid_.set_word(w, img_.in_valid_.word(w) & ~own_.in_mask().word(w));
  img_.anin_valid_ &= ~own_.anin_mask();
  for (int ch = 1; ch <= kDiginChannels; ++ch)
    if (own_.owns_digin(ch)) img_.digin_[ch - 1].valid = false;
}

void InputExchange::copy_owned_in(const IoBits& src) noexcept {
  for (int w = 0; w < IoBits::kWords; ++w) {
    const std::uint64_t m = own_.in_mask().word(w);
    if (m != 0) img_.in_.set_word(w, (img_.in_.word(w) & ~m) | (src.word(w) & m));
  }
}

void InputExchange::copy_owned_anin(const float* values) noexcept {
  const std::uint32_t m = own_.anin_mask();
  for (int ch = 0; ch < kAnalogChannels; ++ch)
    if ((m >> ch) & 1u) img_.anin_[ch] = clamp_normalized(values[ch]);
}

void InputExchange::set_owned_valid(bool valid) noexcept {
  for (int w = 0; w < IoBits::kWords; ++w) {
    const std::uint64_t mi = own_.in_mask().word(w), mo = own_.out_mask().word(w);
    if (mi != 0)
      img_.in_valid_.set_word(w,
                              valid ? img_.in_valid_.word(w) | mi : img_.in_valid_.word(w) & ~mi);
    if (mo != 0)
      img_.out_valid_.set_word(
          w, valid ? img_.out_valid_.word(w) | mo : img_.out_valid_.word(w) & ~mo);
  }
  img_.anin_valid_ =
      valid ? img_.anin_valid_ | own_.anin_mask() : img_.anin_valid_ & ~own_.anin_mask();
  img_.anout_valid_ =
      valid ? img_.anout_valid_ | own_.anout_mask() : img_.anout_valid_ & ~own_.anout_mask();
  for (int ch = 1; ch <= kDiginChannels; ++ch)
    if (own_.owns_digin(ch)) img_.digin_[ch - 1].valid = valid;
}

// ---- OutputExchange ----------------------------------------------------------------------------

bool OutputExchange::out(int i) const noexcept {
  if (!img_.out_index_ok(i)) return false;
  return own_.owns_out(i) ? eff_.get(i - 1) : img_.out_.get(i - 1);
}

std::uint64_t OutputExchange::out_bits(int first, int count) const noexcept {
  if (count < 1 || count > 64 || first < 1 || first + count - 1 > img_.out_count()) return 0;
  const std::uint64_t own = own_.out_mask().get_bits(first - 1, count);
  return (eff_.get_bits(first - 1, count) & own) | (img_.out_.get_bits(first - 1, count) & ~own);
}

bool OutputExchange::out_changed(int i) const noexcept {
  if (!own_.owns_out(i)) return false;
  return eff_.get(i - 1) != prev_.get(i - 1);
}

std::uint64_t OutputExchange::changed_out_words() const noexcept {
  std::uint64_t m = 0;
  for (int w = 0; w < IoBits::kWords; ++w)
    m |= std::uint64_t{((eff_.word(w) ^ prev_.word(w)) & own_.out_mask().word(w)) != 0} << w;
  return m;
}

float OutputExchange::anout(int ch) const noexcept {
  if (!IoImage::analog_index_ok(ch)) return 0.0f;
  return own_.owns_anout(ch) ? eff_an_[ch - 1] : img_.anout_[ch - 1];
}

bool OutputExchange::anout_changed(int ch) const noexcept {
  if (!own_.owns_anout(ch)) return false;
  return eff_an_[ch - 1] != prev_an_[ch - 1];
}

bool OutputExchange::drive_out(int i, bool v) noexcept {
  if (!own_.drives_out(i) || !img_.out_index_ok(i)) {
    ++violations_;
    return false;
  }
  img_.out_.set(i - 1, v);
  return true;
}

}  // namespace krcell::io
