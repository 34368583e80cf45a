#include "krcell/canopen/io/linux/socketcan.h"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace krcell::canopen {

static_assert(CanFrame::kExtended == CAN_EFF_FLAG && CanFrame::kRemote == CAN_RTR_FLAG &&
              CanFrame::kError == CAN_ERR_FLAG);

bool SocketCanChannel::available() noexcept {
  int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

std::unique_ptr<SocketCanChannel> SocketCanChannel::open(const std::string& ifname,
                                                         std::error_code& ec) noexcept {
  ec.clear();
  if (ifname.empty() || ifname.size() >= IFNAMSIZ) {
    ec = std::make_error_code(std::errc::invalid_argument);
    return nullptr;
  }
  int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    ec = std::error_code(errno, std::system_category());
    return nullptr;
  }
  auto fail = [&]() -> std::unique_ptr<SocketCanChannel> {
    ec = std::error_code(errno, std::system_category());
    ::close(fd);
    return nullptr;
  };
  const unsigned index = ::if_nametoindex(ifname.c_str());
  if (index == 0) return fail();
  can_err_mask_t mask = CAN_ERR_TX_TIMEOUT | CAN_ERR_LOSTARB | CAN_ERR_CRTL | CAN_ERR_PROT |
                        CAN_ERR_TRX | CAN_ERR_ACK | CAN_ERR_BUSOFF | CAN_ERR_BUSERROR |
                        CAN_ERR_RESTARTED;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask) < 0) return fail();
  int one = 1;
  if (::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one) < 0) return fail();
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) return fail();
  try {
    return std::unique_ptr<SocketCanChannel>(new SocketCanChannel(fd, ifname));
  } catch (const std::bad_alloc&) {
    errno = ENOMEM;
    return fail();
  }
}

std::unique_ptr<SocketCanChannel> SocketCanChannel::open(const std::string& ifname) {
  std::error_code ec;
  auto ch = open(ifname, ec);
  if (!ch) throw std::system_error(ec, "SocketCAN " + ifname);
  return ch;
}

SocketCanChannel::~SocketCanChannel() {
  ::close(fd_);
}

std::error_code SocketCanChannel::send(const CanFrame& frame) noexcept {
  if (frame.len > 8 || frame.error()) return std::make_error_code(std::errc::invalid_argument);
  can_frame cf{};
  cf.can_id = frame.id;
  cf.can_dlc = frame.len;
  std::memcpy(cf.data, frame.data.data(), frame.len);
  for (;;) {
    ssize_t n = ::write(fd_, &cf, sizeof cf);
    if (n == static_cast<ssize_t>(sizeof cf)) {
      tx_frames_.fetch_add(1, std::memory_order_relaxed);
      return {};
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == ENOBUFS || errno == EAGAIN)) {
      tx_would_block_.fetch_add(1, std::memory_order_relaxed);
      return std::make_error_code(std::errc::resource_unavailable_try_again);
    }
    if (n < 0) return std::error_code(errno, std::system_category());
    return std::make_error_code(std::errc::io_error);  // short write
  }
}

std::error_code SocketCanChannel::set_filters(
    const std::vector<std::pair<uint32_t, uint32_t>>& id_mask) noexcept {
  can_filter filters[64];
  if (id_mask.size() > 64) return std::make_error_code(std::errc::invalid_argument);
  if (id_mask.empty()) {
    filters[0].can_id = 0;
    filters[0].can_mask = 0;  // everything
  }
  for (std::size_t i = 0; i < id_mask.size(); ++i) {
    filters[i].can_id = id_mask[i].first;
    filters[i].can_mask = id_mask[i].second;
  }
  const std::size_t n = id_mask.empty() ? 1 : id_mask.size();
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, filters,
                   static_cast<socklen_t>(n * sizeof(can_filter))) < 0)
    return std::error_code(errno, std::system_category());
  return {};
}

std::error_code SocketCanChannel::set_receive_buffer(int bytes) noexcept {
  if (::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &bytes, sizeof bytes) < 0)
    return std::error_code(errno, std::system_category());
  return {};
}

std::error_code SocketCanChannel::inject_error(const CanFrame& error_frame) noexcept {
  can_frame cf{};
  cf.can_id = CAN_ERR_FLAG | (error_frame.id & CAN_ERR_MASK);
  cf.can_dlc = CAN_ERR_DLC;
  std::memcpy(cf.data, error_frame.data.data(), CAN_ERR_DLC);
  for (;;) {
    const ssize_t n = ::write(fd_, &cf, sizeof cf);
    if (n == static_cast<ssize_t>(sizeof cf)) return {};
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return std::error_code(errno, std::system_category());
    return std::make_error_code(std::errc::io_error);
  }
}

bool SocketCanChannel::receive(CanFrame& frame, std::error_code& ec) noexcept {
  ec.clear();
  can_frame cf{};
  iovec iov{&cf, sizeof cf};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(uint32_t))];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  ssize_t n;
  do {
    n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
  } while (n < 0 && errno == EINTR);
  if (n < 0) {
    if (errno != EAGAIN && errno != EWOULDBLOCK)
      ec = std::error_code(errno, std::system_category());
    return false;
  }
  if (n != static_cast<ssize_t>(sizeof cf)) {
    ec = std::make_error_code(std::errc::io_error);  // CAN FD frame or truncated
    return false;
  }
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
      uint32_t dropped = 0;
      std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
      rx_overflow_.store(dropped, std::memory_order_relaxed);  // cumulative per socket
    }
  }
  frame.id = cf.can_id;
  frame.len = cf.can_dlc > 8 ? 8 : cf.can_dlc;
  frame.data = {};
  std::memcpy(frame.data.data(), cf.data, frame.len);
  if (frame.error()) {
    error_frames_.fetch_add(1, std::memory_order_relaxed);
  } else {
    rx_frames_.fetch_add(1, std::memory_order_relaxed);
  }
  return true;
}

ChannelStats SocketCanChannel::stats() const noexcept {
  ChannelStats s;
  s.rx_frames = rx_frames_.load(std::memory_order_relaxed);
  s.tx_frames = tx_frames_.load(std::memory_order_relaxed);
  s.rx_overflow = rx_overflow_.load(std::memory_order_relaxed);
  s.tx_would_block = tx_would_block_.load(std::memory_order_relaxed);
  s.error_frames = error_frames_.load(std::memory_order_relaxed);
  return s;
}

}  // namespace krcell::canopen
