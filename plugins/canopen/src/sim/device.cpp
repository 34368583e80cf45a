#include "krcell/canopen/sim/device.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace krcell::canopen::sim {

std::vector<ScriptStep> parse_script(const std::string& text, const std::string& origin) {
  std::vector<ScriptStep> steps;
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  auto err = [&](const std::string& what) {
    return std::runtime_error(origin + ":" + std::to_string(lineno) + ": " + what);
  };
  auto number = [&](const std::string& s) -> int64_t {
    try {
      std::size_t used = 0;
      long long v = std::stoll(s, &used, 0);
      if (used != s.size()) throw err("bad number '" + s + "'");
      return v;
    } catch (const std::logic_error&) {
      throw err("bad number '" + s + "'");
    }
  };
  while (std::getline(in, line)) {
    ++lineno;
    if (auto h = line.find('#'); h != std::string::npos) line.resize(h);
    std::istringstream ls(line);
    std::vector<std::string> w;
    for (std::string t; ls >> t;) w.push_back(t);
    if (w.empty()) continue;
    if (w.size() < 2) throw err("expected '<ms> <op> ...'");
    ScriptStep s;
    s.at = std::chrono::milliseconds(number(w[0]));
    const std::string& op = w[1];
    auto need = [&](std::size_t n) {
      if (w.size() != n) throw err("'" + op + "' takes " + std::to_string(n - 2) + " argument(s)");
    };
    auto onoff = [&](const std::string& v) -> int64_t {
      if (v == "on") return 1;
      if (v == "off") return 0;
      throw err("expected on or off, got '" + v + "'");
    };
    if (op == "in") {
      need(4);
      s.op = ScriptStep::Op::input;
      s.channel = static_cast<unsigned>(number(w[2]));
      s.value = number(w[3]) != 0;
    } else if (op == "anin") {
      need(4);
      s.op = ScriptStep::Op::analog;
      s.channel = static_cast<unsigned>(number(w[2]));
      s.value = number(w[3]);
      if (s.value < -32768 || s.value > 32767) throw err("analog value out of INTEGER16 range");
    } else if (op == "emcy") {
      if (w.size() != 3 && w.size() != 4) throw err("'emcy' takes a code and an optional register");
      s.op = ScriptStep::Op::emcy;
      s.value = number(w[2]);
      if (w.size() == 4) s.error_register = static_cast<uint8_t>(number(w[3]));
    } else if (op == "heartbeat") {
      need(3);
      s.op = ScriptStep::Op::heartbeat;
      s.value = onoff(w[2]);
    } else if (op == "garbage") {
      need(3);
      s.op = ScriptStep::Op::garbage;
      s.value = number(w[2]);
    } else if (op == "loopback") {
      need(3);
      s.op = ScriptStep::Op::loopback;
      s.value = onoff(w[2]);
    } else if (op == "reboot") {
      need(2);
      s.op = ScriptStep::Op::reboot;
    } else if (op == "buserror") {
      need(3);
      s.op = ScriptStep::Op::bus_error;
      using E = ErrorFrameInfo;
      const std::string& k = w[2];
      if (k == "busoff") {
        s.error_classes = E::kBusOff;
      } else if (k == "passive") {
        s.error_classes = E::kController;
        s.error_controller = E::kRxPassive | E::kTxPassive;
      } else if (k == "warning") {
        s.error_classes = E::kController;
        s.error_controller = E::kRxWarning | E::kTxWarning;
      } else if (k == "active") {
        s.error_classes = E::kController;
        s.error_controller = E::kBackToActive;
      } else if (k == "restarted") {
        s.error_classes = E::kRestarted;
      } else if (k == "protocol") {
        s.error_classes = E::kProtocol | E::kBusError;
      } else if (k == "overflow") {
        s.error_classes = E::kController;
        s.error_controller = E::kRxOverflow;
      } else {
        throw err("unknown bus error '" + k +
                  "' (busoff, passive, warning, active, restarted, protocol, overflow)");
      }
    } else {
      throw err("unknown operation '" + op + "'");
    }
    if (!steps.empty() && s.at < steps.back().at) throw err("steps must be in time order");
    steps.push_back(s);
  }
  return steps;
}

