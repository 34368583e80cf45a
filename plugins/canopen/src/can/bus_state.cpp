#include "krcell/canopen/can/bus_state.h"

namespace krcell::canopen {

const char* to_string(BusState s) noexcept {
  switch (s) {
    case BusState::active:
      return "error-active";
    case BusState::warning:
      return "error-warning";
    case BusState::passive:
      return "error-passive";
    case BusState::bus_off:
      return "bus-off";
  }
  return "?";
}

ErrorFrameInfo decode_error_frame(const CanFrame& frame) noexcept {
  ErrorFrameInfo info;
  info.classes = frame.id & 0x1FFFFFFFu;
  if (frame.len >= 2) info.controller = frame.data[1];
  using E = ErrorFrameInfo;
  if (info.classes & E::kBusOff) {
    info.changes_state = true;
    info.new_state = BusState::bus_off;
  } else if (info.classes & E::kRestarted) {
    info.changes_state = true;
    info.new_state = BusState::active;
  } else if (info.classes & E::kController) {
    if (info.controller & (E::kRxPassive | E::kTxPassive)) {
      info.changes_state = true;
      info.new_state = BusState::passive;
    } else if (info.controller & (E::kRxWarning | E::kTxWarning)) {
      info.changes_state = true;
      info.new_state = BusState::warning;
    } else if (info.controller & E::kBackToActive) {
      info.changes_state = true;
      info.new_state = BusState::active;
    }
  }
  return info;
}

std::string ErrorFrameInfo::describe() const {
  std::string s;
  auto add = [&](const char* t) {
    if (!s.empty()) s += ", ";
    s += t;
  };
  if (classes & kTxTimeout) add("TX timeout");
  if (classes & kLostArbitration) add("lost arbitration");
  if (classes & kController) {
    if (controller & kRxOverflow) add("controller RX overflow");
    if (controller & kTxOverflow) add("controller TX overflow");
    if (controller & kRxWarning) add("RX error warning");
    if (controller & kTxWarning) add("TX error warning");
    if (controller & kRxPassive) add("RX error passive");
    if (controller & kTxPassive) add("TX error passive");
    if (controller & kBackToActive) add("back to error active");
    if (controller == 0) add("controller problem");
  }
  if (classes & kProtocol) add("protocol violation");
  if (classes & kTransceiver) add("transceiver status");
  if (classes & kNoAck) add("no ACK on transmission");
  if (classes & kBusOff) add("bus-off");
  if (classes & kBusError) add("bus error");
  if (classes & kRestarted) add("controller restarted");
  if (s.empty()) s = "unknown error frame";
  return s;
}

CanFrame make_error_frame(uint32_t classes, uint8_t controller) noexcept {
  CanFrame f;
  f.id = CanFrame::kError | (classes & 0x1FFFFFFFu);
  f.len = 8;
  f.data[1] = controller;
  return f;
}

bool TxQueue::push(const CanFrame& f) noexcept {
  if (size_ == kCapacity) {
    ++dropped_;
    return false;
  }
  ring_[(head_ + size_) % kCapacity] = f;
  ++size_;
  return true;
}

std::size_t TxQueue::clear() noexcept {
  const std::size_t n = size_;
  discarded_ += n;
  head_ = 0;
  size_ = 0;
  return n;
}

std::error_code TxQueue::flush(Channel& ch) noexcept {
  while (size_ > 0) {
    std::error_code ec = ch.send(ring_[head_]);
    if (ec == std::errc::resource_unavailable_try_again) {
      ++deferred_;
      return {};
    }
    head_ = (head_ + 1) % kCapacity;
    --size_;
    if (ec) {
      ++dropped_;
      return ec;
    }
  }
  return {};
}

}  // namespace krcell::canopen
