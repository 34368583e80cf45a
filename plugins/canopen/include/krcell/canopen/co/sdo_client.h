// SDO client (master side) for one remote node: a queue of upload (read) and download (write)
// requests served one at a time, expedited or segmented as the size requires, or as block
// transfers (CiA 301 7.2.4.3.9-16: sub-blocks of up to 127 segments, acknowledged by sequence
// number and repeated from the last good one, CRC-16 over the data) when asked for. A server
// that refuses the block protocol ("command specifier not valid") gets the request again as a
// segmented transfer. Results arrive through a callback with a std::error_code whose category is
// sdo_category(): a remote abort carries the device's abort code, a missing answer
// SdoErrc::timeout (the client then sends an abort frame itself).
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <span>
#include <system_error>
#include <vector>

#include "krcell/canopen/can/bus_state.h"
#include "krcell/canopen/io/frame.h"
#include "krcell/canopen/util/clock.h"

namespace krcell::canopen {

/// Called once per request, on the thread that drives the master. `data` is the uploaded value
/// (empty for downloads and on error). MUST be non-blocking.
using SdoCallback = std::function<void(std::error_code ec, uint16_t index, uint8_t sub,
                                       std::span<const uint8_t> data)>;

class SdoClient {
 public:
  explicit SdoClient(uint8_t node_id, Duration timeout = std::chrono::milliseconds(500))
      : node_(node_id), timeout_(timeout) {}

  /// `block`: use the block protocol (worth it from a few dozen bytes on).
  void upload(uint16_t index, uint8_t sub, SdoCallback cb, bool block = false);
  void download(uint16_t index, uint8_t sub, std::vector<uint8_t> data, SdoCallback cb,
                bool block = false);
  /// Block size asked for in block uploads (1..127 segments per sub-block).
  void set_block_size(uint8_t n) noexcept { blksize_wanted_ = n < 1 ? 1 : (n > 127 ? 127 : n); }
  /// Block transfers done, sub-blocks repeated (partly acknowledged), fallbacks to segmented.
  struct BlockStats {
    uint64_t transfers = 0, repeated = 0, fallbacks = 0;
  };
  const BlockStats& block_stats() const noexcept { return block_stats_; }

  /// A frame with COB-ID 0x580 + node-id.
  void on_response(const CanFrame& f, TimePoint now, TxQueue& tx);
  /// Start the next queued request, time out the running one.
  void poll(TimePoint now, TxQueue& tx);
  /// Fail every pending request with `ec` (node lost, master stopped). Sends nothing.
  void cancel_all(std::error_code ec);

  bool idle() const noexcept { return !active_ && queue_.empty(); }
  uint8_t node_id() const noexcept { return node_; }
  void set_timeout(Duration d) noexcept { timeout_ = d; }

 private:
  struct Request {
    bool upload = true;
    uint16_t index = 0;
    uint8_t sub = 0;
    std::vector<uint8_t> data;
    SdoCallback cb;
    bool block = false;
  };
  enum class Phase { initiate, segments, block_sub, block_end };

  void start(TimePoint now, TxQueue& tx);
  void finish(std::error_code ec);
  void send_abort(TxQueue& tx, uint32_t code);
  CanFrame header(uint8_t cmd) const;
  void send_next_download_segment(TimePoint now, TxQueue& tx);
  void send_download_subblock(TimePoint now, TxQueue& tx);
  void on_block_response(const CanFrame& f, TimePoint now, TxQueue& tx);

  uint8_t node_;
  Duration timeout_;
  std::deque<Request> queue_;
  bool active_ = false;
  Request cur_;
  Phase phase_ = Phase::initiate;
  bool toggle_ = false;
  std::size_t offset_ = 0;
  std::size_t size_ = 0;  // upload size indicated by the server, 0 = not indicated
  Deadline deadline_;
  // Block transfers.
  uint8_t blksize_wanted_ = 32;
  uint8_t blksize_ = 0;
  uint8_t seq_ = 0;            // upload: last good sequence number in this sub-block
  bool last_seen_ = false;     // upload: segment with the "last" flag received
  bool crc_ = false;           // both sides use the CRC
  std::size_t sub_start_ = 0;  // download: offset of the current sub-block
  uint8_t sub_sent_ = 0;       // download: segments in the current sub-block
  BlockStats block_stats_;
};

}  // namespace krcell::canopen
