#include "krcell/canopen/co/master.h"

#include <cstdio>
#include <set>
#include <stdexcept>

#include "krcell/canopen/co/sdo_error.h"

namespace krcell::canopen {

using namespace std::chrono_literals;

const char* to_string(NodeState s) noexcept {
  switch (s) {
    case NodeState::waiting_boot:
      return "waiting for boot-up";
    case NodeState::identifying:
      return "checking identity";
    case NodeState::configuring:
      return "configuring";
    case NodeState::operational:
      return "operational";
    case NodeState::lost:
      return "lost";
    case NodeState::failed:
      return "configuration failed";
    case NodeState::stopped:
      return "stopped";
  }
  return "?";
}

namespace {

std::string hex(uint32_t v, int width) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*X", width, v);
  return buf;
}

std::vector<uint8_t> le(uint64_t v, std::size_t n) {
  std::vector<uint8_t> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<uint8_t>(v >> (8 * i));
  return out;
}

uint32_t default_cob(uint32_t base, const PdoConfig& p, uint8_t node) {
  return p.cob_id != 0 ? (p.cob_id & 0x7FF) : base + node;
}

uint8_t pdo_bytes(const PdoConfig& p) {
  return p.map.empty() ? 8 : static_cast<uint8_t>((mapped_bits(p.map) + 7) / 8);
}

}  // namespace

void validate(const MasterConfig& cfg) {
  std::set<uint8_t> ids;
  std::set<uint32_t> cobs;
  auto claim = [&](uint32_t c, const std::string& who) {
    if (c == cob::nmt || c == cob::sync || c > 0x7FF)
      throw std::invalid_argument(who + ": COB-ID " + hex(c, 3) + " is reserved or out of range");
    if (!cobs.insert(c).second)
      throw std::invalid_argument(who + ": COB-ID " + hex(c, 3) + " is used twice");
  };
  if (cfg.sync_period < Duration{0}) throw std::invalid_argument("sync period is negative");
  for (const NodeConfig& n : cfg.nodes) {
    const std::string who = "node " + std::to_string(n.id);
    if (n.id < 1 || n.id > 127) throw std::invalid_argument(who + ": node-id must be 1..127");
    if (!ids.insert(n.id).second) throw std::invalid_argument(who + ": node-id used twice");
    claim(cob::heartbeat + n.id, who + " heartbeat");
    claim(cob::emcy + n.id, who + " EMCY");
    claim(cob::sdo_tx + n.id, who + " SDO");
    claim(cob::sdo_rx + n.id, who + " SDO");
    for (int p = 0; p < 4; ++p) {
      for (int dir = 0; dir < 2; ++dir) {
        const PdoConfig& pc = dir == 0 ? n.tpdo[p] : n.rpdo[p];
        const std::string pw = who + (dir == 0 ? " TPDO" : " RPDO") + std::to_string(p + 1);
        if (!pc.enabled) continue;
        claim(default_cob(dir == 0 ? cob::tpdo[p] : cob::rpdo[p], pc, n.id), pw);
        if (mapped_bits(pc.map) > 64) throw std::invalid_argument(pw + ": mapping exceeds 64 bits");
        if (pc.map.size() > 8) throw std::invalid_argument(pw + ": more than 8 mapping entries");
        if (pc.transmission > 240 && pc.transmission < 254)
          throw std::invalid_argument(pw + ": transmission type " +
                                      std::to_string(pc.transmission) + " is not supported");
        for (const PdoMapEntry& e : pc.map) {
          if (e.bits == 0) throw std::invalid_argument(pw + ": mapping entry of length 0");
          if (!n.eds) continue;
          const OdEntry* o = n.eds->find(e.index, e.subindex);
          const std::string obj = hex(e.index, 4) + ":" + hex(e.subindex, 2).substr(2);
          if (!o) throw std::invalid_argument(pw + ": object " + obj + " is not in the EDS");
          if (!o->pdo_mappable)
            throw std::invalid_argument(pw + ": object " + obj + " is not PDO-mappable");
          std::size_t sz = type_size(o->type) * 8;
          if (o->type == DataType::boolean) sz = e.bits == 1 ? 1 : 8;
          if (sz != e.bits)
            throw std::invalid_argument(pw + ": object " + obj + " has " + std::to_string(sz) +
                                        " bits, mapped with " + std::to_string(e.bits));
        }
      }
    }
    if (n.eds) {
      for (const SdoWrite& w : n.boot_writes) {
        const OdEntry* o = n.eds->find(w.index, w.subindex);
        const std::string obj = hex(w.index, 4) + ":" + hex(w.subindex, 2).substr(2);
        if (!o) throw std::invalid_argument(who + ": boot write to " + obj + ", not in the EDS");
        if (!o->writable()) throw std::invalid_argument(who + ": boot write to read-only " + obj);
        std::size_t sz = type_size(o->type);
        if (sz != 0 && sz != w.data.size())
          throw std::invalid_argument(who + ": boot write to " + obj + " has " +
                                      std::to_string(w.data.size()) + " bytes, object has " +
                                      std::to_string(sz));
      }
    }
  }
}

