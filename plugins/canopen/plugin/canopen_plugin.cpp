#include "canopen_plugin.h"

#include <poll.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "io/errors.h"
#include "io/params.h"
#include "krcell/canopen/co/sdo_error.h"
#include "krcell/canopen/io/linux/socketcan.h"

namespace krcell::plugins::canopen {

using namespace std::chrono_literals;
using io::ParamError;
using io::ParamReader;

namespace {

uint64_t load_word(const std::array<uint8_t, 8>& d) noexcept {
  uint64_t w = 0;
  for (int i = 0; i < 8; ++i) w |= uint64_t{d[i]} << (8 * i);
  return w;
}

std::array<uint8_t, 8> store_word(uint64_t w) noexcept {
  std::array<uint8_t, 8> d{};
  for (int i = 0; i < 8; ++i) d[i] = static_cast<uint8_t>(w >> (8 * i));
  return d;
}

/// "0x6000:1:8" -> entry.
co::PdoMapEntry parse_map_entry(const YAML::Node& n, const std::string& key) {
  const std::string s = n.as<std::string>();
  auto bad = [&] {
    return ParamError(key, "expected 'INDEX:SUB:BITS' like '0x6000:1:8', got '" + s + "'", n);
  };
  unsigned long v[3] = {};
  std::size_t pos = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t end = i < 2 ? s.find(':', pos) : s.size();
    if (end == std::string::npos || end == pos) throw bad();
    const std::string part = s.substr(pos, end - pos);
    try {
      std::size_t used = 0;
      v[i] = std::stoul(part, &used, 0);
      if (used != part.size()) throw bad();
    } catch (const std::logic_error&) {
      throw bad();
    }
    pos = end + 1;
  }
  if (v[0] > 0xFFFF || v[1] > 0xFF || v[2] == 0 || v[2] > 64) throw bad();
  return {static_cast<uint16_t>(v[0]), static_cast<uint8_t>(v[1]), static_cast<uint8_t>(v[2])};
}

/// Runs of consecutive channels at consecutive PDO bits.
std::vector<BitRun> make_runs(const std::vector<co::cia401::Location>& locs, int first) {
  std::vector<BitRun> runs;
  for (std::size_t k = 0; k < locs.size(); ++k) {
    const auto& l = locs[k];
    if (!runs.empty()) {
      BitRun& r = runs.back();
      if (r.pdo == l.pdo && r.bit + r.count == l.bit && r.count < 64) {
        ++r.count;
        continue;
      }
    }
    runs.push_back({l.pdo, l.bit, 1, first + static_cast<int>(k)});
  }
  return runs;
}

io::DeviceState device_state(co::NodeState s, bool was_lost) {
  switch (s) {
    case co::NodeState::operational:
      return io::DeviceState::kOk;
    case co::NodeState::lost:
    case co::NodeState::failed:
      return io::DeviceState::kLost;
    case co::NodeState::stopped:
      return io::DeviceState::kDegraded;
    default:
      return was_lost ? io::DeviceState::kRecovering : io::DeviceState::kUnknown;
  }
}

}  // namespace

CanopenPlugin::CanopenPlugin() = default;
CanopenPlugin::~CanopenPlugin() {
  shutdown();
}

io::PluginInfo CanopenPlugin::info() const noexcept {
  return {"canopen", "0.1.0", io::PluginInfo::Role::kDevice};
}