namespace {

ObjectDictionary make_dictionary(const DeviceConfig& cfg) {
  ObjectDictionary od = cia401::make_device_dictionary(cfg.node_id, cfg.channels, cfg.vendor,
                                                       cfg.product, cfg.revision, cfg.serial);
  od.add(kControlObject, 0, DataType::uint8, Access::ro, 3, false, "Simulator control");
  od.add(kControlObject, 1, DataType::uint16, Access::rw, 0, false, "Pause heartbeat (ms)");
  od.add(kControlObject, 2, DataType::uint16, Access::rw, 0, false, "Send EMCY (error code)");
  od.add(kControlObject, 3, DataType::uint16, Access::rw, 0, false, "Send garbage (frames)");
  return od;
}

}  // namespace

Device::Device(Channel& ch, const Clock& clock, DeviceConfig cfg)
    : ch_(ch),
      clock_(clock),
      cfg_(std::move(cfg)),
      slave_(ch, clock, make_dictionary(cfg_), cfg_.node_id),
      rng_(cfg_.garbage_seed ? cfg_.garbage_seed : 1) {
  slave_.on_rpdo = [this](int) { on_outputs(); };
  slave_.od().set_write_hook([this](const OdEntry& e) -> std::error_code {
    if (e.index != kControlObject) return {};
    const auto v = static_cast<uint16_t>(e.as_uint());
    switch (e.subindex) {
      case 1:
        if (v == 0) {
          heartbeat_pause_.stop();
          slave_.set_heartbeat_enabled(true);
        } else {
          heartbeat_pause_.start(clock_.now(), std::chrono::milliseconds(v));
          slave_.set_heartbeat_enabled(false);
        }
        break;
      case 2:
        slave_.send_emcy(v, v == 0 ? 0x00 : 0x01);
        break;
      case 3:
        send_garbage(v);
        break;
      default:
        break;
    }
    return {};
  });
  slave_.on_nmt = [this](NmtCommand c) {
    if (c == NmtCommand::reset_node) last_strobe_ = false;
  };
}

void Device::start() {
  started_ = clock_.now();
  slave_.start();
}

void Device::poll() {
  if (heartbeat_pause_.expired(clock_.now())) {
    heartbeat_pause_.stop();
    slave_.set_heartbeat_enabled(true);
  }
  run_script(clock_.now());
  const EncoderConfig& enc = cfg_.encoder;
  if (enc.enabled && enc.transparent && !last_strobe_) {
    const double t = std::chrono::duration<double>(clock_.now() - started_).count();
    show_count(static_cast<uint64_t>(std::floor(t * enc.counts_per_second)));
  }
  slave_.poll();
}

void Device::show_count(uint64_t count) {
  const EncoderConfig& enc = cfg_.encoder;
  for (unsigned i = 0; i < enc.bits; ++i) set_input(enc.first_input + i, (count >> i) & 1u);
}

void Device::set_input(unsigned bit, bool v) {
  if (bit >= cfg_.channels.digital_inputs) return;
  const uint8_t sub = static_cast<uint8_t>(bit / 8 + 1);
  uint64_t b = slave_.od().get(cia401::kDigitalIn, sub);
  b = v ? (b | (1u << (bit % 8))) : (b & ~(1u << (bit % 8)));
  slave_.od().set(cia401::kDigitalIn, sub, b);
}

bool Device::input(unsigned bit) const {
  if (bit >= cfg_.channels.digital_inputs) return false;
  return (slave_.od().get(cia401::kDigitalIn, static_cast<uint8_t>(bit / 8 + 1)) >> (bit % 8)) & 1u;
}

bool Device::output(unsigned bit) const {
  if (bit >= cfg_.channels.digital_outputs) return false;
  return (slave_.od().get(cia401::kDigitalOut, static_cast<uint8_t>(bit / 8 + 1)) >> (bit % 8)) &
         1u;
}

void Device::set_analog_input(unsigned ch, int16_t raw) {
  if (ch >= cfg_.channels.analog_inputs) return;
  slave_.od().set(cia401::kAnalogIn, static_cast<uint8_t>(ch + 1), static_cast<uint16_t>(raw));
}

int16_t Device::analog_output(unsigned ch) const {
  if (ch >= cfg_.channels.analog_outputs) return 0;
  return static_cast<int16_t>(
      static_cast<uint16_t>(slave_.od().get(cia401::kAnalogOut, static_cast<uint8_t>(ch + 1))));
}