Master::Master(Channel& ch, const Clock& clock, MasterConfig cfg)
    : ch_(ch), clock_(clock), cfg_(std::move(cfg)) {
  validate(cfg_);
  node_index_.fill(-1);
  nodes_.resize(cfg_.nodes.size());
  for (std::size_t i = 0; i < cfg_.nodes.size(); ++i) {
    Node& n = nodes_[i];
    n.cfg = cfg_.nodes[i];
    n.sdo = std::make_unique<SdoClient>(n.cfg.id, cfg_.sdo_timeout);
    const uint8_t id = n.cfg.id;
    node_index_[id] = static_cast<int16_t>(i);
    const uint8_t ni = static_cast<uint8_t>(i);
    routes_[cob::heartbeat + id] = {Route::heartbeat, ni, 0};
    routes_[cob::emcy + id] = {Route::emcy, ni, 0};
    routes_[cob::sdo_tx + id] = {Route::sdo, ni, 0};
    for (int p = 0; p < 4; ++p) {
      if (n.cfg.tpdo[p].enabled)
        routes_[tpdo_cob(n, p)] = {Route::tpdo, ni, static_cast<uint8_t>(p)};
      n.tpdo_len[p] = pdo_bytes(n.cfg.tpdo[p]);
      n.rpdo_len[p] = pdo_bytes(n.cfg.rpdo[p]);
    }
    const uint16_t hb = n.cfg.heartbeat_ms;
    n.heartbeat_timeout = n.cfg.heartbeat_timeout_ms != 0
                              ? Duration(std::chrono::milliseconds(n.cfg.heartbeat_timeout_ms))
                              : Duration(std::chrono::microseconds(1500 * hb) + 5ms);
  }
}

uint32_t Master::tpdo_cob(const Node& n, int p) const noexcept {
  return default_cob(cob::tpdo[p], n.cfg.tpdo[p], n.cfg.id);
}
uint32_t Master::rpdo_cob(const Node& n, int p) const noexcept {
  return default_cob(cob::rpdo[p], n.cfg.rpdo[p], n.cfg.id);
}

Master::Node* Master::find(uint8_t node) noexcept {
  if (node > 127 || node_index_[node] < 0) return nullptr;
  return &nodes_[static_cast<std::size_t>(node_index_[node])];
}
const Master::Node* Master::find(uint8_t node) const noexcept {
  if (node > 127 || node_index_[node] < 0) return nullptr;
  return &nodes_[static_cast<std::size_t>(node_index_[node])];
}

void Master::emit(MasterEvent ev) {
  if (events_) events_(ev);
}