io::Result CanopenPlugin::configure(const io::PluginContext& ctx, const YAML::Node& params,
                                    const io::Ownership& owns) {
  if (state_ == io::LifecycleState::kActive) return io::Result::failure("", "plugin is active");
  ctx_ = ctx;
  maps_.clear();
  sims_.clear();
  master_cfg_ = {};
  try {
    ParamReader p(params);
    if (!params.IsMap())
      throw ParamError("", "params: a map with at least 'interface' and 'nodes' is required",
                       params);
    p.allow_keys(
        params, "",
        {"interface", "clock", "sync_period_ms", "sdo_timeout_ms", "boot_timeout_ms", "nodes"});
    ifname_ = p.string(params, "", "interface", std::nullopt);
    const bool virt = ifname_ == "virtual";
    const int clock_kind = p.choice(params, "", "clock", {"thread", "tick"}, virt ? 1 : 0);
    tick_mode_ = clock_kind == 1;
    if (tick_mode_ && !virt)
      throw ParamError("clock", "clock 'tick' is only allowed with interface 'virtual'",
                       params["clock"]);
    const double sync_ms = p.number(params, "", "sync_period_ms", 4.0, 0.0, 1000.0);
    master_cfg_.sync_period = std::chrono::microseconds(static_cast<int64_t>(sync_ms * 1000.0));
    master_cfg_.sdo_timeout =
        std::chrono::milliseconds(p.integer(params, "", "sdo_timeout_ms", 500, 10, 60000));
    master_cfg_.boot_timeout =
        std::chrono::milliseconds(p.integer(params, "", "boot_timeout_ms", 2000, 100, 600000));

    auto nodes = p.list(params, "", "nodes");
    if (nodes.empty()) throw ParamError("nodes", "at least one node is required", params);
    for (auto& [n, key] : nodes) {
      p.allow_keys(n, key,
                   {"id", "name", "profile", "transmission", "in", "out", "anin", "anout", "eds",
                    "heartbeat_ms", "heartbeat_timeout_ms", "identity", "boot_sdo", "tpdo", "rpdo",
                    "simulate"});
      co::NodeConfig nc;
      NodeMap map;
      nc.id = static_cast<uint8_t>(p.integer(n, key, "id", std::nullopt, 1, 127));
      map.id = nc.id;
      nc.name = p.string(n, key, "name", "node " + std::to_string(nc.id));
      map.name = nc.name;
      const bool explicit_map = p.choice(n, key, "profile", {"cia401", "explicit"}, 0) == 1;
      const bool sync_default = master_cfg_.sync_period > co::Duration{0};
      const int tx = p.choice(n, key, "transmission", {"sync", "event"}, sync_default ? 0 : 1);
      if (tx == 0 && !sync_default)
        throw ParamError(ParamReader::join(key, "transmission"), "'sync' needs sync_period_ms > 0",
                         n["transmission"]);
      nc.heartbeat_ms = static_cast<uint16_t>(p.integer(n, key, "heartbeat_ms", 100, 0, 65535));
      nc.heartbeat_timeout_ms =
          static_cast<uint16_t>(p.integer(n, key, "heartbeat_timeout_ms", 0, 0, 65535));

      // Image ranges.
      auto range_of = [&](const char* name, io::RangeKind kind, int& first, int& count) {
        if (!n[name]) return;
        const std::string k = ParamReader::join(key, name);
        p.allow_keys(n[name], k, {"first", "count"});
        first = static_cast<int>(p.integer(n[name], k, "first", std::nullopt, 1, io::kMaxIoBits));
        count = static_cast<int>(p.integer(n[name], k, "count", std::nullopt, 1, 64));
        io::OwnedRange r{kind, first, first + count - 1};
        p.require_owned(r, owns, n[name], k, "first");
      };
      range_of("in", io::RangeKind::kIn, map.in_first, map.in_count);
      range_of("out", io::RangeKind::kOut, map.out_first, map.out_count);
      auto analog_list = [&](const char* name, const char* image_key, io::RangeKind kind,
                             std::vector<AnalogMap>& out, std::vector<unsigned>& dev_ch) {
        for (auto& [a, ak] : p.list(n, key, name)) {
          p.allow_keys(a, ak, {image_key, "channel", "gain", "offset_v", "full_scale_v"});
          AnalogMap m;
          m.channel =
              static_cast<int>(p.integer(a, ak, image_key, std::nullopt, 1, io::kAnalogChannels));
          p.require_owned(io::OwnedRange{kind, m.channel, m.channel}, owns, a, ak, image_key);
          dev_ch.push_back(static_cast<unsigned>(
              p.integer(a, ak, "channel", static_cast<long long>(out.size() + 1), 1, 8)));
          m.cal.gain = p.number(a, ak, "gain", 1.0, -1e6, 1e6);
          if (m.cal.gain == 0.0)
            throw ParamError(ParamReader::join(ak, "gain"), "gain must not be 0", a["gain"]);
          m.cal.offset_v = p.number(a, ak, "offset_v", 0.0, -1e6, 1e6);
          m.cal.full_scale_v = p.number(a, ak, "full_scale_v", 10.0, 1e-6, 1e6);
          out.push_back(m);
        }
      };
      std::vector<unsigned> ai_ch, ao_ch;
      analog_list("anin", "anin", io::RangeKind::kAnin, map.anin, ai_ch);
      analog_list("anout", "anout", io::RangeKind::kAnout, map.anout, ao_ch);
      unsigned max_ai = 0, max_ao = 0;
      for (unsigned c : ai_ch) max_ai = std::max(max_ai, c);
      for (unsigned c : ao_ch) max_ao = std::max(max_ao, c);
      co::cia401::Channels ch{static_cast<unsigned>((map.in_count + 7) / 8 * 8),
                              static_cast<unsigned>((map.out_count + 7) / 8 * 8), max_ai, max_ao};

      if (n["eds"]) {
        std::filesystem::path eds = p.string(n, key, "eds", std::nullopt);
        if (eds.is_relative()) eds = ctx.config_dir / eds;
        try {
          nc.eds = std::make_shared<co::ObjectDictionary>(
              co::ObjectDictionary::from_eds(eds.string(), nc.id));
        } catch (const std::runtime_error& e) {
          throw ParamError(ParamReader::join(key, "eds"), e.what(), n["eds"]);
        }
      }
      if (n["identity"]) {
        const std::string k = ParamReader::join(key, "identity");
        const YAML::Node& idn = n["identity"];
        p.allow_keys(idn, k, {"vendor", "product", "revision", "serial"});
        auto field = [&](const char* f, std::optional<uint32_t>& out) {
          if (idn[f])
            out = static_cast<uint32_t>(p.integer(idn, k, f, std::nullopt, 0, 0xFFFFFFFFll));
        };
        field("vendor", nc.identity.vendor);
        field("product", nc.identity.product);
        field("revision", nc.identity.revision);
        field("serial", nc.identity.serial);
      }
      for (auto& [w, wk] : p.list(n, key, "boot_sdo")) {
        p.allow_keys(w, wk, {"index", "sub", "value", "size", "string"});
        co::SdoWrite sw;
        sw.index = static_cast<uint16_t>(p.integer(w, wk, "index", std::nullopt, 0x1000, 0xFFFF));
        sw.subindex = static_cast<uint8_t>(p.integer(w, wk, "sub", 0, 0, 255));
        if (w["string"]) {
          const std::string s = p.string(w, wk, "string", std::nullopt);
          sw.data.assign(s.begin(), s.end());
        } else {
          const long long v = p.integer(w, wk, "value", std::nullopt, INT32_MIN, 0xFFFFFFFFll);
          long long size = 0;
          if (w["size"]) {
            size = p.integer(w, wk, "size", std::nullopt, 1, 4);
          } else if (nc.eds) {
            const co::OdEntry* e = nc.eds->find(sw.index, sw.subindex);
            if (!e || co::type_size(e->type) == 0 || co::type_size(e->type) > 4)
              throw ParamError(wk, "object not in the EDS or not a number: give 'size'", w);
            size = static_cast<long long>(co::type_size(e->type));
          } else {
            throw ParamError(ParamReader::join(wk, "size"),
                             "'size' (1, 2 or 4 bytes) is required without an EDS", w);
          }
          for (long long i = 0; i < size; ++i)
            sw.data.push_back(static_cast<uint8_t>(static_cast<uint64_t>(v) >> (8 * i)));
        }
        nc.boot_writes.push_back(std::move(sw));
      }
      if (explicit_map) {
        for (int dir = 0; dir < 2; ++dir) {
          const char* name = dir == 0 ? "tpdo" : "rpdo";
          for (auto& [pd, pk] : p.list(n, key, name)) {
            p.allow_keys(
                pd, pk,
                {"number", "transmission", "inhibit_100us", "event_timer_ms", "cob_id", "map"});
            const int num = static_cast<int>(p.integer(pd, pk, "number", std::nullopt, 1, 4));
            co::PdoConfig& pc = dir == 0 ? nc.tpdo[num - 1] : nc.rpdo[num - 1];
            if (pc.enabled)
              throw ParamError(ParamReader::join(pk, "number"), "PDO defined twice", pd["number"]);
            pc.enabled = true;
            pc.transmission =
                static_cast<uint8_t>(p.integer(pd, pk, "transmission", tx == 0 ? 1 : 255, 0, 255));
            pc.inhibit_100us =
                static_cast<uint16_t>(p.integer(pd, pk, "inhibit_100us", 0, 0, 65535));
            pc.event_timer_ms =
                static_cast<uint16_t>(p.integer(pd, pk, "event_timer_ms", 0, 0, 65535));
            pc.cob_id = static_cast<uint32_t>(p.integer(pd, pk, "cob_id", 0, 0, 0x7FF));
            for (auto& [me, mk] : p.list(pd, pk, "map")) pc.map.push_back(parse_map_entry(me, mk));
          }
        }
      } else {
        if (n["tpdo"] || n["rpdo"])
          throw ParamError(key, "'tpdo'/'rpdo' need profile: explicit",
                           n["tpdo"] ? n["tpdo"] : n["rpdo"]);
        co::cia401::apply_default_mapping(nc, ch, tx == 0 ? 1 : 255);
      }
      // Where each channel sits.
      co::cia401::Layout layout;
      try {
        layout = co::cia401::make_layout(nc, ch);
      } catch (const std::invalid_argument& e) {
        throw ParamError(key, e.what(), n);
      }
      map.in_runs = make_runs(layout.digital_inputs, map.in_first);
      map.out_runs = make_runs(layout.digital_outputs, map.out_first);
      for (std::size_t i = 0; i < map.anin.size(); ++i) {
        const auto& l = layout.analog_inputs[ai_ch[i] - 1];
        map.anin[i].pdo = l.pdo;
        map.anin[i].bit = l.bit;
      }
      for (std::size_t i = 0; i < map.anout.size(); ++i) {
        const auto& l = layout.analog_outputs[ao_ch[i] - 1];
        map.anout[i].pdo = l.pdo;
        map.anout[i].bit = l.bit;
      }
      if (n["simulate"]) {
        const std::string k = ParamReader::join(key, "simulate");
        if (!virt) throw ParamError(k, "simulated devices need interface 'virtual'", n["simulate"]);
        const YAML::Node& s = n["simulate"];
        p.allow_keys(s, k,
                     {"loopback", "script", "encoder", "vendor", "product", "revision", "serial"});
        co::sim::DeviceConfig dc;
        dc.node_id = nc.id;
        dc.channels = ch;
        dc.loopback = p.boolean(s, k, "loopback", true);
        dc.vendor = static_cast<uint32_t>(p.integer(s, k, "vendor", dc.vendor, 0, 0xFFFFFFFFll));
        dc.product = static_cast<uint32_t>(p.integer(s, k, "product", dc.product, 0, 0xFFFFFFFFll));
        dc.revision =
            static_cast<uint32_t>(p.integer(s, k, "revision", dc.revision, 0, 0xFFFFFFFFll));
        dc.serial = static_cast<uint32_t>(p.integer(s, k, "serial", dc.serial, 0, 0xFFFFFFFFll));
        if (s["script"]) {
          const std::string text = p.string(s, k, "script", std::nullopt);
          try {
            dc.script = co::sim::parse_script(text, ParamReader::join(k, "script"));
          } catch (const std::runtime_error& e) {
            throw ParamError(ParamReader::join(k, "script"), e.what(), s["script"]);
          }
        }
        if (s["encoder"]) {
          const std::string ek = ParamReader::join(k, "encoder");
          const YAML::Node& e = s["encoder"];
          p.allow_keys(
              e, ek, {"strobe_output", "first_input", "bits", "counts_per_second", "transparent"});
          dc.encoder.enabled = true;
          dc.encoder.strobe_output =
              static_cast<unsigned>(p.integer(e, ek, "strobe_output", std::nullopt, 0, 63));
          dc.encoder.first_input =
              static_cast<unsigned>(p.integer(e, ek, "first_input", std::nullopt, 0, 63));
          dc.encoder.bits = static_cast<unsigned>(p.integer(e, ek, "bits", 16, 1, 32));
          dc.encoder.counts_per_second = p.number(e, ek, "counts_per_second", 1000.0, 0.0, 1e9);
          dc.encoder.transparent = p.boolean(e, ek, "transparent", false);
        }
        sims_.push_back(std::move(dc));
      }
      master_cfg_.nodes.push_back(std::move(nc));
      maps_.push_back(std::move(map));
    }
    try {
      co::validate(master_cfg_);
    } catch (const std::invalid_argument& e) {
      throw ParamError("nodes", e.what(), params["nodes"]);
    }
  } catch (const ParamError& e) {
    return e.result();
  } catch (const YAML::Exception& e) {
    return io::Result::failure("", std::string("bad YAML value: ") + e.what());
  }

  // Open the channel now (configure may block); bus traffic starts in activate().
  shutdown();
  stop_ = false;
  thread_failed_ = false;
  started_ = false;
  if (ifname_ == "virtual") {
    vbus_ = std::make_unique<co::VirtualBus>();
    channel_ = vbus_->open(/*notify=*/!tick_mode_);  // the bus thread waits in poll()
  } else {
    std::error_code ec;
    channel_ = co::SocketCanChannel::open(ifname_, ec);
    if (!channel_) {
      return io::Result::failure(
          "interface", "cannot open SocketCAN interface '" + ifname_ + "': " + ec.message());
    }
  }
  if (tick_mode_) {
    auto vc = std::make_unique<co::VirtualClock>();
    vclock_ = vc.get();
    clock_ = std::move(vc);
  } else {
    clock_ = std::make_unique<co::SteadyClock>();
    vclock_ = nullptr;
  }
  for (auto& dc : sims_) {
    sim_eps_.push_back(vbus_->open());
    devices_.push_back(std::make_unique<co::sim::Device>(*sim_eps_.back(), *clock_, dc));
    devices_.back()->set_error_injector(
        [bus = vbus_.get()](const co::CanFrame& f) { bus->inject_error(f); });
  }
  master_ = std::make_unique<co::Master>(*channel_, *clock_, master_cfg_);
  master_->set_event_handler([this](const co::MasterEvent& e) { on_event(e); });
  shared_ = std::make_unique<Shared[]>(maps_.size());
  out_valid_sent_.assign(maps_.size(), 2);
  rate_ = {};
  bus_state_ = static_cast<uint8_t>(co::BusState::active);
  {
    std::lock_guard lock(health_mu_);
    health_.assign(maps_.size(), Health{});
  }
  state_ = io::LifecycleState::kInactive;
  return io::Result::success();
}

