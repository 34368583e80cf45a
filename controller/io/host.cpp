#include "io/host.h"

#include <dlfcn.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <sstream>
#include <system_error>

#include "io/errors.h"

#ifndef KRCELL_BUILD_PLUGIN_DIR
#define KRCELL_BUILD_PLUGIN_DIR ""
#endif
#ifndef KRCELL_INSTALL_PLUGIN_DIR
#define KRCELL_INSTALL_PLUGIN_DIR "/usr/local/lib/krcell/plugins"
#endif

namespace krcell::io {

namespace fs = std::filesystem;

std::filesystem::path build_plugin_dir() {
  return fs::path(KRCELL_BUILD_PLUGIN_DIR);
}

std::vector<std::filesystem::path> default_plugin_dirs() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("KRCELL_PLUGIN_PATH")) {
    std::string s(env);
    std::size_t start = 0;
    while (start <= s.size()) {
      const std::size_t colon = s.find(':', start);
      const std::string part =
          s.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
      if (!part.empty()) dirs.emplace_back(part);
      if (colon == std::string::npos) break;
      start = colon + 1;
    }
  }
  if (!build_plugin_dir().empty()) dirs.push_back(build_plugin_dir());
  dirs.emplace_back(KRCELL_INSTALL_PLUGIN_DIR);
  return dirs;
}

std::string plugin_file_name(const std::string& type) {
  return "krcell_plugin_" + type + ".so";
}

// ---- instances -------------------------------------------------------------------------------

struct PluginHost::Library {
  void* handle = nullptr;
  fs::path path;
  ~Library() {
    if (handle != nullptr) dlclose(handle);
  }
};

struct PluginHost::Instance {
  PluginSpec spec;
  std::shared_ptr<Library> lib;  // declared before `plugin`: destroyed after it
  std::unique_ptr<Plugin> plugin;
  PluginInfo info;
  LifecycleState state = LifecycleState::kUnconfigured;
  // Written by the tick, read by monitoring threads (info/health).
  std::atomic<CycleStatus> last{CycleStatus::kOk};
  std::atomic<bool> faulted{false};  // host-level fault (kFault returned)
  bool violation_reported = false;
  bool full_update = true;
  std::vector<int> out_words;  // 64-bit words with owned $OUT bits
  IoBits eff_out, prev_out, held_out;
  std::array<float, kAnalogChannels> eff_an{}, prev_an{}, held_an{};
};

PluginHost::PluginHost(HostOptions options)
    : options_(std::move(options)), messages_(options_.message_capacity) {}

PluginHost::~PluginHost() {
  shutdown();
}

void PluginHost::register_builtin(std::string type, BuiltinFactory factory) {
  builtins_.emplace_back(std::move(type), std::move(factory));
}

namespace {
Diagnostic make_diag(IoError e, const CellPluginConfig& cfg, const PluginSpec& spec,
                     std::string key, std::string message) {
  Diagnostic d;
  d.number = e;
  d.file = cfg.file;
  d.line = spec.line;
  d.column = spec.column;
  d.instance = spec.name;
  d.key = std::move(key);
  d.message = std::move(message);
  return d;
}

std::string base_key(const PluginSpec& spec) {
  return "plugins[" + std::to_string(spec.index) + "]";
}
}  // namespace

std::shared_ptr<PluginHost::Library> PluginHost::open_library(const PluginSpec& spec,
                                                              const CellPluginConfig& cfg,
                                                              std::vector<Diagnostic>& diags) {
  fs::path path;
  const bool explicit_path =
      spec.type.find('/') != std::string::npos ||
      (spec.type.size() > 3 && spec.type.compare(spec.type.size() - 3, 3, ".so") == 0);
  if (explicit_path) {
    path = fs::path(spec.type);
    if (path.is_relative()) path = cfg.dir / path;
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      diags.push_back(make_diag(IoError::kPluginNotFound, cfg, spec, base_key(spec) + ".type",
                                "plugin file " + path.string() + " does not exist"));
      return nullptr;
    }
  } else {
    for (const auto& dir : options_.plugin_dirs) {
      std::error_code ec;
      const fs::path p = dir / plugin_file_name(spec.type);
      if (fs::exists(p, ec)) {
        path = p;
        break;
      }
    }
    if (path.empty()) return nullptr;  // caller tries builtins, then reports 7105
  }
  auto lib = std::make_shared<Library>();
  lib->path = path;
  dlerror();
  lib->handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (lib->handle == nullptr) {
    const char* err = dlerror();
    diags.push_back(make_diag(IoError::kPluginLoadFailed, cfg, spec, base_key(spec) + ".type",
                              "cannot load " + path.string() + ": " + (err ? err : "?")));
    return nullptr;
  }
  return lib;
}