void Master::start() {
  started_ = true;
  const TimePoint now = clock_.now();
  // Frames that queued up before the start (e.g. boot-up messages) are stale: every node is
  // reset now and answers with a fresh boot-up.
  CanFrame stale;
  std::error_code ec;
  for (int i = 0; i < 4096 && ch_.receive(stale, ec); ++i) {
  }
  tx_.push(CanFrame::make(cob::nmt, {static_cast<uint8_t>(NmtCommand::reset_communication), 0}));
  for (Node& n : nodes_) begin_boot(n, now, false);
  next_sync_ = now + cfg_.sync_period;
  tx_.flush(ch_);
}

void Master::begin_boot(Node& n, TimePoint now, bool send_reset) {
  ++n.boot_generation;
  n.sdo->cancel_all(SdoErrc::data_state);
  n.state = NodeState::waiting_boot;
  n.tpdo_valid.fill(false);
  n.heartbeat_deadline.stop();
  n.boot_deadline.start(now, cfg_.boot_timeout);
  if (send_reset) {
    tx_.push(CanFrame::make(cob::nmt,
                            {static_cast<uint8_t>(NmtCommand::reset_communication), n.cfg.id}));
  }
}

void Master::nmt(NmtCommand cmd, uint8_t node) {
  tx_.push(CanFrame::make(cob::nmt, {static_cast<uint8_t>(cmd), node}));
  const TimePoint now = clock_.now();
  for (Node& n : nodes_) {
    if (node != 0 && n.cfg.id != node) continue;
    switch (cmd) {
      case NmtCommand::reset_node:
      case NmtCommand::reset_communication:
        begin_boot(n, now, false);
        break;
      case NmtCommand::stop:
      case NmtCommand::enter_preoperational:
        if (n.state == NodeState::operational) {
          n.state = NodeState::stopped;
          n.tpdo_valid.fill(false);
        }
        break;
      case NmtCommand::start:
        if (n.state == NodeState::stopped) {
          n.state = NodeState::operational;
          n.start_confirmed = false;
          n.start_time = now;
          n.rpdo_dirty.fill(true);
          n.rpdo_sent_once.fill(false);
          n.heartbeat_deadline.start(now, n.heartbeat_timeout);
        }
        break;
    }
  }
}

void Master::sdo_read(uint8_t node, uint16_t index, uint8_t sub, SdoCallback cb, bool block) {
  Node* n = find(node);
  if (!n) {
    if (cb) cb(SdoErrc::no_sdo, index, sub, {});
    return;
  }
  n->sdo->upload(index, sub, std::move(cb), block);
}

void Master::sdo_write(uint8_t node, uint16_t index, uint8_t sub, std::vector<uint8_t> data,
                       SdoCallback cb, bool block) {
  Node* n = find(node);
  if (!n) {
    if (cb) cb(SdoErrc::no_sdo, index, sub, {});
    return;
  }
  n->sdo->download(index, sub, std::move(data), std::move(cb), block);
}

bool Master::tpdo(uint8_t node, int p, std::array<uint8_t, 8>& data, TimePoint* received,
                  uint64_t* count) const noexcept {
  const Node* n = find(node);
  if (!n || p < 0 || p > 3 || n->state != NodeState::operational || !n->tpdo_valid[p]) return false;
  data = n->tpdo_data[p];
  if (received) *received = n->tpdo_time[p];
  if (count) *count = n->tpdo_count[p];
  return true;
}

bool Master::set_rpdo(uint8_t node, int p, const std::array<uint8_t, 8>& data) noexcept {
  Node* n = find(node);
  if (!n || p < 0 || p > 3 || !n->cfg.rpdo[p].enabled) return false;
  if (n->rpdo_data[p] != data) {
    n->rpdo_data[p] = data;
    n->rpdo_dirty[p] = true;
  }
  return true;
}

NodeState Master::node_state(uint8_t node) const noexcept {
  const Node* n = find(node);
  return n ? n->state : NodeState::failed;
}