io::RobotTime CanopenPlugin::robot_time() const noexcept {
  return io::RobotTime(last_robot_time_.load(std::memory_order_relaxed));
}

void CanopenPlugin::post(io::MessageKind kind, uint16_t number, const std::string& device,
                         const std::string& text, uint32_t code) noexcept {
  if (ctx_.messages)
    ctx_.messages->post(
        io::IoMessage::make(kind, number, robot_time(), ctx_.instance, device, text, code));
}

void CanopenPlugin::on_event(const co::MasterEvent& e) {
  using K = co::MasterEvent::Kind;
  const std::size_t idx = [&] {
    for (std::size_t i = 0; i < maps_.size(); ++i)
      if (maps_[i].id == e.node) return i;
    return maps_.size();
  }();
  const std::string device = idx < maps_.size() ? maps_[idx].name : std::string();
  switch (e.kind) {
    case K::node_lost:
      post(io::MessageKind::kDeviceLost, io::number(io::IoError::kDeviceLost), device, e.text);
      break;
    case K::node_operational:
      if (e.text.find("recovered") != std::string::npos)
        post(io::MessageKind::kDeviceRecovered, io::number(io::IoError::kDeviceRecovered), device,
             e.text);
      break;
    case K::emcy:
      post(io::MessageKind::kEmergency, io::number(io::IoError::kDeviceEmergency), device, e.text,
           e.emcy_code);
      break;
    case K::config_error:
      post(io::MessageKind::kError, io::number(io::IoError::kDeviceConfigFailed), device, e.text,
           e.ec.category() == co::sdo_category() ? co::abort_code(e.ec) : 0);
      break;
    case K::no_boot_up:
      post(io::MessageKind::kWarning, io::number(io::IoError::kDeviceNoBootUp), device, e.text);
      break;
    case K::node_state:
      post(io::MessageKind::kWarning, io::number(io::IoError::kDeviceUnexpectedState), device,
           e.text);
      break;
    case K::bus_state:
      switch (e.bus) {
        case co::BusState::bus_off:
          post(io::MessageKind::kError, io::number(io::IoError::kBusOff), "", e.text);
          break;
        case co::BusState::passive:
        case co::BusState::warning:
          post(io::MessageKind::kWarning, io::number(io::IoError::kBusErrorPassive), "", e.text);
          break;
        case co::BusState::active:
          post(io::MessageKind::kInfo, io::number(io::IoError::kBusActive), "", e.text);
          break;
      }
      break;
    case K::bus_error: {
      using B = co::MasterEvent::BusError;
      io::IoError num = io::IoError::kBusProblem;
      io::MessageKind kind = io::MessageKind::kWarning;
      std::size_t slot = 0;
      uint32_t code = 0;
      switch (e.bus_error) {
        case B::rx_overflow:
        case B::tx_dropped:
          num = io::IoError::kBusFramesLost;
          slot = 1;
          code = static_cast<uint32_t>(e.count);
          break;
        case B::channel:
          num = io::IoError::kBusChannelError;
          kind = io::MessageKind::kError;
          slot = 2;
          code = static_cast<uint32_t>(e.ec.value());
          break;
        default:
          break;
      }
      // At most one message per kind and second of robot time (a failing bus repeats every
      // poll); the next one says how many were suppressed.
      RateLimit& rl = rate_[slot];
      const int64_t t = robot_time().count();
      if (rl.posted && t - rl.last_ns < 1'000'000'000) {
        ++rl.suppressed;
        break;
      }
      std::string text = e.text;
      if (rl.suppressed != 0) text += " (" + std::to_string(rl.suppressed) + " similar suppressed)";
      rl.posted = true;
      rl.last_ns = t;
      rl.suppressed = 0;
      post(kind, io::number(num), "", text, code);
      break;
    }
    case K::node_booted:
      break;
  }
  std::lock_guard lock(health_mu_);
  if (idx < health_.size()) {
    Health& h = health_[idx];
    const io::DeviceState before = h.state;
    if (e.kind == K::node_lost) ++h.lost;
    if (e.kind == K::node_lost || e.kind == K::config_error || e.kind == K::emcy ||
        e.kind == K::no_boot_up) {
      ++h.errors;
      h.last_error = e.text;
    }
    h.state = device_state(master_->node_state(e.node), h.lost > 0);
    if (e.kind == K::emcy && e.emcy_code != 0 && h.state == io::DeviceState::kOk)
      h.state = io::DeviceState::kDegraded;
    if (h.state != before) h.since = robot_time();
  } else if (e.kind == K::bus_state || e.kind == K::bus_error) {
    if (e.kind == K::bus_error || e.bus != co::BusState::active) {
      ++plugin_errors_;
      plugin_last_error_ = e.text;
    }
    bus_state_.store(static_cast<uint8_t>(master_->bus_state()), std::memory_order_relaxed);
  }
}

