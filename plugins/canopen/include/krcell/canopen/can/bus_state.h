// CAN controller state from error frames, and a bounded transmit queue with back-pressure.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <system_error>

#include "krcell/canopen/io/channel.h"

namespace krcell::canopen {

enum class BusState : uint8_t { active, warning, passive, bus_off };
const char* to_string(BusState s) noexcept;

/// What one error frame says. Bit values follow the Linux SocketCAN error-frame ABI
/// (linux/can/error.h): class bits in the identifier, controller details in data[1].
struct ErrorFrameInfo {
  static constexpr uint32_t kTxTimeout = 0x001, kLostArbitration = 0x002, kController = 0x004,
                            kProtocol = 0x008, kTransceiver = 0x010, kNoAck = 0x020,
                            kBusOff = 0x040, kBusError = 0x080, kRestarted = 0x100;
  static constexpr uint8_t kRxOverflow = 0x01, kTxOverflow = 0x02, kRxWarning = 0x04,
                           kTxWarning = 0x08, kRxPassive = 0x10, kTxPassive = 0x20,
                           kBackToActive = 0x40;
  uint32_t classes = 0;    ///< kTxTimeout...kRestarted
  uint8_t controller = 0;  ///< kRxOverflow...kBackToActive (valid when classes & kController)
  bool changes_state = false;
  BusState new_state = BusState::active;  ///< valid when changes_state
  std::string describe() const;
};

/// Decode an error frame (frame.error() must be true).
ErrorFrameInfo decode_error_frame(const CanFrame& frame) noexcept;

/// Build an error frame (for tests and fault injection on the virtual bus).
CanFrame make_error_frame(uint32_t classes, uint8_t controller = 0) noexcept;

/// Fixed-capacity FIFO of frames waiting for the channel. No allocation after construction.
/// When the channel refuses with resource_unavailable_try_again the frame stays queued and the
/// next flush() retries; when the queue itself is full, push() refuses and counts a drop.
class TxQueue {
 public:
  static constexpr std::size_t kCapacity = 256;

  bool push(const CanFrame& f) noexcept;
  /// Send queued frames until the queue is empty or the channel pushes back. Returns the first
  /// hard channel error (the failed frame is discarded), else {}.
  std::error_code flush(Channel& ch) noexcept;
  /// Discards every queued frame (bus-off: nothing can be sent). Returns how many; they are
  /// counted in discarded(), not in dropped().
  std::size_t clear() noexcept;
  std::size_t size() const noexcept { return size_; }
  uint64_t dropped() const noexcept { return dropped_; }
  uint64_t deferred() const noexcept { return deferred_; }
  uint64_t discarded() const noexcept { return discarded_; }

 private:
  std::array<CanFrame, kCapacity> ring_{};
  std::size_t head_ = 0, size_ = 0;
  uint64_t dropped_ = 0, deferred_ = 0, discarded_ = 0;
};

}  // namespace krcell::canopen