void Master::poll() {
  const TimePoint now = clock_.now();
  CanFrame f;
  std::error_code ec;
  // Bounded per call so that a flooded bus cannot starve the timers.
  for (int i = 0; i < 4096 && ch_.receive(f, ec); ++i) handle(f, now);
  if (ec) {
    MasterEvent ev{MasterEvent::Kind::bus_error};
    ev.time = now;
    ev.ec = ec;
    ev.bus_error = MasterEvent::BusError::channel;
    ev.text = "CAN receive failed: " + ec.message();
    emit(std::move(ev));
  }
  const ChannelStats cs = ch_.stats();
  if (cs.rx_overflow != last_rx_overflow_) {
    MasterEvent ev{MasterEvent::Kind::bus_error};
    ev.time = now;
    ev.bus_error = MasterEvent::BusError::rx_overflow;
    ev.count = cs.rx_overflow - last_rx_overflow_;
    ev.text = "CAN receive queue overflow: " + std::to_string(cs.rx_overflow - last_rx_overflow_) +
              " frame(s) lost";
    last_rx_overflow_ = cs.rx_overflow;
    emit(std::move(ev));
  }
  if (!started_) return;

  for (Node& n : nodes_) {
    n.sdo->poll(now, tx_);
    switch (n.state) {
      case NodeState::waiting_boot:
        if (n.boot_deadline.expired(now)) {
          MasterEvent ev{MasterEvent::Kind::no_boot_up};
          ev.node = n.cfg.id;
          ev.time = now;
          ev.text = "node " + std::to_string(n.cfg.id) + ": no boot-up message, resending reset";
          emit(std::move(ev));
          begin_boot(n, now, true);
        }
        break;
      case NodeState::operational:
      case NodeState::stopped:
        if (n.cfg.heartbeat_ms != 0 && n.heartbeat_deadline.expired(now)) mark_lost(n, now);
        break;
      case NodeState::lost:
        if (n.boot_deadline.expired(now)) {
          n.boot_deadline.start(now, cfg_.boot_timeout);
          tx_.push(CanFrame::make(
              cob::nmt, {static_cast<uint8_t>(NmtCommand::reset_communication), n.cfg.id}));
        }
        break;
      default:
        break;
    }
  }
  if (bus_ == BusState::bus_off) {
    // Nothing can be sent: discard what queued up (NMT, SDO); SYNC and PDOs pause.
    stats_.tx_discarded_bus_off += tx_.clear();
    next_sync_ = now + cfg_.sync_period;
    return;
  }
  run_sync(now);
  run_event_rpdos(now);

  if (std::error_code tec = tx_.flush(ch_)) {
    MasterEvent ev{MasterEvent::Kind::bus_error};
    ev.time = now;
    ev.ec = tec;
    ev.bus_error = MasterEvent::BusError::channel;
    ev.text = "CAN send failed: " + tec.message();
    emit(std::move(ev));
  }
  if (tx_.dropped() != last_tx_dropped_) {
    MasterEvent ev{MasterEvent::Kind::bus_error};
    ev.time = now;
    ev.bus_error = MasterEvent::BusError::tx_dropped;
    ev.count = tx_.dropped() - last_tx_dropped_;
    ev.text = "CAN transmit queue full: " + std::to_string(tx_.dropped() - last_tx_dropped_) +
              " frame(s) dropped";
    last_tx_dropped_ = tx_.dropped();
    emit(std::move(ev));
  }
}