void CanopenPlugin::publish() {
  for (std::size_t i = 0; i < maps_.size(); ++i) {
    Shared& s = shared_[i];
    uint32_t mask = 0;
    uint64_t samples = 0;
    for (int p = 0; p < 4; ++p) {
      std::array<uint8_t, 8> d;
      uint64_t n = 0;
      if (master_->tpdo(maps_[i].id, p, d, nullptr, &n)) {
        s.tpdo[p].store(load_word(d), std::memory_order_relaxed);
        mask |= 1u << p;
      }
      samples += n;
    }
    // Monotonic: counts are only readable while the node is valid.
    if (samples > s.samples.load(std::memory_order_relaxed))
      s.samples.store(samples, std::memory_order_relaxed);
    s.operational.store(master_->node_operational(maps_[i].id), std::memory_order_relaxed);
    s.valid_mask.store(mask, std::memory_order_release);
  }
}

void CanopenPlugin::bus_step() {
  for (std::size_t i = 0; i < maps_.size(); ++i) {
    for (int p = 0; p < 4; ++p) {
      if (!master_cfg_.nodes[i].rpdo[p].enabled) continue;
      master_->set_rpdo(maps_[i].id, p,
                        store_word(shared_[i].rpdo[p].load(std::memory_order_acquire)));
    }
  }
  // Virtual bus: poll until no frame is in flight (instant delivery).
  for (int round = 0; round < 50; ++round) {
    master_->poll();
    for (auto& d : devices_) d->poll();
    if (!vbus_) break;
    bool pending = static_cast<co::VirtualBus::Endpoint*>(channel_.get())->pending() > 0;
    for (auto& ep : sim_eps_) pending = pending || ep->pending() > 0;
    if (!pending) break;
  }
  publish();
}

