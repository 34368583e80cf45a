#include "krcell/canopen/co/slave.h"

#include <chrono>

#include "krcell/canopen/co/sdo_error.h"

namespace krcell::canopen {

using namespace std::chrono_literals;

void add_communication_objects(ObjectDictionary& od, uint8_t node_id, uint32_t device_type,
                               uint32_t vendor, uint32_t product, uint32_t revision,
                               uint32_t serial) {
  od.add(0x1000, 0, DataType::uint32, Access::ro, device_type, false, "Device type");
  od.add(0x1001, 0, DataType::uint8, Access::ro, 0, true, "Error register");
  od.add(0x1017, 0, DataType::uint16, Access::rw, 0, false, "Producer heartbeat time");
  od.add(0x1018, 0, DataType::uint8, Access::ro, 4, false, "Identity object");
  od.add(0x1018, 1, DataType::uint32, Access::ro, vendor, false, "Vendor-ID");
  od.add(0x1018, 2, DataType::uint32, Access::ro, product, false, "Product code");
  od.add(0x1018, 3, DataType::uint32, Access::ro, revision, false, "Revision number");
  od.add(0x1018, 4, DataType::uint32, Access::ro, serial, false, "Serial number");
  for (int n = 0; n < 4; ++n) {
    const uint16_t r = static_cast<uint16_t>(0x1400 + n), rm = static_cast<uint16_t>(0x1600 + n);
    const uint16_t t = static_cast<uint16_t>(0x1800 + n), tm = static_cast<uint16_t>(0x1A00 + n);
    const uint32_t inval = n >= 2 ? cob::invalid : 0;
    od.add(r, 0, DataType::uint8, Access::ro, 2);
    od.add(r, 1, DataType::uint32, Access::rw, (cob::rpdo[n] + node_id) | inval);
    od.add(r, 2, DataType::uint8, Access::rw, transmission::event_profile);
    od.add(rm, 0, DataType::uint8, Access::rw, 0);
    for (uint8_t s = 1; s <= 8; ++s) od.add(rm, s, DataType::uint32, Access::rw, 0);
    od.add(t, 0, DataType::uint8, Access::ro, 5);
    od.add(t, 1, DataType::uint32, Access::rw, (cob::tpdo[n] + node_id) | inval);
    od.add(t, 2, DataType::uint8, Access::rw, transmission::event_profile);
    od.add(t, 3, DataType::uint16, Access::rw, 0);  // inhibit time, 100 us
    od.add(t, 5, DataType::uint16, Access::rw, 0);  // event timer, ms
    od.add(tm, 0, DataType::uint8, Access::rw, 0);
    for (uint8_t s = 1; s <= 8; ++s) od.add(tm, s, DataType::uint32, Access::rw, 0);
  }
}

Slave::Slave(Channel& ch, const Clock& clock, ObjectDictionary od, uint8_t node_id)
    : ch_(ch),
      clock_(clock),
      od_(std::move(od)),
      od_power_on_(od_),
      node_(node_id),
      sdo_(od_, node_id) {}

void Slave::start() {
  started_ = true;
  boot_up();
  poll();
}

void Slave::boot_up() {
  sdo_.reset();
  tpdo_ = {};
  rpdo_ = {};
  tx_.push(CanFrame::make(cob::heartbeat + node_, {0x00}));
  state_ = NmtState::preoperational;
  heartbeat_.stop();
}

void Slave::reset_communication() {
  // Communication objects (0x1000..0x1FFF) go back to their power-on values.
  for (const auto& [k, e] : od_power_on_.entries()) {
    if (e.index < 0x1000 || e.index >= 0x2000) continue;
    if (OdEntry* cur = od_.find(e.index, e.subindex)) cur->value = e.value;
  }
  boot_up();
}

uint32_t Slave::tpdo_cob(int n) const noexcept {
  return static_cast<uint32_t>(od_.get(static_cast<uint16_t>(0x1800 + n), 1, cob::invalid));
}
uint32_t Slave::rpdo_cob(int n) const noexcept {
  return static_cast<uint32_t>(od_.get(static_cast<uint16_t>(0x1400 + n), 1, cob::invalid));
}

void Slave::send_emcy(uint16_t code, uint8_t error_register, std::array<uint8_t, 5> mfr) {
  od_.set(0x1001, 0, error_register);
  CanFrame f = CanFrame::make(cob::emcy + node_,
                              {static_cast<uint8_t>(code), static_cast<uint8_t>(code >> 8),
                               error_register, mfr[0], mfr[1], mfr[2], mfr[3], mfr[4]});
  if (state_ != NmtState::stopped) tx_.push(f);
}

void Slave::poll() {
  const TimePoint now = clock_.now();
  CanFrame f;
  std::error_code ec;
  while (ch_.receive(f, ec)) handle(f, now);
  if (!started_) return;

  CanFrame abort;
  if (sdo_.poll(now, abort)) tx_.push(abort);

  const uint64_t hb_ms = od_.get(0x1017, 0);
  if (hb_ms == 0 || !heartbeat_enabled_) {
    heartbeat_.stop();
  } else {
    if (!heartbeat_.armed()) heartbeat_.start(now, std::chrono::milliseconds(hb_ms));
    if (heartbeat_.expired(now)) {
      tx_.push(CanFrame::make(cob::heartbeat + node_, {static_cast<uint8_t>(state_)}));
      TimePoint next = heartbeat_.at() + std::chrono::milliseconds(hb_ms);
      if (next <= now) next = now + std::chrono::milliseconds(hb_ms);
      heartbeat_.start(next, Duration{0});
    }
  }
  if (state_ == NmtState::operational) run_tpdo_events(now);
  tx_.flush(ch_);
}

void Slave::handle(const CanFrame& f, TimePoint now) {
  if (f.error() || f.extended() || f.remote()) return;
  const uint32_t id = f.cob_id();
  if (id == cob::nmt) {
    handle_nmt(f);
    return;
  }
  if (!started_) return;
  if (id == cob::sync) {
    if (state_ == NmtState::operational) on_sync_received(now);
    return;
  }
  if (id == cob::sdo_rx + node_) {
    if (state_ == NmtState::stopped) return;
    CanFrame resp;
    if (sdo_.on_request(f, now, resp)) tx_.push(resp);
    while (sdo_.take_queued(resp)) tx_.push(resp);  // block upload segments
    return;
  }
  if (state_ != NmtState::operational) return;
  for (int n = 0; n < 4; ++n) {
    const uint32_t c = rpdo_cob(n);
    if ((c & cob::invalid) || (c & 0x7FF) != id) continue;
    const uint8_t type = static_cast<uint8_t>(od_.get(static_cast<uint16_t>(0x1400 + n), 2));
    if (transmission::is_sync(type)) {
      rpdo_[n].pending = f.data;
      rpdo_[n].pending_len = f.len;
      rpdo_[n].has_pending = true;
    } else {
      apply_rpdo(n, f.data.data(), f.len);
    }
  }
}

void Slave::handle_nmt(const CanFrame& f) {
  if (f.len != 2) return;
  if (f.data[1] != 0 && f.data[1] != node_) return;
  if (!started_) return;
  const auto cmd = static_cast<NmtCommand>(f.data[0]);
  switch (cmd) {
    case NmtCommand::start:
      state_ = NmtState::operational;
      break;
    case NmtCommand::stop:
      state_ = NmtState::stopped;
      break;
    case NmtCommand::enter_preoperational:
      state_ = NmtState::preoperational;
      break;
    case NmtCommand::reset_node:
      // Every object back to its power-on value (the write hook stays installed).
      for (const auto& [k, e] : od_power_on_.entries()) {
        if (OdEntry* cur = od_.find(e.index, e.subindex)) cur->value = e.value;
      }
      boot_up();
      break;
    case NmtCommand::reset_communication:
      reset_communication();
      break;
    default:
      return;  // unknown command specifier: ignore
  }
  if (on_nmt) on_nmt(cmd);
}

void Slave::on_sync_received(TimePoint now) {
  ++sync_count_;
  for (int n = 0; n < 4; ++n) {
    if (rpdo_[n].has_pending) {
      rpdo_[n].has_pending = false;
      apply_rpdo(n, rpdo_[n].pending.data(), rpdo_[n].pending_len);
    }
  }
  if (on_sync) on_sync();
  for (int n = 0; n < 4; ++n) {
    if (tpdo_cob(n) & cob::invalid) continue;
    const uint8_t type = static_cast<uint8_t>(od_.get(static_cast<uint16_t>(0x1800 + n), 2));
    if (!transmission::is_sync(type)) continue;
    std::array<uint8_t, 8> data{};
    uint8_t len = 0;
    if (!pack_tpdo(n, data, len)) continue;
    TpdoState& st = tpdo_[n];
    if (type == transmission::sync_acyclic) {
      bool changed = !st.sent_once || len != st.last_len || data != st.last || st.forced;
      if (changed) send_tpdo(n, data, len, now);
    } else if (++st.sync_counter >= type) {
      st.sync_counter = 0;
      send_tpdo(n, data, len, now);
    }
  }
}

bool Slave::pack_tpdo(int n, std::array<uint8_t, 8>& data, uint8_t& len) const {
  const uint16_t map = static_cast<uint16_t>(0x1A00 + n);
  const unsigned count = static_cast<unsigned>(od_.get(map, 0));
  unsigned offset = 0;
  data.fill(0);
  for (unsigned s = 1; s <= count && s <= 8; ++s) {
    PdoMapEntry e =
        PdoMapEntry::decode(static_cast<uint32_t>(od_.get(map, static_cast<uint8_t>(s))));
    if (offset + e.bits > 64) return false;
    const OdEntry* obj = od_.find(e.index, e.subindex);
    uint64_t v = obj ? obj->as_uint() : 0;
    put_bits(data.data(), offset, e.bits, v);
    offset += e.bits;
  }
  len = static_cast<uint8_t>((offset + 7) / 8);
  return count > 0;
}

void Slave::send_tpdo(int n, const std::array<uint8_t, 8>& data, uint8_t len, TimePoint now) {
  CanFrame f;
  f.id = tpdo_cob(n) & 0x7FF;
  f.len = len;
  f.data = data;
  tx_.push(f);
  TpdoState& st = tpdo_[n];
  st.last = data;
  st.last_len = len;
  st.sent_once = true;
  st.forced = false;
  st.last_tx = now;
  ++tpdo_count_;
  const uint64_t ev_ms = od_.get(static_cast<uint16_t>(0x1800 + n), 5);
  if (ev_ms > 0) st.event_timer.start(now, std::chrono::milliseconds(ev_ms));
}

void Slave::run_tpdo_events(TimePoint now) {
  for (int n = 0; n < 4; ++n) {
    if (tpdo_cob(n) & cob::invalid) continue;
    const uint16_t comm = static_cast<uint16_t>(0x1800 + n);
    const uint8_t type = static_cast<uint8_t>(od_.get(comm, 2));
    if (!transmission::is_event(type)) continue;
    std::array<uint8_t, 8> data{};
    uint8_t len = 0;
    if (!pack_tpdo(n, data, len)) continue;
    TpdoState& st = tpdo_[n];
    const Duration inhibit = std::chrono::microseconds(100 * od_.get(comm, 3));
    bool due = !st.sent_once || st.forced || len != st.last_len || data != st.last ||
               st.event_timer.expired(now);
    if (due && (!st.sent_once || now - st.last_tx >= inhibit)) send_tpdo(n, data, len, now);
  }
}

void Slave::apply_rpdo(int n, const uint8_t* data, uint8_t len) {
  const uint16_t map = static_cast<uint16_t>(0x1600 + n);
  const unsigned count = static_cast<unsigned>(od_.get(map, 0));
  unsigned offset = 0;
  for (unsigned s = 1; s <= count && s <= 8; ++s) {
    PdoMapEntry e =
        PdoMapEntry::decode(static_cast<uint32_t>(od_.get(map, static_cast<uint8_t>(s))));
    offset += e.bits;
  }
  if (count == 0 || offset > 8u * len) return;  // too short: ignore (CiA 301 would send EMCY)
  offset = 0;
  for (unsigned s = 1; s <= count && s <= 8; ++s) {
    PdoMapEntry e =
        PdoMapEntry::decode(static_cast<uint32_t>(od_.get(map, static_cast<uint8_t>(s))));
    od_.set(e.index, e.subindex, get_bits(data, offset, e.bits));
    offset += e.bits;
  }
  ++rpdo_count_;
  if (on_rpdo) on_rpdo(n);
}

}  // namespace krcell::canopen