void Master::handle(const CanFrame& f, TimePoint now) {
  if (f.error()) {
    ++stats_.error_frames;
    ErrorFrameInfo info = decode_error_frame(f);
    MasterEvent ev{MasterEvent::Kind::bus_error};
    ev.time = now;
    ev.bus_error = MasterEvent::BusError::error_frame;
    ev.bus = bus_;
    ev.text = "CAN error frame: " + info.describe();
    const bool to_bus_off =
        info.changes_state && info.new_state == BusState::bus_off && bus_ != BusState::bus_off;
    if (info.changes_state && info.new_state != bus_) {
      bus_ = info.new_state;
      ev.kind = MasterEvent::Kind::bus_state;
      ev.bus = bus_;
      ev.text = std::string("CAN controller ") + to_string(bus_) + " (" + info.describe() + ")";
    }
    emit(std::move(ev));
    if (to_bus_off) enter_bus_off(now);
    return;
  }
  if (f.extended()) {
    ++stats_.unknown_frames;
    return;
  }
  const Route r = routes_[f.cob_id()];
  if (r.kind == Route::none) {
    ++stats_.unknown_frames;
    return;
  }
  if (f.remote() || f.len > 8) {
    ++stats_.malformed_frames;
    return;
  }
  Node& n = nodes_[r.node_index];
  switch (r.kind) {
    case Route::heartbeat:
      handle_heartbeat(n, f, now);
      break;
    case Route::emcy: {
      if (f.len != 8) {
        ++stats_.malformed_frames;
        return;
      }
      ++stats_.emcys;
      MasterEvent ev{MasterEvent::Kind::emcy};
      ev.node = n.cfg.id;
      ev.time = now;
      ev.emcy_code = static_cast<uint16_t>(f.data[0] | (f.data[1] << 8));
      ev.error_register = f.data[2];
      for (int i = 0; i < 5; ++i) ev.mfr[i] = f.data[3 + i];
      char buf[96];
      std::snprintf(buf, sizeof buf, "node %u: EMCY error code 0x%04X, error register 0x%02X%s",
                    n.cfg.id, ev.emcy_code, ev.error_register,
                    ev.emcy_code == 0 ? " (error reset)" : "");
      ev.text = buf;
      emit(std::move(ev));
      break;
    }
    case Route::sdo:
      if (f.len != 8) {
        ++stats_.malformed_frames;
        return;
      }
      n.sdo->on_response(f, now, tx_);
      break;
    case Route::tpdo: {
      const int p = r.pdo;
      if (f.len < n.tpdo_len[p]) {
        ++stats_.malformed_frames;
        return;
      }
      if (n.state != NodeState::operational) return;  // e.g. a stale PDO during reconfiguration
      n.tpdo_data[p] = {};
      std::copy_n(f.data.begin(), f.len, n.tpdo_data[p].begin());
      n.tpdo_time[p] = now;
      ++n.tpdo_count[p];
      n.tpdo_valid[p] = true;
      ++stats_.tpdos_received;
      if (on_tpdo_) on_tpdo_(n.cfg.id, p);
      break;
    }
    case Route::none:
      break;
  }
}

void Master::handle_heartbeat(Node& n, const CanFrame& f, TimePoint now) {
  if (f.len != 1) {
    ++stats_.malformed_frames;
    return;
  }
  ++stats_.heartbeats;
  const uint8_t s = f.data[0] & 0x7F;
  if (s == static_cast<uint8_t>(NmtState::boot_up)) {
    on_boot_up(n, now);
    return;
  }
  switch (n.state) {
    case NodeState::operational:
    case NodeState::stopped: {
      n.heartbeat_deadline.start(now, n.heartbeat_timeout);
      const uint8_t expect = n.state == NodeState::operational
                                 ? static_cast<uint8_t>(NmtState::operational)
                                 : s;  // stopped or pre-operational on our command
      if (n.state == NodeState::operational && s == expect) n.start_confirmed = true;
      // A heartbeat the node sent before it processed our NMT start can arrive after it: until
      // the first "operational" heartbeat, tolerate the old state for one heartbeat timeout.
      if (s != expect && n.state == NodeState::operational && !n.start_confirmed &&
          now - n.start_time < n.heartbeat_timeout) {
        break;
      }
      if (s != expect) {
        MasterEvent ev{MasterEvent::Kind::node_state};
        ev.node = n.cfg.id;
        ev.time = now;
        ev.text = "node " + std::to_string(n.cfg.id) + " reports NMT state " +
                  to_string(static_cast<NmtState>(s)) + " instead of operational";
        emit(std::move(ev));
        n.state = NodeState::stopped;
        n.tpdo_valid.fill(false);
      }
      break;
    }
    case NodeState::lost:
      // Alive again without a boot-up: reset its communication so it boots and is reconfigured.
      if (!n.boot_deadline.armed() || n.boot_deadline.expired(now) ||
          now + cfg_.boot_timeout - n.boot_deadline.at() > 100ms) {
        tx_.push(CanFrame::make(cob::nmt,
                                {static_cast<uint8_t>(NmtCommand::reset_communication), n.cfg.id}));
        n.boot_deadline.start(now, cfg_.boot_timeout);
      }
      break;
    default:
      break;
  }
}