void CanopenPlugin::bus_loop() {
  try {
    master_->start();
    for (auto& d : devices_) d->start();
    while (!stop_.load(std::memory_order_relaxed)) {
      // Wake for frames (SocketCAN socket or the virtual bus's eventfd) or every 1 ms for the
      // protocol timers and the outputs.
      pollfd pfd{channel_->native_handle(), POLLIN, 0};
      ::poll(&pfd, 1, 1);
      bus_step();
    }
  } catch (const std::exception& e) {
    {
      std::lock_guard lock(health_mu_);
      ++plugin_errors_;
      plugin_last_error_ = std::string("bus thread stopped: ") + e.what();
    }
    post(io::MessageKind::kError, io::number(io::IoError::kPluginFault), "",
         std::string("CANopen bus thread stopped: ") + e.what());
    thread_failed_ = true;
  }
}

io::Result CanopenPlugin::activate() {
  if (state_ != io::LifecycleState::kInactive) return io::Result::failure("", "not configured");
  cycles_ = 0;
  if (!tick_mode_) {
    stop_ = false;
    try {
      thread_ = std::thread([this] { bus_loop(); });
    } catch (const std::system_error& e) {
      return io::Result::failure("", std::string("cannot start the bus thread: ") + e.what());
    }
  }
  state_ = io::LifecycleState::kActive;
  return io::Result::success();
}

