// SDO server (device side): expedited, segmented and block upload/download on the default SDO
// (0x600 + node-id requests, 0x580 + node-id responses). Block transfers use the CRC
// (CRC-16-CCITT, CiA 301 7.2.4.3.16) when the client supports it, acknowledge the last
// correctly received sequence number (the client repeats from there), and switch to an
// expedited/segmented upload when the object is not larger than the client's protocol switch
// threshold.
#pragma once

#include <cstdint>
#include <vector>

#include "krcell/canopen/co/object_dictionary.h"
#include "krcell/canopen/io/frame.h"
#include "krcell/canopen/util/clock.h"

namespace krcell::canopen {

class SdoServer {
 public:
  SdoServer(ObjectDictionary& od, uint8_t node_id, Duration timeout = std::chrono::seconds(1))
      : od_(od), node_(node_id), timeout_(timeout) {}

  /// Handle one request frame (COB-ID 0x600 + node-id). Returns true and fills `response` when a
  /// response is to be sent (always, except for malformed frames shorter than 8 bytes, which
  /// are ignored as CiA 301 requires 8-byte SDO frames).
  bool on_request(const CanFrame& request, TimePoint now, CanFrame& response);

  /// Abort a segmented transfer the client abandoned. Returns true with the abort frame.
  bool poll(TimePoint now, CanFrame& abort_frame);

  /// Further frames to send after on_request() (the segments of a block upload sub-block).
  bool take_queued(CanFrame& f);

  void reset() noexcept {
    state_ = State::idle;
    queued_.clear();
    queued_pos_ = 0;
  }
  /// Block size the server asks for in block downloads (1..127).
  void set_block_size(uint8_t n) noexcept { blksize_wanted_ = n < 1 ? 1 : (n > 127 ? 127 : n); }

 private:
  enum class State {
    idle,
    download,
    upload,
    block_download,      // receiving sub-block segments
    block_download_end,  // all segments in, waiting for the end request
    block_upload_start,  // initiate answered, waiting for "start upload"
    block_upload,        // sub-block sent, waiting for its acknowledgement
    block_upload_end,    // end sent, waiting for the client's end response
  };
  bool block_request(const CanFrame& req, TimePoint now, CanFrame& resp);
  void send_upload_subblock(CanFrame& resp);
  CanFrame make_abort(uint16_t index, uint8_t sub, uint32_t code) const;
  CanFrame response_header(uint8_t cmd, uint16_t index, uint8_t sub) const;

  ObjectDictionary& od_;
  uint8_t node_;
  Duration timeout_;
  State state_ = State::idle;
  uint16_t index_ = 0;
  uint8_t sub_ = 0;
  bool toggle_ = false;
  std::vector<uint8_t> buffer_;
  std::size_t offset_ = 0;
  std::size_t expected_ = 0;  // download size indicated by the client, 0 = not indicated
  Deadline deadline_;
  // Block transfers.
  bool crc_ = false;  // both sides use the CRC
  uint8_t blksize_wanted_ = 32;
  uint8_t blksize_ = 0;
  uint8_t seq_ = 0;               // download: last correct sequence number in this sub-block
  bool last_seen_ = false;        // download: the segment with the "last" flag arrived
  std::size_t sub_start_ = 0;     // upload: offset of the current sub-block
  uint8_t sub_sent_ = 0;          // upload: segments in the current sub-block
  std::vector<CanFrame> queued_;  // upload: segments still to hand out
  std::size_t queued_pos_ = 0;
};

}  // namespace krcell::canopen
