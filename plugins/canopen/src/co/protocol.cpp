#include "krcell/canopen/co/protocol.h"

namespace krcell::canopen {

const char* to_string(NmtState s) noexcept {
  switch (s) {
    case NmtState::boot_up:
      return "boot-up";
    case NmtState::stopped:
      return "stopped";
    case NmtState::operational:
      return "operational";
    case NmtState::preoperational:
      return "pre-operational";
  }
  return "unknown";
}

unsigned mapped_bits(const std::vector<PdoMapEntry>& map) noexcept {
  unsigned n = 0;
  for (const auto& e : map) n += e.bits;
  return n;
}

uint64_t get_bits(const uint8_t* data, unsigned offset, unsigned bits) noexcept {
  uint64_t v = 0;
  for (unsigned i = 0; i < bits; ++i) {
    unsigned b = offset + i;
    if ((data[b >> 3] >> (b & 7)) & 1u) v |= uint64_t{1} << i;
  }
  return v;
}

void put_bits(uint8_t* data, unsigned offset, unsigned bits, uint64_t value) noexcept {
  for (unsigned i = 0; i < bits; ++i) {
    unsigned b = offset + i;
    uint8_t mask = static_cast<uint8_t>(1u << (b & 7));
    if ((value >> i) & 1u) {
      data[b >> 3] = static_cast<uint8_t>(data[b >> 3] | mask);
    } else {
      data[b >> 3] = static_cast<uint8_t>(data[b >> 3] & ~mask);
    }
  }
}

uint16_t sdo_crc16(const std::vector<uint8_t>& data) noexcept {
  uint16_t crc = 0;
  for (uint8_t b : data) {
    crc = static_cast<uint16_t>(crc ^ (uint16_t{b} << 8));
    for (int i = 0; i < 8; ++i)
      crc = static_cast<uint16_t>((crc & 0x8000) ? (crc << 1) ^ 0x1021 : crc << 1);
  }
  return crc;
}

}  // namespace krcell::canopen