io::CycleStatus CanopenPlugin::read_inputs(io::RobotTime now, io::InputExchange& io) noexcept {
  cycles_.fetch_add(1, std::memory_order_relaxed);
  last_robot_time_.store(now.count(), std::memory_order_relaxed);
  if (tick_mode_) {
    try {
      if (!started_) {
        vclock_->set(now);
        master_->start();
        for (auto& d : devices_) d->start();
        started_ = true;
      }
      // Advance in 1 ms steps so SYNC, heartbeats and timeouts keep their periods.
      const co::TimePoint target = now;
      if (target - vclock_->now() > 10s) vclock_->set(target - 10s);
      while (vclock_->now() < target) {
        vclock_->set(std::min<co::TimePoint>(target, vclock_->now() + 1ms));
        bus_step();
      }
    } catch (const std::exception& e) {
      // Only allocation failures can end up here; report once and fault the plugin.
      if (!thread_failed_.exchange(true))
        post(io::MessageKind::kError, io::number(io::IoError::kPluginFault), "",
             std::string("CANopen tick-mode step failed: ") + e.what());
    }
  }
  if (thread_failed_.load(std::memory_order_relaxed)) {
    io.invalidate_all_inputs();
    return io::CycleStatus::kFault;
  }
  bool all_ok = true;
  for (std::size_t i = 0; i < maps_.size(); ++i) {
    const NodeMap& m = maps_[i];
    Shared& s = shared_[i];
    const uint32_t mask = s.valid_mask.load(std::memory_order_acquire);
    const bool op = s.operational.load(std::memory_order_relaxed);
    all_ok = all_ok && op;
    uint64_t words[4];
    for (int p = 0; p < 4; ++p) words[p] = s.tpdo[p].load(std::memory_order_relaxed);
    for (const BitRun& r : m.in_runs) {
      const bool valid = (mask >> r.pdo) & 1u;
      if (valid) {
        const uint64_t bits = r.count == 64
                                  ? words[r.pdo] >> r.bit
                                  : (words[r.pdo] >> r.bit) & ((uint64_t{1} << r.count) - 1);
        io.set_in_bits(r.first, r.count, bits);
      }
      io.set_in_valid(r.first, r.count, valid);
    }
    for (const AnalogMap& a : m.anin) {
      const bool valid = (mask >> a.pdo) & 1u;
      if (valid) {
        const auto raw = static_cast<int16_t>(static_cast<uint16_t>(words[a.pdo] >> a.bit));
        io.set_anin(a.channel, io::raw_to_normalized(raw, io::cia401_int16(), a.cal).value);
      }
      io.set_anin_valid(a.channel, valid);
    }
    // Outputs reach the device only while it is operational (else the host hands safe state).
    const uint8_t ov = op ? 1 : 0;
    if (out_valid_sent_[i] != ov) {
      if (m.out_count > 0) io.set_out_valid(m.out_first, m.out_count, op);
      for (const AnalogMap& a : m.anout) io.set_anout_valid(a.channel, op);
      out_valid_sent_[i] = ov;
    }
  }
  return all_ok ? io::CycleStatus::kOk : io::CycleStatus::kDegraded;
}

