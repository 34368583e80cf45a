// CiA 301 constants: predefined connection set, NMT commands and states, PDO helpers.
#pragma once

#include <cstdint>
#include <vector>

namespace krcell::canopen {

namespace cob {
constexpr uint32_t nmt = 0x000;
constexpr uint32_t sync = 0x080;
constexpr uint32_t emcy = 0x080;                            // + node-id
constexpr uint32_t tpdo[4] = {0x180, 0x280, 0x380, 0x480};  // + node-id, device -> master
constexpr uint32_t rpdo[4] = {0x200, 0x300, 0x400, 0x500};  // + node-id, master -> device
constexpr uint32_t sdo_tx = 0x580;                          // + node-id, server -> client
constexpr uint32_t sdo_rx = 0x600;                          // + node-id, client -> server
constexpr uint32_t heartbeat = 0x700;   // + node-id (NMT error control, boot-up)
constexpr uint32_t invalid = 1u << 31;  // COB-ID bit 31: PDO/SYNC/EMCY not valid
}  // namespace cob

enum class NmtCommand : uint8_t {
  start = 0x01,
  stop = 0x02,
  enter_preoperational = 0x80,
  reset_node = 0x81,
  reset_communication = 0x82,
};

/// States as sent in heartbeat messages.
enum class NmtState : uint8_t {
  boot_up = 0x00,  // the boot-up message; the node is then pre-operational
  stopped = 0x04,
  operational = 0x05,
  preoperational = 0x7F,
};
const char* to_string(NmtState s) noexcept;

/// PDO transmission types (CiA 301, sub-index 2 of the communication parameter).
namespace transmission {
constexpr uint8_t sync_acyclic = 0;  ///< on SYNC, only when changed
// 1..240: every n-th SYNC
constexpr uint8_t event_manufacturer = 254;
constexpr uint8_t event_profile = 255;
constexpr bool is_sync(uint8_t t) noexcept {
  return t <= 240;
}
constexpr bool is_event(uint8_t t) noexcept {
  return t >= 254;
}
}  // namespace transmission

/// One PDO mapping entry: (index << 16) | (sub-index << 8) | length in bits.
struct PdoMapEntry {
  uint16_t index = 0;
  uint8_t subindex = 0;
  uint8_t bits = 0;
  uint32_t encode() const noexcept {
    return (uint32_t{index} << 16) | (uint32_t{subindex} << 8) | bits;
  }
  static PdoMapEntry decode(uint32_t v) noexcept {
    return {static_cast<uint16_t>(v >> 16), static_cast<uint8_t>(v >> 8), static_cast<uint8_t>(v)};
  }
};

/// Sum of the mapped lengths in bits.
unsigned mapped_bits(const std::vector<PdoMapEntry>& map) noexcept;

/// Little-endian bit field access inside a PDO payload (bit 0 = LSB of byte 0).
uint64_t get_bits(const uint8_t* data, unsigned offset, unsigned bits) noexcept;
void put_bits(uint8_t* data, unsigned offset, unsigned bits, uint64_t value) noexcept;

/// CRC of SDO block transfers (CiA 301): CRC-16-CCITT, polynomial x^16 + x^12 + x^5 + 1
/// (0x1021), initial value 0, no reflection. sdo_crc16("123456789") == 0x31C3.
uint16_t sdo_crc16(const std::vector<uint8_t>& data) noexcept;

}  // namespace krcell::canopen