bool PluginHost::configure_instance(Instance& inst, const CellPluginConfig& cfg,
                                    std::vector<Diagnostic>& diags) {
  PluginContext ctx;
  ctx.instance = inst.spec.name;
  ctx.messages = &messages_;
  ctx.config_dir = cfg.dir;
  ctx.config_file = cfg.file;
  ctx.io_size = options_.io_size;
  ctx.cycle_time = options_.cycle_time;
  inst.info = inst.plugin->info();
  Result r = inst.plugin->configure(ctx, inst.spec.params, inst.spec.owns);
  if (!r.ok()) {
    Diagnostic d = make_diag(IoError::kPluginBadParam, cfg, inst.spec,
                             base_key(inst.spec) + ".params" + (r.key.empty() ? "" : ".") + r.key,
                             r.message.empty() ? "configuration refused" : r.message);
    if (r.line > 0) {
      d.line = r.line;
      d.column = r.column;
    }
    diags.push_back(std::move(d));
    inst.state =
        r.status == Result::Status::kError ? LifecycleState::kFault : LifecycleState::kUnconfigured;
    return false;
  }
  inst.state = LifecycleState::kInactive;
  inst.out_words.clear();
  for (int w = 0; w < IoBits::kWords; ++w)
    if (inst.spec.owns.out_mask().word(w) != 0) inst.out_words.push_back(w);
  return true;
}

std::vector<Diagnostic> PluginHost::load(const CellPluginConfig& cfg) {
  std::vector<Diagnostic> diags;
  std::vector<std::unique_ptr<Instance>> added;
  {
    // Ownership overlaps against instances already in the host (cfg itself was checked when
    // it was parsed, but check again: cfg may have been built by code).
    std::vector<const PluginSpec*> specs;
    for (const auto& i : instances_) specs.push_back(&i->spec);
    for (const auto& s : cfg.plugins)
      if (s.enabled) specs.push_back(&s);
    diags = check_ownership_overlaps(specs, cfg.file);
    for (const auto& s : cfg.plugins)
      if (s.enabled && find(s.name) >= 0)
        diags.push_back(make_diag(IoError::kConfigDuplicateName, cfg, s, base_key(s) + ".name",
                                  "an instance with this name is already loaded"));
  }
  for (const auto& spec : cfg.plugins) {
    if (!spec.enabled) continue;
    auto inst = std::make_unique<Instance>();
    inst->spec = spec;
    const std::size_t before = diags.size();
    inst->lib = open_library(spec, cfg, diags);
    if (diags.size() != before) continue;
    if (inst->lib == nullptr) {
      auto b = std::find_if(builtins_.begin(), builtins_.end(),
                            [&](const auto& p) { return p.first == spec.type; });
      if (b == builtins_.end()) {
        std::string where;
        for (const auto& d : options_.plugin_dirs)
          where += (where.empty() ? "" : ", ") + d.string();
        diags.push_back(make_diag(IoError::kPluginNotFound, cfg, spec, base_key(spec) + ".type",
                                  "no " + plugin_file_name(spec.type) + " for type '" + spec.type +
                                      "' in the plugin directories [" + where + "]"));
        continue;
      }
      inst->plugin = b->second();
      if (!inst->plugin) {
        diags.push_back(make_diag(IoError::kPluginNoFactory, cfg, spec, base_key(spec) + ".type",
                                  "builtin factory for '" + spec.type + "' returned no plugin"));
        continue;
      }
    } else {
      const auto* abi =
          static_cast<const std::uint32_t*>(dlsym(inst->lib->handle, kPluginAbiSymbol));
      if (abi == nullptr) {
        diags.push_back(make_diag(IoError::kPluginNoAbi, cfg, spec, base_key(spec) + ".type",
                                  inst->lib->path.string() + " exports no '" + kPluginAbiSymbol +
                                      "' (not a krcell plugin?)"));
        continue;
      }
      if (*abi != kPluginAbiVersion) {
        diags.push_back(make_diag(IoError::kPluginAbiMismatch, cfg, spec, base_key(spec) + ".type",
                                  inst->lib->path.string() + " was built for plugin ABI " +
                                      std::to_string(*abi) + ", this controller has ABI " +
                                      std::to_string(kPluginAbiVersion) + " (rebuild the plugin)"));
        continue;
      }
      auto factory =
          reinterpret_cast<PluginFactoryFn>(dlsym(inst->lib->handle, kPluginFactorySymbol));
      if (factory == nullptr) {
        diags.push_back(
            make_diag(IoError::kPluginNoFactory, cfg, spec, base_key(spec) + ".type",
                      inst->lib->path.string() + " exports no '" + kPluginFactorySymbol + "'"));
        continue;
      }
      inst->plugin.reset(factory());
      if (!inst->plugin) {
        diags.push_back(
            make_diag(IoError::kPluginNoFactory, cfg, spec, base_key(spec) + ".type",
                      "the factory of " + inst->lib->path.string() + " returned no plugin"));
        continue;
      }
    }
    if (configure_instance(*inst, cfg, diags))
      added.push_back(std::move(inst));
    else if (inst->plugin)
      inst->plugin->shutdown();
  }
  if (!diags.empty()) {
    for (auto& i : added) i->plugin->shutdown();
    return diags;
  }
  for (auto& i : added) instances_.push_back(std::move(i));
  rebuild_order();
  return diags;
}

