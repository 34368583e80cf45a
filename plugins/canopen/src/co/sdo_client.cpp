#include "krcell/canopen/co/sdo_client.h"

#include <algorithm>

#include "krcell/canopen/co/protocol.h"
#include "krcell/canopen/co/sdo_error.h"

namespace krcell::canopen {

void SdoClient::upload(uint16_t index, uint8_t sub, SdoCallback cb, bool block) {
  queue_.push_back(Request{true, index, sub, {}, std::move(cb), block});
}

void SdoClient::download(uint16_t index, uint8_t sub, std::vector<uint8_t> data, SdoCallback cb,
                         bool block) {
  queue_.push_back(Request{false, index, sub, std::move(data), std::move(cb), block});
}

CanFrame SdoClient::header(uint8_t cmd) const {
  CanFrame f;
  f.id = cob::sdo_rx + node_;
  f.len = 8;
  f.data[0] = cmd;
  f.data[1] = static_cast<uint8_t>(cur_.index);
  f.data[2] = static_cast<uint8_t>(cur_.index >> 8);
  f.data[3] = cur_.sub;
  return f;
}

void SdoClient::send_abort(TxQueue& tx, uint32_t code) {
  CanFrame f = header(0x80);
  for (int i = 0; i < 4; ++i) f.data[4 + i] = static_cast<uint8_t>(code >> (8 * i));
  tx.push(f);
}

void SdoClient::finish(std::error_code ec) {
  active_ = false;
  Request r = std::move(cur_);
  cur_ = Request{};
  if (r.cb) {
    if (ec || !r.upload) {
      r.cb(ec, r.index, r.sub, {});
    } else {
      r.cb(ec, r.index, r.sub, r.data);
    }
  }
}

void SdoClient::start(TimePoint now, TxQueue& tx) {
  cur_ = std::move(queue_.front());
  queue_.pop_front();
  active_ = true;
  phase_ = Phase::initiate;
  toggle_ = false;
  offset_ = 0;
  size_ = 0;
  deadline_.start(now, timeout_);
  if (cur_.block) {
    seq_ = 0;
    last_seen_ = false;
    crc_ = false;
    if (cur_.upload) {
      cur_.data.clear();
      CanFrame f = header(0xA4);  // ccs 5, client CRC support, initiate
      f.data[4] = blksize_wanted_;
      f.data[5] = 0;  // no protocol switch
      tx.push(f);
    } else {
      CanFrame f = header(0xC6);  // ccs 6, client CRC support, size indicated, initiate
      const std::size_t n = cur_.data.size();
      for (int i = 0; i < 4; ++i) f.data[4 + i] = static_cast<uint8_t>(n >> (8 * i));
      tx.push(f);
    }
    return;
  }
  if (cur_.upload) {
    cur_.data.clear();
    tx.push(header(0x40));
    return;
  }
  const std::size_t n = cur_.data.size();
  if (n >= 1 && n <= 4) {
    CanFrame f = header(static_cast<uint8_t>(0x23 | ((4 - n) << 2)));
    std::copy(cur_.data.begin(), cur_.data.end(), &f.data[4]);
    tx.push(f);
  } else {
    CanFrame f = header(0x21);
    for (int i = 0; i < 4; ++i) f.data[4 + i] = static_cast<uint8_t>(n >> (8 * i));
    tx.push(f);
  }
}

void SdoClient::send_next_download_segment(TimePoint now, TxQueue& tx) {
  const std::size_t n = std::min<std::size_t>(7, cur_.data.size() - offset_);
  const bool last = offset_ + n == cur_.data.size();
  CanFrame f;
  f.id = cob::sdo_rx + node_;
  f.len = 8;
  f.data[0] = static_cast<uint8_t>((toggle_ ? 0x10 : 0) | ((7 - n) << 1) | (last ? 1 : 0));
  std::copy_n(cur_.data.begin() + static_cast<std::ptrdiff_t>(offset_), n, &f.data[1]);
  offset_ += n;
  tx.push(f);
  deadline_.start(now, timeout_);
}

void SdoClient::send_download_subblock(TimePoint now, TxQueue& tx) {
  sub_start_ = offset_;
  sub_sent_ = 0;
  std::size_t off = offset_;
  do {
    const std::size_t n = std::min<std::size_t>(7, cur_.data.size() - off);
    const bool last = off + n == cur_.data.size();
    ++sub_sent_;
    CanFrame f;
    f.id = cob::sdo_rx + node_;
    f.len = 8;
    f.data[0] = static_cast<uint8_t>(sub_sent_ | (last ? 0x80 : 0));
    std::copy_n(cur_.data.begin() + static_cast<std::ptrdiff_t>(off), n, &f.data[1]);
    off += n;
    tx.push(f);
    if (last) break;
  } while (sub_sent_ < blksize_);
  phase_ = Phase::block_sub;
  deadline_.start(now, timeout_);
}

void SdoClient::on_block_response(const CanFrame& f, TimePoint now, TxQueue& tx) {
  const uint8_t cmd = f.data[0];
  const uint8_t scs = cmd >> 5;
  const uint16_t index = static_cast<uint16_t>(f.data[1] | (f.data[2] << 8));
  const uint8_t sub = f.data[3];
  auto protocol_error = [&](SdoErrc e) {
    send_abort(tx, static_cast<uint32_t>(e));
    finish(e);
  };
  deadline_.start(now, timeout_);

  if (cur_.upload) {
    if (phase_ == Phase::initiate) {
      if (scs == 2) {  // the server switched to a normal upload: continue as one
        cur_.block = false;
        on_response(f, now, tx);
        return;
      }
      if (scs != 6 || (cmd & 0x01) != 0) return protocol_error(SdoErrc::command);
      if (index != cur_.index || sub != cur_.sub)
        return protocol_error(SdoErrc::param_incompatible);
      crc_ = cmd & 0x04;
      size_ =
          (cmd & 0x02)
              ? (f.data[4] | (f.data[5] << 8) | (f.data[6] << 16) | (std::size_t{f.data[7]} << 24))
              : 0;
      if (size_ > 0x10000) return protocol_error(SdoErrc::no_memory);
      blksize_ = blksize_wanted_;
      seq_ = 0;
      phase_ = Phase::block_sub;
      tx.push(header(0xA3));  // start upload
      return;
    }
    if (phase_ == Phase::block_sub) {  // a segment: seqno | last flag, 7 data bytes
      const uint8_t seq = cmd & 0x7F;
      const bool last = cmd & 0x80;
      if (seq == seq_ + 1 && !last_seen_) {
        cur_.data.insert(cur_.data.end(), &f.data[1], &f.data[8]);
        seq_ = seq;
        last_seen_ = last;
        if (cur_.data.size() > 0x10000 + 7) return protocol_error(SdoErrc::no_memory);
      }
      if (seq != blksize_ && !last) return;
      if (seq_ != seq) ++block_stats_.repeated;
      CanFrame ack = header(0xA2);
      ack.data[1] = seq_;
      ack.data[2] = blksize_;
      ack.data[3] = 0;
      tx.push(ack);
      seq_ = 0;
      if (last_seen_) phase_ = Phase::block_end;
      return;
    }
    // block_end: scs 6, ss 1, unused bytes of the last segment, CRC
    if (scs != 6 || (cmd & 0x01) != 1) return protocol_error(SdoErrc::command);
    const std::size_t unused = (cmd >> 2) & 7;
    if (unused > cur_.data.size()) return protocol_error(SdoErrc::type_length_low);
    cur_.data.resize(cur_.data.size() - unused);
    if (size_ != 0 && cur_.data.size() != size_)
      return protocol_error(cur_.data.size() > size_ ? SdoErrc::type_length_high
                                                     : SdoErrc::type_length_low);
    if (crc_ && static_cast<uint16_t>(f.data[1] | (f.data[2] << 8)) != sdo_crc16(cur_.data))
      return protocol_error(SdoErrc::block_crc);
    CanFrame end = header(0xA1);
    end.data[1] = end.data[2] = end.data[3] = 0;
    tx.push(end);
    ++block_stats_.transfers;
    finish({});
    return;
  }

  // block download: responses have scs 5
  if (scs != 5) return protocol_error(SdoErrc::command);
  switch (cmd & 0x03) {
    case 0:  // initiate response
      if (phase_ != Phase::initiate) return protocol_error(SdoErrc::command);
      if (index != cur_.index || sub != cur_.sub)
        return protocol_error(SdoErrc::param_incompatible);
      crc_ = cmd & 0x04;
      blksize_ = f.data[4];
      if (blksize_ < 1 || blksize_ > 127) return protocol_error(SdoErrc::block_size);
      offset_ = 0;
      send_download_subblock(now, tx);
      return;
    case 2: {  // sub-block acknowledgement
      if (phase_ != Phase::block_sub) return protocol_error(SdoErrc::command);
      const uint8_t ack = f.data[1];
      if (ack > sub_sent_) return protocol_error(SdoErrc::block_seq);
      const uint8_t blk = f.data[2];
      if (blk < 1 || blk > 127) return protocol_error(SdoErrc::block_size);
      blksize_ = blk;
      if (ack < sub_sent_) ++block_stats_.repeated;
      offset_ = std::min(cur_.data.size(), sub_start_ + std::size_t{ack} * 7);
      const bool last_acked =
          ack == sub_sent_ && sub_start_ + std::size_t{ack} * 7 >= cur_.data.size();
      if (last_acked) {
        const std::size_t in_last = cur_.data.empty() ? 0 : (cur_.data.size() - 1) % 7 + 1;
        CanFrame end;
        end.id = cob::sdo_rx + node_;
        end.len = 8;
        end.data[0] = static_cast<uint8_t>(0xC1 | ((7 - in_last) << 2));
        const uint16_t crc = crc_ ? sdo_crc16(cur_.data) : 0;
        end.data[1] = static_cast<uint8_t>(crc);
        end.data[2] = static_cast<uint8_t>(crc >> 8);
        tx.push(end);
        phase_ = Phase::block_end;
        return;
      }
      send_download_subblock(now, tx);
      return;
    }
    case 1:  // end response
      if (phase_ != Phase::block_end) return protocol_error(SdoErrc::command);
      ++block_stats_.transfers;
      finish({});
      return;
    default:
      return protocol_error(SdoErrc::command);
  }
}

void SdoClient::on_response(const CanFrame& f, TimePoint now, TxQueue& tx) {
  if (!active_ || f.len != 8 || f.remote()) return;  // stray or malformed: ignore
  const uint8_t cmd = f.data[0];
  const uint8_t scs = cmd >> 5;
  const uint16_t index = static_cast<uint16_t>(f.data[1] | (f.data[2] << 8));
  const uint8_t sub = f.data[3];

  if (cmd == 0x80) {
    if (phase_ == Phase::initiate && (index != cur_.index || sub != cur_.sub)) return;
    uint32_t code = f.data[4] | (f.data[5] << 8) | (f.data[6] << 16) | (uint32_t{f.data[7]} << 24);
    if (cur_.block && phase_ == Phase::initiate &&
        code == static_cast<uint32_t>(SdoErrc::command)) {
      // The server has no block transfer: the same request again, segmented.
      ++block_stats_.fallbacks;
      cur_.block = false;
      queue_.push_front(std::move(cur_));
      cur_ = Request{};
      active_ = false;
      start(now, tx);
      return;
    }
    finish(std::error_code(static_cast<int>(code), sdo_category()));
    return;
  }
  if (cur_.block) {
    on_block_response(f, now, tx);
    return;
  }

  auto protocol_error = [&](SdoErrc e) {
    send_abort(tx, static_cast<uint32_t>(e));
    finish(e);
  };

  if (cur_.upload) {
    if (phase_ == Phase::initiate) {
      if (scs != 2) return protocol_error(SdoErrc::command);
      if (index != cur_.index || sub != cur_.sub)
        return protocol_error(SdoErrc::param_incompatible);
      if (cmd & 0x02) {  // expedited
        std::size_t n = (cmd & 0x01) ? 4 - ((cmd >> 2) & 3) : 4;
        cur_.data.assign(&f.data[4], &f.data[4] + n);
        finish({});
        return;
      }
      size_ =
          (cmd & 0x01)
              ? (f.data[4] | (f.data[5] << 8) | (f.data[6] << 16) | (std::size_t{f.data[7]} << 24))
              : 0;
      phase_ = Phase::segments;
      CanFrame req;
      req.id = cob::sdo_rx + node_;
      req.len = 8;
      req.data[0] = 0x60;
      tx.push(req);
      deadline_.start(now, timeout_);
      return;
    }
    if (scs != 0) return protocol_error(SdoErrc::command);
    if (((cmd & 0x10) != 0) != toggle_) return protocol_error(SdoErrc::toggle);
    std::size_t n = 7 - ((cmd >> 1) & 7);
    cur_.data.insert(cur_.data.end(), &f.data[1], &f.data[1] + n);
    if (cur_.data.size() > 0x10000) return protocol_error(SdoErrc::no_memory);
    if (cmd & 0x01) {
      if (size_ != 0 && cur_.data.size() != size_) {
        return protocol_error(cur_.data.size() > size_ ? SdoErrc::type_length_high
                                                       : SdoErrc::type_length_low);
      }
      finish({});
      return;
    }
    toggle_ = !toggle_;
    CanFrame req;
    req.id = cob::sdo_rx + node_;
    req.len = 8;
    req.data[0] = static_cast<uint8_t>(0x60 | (toggle_ ? 0x10 : 0));
    tx.push(req);
    deadline_.start(now, timeout_);
    return;
  }

  // download
  if (phase_ == Phase::initiate) {
    if (scs != 3) return protocol_error(SdoErrc::command);
    if (index != cur_.index || sub != cur_.sub) return protocol_error(SdoErrc::param_incompatible);
    const std::size_t n = cur_.data.size();
    if (n >= 1 && n <= 4) {
      finish({});
      return;
    }
    phase_ = Phase::segments;
    send_next_download_segment(now, tx);
    return;
  }
  if (scs != 1) return protocol_error(SdoErrc::command);
  if (((cmd & 0x10) != 0) != toggle_) return protocol_error(SdoErrc::toggle);
  toggle_ = !toggle_;
  if (offset_ == cur_.data.size()) {
    finish({});
    return;
  }
  send_next_download_segment(now, tx);
}

void SdoClient::poll(TimePoint now, TxQueue& tx) {
  if (active_ && deadline_.expired(now)) {
    send_abort(tx, static_cast<uint32_t>(SdoErrc::timeout));
    finish(SdoErrc::timeout);
  }
  if (!active_ && !queue_.empty()) start(now, tx);
}

void SdoClient::cancel_all(std::error_code ec) {
  std::deque<Request> q = std::move(queue_);
  queue_.clear();
  if (active_) finish(ec);
  for (auto& r : q) {
    if (r.cb) r.cb(ec, r.index, r.sub, {});
  }
}

}  // namespace krcell::canopen