void Device::on_outputs() {
  const EncoderConfig& enc = cfg_.encoder;
  auto owned_by_encoder = [&](unsigned bit) {
    return enc.enabled && bit >= enc.first_input && bit < enc.first_input + enc.bits;
  };
  if (cfg_.loopback) {
    const unsigned n = std::min(cfg_.channels.digital_inputs, cfg_.channels.digital_outputs);
    for (unsigned b = 0; b < n; ++b) {
      if (!owned_by_encoder(b)) set_input(b, output(b));
    }
    const unsigned a = std::min(cfg_.channels.analog_inputs, cfg_.channels.analog_outputs);
    for (unsigned c = 0; c < a; ++c) set_analog_input(c, analog_output(c));
  }
  if (enc.enabled) {
    const bool strobe = output(enc.strobe_output);
    if (strobe && !last_strobe_) {
      const double t = std::chrono::duration<double>(clock_.now() - started_).count();
      latched_ = static_cast<uint64_t>(std::floor(t * enc.counts_per_second));
      show_count(latched_);
      if (on_latch_)
        on_latch_(enc.bits >= 64 ? latched_ : latched_ & ((uint64_t{1} << enc.bits) - 1));
    }
    last_strobe_ = strobe;
  }
}

void Device::run_script(TimePoint now) {
  while (next_step_ < cfg_.script.size() && now - started_ >= cfg_.script[next_step_].at) {
    const ScriptStep& s = cfg_.script[next_step_++];
    switch (s.op) {
      case ScriptStep::Op::input:
        set_input(s.channel, s.value != 0);
        break;
      case ScriptStep::Op::analog:
        set_analog_input(s.channel, static_cast<int16_t>(s.value));
        break;
      case ScriptStep::Op::emcy:
        slave_.send_emcy(static_cast<uint16_t>(s.value), s.error_register);
        break;
      case ScriptStep::Op::heartbeat:
        slave_.set_heartbeat_enabled(s.value != 0);
        break;
      case ScriptStep::Op::garbage:
        send_garbage(static_cast<unsigned>(s.value));
        break;
      case ScriptStep::Op::loopback:
        cfg_.loopback = s.value != 0;
        break;
      case ScriptStep::Op::reboot:
        slave_.set_heartbeat_enabled(true);
        slave_.reboot();
        break;
      case ScriptStep::Op::bus_error:
        ++bus_errors_sent_;
        if (inject_) inject_(make_error_frame(s.error_classes, s.error_controller));
        break;
    }
  }
}

uint32_t Device::rnd() noexcept {
  rng_ = rng_ * 1664525u + 1013904223u;
  return rng_ >> 8;
}

void Device::send_garbage(unsigned frames) {
  // Only frames a correct master must reject: wrong lengths on this node's COB-IDs, remote
  // frames, extended identifiers and identifiers no CANopen service uses (0x7F0..0x7FF).
  const uint8_t id = cfg_.node_id;
  for (unsigned i = 0; i < frames; ++i) {
    CanFrame f;
    const uint32_t kind = rnd() % 7;
    const uint32_t r = rnd();
    switch (kind) {
      case 0:  // heartbeat with a length other than 1
        f.id = cob::heartbeat + id;
        f.len = static_cast<uint8_t>(r % 2 ? 0 : 2 + r % 7);
        break;
      case 1:  // EMCY shorter than 8
        f.id = cob::emcy + id;
        f.len = static_cast<uint8_t>(r % 8);
        break;
      case 2:  // SDO response shorter than 8
        f.id = cob::sdo_tx + id;
        f.len = static_cast<uint8_t>(r % 8);
        break;
      case 3:  // TPDO1 with no data (mapped length is at least 1 byte)
        f.id = cob::tpdo[0] + id;
        f.len = 0;
        break;
      case 4:  // remote frame on one of our COB-IDs
        f.id = (r % 2 ? cob::tpdo[r % 4] : cob::heartbeat) + id;
        f.id |= CanFrame::kRemote;
        f.len = 0;
        break;
      case 5:  // extended identifier
        f.id = CanFrame::kExtended | (r & 0x1FFFFFFF);
        f.len = static_cast<uint8_t>(r % 9);
        break;
      default:  // unused standard identifier
        f.id = 0x7F0 + (r & 0xF);
        f.len = static_cast<uint8_t>(r % 9);
        break;
    }
    for (uint8_t k = 0; k < f.len; ++k) f.data[k] = static_cast<uint8_t>(rnd());
    slave_.send_raw(f);
  }
}

}  // namespace krcell::canopen::sim