void PluginHost::load_or_throw(const CellPluginConfig& cfg) {
  auto d = load(cfg);
  if (!d.empty()) throw ConfigError(std::move(d));
}

std::vector<Diagnostic> PluginHost::add(std::unique_ptr<Plugin> plugin, PluginSpec spec,
                                        const CellPluginConfig& cfg) {
  std::vector<Diagnostic> diags;
  std::vector<const PluginSpec*> specs;
  for (const auto& i : instances_) specs.push_back(&i->spec);
  specs.push_back(&spec);
  diags = check_ownership_overlaps(specs, cfg.file);
  if (find(spec.name) >= 0)
    diags.push_back(make_diag(IoError::kConfigDuplicateName, cfg, spec, base_key(spec) + ".name",
                              "an instance with this name is already loaded"));
  if (!plugin)
    diags.push_back(
        make_diag(IoError::kPluginNoFactory, cfg, spec, base_key(spec), "no plugin object given"));
  if (!diags.empty()) return diags;
  auto inst = std::make_unique<Instance>();
  inst->spec = std::move(spec);
  inst->plugin = std::move(plugin);
  if (!configure_instance(*inst, cfg, diags)) {
    inst->plugin->shutdown();
    return diags;
  }
  instances_.push_back(std::move(inst));
  rebuild_order();
  return diags;
}

std::vector<Diagnostic> PluginHost::load_default_sim() {
  const IoImage probe(options_.io_size);
  PluginSpec spec;
  spec.name = "sim";
  spec.type = "sim";
  auto add_range = [&](RangeKind k, int a, int b) {
    if (a > b) return;
    OwnedRange r;
    r.kind = k;
    r.first = a;
    r.last = b;
    spec.owns.add(r);
  };
  const int n = probe.out_count();
  add_range(RangeKind::kIn, 1, std::min(n, kInAlwaysTrue - 1));
  add_range(RangeKind::kIn, kInAlwaysFalse + 1, n);
  add_range(RangeKind::kOut, 1, n);
  add_range(RangeKind::kAnin, 1, kAnalogChannels);
  add_range(RangeKind::kAnout, 1, kAnalogChannels);
  CellPluginConfig cfg;
  cfg.file = "<embedded default>";
  cfg.plugins.push_back(std::move(spec));
  return load(cfg);
}

void PluginHost::rebuild_order() {
  input_order_.clear();
  output_order_.clear();
  for (auto& i : instances_)
    if (i->info.role == PluginInfo::Role::kDevice) input_order_.push_back(i.get());
  for (auto& i : instances_)
    if (i->info.role == PluginInfo::Role::kDerived) {
      input_order_.push_back(i.get());
      output_order_.push_back(i.get());
    }
  for (auto& i : instances_)
    if (i->info.role == PluginInfo::Role::kDevice) output_order_.push_back(i.get());
}

std::vector<Diagnostic> PluginHost::activate() {
  std::vector<Diagnostic> diags;
  std::vector<Instance*> done;
  CellPluginConfig none;
  for (auto& ip : instances_) {
    Instance& inst = *ip;
    if (inst.state == LifecycleState::kActive) continue;
    Result r = inst.plugin->activate();
    if (!r.ok()) {
      none.file = "";
      Diagnostic d = make_diag(IoError::kPluginActivateFailed, none, inst.spec, base_key(inst.spec),
                               r.message);
      diags.push_back(std::move(d));
      if (r.status == Result::Status::kError) inst.state = LifecycleState::kFault;
      break;
    }
    inst.state = LifecycleState::kActive;
    inst.faulted = false;
    inst.full_update = true;
    inst.prev_out.clear();
    inst.held_out.clear();
    inst.prev_an.fill(0.0f);
    inst.held_an.fill(0.0f);
    done.push_back(&inst);
  }
  if (!diags.empty()) {
    for (auto it = done.rbegin(); it != done.rend(); ++it) {
      (*it)->plugin->deactivate();
      (*it)->state = LifecycleState::kInactive;
    }
  }
  return diags;
}