void Master::on_boot_up(Node& n, TimePoint now) {
  MasterEvent ev{MasterEvent::Kind::node_booted};
  ev.node = n.cfg.id;
  ev.time = now;
  ev.text = "node " + std::to_string(n.cfg.id) + " booted";
  emit(std::move(ev));
  ++n.boot_generation;
  n.sdo->cancel_all(SdoErrc::data_state);
  n.tpdo_valid.fill(false);
  n.heartbeat_deadline.stop();
  n.boot_deadline.stop();
  identify(n, now);
}

void Master::identify(Node& n, TimePoint now) {
  struct Field {
    uint8_t sub;
    const std::optional<uint32_t>* want;
    const char* name;
  };
  static constexpr const char* names[] = {"vendor-ID", "product code", "revision", "serial number"};
  const std::optional<uint32_t>* wants[] = {&n.cfg.identity.vendor, &n.cfg.identity.product,
                                            &n.cfg.identity.revision, &n.cfg.identity.serial};
  bool any = false;
  for (auto* w : wants) any = any || w->has_value();
  if (!any) {
    configure(n);
    return;
  }
  (void)now;
  n.state = NodeState::identifying;
  const unsigned gen = n.boot_generation;
  const uint8_t id = n.cfg.id;
  auto remaining = std::make_shared<int>(0);
  for (int i = 0; i < 4; ++i) {
    if (!wants[i]->has_value()) continue;
    ++*remaining;
    const uint32_t expected = **wants[i];
    const char* name = names[i];
    n.sdo->upload(0x1018, static_cast<uint8_t>(i + 1),
                  [this, id, gen, expected, name, remaining](std::error_code ec, uint16_t, uint8_t,
                                                             std::span<const uint8_t> d) {
                    Node* node = find(id);
                    if (!node || node->boot_generation != gen) return;
                    if (ec) {
                      boot_failed(*node, "reading the identity object 0x1018", ec);
                      return;
                    }
                    uint32_t v = 0;
                    for (std::size_t k = 0; k < d.size() && k < 4; ++k)
                      v |= uint32_t{d[k]} << (8 * k);
                    if (v != expected) {
                      boot_failed(*node,
                                  std::string("identity mismatch: ") + name + " is " + hex(v, 8) +
                                      ", configured " + hex(expected, 8),
                                  SdoErrc::param_incompatible);
                      return;
                    }
                    if (--*remaining == 0) configure(*node);
                  });
  }
}