io::CycleStatus CanopenPlugin::write_outputs(io::RobotTime, io::OutputExchange& io) noexcept {
  if (thread_failed_.load(std::memory_order_relaxed)) return io::CycleStatus::kFault;
  for (std::size_t i = 0; i < maps_.size(); ++i) {
    const NodeMap& m = maps_[i];
    uint64_t words[4] = {};
    std::array<uint8_t, 8> tmp[4];
    for (int p = 0; p < 4; ++p) tmp[p] = {};
    for (const BitRun& r : m.out_runs)
      co::put_bits(tmp[r.pdo].data(), r.bit, r.count, io.out_bits(r.first, r.count));
    for (const AnalogMap& a : m.anout) {
      const io::Counts c = io::normalized_to_raw(io.anout(a.channel), io::cia401_int16(), a.cal);
      co::put_bits(tmp[a.pdo].data(), a.bit, 16,
                   static_cast<uint16_t>(static_cast<int16_t>(c.raw)));
    }
    for (int p = 0; p < 4; ++p) {
      words[p] = load_word(tmp[p]);
      shared_[i].rpdo[p].store(words[p], std::memory_order_release);
    }
  }
  return io::CycleStatus::kOk;
}

io::Result CanopenPlugin::deactivate() {
  if (state_ != io::LifecycleState::kActive) return io::Result::failure("", "not active");
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  // Leave the nodes in pre-operational: no PDO traffic, SDO still possible.
  if (master_ && (started_ || !tick_mode_)) {
    master_->nmt(co::NmtCommand::enter_preoperational, 0);
    master_->poll();
    // The socket may push back (ENOBUFS) right now: retry, bounded (control thread, not RT).
    for (int i = 0; i < 200 && master_->tx_queue().size() > 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      master_->poll();
    }
  }
  started_ = false;
  state_ = io::LifecycleState::kInactive;
  return io::Result::success();
}

