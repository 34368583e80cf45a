#include "krcell/canopen/co/sdo_server.h"

#include <algorithm>

#include "krcell/canopen/co/protocol.h"
#include "krcell/canopen/co/sdo_error.h"

namespace krcell::canopen {

CanFrame SdoServer::response_header(uint8_t cmd, uint16_t index, uint8_t sub) const {
  CanFrame f;
  f.id = cob::sdo_tx + node_;
  f.len = 8;
  f.data[0] = cmd;
  f.data[1] = static_cast<uint8_t>(index);
  f.data[2] = static_cast<uint8_t>(index >> 8);
  f.data[3] = sub;
  return f;
}

CanFrame SdoServer::make_abort(uint16_t index, uint8_t sub, uint32_t code) const {
  CanFrame f = response_header(0x80, index, sub);
  for (int i = 0; i < 4; ++i) f.data[4 + i] = static_cast<uint8_t>(code >> (8 * i));
  return f;
}

bool SdoServer::on_request(const CanFrame& req, TimePoint now, CanFrame& resp) {
  if (req.len != 8 || req.remote()) return false;
  const uint8_t cmd = req.data[0];
  const uint8_t ccs = cmd >> 5;
  const uint16_t index = static_cast<uint16_t>(req.data[1] | (req.data[2] << 8));
  const uint8_t sub = req.data[3];

  if (cmd == 0x80 && state_ != State::block_download) {  // abort from the client
    state_ = State::idle;
    queued_.clear();
    queued_pos_ = 0;
    return false;
  }
  if (state_ == State::block_download || ccs == 5 || ccs == 6) {
    if (state_ == State::block_download && cmd == 0x80) {  // abort (seq 0 is no segment)
      state_ = State::idle;
      return false;
    }
    return block_request(req, now, resp);
  }
  if (state_ != State::idle && state_ != State::download && state_ != State::upload) {
    state_ = State::idle;  // a normal request ends an unfinished block transfer
    queued_.clear();
    queued_pos_ = 0;
  }

  switch (ccs) {
    case 1: {  // initiate download
      state_ = State::idle;
      const bool expedited = cmd & 0x02;
      const bool sized = cmd & 0x01;
      if (expedited) {
        std::size_t n = sized ? 4 - ((cmd >> 2) & 3) : 4;
        std::error_code ec = od_.write(index, sub, std::span<const uint8_t>(&req.data[4], n));
        if (!ec) {
          // Unsized expedited writes of 4 bytes to a shorter object: accept the object size.
          resp = response_header(0x60, index, sub);
          return true;
        }
        if (!sized) {
          const OdEntry* e = od_.find(index, sub);
          if (e && type_size(e->type) > 0 && type_size(e->type) < 4 && e->writable()) {
            ec = od_.write(index, sub, std::span<const uint8_t>(&req.data[4], type_size(e->type)));
            if (!ec) {
              resp = response_header(0x60, index, sub);
              return true;
            }
          }
        }
        resp = make_abort(index, sub, abort_code(ec));
        return true;
      }
      const OdEntry* e = od_.find(index, sub);
      if (!e) {
        resp = make_abort(index, sub,
                          static_cast<uint32_t>(od_.has_index(index) ? SdoErrc::no_subindex
                                                                     : SdoErrc::no_object));
        return true;
      }
      if (!e->writable()) {
        resp = make_abort(index, sub, static_cast<uint32_t>(SdoErrc::read_only));
        return true;
      }
      expected_ = sized ? (req.data[4] | (req.data[5] << 8) | (req.data[6] << 16) |
                           (std::size_t{req.data[7]} << 24))
                        : 0;
      if (expected_ > 0x10000) {
        resp = make_abort(index, sub, static_cast<uint32_t>(SdoErrc::no_memory));
        return true;
      }
      state_ = State::download;
      index_ = index;
      sub_ = sub;
      toggle_ = false;
      buffer_.clear();
      deadline_.start(now, timeout_);
      resp = response_header(0x60, index, sub);
      return true;
    }
    case 0: {  // download segment
      if (state_ != State::download) {
        resp = make_abort(index_, sub_, static_cast<uint32_t>(SdoErrc::command));
        return true;
      }
      const bool t = cmd & 0x10;
      if (t != toggle_) {
        state_ = State::idle;
        resp = make_abort(index_, sub_, static_cast<uint32_t>(SdoErrc::toggle));
        return true;
      }
      std::size_t n = 7 - ((cmd >> 1) & 7);
      buffer_.insert(buffer_.end(), &req.data[1], &req.data[1] + n);
      if (buffer_.size() > 0x10000) {
        state_ = State::idle;
        resp = make_abort(index_, sub_, static_cast<uint32_t>(SdoErrc::no_memory));
        return true;
      }
      resp = response_header(static_cast<uint8_t>(0x20 | (t ? 0x10 : 0)), 0, 0);
      resp.data[1] = resp.data[2] = resp.data[3] = 0;
      toggle_ = !toggle_;
      deadline_.start(now, timeout_);
      if (cmd & 0x01) {  // last segment
        state_ = State::idle;
        std::error_code ec;
        if (expected_ != 0 && buffer_.size() != expected_) {
          ec = buffer_.size() > expected_ ? SdoErrc::type_length_high : SdoErrc::type_length_low;
        } else {
          ec = od_.write(index_, sub_, buffer_);
        }
        if (ec) resp = make_abort(index_, sub_, abort_code(ec));
      }
      return true;
    }
    case 2: {  // initiate upload
      state_ = State::idle;
      std::vector<uint8_t> data;
      if (std::error_code ec = od_.read(index, sub, data)) {
        resp = make_abort(index, sub, abort_code(ec));
        return true;
      }
      if (data.size() <= 4 && !data.empty()) {
        uint8_t n = static_cast<uint8_t>(4 - data.size());
        resp = response_header(static_cast<uint8_t>(0x43 | (n << 2)), index, sub);
        std::copy(data.begin(), data.end(), &resp.data[4]);
        return true;
      }
      resp = response_header(0x41, index, sub);
      uint32_t size = static_cast<uint32_t>(data.size());
      for (int i = 0; i < 4; ++i) resp.data[4 + i] = static_cast<uint8_t>(size >> (8 * i));
      state_ = State::upload;
      index_ = index;
      sub_ = sub;
      toggle_ = false;
      buffer_ = std::move(data);
      offset_ = 0;
      deadline_.start(now, timeout_);
      return true;
    }
    case 3: {  // upload segment
      if (state_ != State::upload) {
        resp = make_abort(index_, sub_, static_cast<uint32_t>(SdoErrc::command));
        return true;
      }
      const bool t = cmd & 0x10;
      if (t != toggle_) {
        state_ = State::idle;
        resp = make_abort(index_, sub_, static_cast<uint32_t>(SdoErrc::toggle));
        return true;
      }
      std::size_t n = std::min<std::size_t>(7, buffer_.size() - offset_);
      bool last = offset_ + n == buffer_.size();
      resp = response_header(static_cast<uint8_t>((t ? 0x10 : 0) | ((7 - n) << 1) | (last ? 1 : 0)),
                             0, 0);
      resp.data[1] = resp.data[2] = resp.data[3] = 0;
      std::copy_n(buffer_.begin() + static_cast<std::ptrdiff_t>(offset_), n, &resp.data[1]);
      offset_ += n;
      toggle_ = !toggle_;
      deadline_.start(now, timeout_);
      if (last) state_ = State::idle;
      return true;
    }
    default:  // reserved specifiers
      state_ = State::idle;
      resp = make_abort(index, sub, static_cast<uint32_t>(SdoErrc::command));
      return true;
  }
}

bool SdoServer::take_queued(CanFrame& f) {
  if (queued_pos_ >= queued_.size()) {
    queued_.clear();
    queued_pos_ = 0;
    return false;
  }
  f = queued_[queued_pos_++];
  return true;
}

void SdoServer::send_upload_subblock(CanFrame& resp) {
  queued_.clear();
  queued_pos_ = 0;
  sub_start_ = offset_;
  sub_sent_ = 0;
  std::size_t off = offset_;
  do {
    const std::size_t n = std::min<std::size_t>(7, buffer_.size() - off);
    const bool last = off + n == buffer_.size();
    ++sub_sent_;
    CanFrame f;
    f.id = cob::sdo_tx + node_;
    f.len = 8;
    f.data[0] = static_cast<uint8_t>(sub_sent_ | (last ? 0x80 : 0));
    std::copy_n(buffer_.begin() + static_cast<std::ptrdiff_t>(off), n, &f.data[1]);
    off += n;
    queued_.push_back(f);
    if (last) break;
  } while (sub_sent_ < blksize_);
  resp = queued_[0];
  queued_pos_ = 1;
  state_ = State::block_upload;
}

// Everything of the block protocol: ccs 5 (block upload), ccs 6 (block download) and the
// sub-block segments of a block download, whose first byte is a sequence number.
bool SdoServer::block_request(const CanFrame& req, TimePoint now, CanFrame& resp) {
  const uint8_t cmd = req.data[0];
  const uint16_t index = static_cast<uint16_t>(req.data[1] | (req.data[2] << 8));
  const uint8_t sub = req.data[3];
  auto abort = [&](SdoErrc e) {
    state_ = State::idle;
    queued_.clear();
    queued_pos_ = 0;
    resp = make_abort(index_, sub_, static_cast<uint32_t>(e));
    return true;
  };
  deadline_.start(now, timeout_);

  if (state_ == State::block_download) {  // a segment: seqno | last flag, 7 data bytes
    const uint8_t seq = cmd & 0x7F;
    const bool last = cmd & 0x80;
    if (seq == seq_ + 1 && !last_seen_) {
      buffer_.insert(buffer_.end(), &req.data[1], &req.data[8]);
      seq_ = seq;
      last_seen_ = last;
      if (buffer_.size() > 0x10000 + 7) return abort(SdoErrc::no_memory);
    }
    if (seq != blksize_ && !last) return false;  // the sub-block goes on
    resp = response_header(0xA2, 0, 0);
    resp.data[1] = seq_;
    resp.data[2] = blksize_;
    resp.data[3] = 0;
    if (last_seen_) state_ = State::block_download_end;
    seq_ = 0;
    return true;
  }

  const uint8_t ccs = cmd >> 5;
  if (ccs == 6) {  // block download: initiate (cs 0) or end (cs 1)
    if ((cmd & 0x01) == 0) {
      state_ = State::idle;
      const OdEntry* e = od_.find(index, sub);
      if (!e) {
        resp = make_abort(index, sub,
                          static_cast<uint32_t>(od_.has_index(index) ? SdoErrc::no_subindex
                                                                     : SdoErrc::no_object));
        return true;
      }
      if (!e->writable()) {
        resp = make_abort(index, sub, static_cast<uint32_t>(SdoErrc::read_only));
        return true;
      }
      expected_ = (cmd & 0x02) ? (req.data[4] | (req.data[5] << 8) | (req.data[6] << 16) |
                                  (std::size_t{req.data[7]} << 24))
                               : 0;
      if (expected_ > 0x10000) {
        resp = make_abort(index, sub, static_cast<uint32_t>(SdoErrc::no_memory));
        return true;
      }
      crc_ = cmd & 0x04;
      index_ = index;
      sub_ = sub;
      buffer_.clear();
      blksize_ = blksize_wanted_;
      seq_ = 0;
      last_seen_ = false;
      state_ = State::block_download;
      resp = response_header(0xA4, index, sub);  // scs 5, server CRC support
      resp.data[4] = blksize_;
      return true;
    }
    if (state_ != State::block_download_end) return abort(SdoErrc::command);
    const std::size_t unused = (cmd >> 2) & 7;
    if (unused > buffer_.size()) return abort(SdoErrc::type_length_low);
    buffer_.resize(buffer_.size() - unused);
    state_ = State::idle;
    if (crc_) {
      const uint16_t crc = static_cast<uint16_t>(req.data[1] | (req.data[2] << 8));
      if (crc != sdo_crc16(buffer_)) return abort(SdoErrc::block_crc);
    }
    std::error_code ec;
    if (expected_ != 0 && buffer_.size() != expected_)
      ec = buffer_.size() > expected_ ? SdoErrc::type_length_high : SdoErrc::type_length_low;
    else
      ec = od_.write(index_, sub_, buffer_);
    if (ec) {
      resp = make_abort(index_, sub_, abort_code(ec));
      return true;
    }
    resp = response_header(0xA1, 0, 0);
    resp.data[1] = resp.data[2] = resp.data[3] = 0;
    return true;
  }

  // ccs 5: block upload
  switch (cmd & 0x03) {
    case 0: {  // initiate: blksize in byte 4, protocol switch threshold in byte 5
      state_ = State::idle;
      std::vector<uint8_t> data;
      if (std::error_code ec = od_.read(index, sub, data)) {
        resp = make_abort(index, sub, abort_code(ec));
        return true;
      }
      const uint8_t blk = req.data[4];
      if (blk < 1 || blk > 127) {
        resp = make_abort(index, sub, static_cast<uint32_t>(SdoErrc::block_size));
        return true;
      }
      const uint8_t pst = req.data[5];
      if (pst != 0 && data.size() <= pst) {  // protocol switch: answer as a normal upload
        CanFrame normal = req;
        normal.data[0] = 0x40;
        return on_request(normal, now, resp);
      }
      crc_ = cmd & 0x04;
      index_ = index;
      sub_ = sub;
      blksize_ = blk;
      buffer_ = std::move(data);
      offset_ = 0;
      state_ = State::block_upload_start;
      resp = response_header(0xC6, index, sub);  // scs 6, CRC support, size indicated
      const auto size = static_cast<uint32_t>(buffer_.size());
      for (int i = 0; i < 4; ++i) resp.data[4 + i] = static_cast<uint8_t>(size >> (8 * i));
      return true;
    }
    case 3:  // start upload
      if (state_ != State::block_upload_start) return abort(SdoErrc::command);
      send_upload_subblock(resp);
      return true;
    case 2: {  // block acknowledgement: last good sequence number, next block size
      if (state_ != State::block_upload) return abort(SdoErrc::command);
      const uint8_t ack = req.data[1];
      const uint8_t blk = req.data[2];
      if (ack > sub_sent_) return abort(SdoErrc::block_seq);
      if (blk < 1 || blk > 127) return abort(SdoErrc::block_size);
      offset_ = std::min(buffer_.size(), sub_start_ + std::size_t{ack} * 7);
      blksize_ = blk;
      const bool all = ack == sub_sent_ && (queued_.empty() || (queued_.back().data[0] & 0x80));
      if (all && offset_ == buffer_.size()) {
        // End: how many bytes of the last segment carry no data, and the CRC.
        const std::size_t in_last = buffer_.empty() ? 0 : (buffer_.size() - 1) % 7 + 1;
        resp = response_header(static_cast<uint8_t>(0xC1 | ((7 - in_last) << 2)), 0, 0);
        const uint16_t crc = crc_ ? sdo_crc16(buffer_) : 0;
        resp.data[1] = static_cast<uint8_t>(crc);
        resp.data[2] = static_cast<uint8_t>(crc >> 8);
        resp.data[3] = 0;
        queued_.clear();
        queued_pos_ = 0;
        state_ = State::block_upload_end;
        return true;
      }
      send_upload_subblock(resp);
      return true;
    }
    case 1:  // end response of the client
      if (state_ != State::block_upload_end) return abort(SdoErrc::command);
      state_ = State::idle;
      return false;
  }
  return false;
}

bool SdoServer::poll(TimePoint now, CanFrame& abort_frame) {
  if (state_ == State::idle || !deadline_.expired(now)) return false;
  state_ = State::idle;
  abort_frame = make_abort(index_, sub_, static_cast<uint32_t>(SdoErrc::timeout));
  return true;
}

}  // namespace krcell::canopen
