// SocketCAN backend: a CAN_RAW socket bound to an existing interface (can0, vcan0, ...).
// It never configures the link (bit rate, up/down): that belongs to the deployment.
// Non-blocking; error frames are enabled (bus-off, error passive/warning, controller problems,
// protocol violations, missing ACK, restarts) and delivered as CanFrame with kError; the
// kernel's drop counter (SO_RXQ_OVFL) feeds ChannelStats::rx_overflow; ENOBUFS/EAGAIN on
// send is reported as back-pressure (std::errc::resource_unavailable_try_again).
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "krcell/canopen/io/channel.h"

namespace krcell::canopen {

class SocketCanChannel final : public Channel {
 public:
  /// Open `ifname`. On failure returns nullptr with `ec` set (e.g. address_family_not_supported
  /// where the kernel has no AF_CAN, no_such_device for an unknown interface).
  static std::unique_ptr<SocketCanChannel> open(const std::string& ifname,
                                                std::error_code& ec) noexcept;
  /// Throwing form: std::system_error "SocketCAN <ifname>: <reason>".
  static std::unique_ptr<SocketCanChannel> open(const std::string& ifname);

  ~SocketCanChannel() override;
  SocketCanChannel(const SocketCanChannel&) = delete;
  SocketCanChannel& operator=(const SocketCanChannel&) = delete;

  std::error_code send(const CanFrame& frame) noexcept override;
  bool receive(CanFrame& frame, std::error_code& ec) noexcept override;
  ChannelStats stats() const noexcept override;
  /// Writes an error frame (CAN_ERR_FLAG | classes) as if the controller had reported it. Only
  /// for fault injection on vcan (a real controller's error frames come from its driver); the
  /// other sockets on the interface receive it. Not counted in tx_frames.
  std::error_code inject_error(const CanFrame& error_frame) noexcept;
  int native_handle() const noexcept override { return fd_; }
  /// Kernel receive filter (CAN_RAW_FILTER): only frames with (id & mask) == (filter & mask)
  /// for some pair are delivered (error frames are unaffected). An empty list restores
  /// "receive everything". Use it for simulated devices on a busy bus.
  std::error_code set_filters(const std::vector<std::pair<uint32_t, uint32_t>>& id_mask) noexcept;
  /// Size of the kernel receive buffer (SO_RCVBUF), for many frames per poll.
  std::error_code set_receive_buffer(int bytes) noexcept;
  const std::string& interface_name() const noexcept { return ifname_; }

  /// True when this kernel offers AF_CAN/CAN_RAW sockets at all.
  static bool available() noexcept;

 private:
  SocketCanChannel(int fd, std::string ifname) : fd_(fd), ifname_(std::move(ifname)) {}
  int fd_;
  std::string ifname_;
  std::atomic<uint64_t> rx_frames_{0}, tx_frames_{0}, rx_overflow_{0}, tx_would_block_{0},
      error_frames_{0};
};

}  // namespace krcell::canopen