void Master::configure(Node& n) {
  n.state = NodeState::configuring;
  n.pending.clear();
  n.pending_pos = 0;
  auto w = [&](uint16_t idx, uint8_t sub, uint64_t v, std::size_t size) {
    n.pending.push_back(SdoWrite{idx, sub, le(v, size)});
  };
  if (n.cfg.heartbeat_ms != 0) w(0x1017, 0, n.cfg.heartbeat_ms, 2);
  for (int dir = 0; dir < 2; ++dir) {
    for (int p = 0; p < 4; ++p) {
      const PdoConfig& pc = dir == 0 ? n.cfg.tpdo[p] : n.cfg.rpdo[p];
      if (!pc.enabled || !pc.configure) continue;
      const uint16_t comm = static_cast<uint16_t>((dir == 0 ? 0x1800 : 0x1400) + p);
      const uint16_t map = static_cast<uint16_t>((dir == 0 ? 0x1A00 : 0x1600) + p);
      const uint32_t c = dir == 0 ? tpdo_cob(n, p) : rpdo_cob(n, p);
      w(comm, 1, c | cob::invalid, 4);
      w(comm, 2, pc.transmission, 1);
      if (dir == 0 && pc.inhibit_100us != 0) w(comm, 3, pc.inhibit_100us, 2);
      if (dir == 0 && pc.event_timer_ms != 0) w(comm, 5, pc.event_timer_ms, 2);
      if (!pc.map.empty()) {
        w(map, 0, 0, 1);
        for (std::size_t k = 0; k < pc.map.size(); ++k)
          w(map, static_cast<uint8_t>(k + 1), pc.map[k].encode(), 4);
        w(map, 0, pc.map.size(), 1);
      }
      w(comm, 1, c, 4);
    }
  }
  for (const SdoWrite& bw : n.cfg.boot_writes) n.pending.push_back(bw);
  next_write(n);
}

void Master::next_write(Node& n) {
  if (n.pending_pos == n.pending.size()) {
    go_operational(n, clock_.now());
    return;
  }
  const SdoWrite& sw = n.pending[n.pending_pos++];
  const unsigned gen = n.boot_generation;
  const uint8_t id = n.cfg.id;
  n.sdo->download(
      sw.index, sw.subindex, sw.data,
      [this, id, gen](std::error_code ec, uint16_t idx, uint8_t sub, std::span<const uint8_t>) {
        Node* node = find(id);
        if (!node || node->boot_generation != gen) return;
        if (ec) {
          boot_failed(*node, "configuring " + hex(idx, 4) + ":" + hex(sub, 2).substr(2), ec);
          return;
        }
        next_write(*node);
      });
}

void Master::boot_failed(Node& n, const std::string& what, std::error_code ec) {
  ++n.boot_generation;
  MasterEvent ev{MasterEvent::Kind::config_error};
  ev.node = n.cfg.id;
  ev.time = clock_.now();
  ev.ec = ec;
  ev.text = "node " + std::to_string(n.cfg.id) + ": " + what + ": " + ec.message();
  if (ec.category() == sdo_category()) {
    char buf[24];
    std::snprintf(buf, sizeof buf, " (SDO abort 0x%08X)", abort_code(ec));
    ev.text += buf;
  }
  emit(std::move(ev));
  if (ec == SdoErrc::timeout) {
    // No answer: the node may have gone away; retry the whole sequence.
    begin_boot(n, clock_.now(), true);
  } else {
    n.state = NodeState::failed;
  }
}

void Master::go_operational(Node& n, TimePoint now) {
  tx_.push(CanFrame::make(cob::nmt, {static_cast<uint8_t>(NmtCommand::start), n.cfg.id}));
  n.state = NodeState::operational;
  n.start_confirmed = false;
  n.start_time = now;
  n.tpdo_valid.fill(false);
  n.rpdo_dirty.fill(true);
  n.rpdo_sent_once.fill(false);
  n.rpdo_sync_counter.fill(0);
  n.heartbeat_deadline.start(now, n.heartbeat_timeout);
  MasterEvent ev{MasterEvent::Kind::node_operational};
  ev.node = n.cfg.id;
  ev.time = now;
  ev.text = "node " + std::to_string(n.cfg.id) +
            (n.was_lost ? " recovered, operational" : " operational");
  n.was_lost = false;
  emit(std::move(ev));
}