void CanopenPlugin::shutdown() noexcept {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  master_.reset();
  devices_.clear();
  sim_eps_.clear();
  channel_.reset();
  vbus_.reset();
  clock_.reset();
  vclock_ = nullptr;
  if (state_ != io::LifecycleState::kUnconfigured) state_ = io::LifecycleState::kFinalized;
}

io::PluginHealth CanopenPlugin::health() const {
  io::PluginHealth h;
  h.state = state_;
  h.cycles = cycles_.load(std::memory_order_relaxed);
  std::lock_guard lock(health_mu_);
  h.error_count = plugin_errors_;
  h.last_error = plugin_last_error_;
  for (std::size_t i = 0; i < health_.size(); ++i) {
    io::DeviceHealth d;
    d.name = maps_[i].name;
    d.state = health_[i].state;
    d.error_count = health_[i].errors;
    d.lost_count = health_[i].lost;
    d.last_error = health_[i].last_error;
    d.since = health_[i].since;
    d.samples = shared_ ? shared_[i].samples.load(std::memory_order_relaxed) : 0;
    h.devices.push_back(std::move(d));
  }
  // The CAN controller itself, last: "bus <interface>", lost while bus-off.
  io::DeviceHealth bus;
  bus.name = "bus " + ifname_;
  switch (static_cast<co::BusState>(bus_state_.load(std::memory_order_relaxed))) {
    case co::BusState::active:
      bus.state =
          state_ == io::LifecycleState::kActive ? io::DeviceState::kOk : io::DeviceState::kUnknown;
      break;
    case co::BusState::warning:
    case co::BusState::passive:
      bus.state = io::DeviceState::kDegraded;
      break;
    case co::BusState::bus_off:
      bus.state = io::DeviceState::kLost;
      break;
  }
  bus.error_count = plugin_errors_;
  bus.last_error = plugin_last_error_;
  h.devices.push_back(std::move(bus));
  return h;
}

}  // namespace krcell::plugins::canopen