void PluginHost::activate_or_throw() {
  auto d = activate();
  if (!d.empty()) throw ConfigError(std::move(d));
}

std::vector<Diagnostic> PluginHost::deactivate() {
  std::vector<Diagnostic> diags;
  CellPluginConfig none;
  for (auto it = instances_.rbegin(); it != instances_.rend(); ++it) {
    Instance& inst = **it;
    if (inst.state != LifecycleState::kActive) continue;
    Result r = inst.plugin->deactivate();
    if (!r.ok())
      diags.push_back(make_diag(IoError::kPluginActivateFailed, none, inst.spec,
                                base_key(inst.spec), "deactivate: " + r.message));
    inst.state =
        r.status == Result::Status::kError ? LifecycleState::kFault : LifecycleState::kInactive;
  }
  return diags;
}

void PluginHost::shutdown() {
  for (auto it = instances_.rbegin(); it != instances_.rend(); ++it) {
    Instance& inst = **it;
    if (inst.plugin && inst.state != LifecycleState::kFinalized) {
      inst.plugin->shutdown();
      inst.state = LifecycleState::kFinalized;
    }
  }
  input_order_.clear();
  output_order_.clear();
  // Destroy plugin objects before their libraries are closed (Instance member order).
  while (!instances_.empty()) instances_.pop_back();
}

void PluginHost::post(IoError e, MessageKind k, RobotTime t, const std::string& source,
                      const char* text) noexcept {
  messages_.post(IoMessage::make(k, number(e), t, source, "", text));
}

// ---- tick ------------------------------------------------------------------------------------

void PluginHost::exchange_inputs(RobotTime now, IoImage& image) noexcept {
  image.begin_input_cycle();
  for (Instance* ip : input_order_) {
    Instance& inst = *ip;
    InputExchange ex(image, inst.spec.owns);
    if (inst.state != LifecycleState::kActive) {
      ex.invalidate_all_inputs();
      for (int w : inst.out_words)
        image.out_valid_.set_word(w, image.out_valid_.word(w) & ~inst.spec.owns.out_mask().word(w));
      image.anout_valid_ &= ~inst.spec.owns.anout_mask();
      continue;
    }
    const CycleStatus s = inst.plugin->read_inputs(now, ex);
    inst.last = s;
    if (s == CycleStatus::kFault) {
      ex.invalidate_all_inputs();
      for (int w : inst.out_words)
        image.out_valid_.set_word(w, image.out_valid_.word(w) & ~inst.spec.owns.out_mask().word(w));
      image.anout_valid_ &= ~inst.spec.owns.anout_mask();
      if (!inst.faulted) {
        inst.faulted = true;
        post(IoError::kPluginFault, MessageKind::kError, now, inst.spec.name,
             io_error_text(IoError::kPluginFault));
      }
    } else if (inst.faulted) {
      inst.faulted = false;
      inst.full_update = true;
      post(IoError::kPluginRecovered, MessageKind::kDeviceRecovered, now, inst.spec.name,
           io_error_text(IoError::kPluginRecovered));
    }
    if (ex.violations() != 0 && !inst.violation_reported) {
      inst.violation_reported = true;
      post(IoError::kOwnershipViolation, MessageKind::kError, now, inst.spec.name,
           io_error_text(IoError::kOwnershipViolation));
    }
  }
  image.end_input_cycle();
  const std::uint64_t dropped = messages_.dropped();
  if (dropped != last_dropped_ &&
      messages_.post(IoMessage::make(MessageKind::kWarning, number(IoError::kMessagesDropped), now,
                                     "io", "", io_error_text(IoError::kMessagesDropped),
                                     static_cast<std::uint32_t>(dropped - last_dropped_))))
    last_dropped_ = dropped;
}