void Master::enter_bus_off(TimePoint now) {
  ++stats_.bus_offs;
  stats_.tx_discarded_bus_off += tx_.clear();
  for (Node& n : nodes_) {
    switch (n.state) {
      case NodeState::operational:
      case NodeState::stopped:
      case NodeState::identifying:
      case NodeState::configuring:
        mark_lost(n, now, "CAN bus-off");
        break;
      default:
        break;
    }
  }
}

void Master::mark_lost(Node& n, TimePoint now, const char* why) {
  n.state = NodeState::lost;
  n.was_lost = true;
  n.tpdo_valid.fill(false);
  n.heartbeat_deadline.stop();
  n.boot_deadline.start(now, cfg_.boot_timeout);
  ++n.boot_generation;
  n.sdo->cancel_all(SdoErrc::timeout);
  MasterEvent ev{MasterEvent::Kind::node_lost};
  ev.node = n.cfg.id;
  ev.time = now;
  if (why != nullptr) {
    ev.text = "node " + std::to_string(n.cfg.id) + ": " + why + "; inputs invalid";
  } else {
    ev.text =
        "node " + std::to_string(n.cfg.id) + ": heartbeat lost (no heartbeat for " +
        std::to_string(
            std::chrono::duration_cast<std::chrono::milliseconds>(n.heartbeat_timeout).count()) +
        " ms); inputs invalid";
  }
  emit(std::move(ev));
}

void Master::send_rpdo(Node& n, int p, TimePoint now) {
  CanFrame f;
  f.id = rpdo_cob(n, p);
  f.len = n.rpdo_len[p];
  f.data = n.rpdo_data[p];
  if (!tx_.push(f)) return;
  n.rpdo_sent[p] = n.rpdo_data[p];
  n.rpdo_sent_once[p] = true;
  n.rpdo_dirty[p] = false;
  n.rpdo_last_tx[p] = now;
  ++stats_.rpdos_sent;
}

void Master::run_sync(TimePoint now) {
  if (cfg_.sync_period <= Duration{0} || now < next_sync_) return;
  tx_.push(CanFrame::make(cob::sync, {}));
  ++stats_.syncs_sent;
  for (Node& n : nodes_) {
    if (n.state != NodeState::operational) continue;
    for (int p = 0; p < 4; ++p) {
      const PdoConfig& pc = n.cfg.rpdo[p];
      if (!pc.enabled || !transmission::is_sync(pc.transmission)) continue;
      if (pc.transmission == transmission::sync_acyclic) {
        if (n.rpdo_dirty[p] || !n.rpdo_sent_once[p]) send_rpdo(n, p, now);
      } else if (++n.rpdo_sync_counter[p] >= pc.transmission) {
        n.rpdo_sync_counter[p] = 0;
        send_rpdo(n, p, now);
      }
    }
  }
  next_sync_ += cfg_.sync_period;
  if (next_sync_ <= now) {
    const auto behind = (now - next_sync_) / cfg_.sync_period + 1;
    stats_.syncs_late += static_cast<uint64_t>(behind);
    next_sync_ += behind * cfg_.sync_period;
  }
}

void Master::run_event_rpdos(TimePoint now) {
  for (Node& n : nodes_) {
    if (n.state != NodeState::operational) continue;
    for (int p = 0; p < 4; ++p) {
      const PdoConfig& pc = n.cfg.rpdo[p];
      if (!pc.enabled || !transmission::is_event(pc.transmission)) continue;
      const Duration inhibit = std::chrono::microseconds(100 * pc.inhibit_100us);
      const bool changed = !n.rpdo_sent_once[p] || n.rpdo_data[p] != n.rpdo_sent[p];
      const bool timer = pc.event_timer_ms != 0 &&
                         now - n.rpdo_last_tx[p] >= std::chrono::milliseconds(pc.event_timer_ms);
      if ((changed && (!n.rpdo_sent_once[p] || now - n.rpdo_last_tx[p] >= inhibit)) || timer)
        send_rpdo(n, p, now);
    }
  }
}

}  // namespace krcell::canopen