void PluginHost::exchange_outputs(RobotTime now, IoImage& image) noexcept {
  for (Instance* ip : output_order_) {
    Instance& inst = *ip;
    if (inst.state != LifecycleState::kActive) continue;
    const Ownership& own = inst.spec.owns;
    const bool all_safe = inst.faulted;
    for (int w : inst.out_words) {
      const std::uint64_t mask = own.out_mask().word(w);
      const std::uint64_t img = image.out_.word(w);
      const std::uint64_t valid = all_safe ? 0 : image.out_valid_.word(w);
      const std::uint64_t held = inst.held_out.word(w);
      const std::uint64_t safe = own.out_safe_on().word(w) | (own.out_safe_hold().word(w) & held);
      const std::uint64_t eff = ((img & valid) | (safe & ~valid)) & mask;
      inst.eff_out.set_word(w, eff);
      inst.held_out.set_word(w, (eff & valid) | (held & ~valid));
    }
    const std::uint32_t anmask = own.anout_mask();
    for (int ch = 1; ch <= kAnalogChannels; ++ch) {
      if (!((anmask >> (ch - 1)) & 1u)) continue;
      const bool valid = !all_safe && image.anout_valid(ch);
      float v = image.anout(ch);
      if (!valid) {
        switch (own.anout_safe(ch)) {
          case SafeMode::kHold:
            v = inst.held_an[ch - 1];
            break;
          case SafeMode::kValue:
            v = own.anout_safe_value(ch);
            break;
          default:
            v = 0.0f;
            break;
        }
      } else {
        inst.held_an[ch - 1] = v;
      }
      inst.eff_an[ch - 1] = v;
    }
    OutputExchange ex(image, own, inst.eff_out, inst.prev_out, inst.eff_an.data(),
                      inst.prev_an.data(), inst.full_update);
    const CycleStatus s = inst.plugin->write_outputs(now, ex);
    inst.full_update = false;
    for (int w : inst.out_words) inst.prev_out.set_word(w, inst.eff_out.word(w));
    inst.prev_an = inst.eff_an;
    if (s == CycleStatus::kFault && !inst.faulted) {
      inst.faulted = true;
      post(IoError::kPluginFault, MessageKind::kError, now, inst.spec.name,
           io_error_text(IoError::kPluginFault));
    }
    if (ex.violations() != 0 && !inst.violation_reported) {
      inst.violation_reported = true;
      post(IoError::kOwnershipViolation, MessageKind::kError, now, inst.spec.name,
           io_error_text(IoError::kOwnershipViolation));
    }
  }
}

// ---- monitoring ------------------------------------------------------------------------------

std::size_t PluginHost::size() const noexcept {
  return instances_.size();
}

InstanceInfo PluginHost::info(std::size_t i) const {
  const Instance& inst = *instances_.at(i);
  InstanceInfo r;
  r.name = inst.spec.name;
  r.type = inst.spec.type;
  if (inst.lib) r.library = inst.lib->path;
  r.role = inst.info.role;
  r.state = inst.faulted ? LifecycleState::kFault : inst.state;
  r.last_status = inst.last;
  r.owns = inst.spec.owns.describe();
  return r;
}

vm::HostFunctions PluginHost::krl_functions() const {
  vm::HostFunctions out;
  for (const auto& inst : instances_) {
    if (!inst->plugin) continue;
    for (auto& f : inst->plugin->krl_functions()) {
      if (f) out.push_back(std::move(f));
    }
  }
  return out;
}

PluginHealth PluginHost::health(std::size_t i) const {
  const Instance& inst = *instances_.at(i);
  PluginHealth h = inst.plugin->health();
  h.state = inst.faulted ? LifecycleState::kFault : inst.state;
  return h;
}

InstanceStatus PluginHost::status(std::size_t i) const noexcept {
  InstanceStatus st;
  if (i >= instances_.size()) return st;
  const Instance& inst = *instances_[i];
  st.faulted = inst.faulted.load(std::memory_order_relaxed);
  st.state = st.faulted ? LifecycleState::kFault : inst.state;
  st.last_status = inst.last.load(std::memory_order_relaxed);
  st.role = inst.info.role;
  return st;
}

HostStatus PluginHost::status() const noexcept {
  HostStatus h;
  h.instances = instances_.size();
  for (const auto& ip : instances_) {
    const bool faulted = ip->faulted.load(std::memory_order_relaxed);
    if (ip->state == LifecycleState::kActive && !faulted) {
      ++h.active;
      if (ip->last.load(std::memory_order_relaxed) == CycleStatus::kDegraded) ++h.degraded;
    }
    if (faulted) ++h.faulted;
  }
  h.messages_dropped = messages_.dropped();
  return h;
}

bool PluginHost::digin_available(int ch) const noexcept {
  for (const auto& ip : instances_)
    if (ip->state == LifecycleState::kActive && !ip->faulted.load(std::memory_order_relaxed) &&
        ip->spec.owns.owns_digin(ch))
      return true;
  return false;
}

int PluginHost::find(const std::string& name) const noexcept {
  for (std::size_t i = 0; i < instances_.size(); ++i)
    if (instances_[i]->spec.name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace krcell::io
