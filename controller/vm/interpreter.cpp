#include "vm/interpreter.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <vector>

#include "krl/program.h"
#include "krl/types.h"
#include "vm/builtins.h"

namespace krcell::vm {

// Implemented in builtins.cpp.
bool run_builtin(Interpreter& vm, BuiltinId id, std::uint32_t* args, std::uint8_t* args_valid,
                 std::int32_t argc, std::uint32_t* result, std::uint8_t* result_valid);

namespace {

constexpr OpInfo kOps[] = {
#define KRL_OP(name, mnemonic, format, meaning) {#name, mnemonic, format, meaning},
#include "vm/opcodes.def"
#undef KRL_OP
};

inline float as_real(std::uint32_t c) {
  return std::bit_cast<float>(c);
}
inline std::uint32_t real_cell(float f) {
  return std::bit_cast<std::uint32_t>(f);
}
inline std::int32_t as_int(std::uint32_t c) {
  return static_cast<std::int32_t>(c);
}
inline std::uint32_t int_cell(std::int32_t i) {
  return static_cast<std::uint32_t>(i);
}

}  // namespace

const OpInfo& op_info(Op op) {
  return kOps[static_cast<std::size_t>(op)];
}

const char* run_status_name(RunStatus s) {
  switch (s) {
    case RunStatus::Ready:
      return "ready";
    case RunStatus::WaitFor:
      return "wait_for";
    case RunStatus::WaitSec:
      return "wait_sec";
    case RunStatus::Halted:
      return "halted";
    case RunStatus::Motion:
      return "motion";
    case RunStatus::Host:
      return "host";
    case RunStatus::Ended:
      return "ended";
    case RunStatus::Error:
      return "error";
  }
  return "?";
}

std::string RuntimeError::message() const {
  if (code == krl::Err{}) return detail;  // no error
  std::string m(krl::error_info(code).text);
  if (!detail.empty()) m += ": " + detail;
  return m;
}

Interpreter::Interpreter(const Image& image, const system::Clock& clock, Interpreter& robot)
    : img_(image), clock_(clock), shared_(robot.shared_) {
  stack_.resize(1 << 14);
  stack_valid_.resize(1 << 14);
  frames_.reserve(2 * kMaxDepth);
  if (const StaticVar* in = img_.find_static("$IN")) {
    in_first_ = in->first;
    in_count_ = in->count;
  }
}

Interpreter::Interpreter(const Image& image, const system::Clock& clock)
    : img_(image), clock_(clock), shared_(std::make_shared<Shared>()) {
  stack_.resize(1 << 16);
  stack_valid_.resize(1 << 16);
  frames_.reserve(2 * kMaxDepth);
  if (const StaticVar* in = img_.find_static("$IN")) {
    in_first_ = in->first;
    in_count_ = in->count;
  }
}

bool Interpreter::load_statics() {
  statics_.assign(img_.static_cells, 0);
  statics_valid_.assign(img_.static_cells, 0);
  dirty_flag_.assign(img_.statics.size(), 0);
  dirty_.clear();
  for (std::size_t i = 0; i + 1 < img_.const_cells.size(); i += 2) {
    statics_[img_.const_cells[i]] = img_.const_cells[i + 1];
    statics_valid_[img_.const_cells[i]] = 1;
  }
  for (std::int32_t init : img_.module_init) {
    if (init < 0) continue;
    start(init);
    while (run(1 << 20) == RunStatus::Ready) {
    }
    if (status_ == RunStatus::Error) return false;
  }
  // Initial values are the file's own: nothing to write back.
  take_dirty();
  status_ = RunStatus::Ready;
  frames_.clear();
  return true;
}

void Interpreter::start(std::int32_t code_index) {
  cancel_host();
  digin_pending_ = 0;
  frames_.clear();
  error_ = {};
  status_ = RunStatus::Ready;
  ints_ = {};
  local_int_levels_ = 0;
  cyc_.fill(-1);
  pulses_.clear();
  trig_pending_.clear();
  cyclic_.clear();
  int_running_.clear();
  push_frame(code_index, 0, 0);
}

void Interpreter::start_at(std::int32_t code_index, std::uint32_t pc) {
  start(code_index);
  frames_.back().pc = pc;
}

void Interpreter::resume() {
  if (status_ == RunStatus::Halted) status_ = RunStatus::Ready;
}

void Interpreter::push_frame(std::int32_t code, std::uint32_t fp, Ref ret_dst) {
  const Code& c = img_.codes[static_cast<std::size_t>(code)];
  const std::size_t need = static_cast<std::size_t>(fp) + c.frame_cells + kFrameSlack;
  if (need > stack_.size()) {
    stack_.resize(std::max(need, stack_.size() * 2));
    stack_valid_.resize(stack_.size());
  }
  // Runtime variables have no value until assigned (the parameters are set by the caller).
  // A small frame (a function of a few variables) in one 8-byte store: the validity bytes above
  // the new frame belong to nothing live (the stack keeps kFrameSlack bytes beyond every frame).
  std::uint8_t* v = stack_valid_.data() + fp + c.param_cells;
  const std::uint32_t n = c.frame_cells - c.param_cells;
  if (n <= kFrameSlack) {
    constexpr std::uint64_t kZero = 0;
    std::memcpy(v, &kZero, sizeof kZero);
  } else {
    std::memset(v, 0, n);
  }
  frames_.push_back(Frame{code, 0, fp, ret_dst});
}

std::uint32_t* Interpreter::cell_at(std::int32_t addr) {
  if (addr >= 0) {
    return static_cast<std::size_t>(addr) < stack_.size() ? &stack_[static_cast<std::size_t>(addr)]
                                                          : nullptr;
  }
  const auto i = static_cast<std::size_t>(~addr);
  return i < statics_.size() ? &statics_[i] : nullptr;
}

std::uint8_t* Interpreter::valid_at(std::int32_t addr) {
  if (addr >= 0) {
    return static_cast<std::size_t>(addr) < stack_valid_.size()
               ? &stack_valid_[static_cast<std::size_t>(addr)]
               : nullptr;
  }
  const auto i = static_cast<std::size_t>(~addr);
  return i < statics_valid_.size() ? &statics_valid_[i] : nullptr;
}

void Interpreter::mark_dirty(std::uint32_t static_cell) {
  if (static_cell >= img_.static_owner.size()) return;
  const std::uint32_t owner = img_.static_owner[static_cell];
  if (!img_.statics[owner].persistent || dirty_flag_[owner]) return;
  dirty_flag_[owner] = 1;
  dirty_.push_back(owner);
}

std::vector<std::uint32_t> Interpreter::take_dirty() {
  std::vector<std::uint32_t> out;
  out.swap(dirty_);
  for (std::uint32_t v : out) dirty_flag_[v] = 0;
  return out;
}

std::string Interpreter::name_of(Ref r, const Frame& f) const {
  if (is_static(r)) {
    const std::uint32_t cell = static_index(r);
    if (cell < img_.static_owner.size()) {
      const StaticVar& v = img_.statics[img_.static_owner[cell]];
      if (!v.name.empty()) {
        if (v.count > 1 && v.type)
          return v.name + " (cell " + std::to_string(cell - v.first + 1) + ")";
        return v.name;
      }
    }
    return "a constant";
  }
  const Code& c = img_.codes[static_cast<std::size_t>(f.code)];
  const auto cell = static_cast<std::uint32_t>(r);
  for (const CellName& n : c.locals) {
    if (cell >= n.first && cell < n.first + n.count) return n.name;
  }
  return "an intermediate value";
}

void Interpreter::fail(krl::Err code, std::string detail) {
  error_.code = code;
  error_.detail = std::move(detail);
  if (!frames_.empty()) {
    const Frame& f = frames_.back();
    const Code& c = img_.codes[static_cast<std::size_t>(f.code)];
    const std::uint32_t pc =
        f.pc < c.pos.size() ? f.pc : static_cast<std::uint32_t>(c.pos.size() - 1);
    if (!c.pos.empty()) error_.pos = c.pos[pc];
    error_.module = c.module;
    error_.routine = c.name;
  }
  status_ = RunStatus::Error;
}

void Interpreter::fail_at(krl::Err code, std::string detail, const CodePos& pos,
                          std::string module) {
  error_ = {};
  error_.code = code;
  error_.detail = std::move(detail);
  error_.pos = pos;
  error_.module = std::move(module);
  status_ = RunStatus::Error;
}

bool Interpreter::eval_condition(std::int32_t code, bool& out, bool has_result,
                                 const InterruptDecl* outer, std::uint32_t outer_fp) {
  const Frame& top = frames_.back();
  const Code& tc = img_.codes[static_cast<std::size_t>(top.code)];
  const std::uint32_t result = top.fp + tc.frame_cells;  // one cell above the innermost frame
  const RunStatus saved = status_;
  in_eval_ = true;
  eval_returned_ = false;
  stop_depth_ = frames_.size();
  push_frame(code, result + 1, static_cast<Ref>(tc.frame_cells));
  if (outer != nullptr && !outer->outer.empty()) bind_outer(result + 1, *outer, outer_fp);
  stack_valid_[result] = 0;
  status_ = RunStatus::Ready;
  run(100000);
  in_eval_ = false;
  if (!eval_returned_) {
    if (status_ != RunStatus::Error) fail(krl::Err::NotExecutedYet, "interrupt condition");
    while (frames_.size() > stop_depth_) frames_.pop_back();
    return false;
  }
  status_ = saved;
  out = has_result && stack_valid_[result] != 0 && stack_[result] != 0;
  return true;
}

void Interpreter::tick_pulses() {
  // DESIGN.md step 4: ANOUT ON from the state the main run has just produced.
  if (!cyclic_.empty() && !frames_.empty() && status_ != RunStatus::Ended &&
      status_ != RunStatus::Error) {
    for (CyclicSlot& c : cyclic_) {
      if (!c.anout) continue;
      // DELAY < 0 on $VEL_ACT: the code reads the velocity of `|delay|` ahead, then the
      // cell gets this cycle's value back.
      double ahead = 0;
      const bool fc = c.vel != nullptr && forecast_ && forecast_(-c.delay_s, ahead);
      const std::uint32_t cell = fc ? c.vel->first : 0;
      std::uint32_t saved = 0;
      std::uint8_t saved_valid = 0;
      if (fc) {
        saved = statics_[cell];
        saved_valid = statics_valid_[cell];
        statics_[cell] = std::bit_cast<std::uint32_t>(static_cast<float>(ahead));
        statics_valid_[cell] = 1;
      }
      bool unused = false;
      const bool ok = eval_condition(c.code, unused, false);
      if (fc) {
        statics_[cell] = saved;
        statics_valid_[cell] = saved_valid;
      }
      if (!ok) break;
      if (c.delay_s != 0) apply_anout_delay(c, fc);
    }
  }
  const system::RobotTimeNs now = clock_.now();
  std::erase_if(pulses_, [&](const Pulse& p) {
    if (now < p.end) return false;
    if (std::uint32_t* c = cell_at(p.addr)) {
      *c = p.level ? 0 : 1;
      *valid_at(p.addr) = 1;
    }
    return true;
  });
}

void Interpreter::fire_trigger(std::int32_t index) {
  if (index < 0 || static_cast<std::size_t>(index) >= img_.triggers.size()) return;
  const TriggerDecl& td = img_.triggers[static_cast<std::size_t>(index)];
  if (td.code < 0 || frames_.empty() || status_ == RunStatus::Error) return;
  if (td.call) {
    // Like an interrupt routine; PRIO=-1 (automatic) ranks below the interrupts 1..39.
    const std::int32_t p = td.prio > 0 && td.prio <= 128 ? td.prio : 40;
    trig_pending_.emplace_back(static_cast<std::uint8_t>(p), index);
    return;
  }
  bool unused = false;
  eval_condition(td.code, unused, false);
}

void Interpreter::check_interrupts() {
  // Also after the advance run reached END: the program runs until the robot has finished its
  // last motions, and an input edge during them still triggers its interrupt.
  if (frames_.empty() || status_ == RunStatus::Error) return;
  // DESIGN.md step 2: $CYCFLAG[n] = expression, re-evaluated every tick.
  if (cycflag_first_ == UINT32_MAX) {
    cycflag_first_ = 0;
    for (const StaticVar& v : img_.statics) {
      if (v.system && v.name == "$CYCFLAG") cycflag_first_ = v.first + 1;
    }
  }
  // ANIN ON / ANOUT ON (manual 5.5): every tick until OFF.
  // (ANOUT ON: in tick_pulses(), after the main run, from this cycle's $VEL_ACT.)
  for (CyclicSlot& c : cyclic_) {
    if (c.anout) continue;
    bool unused = false;
    const RunStatus before = status_;
    if (!eval_condition(c.code, unused, false)) {
      // An input without a value (a lost device, a tracker that lost its tag): the target keeps
      // its last value and the program goes on; a note says so once per loss.
      if (error_.code != krl::Err::ValueInvalid) return;
      const std::string what = error_.detail;
      status_ = before;
      error_ = {};
      if (!c.held && window_ != nullptr) {
        window_->add(system::MessageKind::Notify, static_cast<std::int32_t>(krl::Err::ValueInvalid),
                     img_.codes[static_cast<std::size_t>(c.code)].module, clock_.now(),
                     "ANIN ON: " + what + ": the value is held");
      }
      c.held = true;
      continue;
    }
    c.held = false;
  }
  for (std::size_t k = 0; k < cyc_.size(); ++k) {
    if (cyc_[k] < 0 || cycflag_first_ == 0) continue;
    bool c = false;
    if (!eval_condition(cyc_[k], c)) return;
    statics_[cycflag_first_ - 1 + k] = c ? 1 : 0;
    statics_valid_[cycflag_first_ - 1 + k] = 1;
  }
  for (std::size_t p = 1; p < ints_.size(); ++p) {
    IntSlot& slot = ints_[p];
    if (!slot.on) continue;
    // A declaration is valid at and below its level unless GLOBAL.
    if (!slot.global && frames_.size() < slot.level) {
      slot = IntSlot{};
      continue;
    }
    const InterruptDecl& d = img_.interrupts[static_cast<std::size_t>(slot.decl)];
    bool c = false;
    if (!eval_condition(d.cond_code, c, true, &d, decl_fp(slot))) return;
    if (slot.init && c && !slot.last) {
      slot.pending = true;
      save_interrupt_position(slot);
    }
    slot.init = true;
    slot.last = c;
  }
}

void Interpreter::push_interrupt_frame(std::int32_t code, std::uint8_t prio, std::size_t level) {
  // Above the innermost frame; the interrupted state comes back when the routine returns.
  const Frame& top = frames_.back();
  const Code& tc = img_.codes[static_cast<std::size_t>(top.code)];
  const RunStatus interrupted = status_;
  const system::RobotTimeNs wait_end = wait_end_;
  push_frame(code, top.fp + tc.frame_cells, 0);
  Frame& f = frames_.back();
  f.int_prio = prio;
  f.saved_status = interrupted;
  f.saved_wait_end = wait_end;
  f.int_level = static_cast<std::uint8_t>(level);
  int_running_.push_back(prio);
  status_ = RunStatus::Ready;
}

void Interpreter::dispatch_interrupt() {
  // The highest priority (lowest number) pending, enabled and switched-on interrupt above the
  // running interrupt routine's priority.
  const std::size_t limit = int_running_.empty() ? ints_.size() : int_running_.back();
  // Stopped: only $STOPMESS/$ALARM_STOP interrupts (docs/interrupts.md); trigger subprograms
  // and the other interrupts wait for the restart.
  if (stopped_) return start_pending_interrupt(limit, true);
  // Pending trigger subprograms first if their priority is higher than the best interrupt.
  std::size_t best_int = limit;
  for (std::size_t p = 1; p < limit; ++p) {
    if (ints_[p].on && ints_[p].enabled && ints_[p].pending) {
      best_int = p;
      break;
    }
  }
  for (std::size_t k = 0; k < trig_pending_.size(); ++k) {
    const auto [prio, index] = trig_pending_[k];
    if (prio >= best_int || prio >= limit || frames_.size() + 2 > kMaxDepth) continue;
    trig_pending_.erase(trig_pending_.begin() + static_cast<std::ptrdiff_t>(k));
    push_interrupt_frame(img_.triggers[static_cast<std::size_t>(index)].code, prio);
    return;
  }
  start_pending_interrupt(limit, false);
}

Interpreter::Resolved Interpreter::resolve(std::string_view path_in, bool main_frame) const {
  Resolved out;
  std::string path;
  for (char ch : path_in) {
    if (ch != ' ' && ch != '\t') {
      path += static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    }
  }
  std::size_t i = 0;
  while (i < path.size() && path[i] != '.' && path[i] != '[') ++i;
  const std::string root = path.substr(0, i);
  if (root.empty()) return out;
  const krl::Type* type = nullptr;
  std::int32_t addr = 0;
  bool have = false;
  std::string module;
  if (!frames_.empty()) {
    const Frame& f = main_frame ? frames_.front() : frames_.back();
    const Code& c = img_.codes[static_cast<std::size_t>(f.code)];
    module = c.module;
    for (std::size_t k = 0; k < c.locals.size() && !have; ++k) {
      const CellName& n = c.locals[k];
      if (n.name != root) continue;
      const krl::Symbol* s = img_.program ? img_.program->symbol(n.symbol) : nullptr;
      if (s == nullptr || s->type == nullptr) return out;
      type = s->type;
      addr = static_cast<std::int32_t>(f.fp + n.first);
      // Parameters passed by reference hold the address of the caller's variable.
      for (const Code::ParamSlot& ps : c.params) {
        if (ps.cell == n.first && ps.by_ref) addr = static_cast<std::int32_t>(stack_[addr]);
      }
      have = true;
    }
  }
  if (!have) {
    const StaticVar* v = img_.find_static(root, module);
    if (v == nullptr) v = img_.find_static(root);
    if (v == nullptr || v->type == nullptr) return out;
    type = v->type;
    addr = ~static_cast<std::int32_t>(v->first);
  }
  auto step = [&](std::uint32_t off) {
    addr =
        addr >= 0 ? addr + static_cast<std::int32_t>(off) : addr - static_cast<std::int32_t>(off);
  };
  while (i < path.size()) {
    if (path[i] == '.') {
      std::size_t j = ++i;
      while (j < path.size() && path[j] != '.' && path[j] != '[') ++j;
      const std::string comp = path.substr(i, j - i);
      i = j;
      if (type->kind != krl::TypeKind::Struc) return out;
      std::uint32_t off = 0;
      const krl::Type* ct = nullptr;
      for (const auto& c : type->components) {
        if (c.name == comp) {
          ct = c.type;
          break;
        }
        off += cell_count(c.type);
      }
      if (ct == nullptr) return out;
      type = ct;
      step(off);
    } else if (path[i] == '[') {
      if (!type->is_array()) return out;
      std::vector<long> idx;
      ++i;
      while (i < path.size() && path[i] != ']') {
        char* e = nullptr;
        idx.push_back(std::strtol(path.c_str() + i, &e, 10));
        i = static_cast<std::size_t>(e - path.c_str());
        if (i < path.size() && path[i] == ',') {
          ++i;
        } else if (i < path.size() && path[i] != ']') {
          return out;
        }
      }
      ++i;
      if (idx.size() != type->ndims) return out;
      std::uint32_t stride = cell_count(type->elem), off = 0;
      for (int d = type->ndims - 1; d >= 0; --d) {
        const long k = idx[static_cast<std::size_t>(d)];
        if (k < 1 || static_cast<std::uint32_t>(k) > type->dims[d]) return out;
        off += static_cast<std::uint32_t>(k - 1) * stride;
        stride *= type->dims[d];
      }
      type = type->elem;
      step(off);
    } else {
      return out;
    }
  }
  out.found = true;
  out.addr = addr;
  out.type = type;
  out.count = std::max<std::uint32_t>(1, cell_count(type));
  return out;
}

std::string Interpreter::wait_message() const {
  if (status_ != RunStatus::WaitFor || wait_text_ <= 0 ||
      static_cast<std::size_t>(wait_text_) > img_.wait_texts.size()) {
    return {};
  }
  const WaitText& t = img_.wait_texts[static_cast<std::size_t>(wait_text_ - 1)];
  return t.prefix + (t.has_index ? std::to_string(wait_index_) : std::string()) + t.suffix;
}

FrameView Interpreter::frame(std::size_t i) const {
  const Frame& f = frames_[i];
  const Code& c = img_.codes[static_cast<std::size_t>(f.code)];
  FrameView v{c.name, c.module, {}};
  if (!c.pos.empty()) v.pos = c.pos[std::min<std::size_t>(f.pc, c.pos.size() - 1)];
  return v;
}

std::vector<FramePos> Interpreter::call_stack() const {
  std::vector<FramePos> out;
  for (std::size_t i = 0; i < frames_.size(); ++i) {
    const FrameView v = frame(i);
    out.push_back(FramePos{std::string(v.routine), std::string(v.module), v.pos});
  }
  return out;
}

const Interpreter::ThreadedCode* Interpreter::threaded(void* const* labels, bool stepping) {
  Threaded& t = threaded_[stepping ? 1 : 0];
  if (t.code.size() != img_.codes.size()) {
    // Every code at once in one array, each code's part found by its start.
    std::size_t total = 0;
    for (const Code& c : img_.codes) total += c.instrs.size();
    t.instrs.clear();
    t.instrs.reserve(total);
    std::size_t at = 0;  // the first instruction of code c
    for (const Code& c : img_.codes) {
      for (const Instr& in : c.instrs) {
        // A jump target (format J) becomes relative to its instruction: run() jumps without the
        // code's start.
        const std::int32_t here = static_cast<std::int32_t>(t.instrs.size() - at);
        const std::int32_t a = op_info(in.op).format[0] == 'J' ? in.a - here : in.a;
        t.instrs.push_back(ThreadedInstr{labels[static_cast<std::size_t>(in.op)], a, in.b, in.c,
                                         in.d, in.op, in.flags});
      }
      at += c.instrs.size();
    }
    t.code.clear();
    t.code.reserve(img_.codes.size());
    at = 0;
    for (const Code& c : img_.codes) {
      t.code.push_back(ThreadedCode{t.instrs.data() + at, c.dims.data(), c.param_cells,
                                    c.frame_cells, c.frame_cells - c.param_cells <= kFrameSlack});
      at += c.instrs.size();
    }
  }
  return t.code.data();
}

RunStatus Interpreter::run(std::uint64_t budget) {
  if (!in_eval_ && !frames_.empty() &&
      (status_ == RunStatus::Ready || status_ == RunStatus::WaitFor ||
       status_ == RunStatus::WaitSec || status_ == RunStatus::Motion ||
       status_ == RunStatus::Host || status_ == RunStatus::Ended)) {
    dispatch_interrupt();
  }
  switch (status_) {
    case RunStatus::Ended:
    case RunStatus::Error:
    case RunStatus::Halted:
      return status_;
    case RunStatus::WaitSec:
      if (clock_.now() < wait_end_) return status_;
      status_ = RunStatus::Ready;
      break;
    case RunStatus::WaitFor:
    case RunStatus::Motion:
    case RunStatus::Host:
    case RunStatus::Ready:
      status_ = RunStatus::Ready;
      break;
  }
  if (frames_.empty()) return status_ = RunStatus::Ended;

  // Direct threading (GCC/Clang labels as values): every handler ends in its own indirect jump,
  // which the branch predictor learns per opcode. Every instruction carries its handler's
  // address (threaded()): a dispatch is one load through the instruction pointer, and the
  // instruction pointer is the only position the handlers keep (the index is ip - B).
  static void* const kLabels[] = {
#define KRL_OP(name, mnemonic, format, meaning) &&L_##name,
#include "vm/opcodes.def"
#undef KRL_OP
  };
  // Stepping: every instruction goes through L_STEP_CHECK first (no cost without stepping).
  static void* const kStepLabels[] = {
#define KRL_OP(name, mnemonic, format, meaning) &&L_STEP_CHECK,
#include "vm/opcodes.def"
#undef KRL_OP
  };
  const bool stepping = step_mode_ != StepMode::Go;
  void* const* const labels = stepping ? kStepLabels : kLabels;

  Frame* f = &frames_.back();
  const ThreadedCode* const tcode = threaded(labels, stepping);
  const DimInfo* dims = tcode[f->code].dims;
  const ThreadedInstr* B = tcode[f->code].start;  // the current code's first instruction
  const ThreadedInstr* ip = B + f->pc;
  std::uint32_t* S = stack_.data() + f->fp;
  std::uint8_t* SV = stack_valid_.data() + f->fp;
  std::uint32_t* T = statics_.data();
  std::uint8_t* TV = statics_valid_.data();

  // Operand reads without a branch: pick the base (frame or statics) and the index
  // (r for frame cells, ~r for static cells, both r ^ (r >> 31)).
#define SEL(r) ((r) ^ ((r) >> 31))
#define CELL(r) (((r) < 0 ? T : S)[SEL(r)])
#define VALID(r) (((r) < 0 ? TV : SV)[SEL(r)])
#define SET(r, v)       \
  do {                  \
    const Ref r_ = (r); \
    if (r_ >= 0) {      \
      S[r_] = (v);      \
      SV[r_] = 1;       \
    } else {            \
      T[~r_] = (v);     \
      TV[~r_] = 1;      \
      mark_dirty(~r_);  \
    }                   \
  } while (0)
// SET of a frame cell (`_F` forms): the operand read once (a store to S may alias the
// instruction's fields, so ip->a would be read again).
#define SET_F(r, v)     \
  do {                  \
    const Ref r_ = (r); \
    S[r_] = (v);        \
    SV[r_] = 1;         \
  } while (0)
#define PC() static_cast<std::uint32_t>(ip - B)
#define TARGET(p) ((p) + (p)->a)  // the jump target of instruction p (a is relative)
#define SYNC() (f->pc = PC())
#define CODE() img_.codes[static_cast<std::size_t>(f->code)]
// Continue in frame f: its code's instructions and array shapes, its cells, its position.
#define ENTER_FRAME()                 \
  do {                                \
    dims = tcode[f->code].dims;       \
    B = tcode[f->code].start;         \
    ip = B + f->pc;                   \
    S = stack_.data() + f->fp;        \
    SV = stack_valid_.data() + f->fp; \
  } while (0)
#define RELOAD()         \
  do {                   \
    f = &frames_.back(); \
    ENTER_FRAME();       \
  } while (0)
#define INVALID_OPERAND(r)                          \
  do {                                              \
    SYNC();                                         \
    fail(krl::Err::ValueInvalid, name_of((r), *f)); \
    LEAVE(status_);                                 \
  } while (0)
#define CHECK1(r) \
  if (!VALID(r)) INVALID_OPERAND(r)
#define CHECK2(r1, r2) \
  if (!(VALID(r1) & VALID(r2))) INVALID_OPERAND(VALID(r1) ? (r2) : (r1))
#define FAIL(code_, detail_)  \
  do {                        \
    SYNC();                   \
    fail((code_), (detail_)); \
    LEAVE(status_);           \
  } while (0)

  // Dispatches left (jumps, calls and returns count down from the budget). Every way out adds
  // the dispatches done, plus the instruction a handler leaves from, to executed_ (LEAVE,
  // out_of_budget).
  std::uint64_t left = budget;
#define LEAVE(x)                                               \
  do {                                                         \
    const RunStatus leave_ = (x);                              \
    executed_ += left > 0 ? budget - left + 1 : budget - left; \
    return leave_;                                             \
  } while (0)
  // The budget counts jumps, calls and returns (DISPATCH): every loop iteration passes one.
  // Straight-line instructions (NEXT) neither count nor test (a counter updated by every
  // instruction costs a memory round trip per instruction once it is spilled).
#define DISPATCH()                       \
  do {                                   \
    if (--left == 0) goto out_of_budget; \
    goto * ip->handler;                  \
  } while (0)
#define NEXT() goto * ip->handler
  std::int32_t load_addr = 0;   // operand of load_one (shared by the one-cell loads)
  std::int32_t store_addr = 0;  // operands of store_one (shared by the one-cell stores)
  Ref store_val = 0;
  if (budget == 0) goto out_of_budget;
  NEXT();
  {
  L_STEP_CHECK:
    if (step_boundary(CODE(), PC())) {
      SYNC();
      step_hit_ = true;
      LEAVE(status_);
    }
    // A fused instruction runs as its first part: the second may be a statement of its own.
    goto* kLabels[static_cast<std::size_t>(unfused(ip->op))];
  L_CONST:
    SET(ip->a, static_cast<std::uint32_t>(ip->b));
    ++ip;
    NEXT();
  L_MOV:
    CHECK1(ip->b);
    SET(ip->a, CELL(ip->b));
    ++ip;
    NEXT();
  L_COPY:
    for (std::int32_t k = 0; k < ip->c; ++k) {
      const Ref d = ip->a >= 0 ? ip->a + k : ip->a - k;
      const Ref s = ip->b >= 0 ? ip->b + k : ip->b - k;
      if (d >= 0) {
        S[d] = CELL(s);
        SV[d] = VALID(s);
      } else {
        T[~d] = CELL(s);
        TV[~d] = VALID(s);
        mark_dirty(~d);
      }
    }
    ++ip;
    NEXT();
  L_STR_SET : {
    const std::int32_t dst = as_int(CELL(ip->a)), src = as_int(CELL(ip->b));
    const std::int32_t len = as_int(CELL(ip->c)), cap = as_int(CELL(ip->d));
    const std::int32_t copy = std::min(len, cap);
    auto at = [](std::int32_t addr, std::int32_t k) { return addr >= 0 ? addr + k : addr - k; };
    if (len > cap) {
      const std::uint8_t* beyond = valid_at(at(src, cap));
      if (beyond != nullptr && *beyond != 0) {
        FAIL(krl::Err::StringTooLongRt, "the text does not fit the CHAR array");
      }
    }
    for (std::int32_t k = 0; k < cap; ++k) {
      const std::int32_t d = at(dst, k);
      std::uint32_t* dc = cell_at(d);
      std::uint8_t* dv = valid_at(d);
      const std::uint32_t* sc = k < copy ? cell_at(at(src, k)) : nullptr;
      if (dc == nullptr || dv == nullptr || (k < copy && sc == nullptr)) {
        FAIL(krl::Err::IndexRange, "address outside the memory");
      }
      if (d < 0 && static_cast<std::uint32_t>(~d) - in_first_ < in_count_) {
        FAIL(krl::Err::WriteToInput,
             "$IN[" + std::to_string(static_cast<std::uint32_t>(~d) - in_first_ + 1) + "]");
      }
      if (k < copy) {
        *dc = *sc;
        *dv = *valid_at(at(src, k));
      } else {
        *dv = 0;
      }
      if (d < 0) mark_dirty(static_cast<std::uint32_t>(~d));
    }
    ++ip;
    NEXT();
  }
  L_STR_FITS:
    // The source text goes on beyond the target's length (its texts end at the first invalid
    // cell): the manual's string assignment does not cut it off.
    if (VALID(ip->a)) FAIL(krl::Err::StringTooLongRt, "the text does not fit the CHAR array");
    ++ip;
    NEXT();
  L_INVALIDATE:
    for (std::int32_t k = 0; k < ip->b; ++k) {
      const Ref d = ip->a >= 0 ? ip->a + k : ip->a - k;
      if (d >= 0) {
        SV[d] = 0;
      } else {
        TV[~d] = 0;
        mark_dirty(~d);
      }
    }
    ++ip;
    NEXT();
  L_SIG_GET : {
    std::uint32_t v = 0;
    for (std::int32_t k = 0; k < ip->c; ++k) {
      const Ref r = ip->b >= 0 ? ip->b + k : ip->b - k;
      CHECK1(r);
      if (CELL(r)) v |= 1u << k;
    }
    SET(ip->a, v);
    ++ip;
    NEXT();
  }
  L_SIG_SET : {
    CHECK1(ip->b);
    const std::uint32_t v = CELL(ip->b);
    for (std::int32_t k = 0; k < ip->c; ++k) SET(ip->a >= 0 ? ip->a + k : ip->a - k, (v >> k) & 1u);
    ++ip;
    NEXT();
  }
  L_LEA:
    SET(ip->a, int_cell(ip->b >= 0 ? static_cast<std::int32_t>(f->fp) + ip->b : ip->b));
    ++ip;
    NEXT();
  L_LOADA : {
    const std::int32_t addr = as_int(CELL(ip->b));
    if (ip->c == 1) {  // one cell (array elements): the shared scalar load below
      load_addr = addr;
      goto load_one;
    }
    // Several cells (structures): copied with their validity, no check.
    for (std::int32_t k = 0; k < ip->c; ++k) {
      const std::int32_t a = addr >= 0 ? addr + k : addr - k;
      const std::uint32_t* src = cell_at(a);
      if (!src) FAIL(krl::Err::IndexRange, "address outside the memory");
      S[ip->a + k] = *src;
      SV[ip->a + k] = *valid_at(a);
    }
    ++ip;
    NEXT();
  }
  L_STOREA : {
    const std::int32_t addr = as_int(CELL(ip->a));
    if (ip->c == 1) {
      if (ip->d != 0) CHECK1(ip->b);  // a scalar: an invalid value is an error, as for MOV
      store_addr = addr;
      store_val = ip->b;
      goto store_one;
    }
    for (std::int32_t k = 0; k < ip->c; ++k) {
      const std::int32_t a = addr >= 0 ? addr + k : addr - k;
      std::uint32_t* dst = cell_at(a);
      if (!dst) FAIL(krl::Err::IndexRange, "address outside the memory");
      if (a < 0 && static_cast<std::uint32_t>(~a) - in_first_ < in_count_) {
        FAIL(krl::Err::WriteToInput,
             "$IN[" + std::to_string(static_cast<std::uint32_t>(~a) - in_first_ + 1) + "]");
      }
      const Ref s = ip->b >= 0 ? ip->b + k : ip->b - k;
      *dst = CELL(s);
      *valid_at(a) = VALID(s);
      if (a < 0) mark_dirty(static_cast<std::uint32_t>(~a));
    }
    ++ip;
    NEXT();
  }
  // The index c of an INDEX-like instruction, checked against dimension d (the declaration, or
  // for an open-array parameter the count and stride the caller passed).
#define ELEMENT_STEP(idx, d)                                                           \
  CHECK1(ip->c);                                                                       \
  const std::int32_t idx = as_int(CELL(ip->c));                                        \
  const DimInfo& d##_decl = dims[static_cast<std::size_t>(ip->d)];                     \
  const DimInfo d =                                                                    \
      d##_decl.dyn == 0 ? d##_decl : DimInfo{S[d##_decl.dyn - 1], S[d##_decl.dyn], 0}; \
  if (idx < 1 || (d.count != 0 && static_cast<std::uint32_t>(idx) > d.count)) {        \
    FAIL(krl::Err::IndexRange,                                                         \
         "index " + std::to_string(idx) + " outside 1.." + std::to_string(d.count));   \
  }
  L_INDEX_CELL : {
    ELEMENT_STEP(idx, d);
    const auto off = static_cast<std::int32_t>(static_cast<std::uint32_t>(idx - 1) * d.stride);
    SET(ip->a, int_cell(ip->b >= 0 ? static_cast<std::int32_t>(f->fp) + ip->b + off : ip->b - off));
    ++ip;
    NEXT();
  }
  L_LOAD_CELL:
  L_LOAD_INDEX : {
    ELEMENT_STEP(idx, d);
    const auto off = static_cast<std::int32_t>(static_cast<std::uint32_t>(idx - 1) * d.stride);
    if (ip->op == Op::LOAD_CELL) {
      load_addr = ip->b >= 0 ? static_cast<std::int32_t>(f->fp) + ip->b + off : ip->b - off;
    } else {
      const std::int32_t base = as_int(CELL(ip->b));
      load_addr = base >= 0 ? base + off : base - off;
    }
    goto load_one;
  }
  L_STORE_CELL:
  L_STORE_INDEX : {
    ELEMENT_STEP(idx, d);
    const auto off = static_cast<std::int32_t>(static_cast<std::uint32_t>(idx - 1) * d.stride);
    if (ip->op == Op::STORE_CELL) {
      store_addr = ip->b >= 0 ? static_cast<std::int32_t>(f->fp) + ip->b + off : ip->b - off;
    } else {
      const std::int32_t base = as_int(CELL(ip->b));
      store_addr = base >= 0 ? base + off : base - off;
    }
    CHECK1(ip->a);
    store_val = ip->a;
    goto store_one;
  }
  // One cell, operand store_val with its validity, to the absolute address store_addr (STOREA of
  // one cell, STORE_CELL, STORE_INDEX): bounds-checked; inputs cannot be written.
  store_one : {
    // The value's cell with a branch, not CELL/VALID: with the branch-free form the sanitizer
    // build (GCC 12, -fsanitize=address,undefined) reported a load of the frame base with the
    // statics index here, below the stack, in every store through an address.
    const std::uint32_t store_cell = store_val >= 0 ? S[store_val] : T[~store_val];
    const std::uint8_t store_valid = store_val >= 0 ? SV[store_val] : TV[~store_val];
    if (store_addr >= 0) {
      if (static_cast<std::size_t>(store_addr) >= stack_.size()) {
        FAIL(krl::Err::IndexRange, "address outside the memory");
      }
      stack_[static_cast<std::size_t>(store_addr)] = store_cell;
      stack_valid_[static_cast<std::size_t>(store_addr)] = store_valid;
    } else {
      const auto k = static_cast<std::uint32_t>(~store_addr);
      if (k >= statics_.size()) FAIL(krl::Err::IndexRange, "address outside the memory");
      if (k - in_first_ < in_count_) {
        FAIL(krl::Err::WriteToInput, "$IN[" + std::to_string(k - in_first_ + 1) + "]");
      }
      T[k] = store_cell;
      TV[k] = store_valid;
      mark_dirty(k);
    }
    ++ip;
    NEXT();
  }
  // One cell from the absolute address load_addr into operand a (LOADA of one cell, LOAD_CELL,
  // LOAD_INDEX): bounds-checked, and an invalid value names the variable it belongs to.
  load_one : {
    const std::uint32_t* src;
    const std::uint8_t* sv;
    if (load_addr >= 0) {
      if (static_cast<std::size_t>(load_addr) >= stack_.size()) {
        FAIL(krl::Err::IndexRange, "address outside the memory");
      }
      src = stack_.data() + load_addr;
      sv = stack_valid_.data() + load_addr;
    } else {
      const auto k = static_cast<std::size_t>(~load_addr);
      if (k >= statics_.size()) FAIL(krl::Err::IndexRange, "address outside the memory");
      src = T + k;
      sv = TV + k;
    }
    if (!*sv) {
      SYNC();
      fail(krl::Err::ValueInvalid,
           load_addr < 0 ? name_of(load_addr, *f) : std::string("a variable passed by reference"));
      LEAVE(status_);
    }
    SET_F(ip->a, *src);
    ++ip;
    NEXT();
  }
  L_ADDR_ADD : {
    const std::int32_t addr = as_int(CELL(ip->b));
    SET(ip->a, int_cell(addr >= 0 ? addr + ip->c : addr - ip->c));
    ++ip;
    NEXT();
  }
  L_INDEX : {
    ELEMENT_STEP(idx, d);
    const std::int32_t addr = as_int(CELL(ip->b));
    const auto off = static_cast<std::int32_t>(static_cast<std::uint32_t>(idx - 1) * d.stride);
    SET(ip->a, int_cell(addr >= 0 ? addr + off : addr - off));
    ++ip;
    NEXT();
  }

  // Arithmetic in four operand shapes: G (b and c frame or static cells), K (c an immediate:
  // fold_literals in the compiler), F and KF (the same with frame cells only: frame_form, no
  // static-cell test).
#define CHECK_G() CHECK2(ip->b, ip->c)
#define CHECK_K() CHECK1(ip->b)
#define CHECK_F() \
  if (!(SV[ip->b] & SV[ip->c])) INVALID_OPERAND(SV[ip->b] ? ip->c : ip->b)
#define CHECK_KF() \
  if (!SV[ip->b]) INVALID_OPERAND(ip->b)
#define LHS_G CELL(ip->b)
#define LHS_K CELL(ip->b)
#define LHS_F S[ip->b]
#define LHS_KF S[ip->b]
#define RHS_G CELL(ip->c)
#define RHS_K static_cast<std::uint32_t>(ip->c)
#define RHS_F S[ip->c]
#define RHS_KF static_cast<std::uint32_t>(ip->c)
#define STORE_G SET
#define STORE_K SET
#define STORE_F SET_F
#define STORE_KF SET_F
  // INT +, -, *: 32-bit two's complement, a result outside the range stops with 9004.
#define INT_ARITH(label, builtin, sym, SH)                                      \
  label : {                                                                     \
    CHECK_##SH();                                                               \
    const std::int32_t x = as_int(LHS_##SH), y = as_int(RHS_##SH);              \
    std::int32_t r;                                                             \
    if (builtin(x, y, &r))                                                      \
      FAIL(krl::Err::IntOverflow, std::to_string(x) + sym + std::to_string(y)); \
    STORE_##SH(ip->a, int_cell(r));                                             \
    ++ip;                                                                       \
    NEXT();                                                                     \
  }
  // INT /: truncated; 9002 for a zero divisor, 9004 for the one quotient out of range.
#define INT_DIV(label, SH)                                              \
  label : {                                                             \
    CHECK_##SH();                                                       \
    const std::int32_t num = as_int(LHS_##SH), den = as_int(RHS_##SH);  \
    if (den == 0) FAIL(krl::Err::DivisionByZeroRt, "");                 \
    if (den == -1 && num == std::numeric_limits<std::int32_t>::min()) { \
      FAIL(krl::Err::IntOverflow, "-2147483648 / -1");                  \
    }                                                                   \
    STORE_##SH(ip->a, int_cell(den == -1 ? -num : num / den));          \
    ++ip;                                                               \
    NEXT();                                                             \
  }
  // REAL: IEEE binary32; a division by zero stops with 9002.
#define REAL_ARITH(label, op, SH)                                         \
  label : {                                                               \
    CHECK_##SH();                                                         \
    STORE_##SH(ip->a, real_cell(as_real(LHS_##SH) op as_real(RHS_##SH))); \
    ++ip;                                                                 \
    NEXT();                                                               \
  }
#define REAL_DIV(label, SH)                                \
  label : {                                                \
    CHECK_##SH();                                          \
    const float den = as_real(RHS_##SH);                   \
    if (den == 0.0f) FAIL(krl::Err::DivisionByZeroRt, ""); \
    STORE_##SH(ip->a, real_cell(as_real(LHS_##SH) / den)); \
    ++ip;                                                  \
    NEXT();                                                \
  }
#define ARITH_SHAPE(SH, I, R)                             \
  INT_ARITH(L_ADD_##I, __builtin_add_overflow, " + ", SH) \
  INT_ARITH(L_SUB_##I, __builtin_sub_overflow, " - ", SH) \
  INT_ARITH(L_MUL_##I, __builtin_mul_overflow, " * ", SH) \
  REAL_ARITH(L_ADD_##R, +, SH)                            \
  REAL_ARITH(L_SUB_##R, -, SH)                            \
  REAL_ARITH(L_MUL_##R, *, SH)
    ARITH_SHAPE(G, I, R)
    ARITH_SHAPE(K, IK, RK)
    ARITH_SHAPE(F, IF, RF)
    ARITH_SHAPE(KF, IKF, RKF)
    INT_DIV(L_DIV_I, G)
    INT_DIV(L_DIV_IK, K)
    REAL_DIV(L_DIV_R, G)
    REAL_DIV(L_DIV_RK, K)
#undef ARITH_SHAPE
#undef INT_ARITH
#undef INT_DIV
#undef REAL_ARITH
#undef REAL_DIV
  L_NEG_I:
    CHECK1(ip->b);
    if (as_int(CELL(ip->b)) == std::numeric_limits<std::int32_t>::min()) {
      FAIL(krl::Err::IntOverflow, "-(-2147483648)");
    }
    SET(ip->a, 0u - CELL(ip->b));
    ++ip;
    NEXT();
  L_NEG_R:
    CHECK1(ip->b);
    SET(ip->a, real_cell(-as_real(CELL(ip->b))));
    ++ip;
    NEXT();
  L_I2R:
    CHECK1(ip->b);
    SET(ip->a, real_cell(static_cast<float>(as_int(CELL(ip->b)))));
    ++ip;
    NEXT();
  L_R2I : {
    CHECK1(ip->b);
    const double v = std::round(static_cast<double>(as_real(CELL(ip->b))));  // half away
    if (!(v >= -2147483648.0 && v <= 2147483647.0)) {
      FAIL(krl::Err::IntOverflow, std::to_string(as_real(CELL(ip->b))));
    }
    SET(ip->a, int_cell(static_cast<std::int32_t>(v)));
    ++ip;
    NEXT();
  }

  // The six INT/REAL comparisons, for the handlers of each comparison form.
#define KRL_COMPARISONS(X) \
  X(EQ, x == y) X(NE, x != y) X(LT, x < y) X(LE, x <= y) X(GT, x > y) X(GE, x >= y)
  // Comparisons into a BOOL cell, and the conditional jumps (jump to a unless it holds), in the
  // operand shapes above; AS reads the cells as INT or REAL.
#define CMP(OPC, EXPR, SH, AS)                     \
  L_##OPC : {                                      \
    CHECK_##SH();                                  \
    const auto x = AS(LHS_##SH), y = AS(RHS_##SH); \
    STORE_##SH(ip->a, (EXPR) ? 1u : 0u);           \
    ++ip;                                          \
    NEXT();                                        \
  }
#define JF_CMP(OPC, EXPR, SH, AS)                  \
  L_##OPC : {                                      \
    CHECK_##SH();                                  \
    const auto x = AS(LHS_##SH), y = AS(RHS_##SH); \
    ip = (EXPR) ? ip + 1 : TARGET(ip);             \
    DISPATCH();                                    \
  }
  // Fused loop steps (compiler: fuse_loop_steps): the add (shape F or KF), then the next
  // instruction's test on its result. While stepping the two run apart (L_STEP_CHECK runs the
  // add alone).
#define ADD_JF(OPC, SH, EXPR)                                                           \
  L_##OPC : {                                                                           \
    CHECK_##SH();                                                                       \
    const std::int32_t lhs_ = as_int(LHS_##SH), rhs_ = as_int(RHS_##SH);                \
    std::int32_t sum;                                                                   \
    if (__builtin_add_overflow(lhs_, rhs_, &sum)) {                                     \
      FAIL(krl::Err::IntOverflow, std::to_string(lhs_) + " + " + std::to_string(rhs_)); \
    }                                                                                   \
    SET_F(ip->a, int_cell(sum));                                                        \
    const ThreadedInstr* t_ = ip + 1;                                                   \
    const std::int32_t x = sum, y = t_->c;                                              \
    ip = (EXPR) ? ip + 2 : TARGET(t_);                                                  \
    DISPATCH();                                                                         \
  }
#define COMPARISON_OPS(C, E)          \
  CMP(C##_I, E, G, as_int)            \
  CMP(C##_R, E, G, as_real)           \
  JF_CMP(JF_##C##_I, E, G, as_int)    \
  JF_CMP(JF_##C##_R, E, G, as_real)   \
  JF_CMP(JF_##C##_IK, E, K, as_int)   \
  JF_CMP(JF_##C##_IKF, E, KF, as_int) \
  ADD_JF(ADD_JF_##C##_IKF, F, E)      \
  ADD_JF(ADDK_JF_##C##_IKF, KF, E)
    KRL_COMPARISONS(COMPARISON_OPS)
#undef COMPARISON_OPS
#undef KRL_COMPARISONS
#undef CMP
#undef JF_CMP
#undef ADD_JF
#undef CHECK_G
#undef CHECK_K
#undef CHECK_F
#undef CHECK_KF
#undef LHS_G
#undef LHS_K
#undef LHS_F
#undef LHS_KF
#undef RHS_G
#undef RHS_K
#undef RHS_F
#undef RHS_KF
#undef STORE_G
#undef STORE_K
#undef STORE_F
#undef STORE_KF

  L_NOT:
    CHECK1(ip->b);
    SET(ip->a, CELL(ip->b) ? 0u : 1u);
    ++ip;
    NEXT();
  L_AND:
    CHECK2(ip->b, ip->c);
    SET(ip->a, (CELL(ip->b) && CELL(ip->c)) ? 1u : 0u);
    ++ip;
    NEXT();
  L_OR:
    CHECK2(ip->b, ip->c);
    SET(ip->a, (CELL(ip->b) || CELL(ip->c)) ? 1u : 0u);
    ++ip;
    NEXT();
  L_EXOR:
    CHECK2(ip->b, ip->c);
    SET(ip->a, ((CELL(ip->b) != 0) != (CELL(ip->c) != 0)) ? 1u : 0u);
    ++ip;
    NEXT();
  L_B_NOT:
    CHECK1(ip->b);
    SET(ip->a, ~CELL(ip->b));  // two's complement: ~x == -(x+1)
    ++ip;
    NEXT();
  L_B_AND:
    CHECK2(ip->b, ip->c);
    SET(ip->a, CELL(ip->b) & CELL(ip->c));
    ++ip;
    NEXT();
  L_B_OR:
    CHECK2(ip->b, ip->c);
    SET(ip->a, CELL(ip->b) | CELL(ip->c));
    ++ip;
    NEXT();
  L_B_EXOR:
    CHECK2(ip->b, ip->c);
    SET(ip->a, CELL(ip->b) ^ CELL(ip->c));
    ++ip;
    NEXT();

  L_JMP:
    ip = TARGET(ip);
    DISPATCH();
  L_JT:
    CHECK1(ip->b);
    ip = CELL(ip->b) ? TARGET(ip) : ip + 1;
    DISPATCH();
  L_JF:
    CHECK1(ip->b);
    ip = CELL(ip->b) ? ip + 1 : TARGET(ip);
    DISPATCH();
  L_FOR_CHECK : {
    CHECK2(ip->b, ip->c);
    const std::int32_t v = as_int(CELL(ip->b)), end = as_int(CELL(ip->c));
    const bool done = ip->d >= 0 ? v > end : v < end;
    ip = done ? TARGET(ip) : ip + 1;
    DISPATCH();
  }
  L_FOR_NEXT : {
    // End and step are the loop's own temporaries, checked when the loop was entered.
    CHECK1(ip->b);
    const std::int32_t step = as_int(CELL(ip->d)), end = as_int(CELL(ip->c));
    std::int32_t v;
    // A step past the INT range (FOR I = 2147483640 TO 2147483647 STEP 5) stops with 9004
    // instead of wrapping around and looping forever.
    if (__builtin_add_overflow(as_int(CELL(ip->b)), step, &v)) {
      FAIL(krl::Err::IntOverflow, "loop counter " + std::to_string(as_int(CELL(ip->b))) +
                                      " + step " + std::to_string(step));
    }
    SET(ip->b, int_cell(v));
    const bool done = step >= 0 ? v > end : v < end;
    ip = done ? ip + 1 : TARGET(ip);
    DISPATCH();
  }
  L_FOR_NEXT_F : {
    if (!SV[ip->b]) INVALID_OPERAND(ip->b);
    const std::int32_t step = as_int(S[ip->d]), end = as_int(S[ip->c]);
    std::int32_t v;
    if (__builtin_add_overflow(as_int(S[ip->b]), step, &v)) {
      FAIL(krl::Err::IntOverflow,
           "loop counter " + std::to_string(as_int(S[ip->b])) + " + step " + std::to_string(step));
    }
    S[ip->b] = int_cell(v);
    const bool done = step >= 0 ? v > end : v < end;
    ip = done ? ip + 1 : TARGET(ip);
    DISPATCH();
  }
  // A local array: the element is a frame cell (index checked against its declaration). One
  // handler each, so that each has its own indirect jump.
#define LOCAL_ELEMENT(e)                                                             \
  if (!SV[ip->c]) INVALID_OPERAND(ip->c);                                            \
  const std::int32_t idx = as_int(S[ip->c]);                                         \
  const DimInfo& d = dims[static_cast<std::size_t>(ip->d)];                          \
  if (idx < 1 || static_cast<std::uint32_t>(idx) > d.count) {                        \
    FAIL(krl::Err::IndexRange,                                                       \
         "index " + std::to_string(idx) + " outside 1.." + std::to_string(d.count)); \
  }                                                                                  \
  const Ref e = ip->b + static_cast<Ref>(static_cast<std::uint32_t>(idx - 1) * d.stride)
  L_LOAD_CELL_F : {
    LOCAL_ELEMENT(e);
    if (!SV[e]) INVALID_OPERAND(e);
    SET_F(ip->a, S[e]);
    ++ip;
    NEXT();
  }
  L_STORE_CELL_F : {
    LOCAL_ELEMENT(e);
    if (!SV[ip->a]) INVALID_OPERAND(ip->a);
    S[e] = S[ip->a];
    SV[e] = 1;
    ++ip;
    NEXT();
  }
  L_STORE_CELL_KF : {
    LOCAL_ELEMENT(e);
    S[e] = static_cast<std::uint32_t>(ip->a);
    SV[e] = 1;
    ++ip;
    NEXT();
  }
#undef LOCAL_ELEMENT
#undef ELEMENT_STEP
  L_CALL : {
    if (frames_.size() >= kMaxDepth) FAIL(krl::Err::StackOverflow, "");
    f->pc = PC() + 1;
    const std::int32_t callee = ip->a;
    const Ref base = ip->b;  // the callee's frame starts at this cell of the caller's
    const std::uint32_t fp = f->fp + static_cast<std::uint32_t>(base);
    const ThreadedCode& tc = tcode[callee];
    if (tc.small_locals && fp + tc.frame_cells + kFrameSlack <= stack_.size()) {
      // The common small function: its locals invalid in one store (see push_frame), the
      // stack unmoved, so the callee's cells are the caller's from base on.
      constexpr std::uint64_t kZero = 0;
      std::memcpy(SV + base + tc.param_cells, &kZero, sizeof kZero);
      f = frames_.push_back(Frame{callee, 0, fp, ip->c});
      S += base;
      SV += base;
      dims = tc.dims;
      B = ip = tc.start;
      DISPATCH();
    }
    push_frame(callee, fp, ip->c);
    T = statics_.data();
    TV = statics_valid_.data();
    RELOAD();
    DISPATCH();
  }
  L_DIGIN_READ:
    SYNC();
    if (!digin_read(ip->a, ip->b)) LEAVE(status_);
    ++ip;
    NEXT();
  L_CALL_HOST : {
    SYNC();
    if (!host_call(ip->a, &S[ip->b], ip->d, &S[ip->c], &SV[ip->c])) LEAVE(status_);
    RELOAD();  // writes may have touched cells; frames are unchanged
    ++ip;
    DISPATCH();
  }
  L_CALL_BUILTIN : {
    SYNC();
    if (!run_builtin(*this, static_cast<BuiltinId>(ip->a), &S[ip->b], &SV[ip->b], ip->d, &S[ip->c],
                     &SV[ip->c])) {
      LEAVE(status_);
    }
    ++ip;
    DISPATCH();
  }
  // A function's result: b cells from a into the caller's frame at ret_dst.
#define COPY_RESULT(dst, dv)                              \
  do {                                                    \
    if (ip->b == 1) {                                     \
      (dst)[0] = CELL(ip->a);                             \
      (dv)[0] = VALID(ip->a);                             \
    } else {                                              \
      for (std::int32_t k = 0; k < ip->b; ++k) {          \
        const Ref s = ip->a >= 0 ? ip->a + k : ip->a - k; \
        (dst)[k] = CELL(s);                               \
        (dv)[k] = VALID(s);                               \
      }                                                   \
    }                                                     \
  } while (0)
  // The common return of a subprogram or function: no interrupt routine, no interrupt declared
  // at this level, not a condition's evaluation, not the program's END. The caller's frame is
  // the one below; its code's cells and instructions are taken from it directly.
#define PLAIN_RETURN()                                                                             \
  ((f->int_prio | static_cast<std::uint8_t>(f->braked)) == 0 && !in_eval_ && frames_.size() > 1 && \
   ((local_int_levels_ >> frames_.size()) & 1u) == 0)
#define INTO_CALLER()   \
  do {                  \
    frames_.pop_back(); \
    --f;                \
    ENTER_FRAME();      \
  } while (0)
  L_RET_VAL:
    if (ip->c != 0) CHECK1(ip->a);  // a scalar result: an invalid value is an error at RETURN
    if (PLAIN_RETURN()) {
      const std::uint32_t at = (f - 1)->fp + static_cast<std::uint32_t>(f->ret_dst);
      COPY_RESULT(stack_.data() + at, stack_valid_.data() + at);
      INTO_CALLER();
      DISPATCH();
    }
    goto ret;
  L_RET_VAL1_F:
    if (!SV[ip->a]) INVALID_OPERAND(ip->a);
    if (PLAIN_RETURN()) {
      const std::uint32_t at = (f - 1)->fp + static_cast<std::uint32_t>(f->ret_dst);
      stack_[at] = S[ip->a];
      stack_valid_[at] = 1;
      INTO_CALLER();
      DISPATCH();
    }
    goto ret;
  L_RET:
    if (PLAIN_RETURN()) {
      INTO_CALLER();
      DISPATCH();
    }
  ret : {
    if (frames_.size() == 1) {
      // END of the program: the first frame stays for the dump of its variables.
      SYNC();
      LEAVE(status_ = RunStatus::Ended);
    }
    const Frame done = *f;
    if ((local_int_levels_ >> frames_.size()) & 1u) drop_interrupts_of_level(frames_.size());
    frames_.pop_back();
    Frame& caller = frames_.back();
    if (done.int_prio != 0 && !int_running_.empty()) int_running_.pop_back();
    if (done.braked && hooks_ != nullptr) hooks_->brake_release(*this);
    if (ip->op != Op::RET) {  // RET_VAL, RET_VAL1_F
      const std::uint32_t at = caller.fp + static_cast<std::uint32_t>(done.ret_dst);
      COPY_RESULT(stack_.data() + at, stack_valid_.data() + at);
    }
    RELOAD();
    if (in_eval_ && frames_.size() == stop_depth_) {
      eval_returned_ = true;
      LEAVE(status_ = RunStatus::Ready);
    }
    if (done.int_prio != 0 && stopped_ && int_running_.size() <= stop_base_)
      LEAVE(back_to_stop(done));
    if (done.int_prio != 0 && done.saved_status == RunStatus::WaitSec) {
      // The interrupted WAIT SEC goes on waiting for its end time.
      wait_end_ = done.saved_wait_end;
      LEAVE(status_ = RunStatus::WaitSec);
    }
    DISPATCH();
  }
  L_NO_RETURN:
    FAIL(krl::Err::FunctionWithoutReturn, CODE().name);
  L_WAIT_FOR:
    CHECK1(ip->b);
    if (CELL(ip->b)) {
      ++ip;
      NEXT();
    }
    wait_text_ = ip->c;
    wait_index_ =
        ip->c > 0 && img_.wait_texts[static_cast<std::size_t>(ip->c - 1)].has_index && VALID(ip->d)
            ? as_int(CELL(ip->d))
            : 0;
    ip = TARGET(ip);
    SYNC();
    LEAVE(status_ = RunStatus::WaitFor);
  L_WAIT_SEC : {
    CHECK1(ip->a);
    const double sec = as_real(CELL(ip->a));
    ++ip;
    if (sec <= 0.0) NEXT();
    wait_end_ = clock_.now() + static_cast<system::RobotTimeNs>(std::llround(sec * 1e9));
    SYNC();
    LEAVE(status_ = RunStatus::WaitSec);
  }
  L_HALT:
    ++ip;
    SYNC();
    LEAVE(status_ = RunStatus::Halted);
  L_ADV_STOP_IF : {
    const std::int32_t addr = as_int(CELL(ip->a));
    const std::uint32_t* flag = cell_at(addr);
    const std::uint8_t* fv = valid_at(addr);
    if (flag != nullptr && fv != nullptr && *fv != 0 && *flag == 0) {
      ++ip;
      NEXT();
    }
    goto adv_stop;
  }
  L_ADV_STOP:
  adv_stop : {
    // Interrupt routines run line by line at command level: there is no advance run to stop.
    if (hooks_ != nullptr && int_running_.empty()) {
      SYNC();
      const RobotHooks::Result r = hooks_->advance_stop(*this);
      if (r == RobotHooks::Result::kWait) LEAVE(status_ = RunStatus::Motion);
      if (r == RobotHooks::Result::kError) LEAVE(status_);
    }
    ++ip;
    NEXT();
  }
  L_MOVE : {
    SYNC();
    ++moves_;
    if (hooks_ == nullptr) FAIL(krl::Err::NotExecutedYet, "motion statement (no robot)");
    auto span = [&](Ref r) { return r < 0 ? CellSpan{&T[~r], &TV[~r]} : CellSpan{&S[r], &SV[r]}; };
    const MotionOp& op = img_.motions[static_cast<std::size_t>(ip->a)];
    const RobotHooks::Result r =
        hooks_->move(*this, op, span(ip->b), op.has_aux ? span(ip->c) : CellSpan{},
                     op.has_ca ? span(ip->d) : CellSpan{});
    if (r == RobotHooks::Result::kWait) LEAVE(status_ = RunStatus::Motion);
    if (r == RobotHooks::Result::kError) LEAVE(status_);
    ++ip;
    DISPATCH();
  }
  L_OUT_C : {
    CHECK2(ip->a, ip->b);
    SYNC();
    if (hooks_ == nullptr) FAIL(krl::Err::NotExecutedYet, "$OUT_C (no robot)");
    const RobotHooks::Result r = hooks_->out_c(*this, as_int(CELL(ip->a)), CELL(ip->b) != 0);
    if (r == RobotHooks::Result::kWait) LEAVE(status_ = RunStatus::Motion);
    if (r == RobotHooks::Result::kError) LEAVE(status_);
    ++ip;
    DISPATCH();
  }
  L_INT_DECL : {
    CHECK1(ip->b);
    const std::int32_t prio = as_int(CELL(ip->b));
    if (prio < 1 || prio > 128 || (prio > 39 && prio < 81)) {
      FAIL(krl::Err::InterruptPriorityRt, std::to_string(prio));
    }
    const InterruptDecl& d = img_.interrupts[static_cast<std::size_t>(ip->a)];
    if (d.cond_code < 0) FAIL(krl::Err::NotExecutedYet, d.unsupported);
    IntSlot& slot = ints_[static_cast<std::size_t>(prio)];
    if (!slot.declared) {
      int declared = 0;
      for (const IntSlot& x : ints_) declared += x.declared ? 1 : 0;
      if (declared >= 32) FAIL(krl::Err::TooManyInterrupts, "32 declared");
    }
    slot = IntSlot{};
    slot.declared = true;
    slot.global = d.global;
    slot.decl = ip->a;
    slot.level = frames_.size();
    if (!d.global && slot.level < 32) local_int_levels_ |= 1u << slot.level;
    ++ip;
    NEXT();
  }
  L_INT_CTL : {
    const bool all = ip->c != 0;
    bool switched_on = false;
    std::int32_t first = 1, last = 128;
    if (!all) {
      CHECK1(ip->b);
      first = last = as_int(CELL(ip->b));
      if (first < 1 || first > 128 || !ints_[static_cast<std::size_t>(first)].declared) {
        FAIL(krl::Err::InterruptNotDeclared, std::to_string(first));
      }
    }
    for (std::int32_t p = first; p <= last; ++p) {
      IntSlot& slot = ints_[static_cast<std::size_t>(p)];
      if (!slot.declared) continue;
      switch (ip->a) {
        case 0: {  // ON: edge-triggered from now on
          if (!slot.on) {
            int on = 0;
            for (const IntSlot& x : ints_) on += x.on ? 1 : 0;
            if (on >= 16) FAIL(krl::Err::TooManyInterrupts, "16 switched on");
          }
          slot.on = true;
          slot.init = false;
          slot.pending = false;
          switched_on = true;
          break;
        }
        case 1:  // OFF: occurrences are dropped
          slot.on = false;
          slot.pending = false;
          break;
        case 2:
          slot.enabled = true;
          break;
        default:
          slot.enabled = false;
          break;
      }
    }
    if (switched_on) {
      // Edge-triggered from the switching on: the condition's state now is the reference, so
      // a condition TRUE already does not trigger and a change later in this tick does.
      SYNC();
      if (!init_switched_on(first, last)) LEAVE(status_);
      T = statics_.data();
      TV = statics_valid_.data();
      RELOAD();
    }
    ++ip;
    NEXT();
  }
  L_BRAKE : {
    SYNC();
    const std::ptrdiff_t k = innermost_interrupt_frame();
    if (k < 0) FAIL(krl::Err::NotInInterrupt, ip->a != 0 ? "BRAKE F" : "BRAKE");
    if (hooks_ != nullptr) {
      frames_[static_cast<std::size_t>(k)].braked = true;
      const RobotHooks::Result r = hooks_->brake(*this, ip->a != 0);
      if (r == RobotHooks::Result::kWait) LEAVE(status_ = RunStatus::Motion);
      if (r == RobotHooks::Result::kError) LEAVE(status_);
    }
    ++ip;
    NEXT();
  }
  L_ADV_SET : {
    SYNC();
    if (innermost_interrupt_frame() >= 0) FAIL(krl::Err::AdvanceInInterrupt, "");
    if (hooks_ != nullptr && VALID(ip->a) && as_int(CELL(ip->a)) <= 0) {
      const RobotHooks::Result r = hooks_->advance_stop(*this);
      if (r == RobotHooks::Result::kWait) LEAVE(status_ = RunStatus::Motion);
      if (r == RobotHooks::Result::kError) LEAVE(status_);
    }
    ++ip;
    NEXT();
  }
  L_RESUME : {
    SYNC();
    if (!resume_unwind(true)) LEAVE(status_);
    if (hooks_ != nullptr) {
      const RobotHooks::Result r = hooks_->resume_cancel(*this);
      if (r == RobotHooks::Result::kWait) LEAVE(status_ = RunStatus::Motion);
      if (r == RobotHooks::Result::kError) LEAVE(status_);
    }
    if (!resume_unwind(false)) LEAVE(status_);
    RELOAD();
    DISPATCH();
  }
  L_CYC_SET : {
    CHECK1(ip->a);
    const std::int32_t flag = as_int(CELL(ip->a));
    const auto& ce = img_.cyc_exprs[static_cast<std::size_t>(ip->b)];
    if (ce.code < 0) FAIL(krl::Err::NotExecutedYet, ce.unsupported);
    if (flag >= 1 && flag <= static_cast<std::int32_t>(cyc_.size())) {
      cyc_[static_cast<std::size_t>(flag - 1)] = ce.code;
    }
    ++ip;
    NEXT();
  }
  L_CYC_ASSIGN : {
    const auto key = static_cast<std::uint32_t>(ip->a);
    if (digin_channel(key) != 0) {
      SYNC();
      if (!digin_assign(CODE().instrs[PC()])) LEAVE(status_);
      ++ip;
      NEXT();
    }
    std::erase_if(cyclic_, [&](const CyclicSlot& c) { return c.key == key; });
    if (ip->c == 0) {
      const auto& ca = img_.cyclic_assigns[static_cast<std::size_t>(ip->b)];
      if (ca.code < 0) FAIL(krl::Err::NotExecutedYet, ca.unsupported);
      const auto same = std::count_if(cyclic_.begin(), cyclic_.end(),
                                      [&](const CyclicSlot& c) { return c.anout == ca.anout; });
      // Manual 5.5: at most 3 ANIN ON at the same time; ANOUT ON: 4.
      if (same >= (ca.anout ? 4 : 3)) {
        FAIL(krl::Err::TooManyAnalog, ca.anout ? "ANOUT ON" : "ANIN ON");
      }
      cyclic_.push_back(CyclicSlot{key, ca.code, ca.anout});
      cyclic_.back().delay_s = ca.delay_s;
      if (ca.anout && ca.delay_s < 0 && code_reads(ca.code, "$VEL_ACT")) {
        cyclic_.back().vel = img_.find_static("$VEL_ACT");
      }
    }
    ++ip;
    NEXT();
  }
  L_CLAMP_R : {
    CHECK1(ip->b);
    float v = as_real(CELL(ip->b));
    const float lo = as_real(CELL(ip->c)), hi = as_real(CELL(ip->c + 1));
    if (v < lo) v = lo;
    if (v > hi) v = hi;
    SET(ip->a, real_cell(v));
    ++ip;
    NEXT();
  }
  L_CLIP_R : {
    std::uint32_t* c = nullptr;
    if (ip->b != 0) {
      c = cell_at(as_int(CELL(ip->a)));
    } else {
      c = &CELL(ip->a);
    }
    if (c != nullptr) {
      const float v = as_real(*c);
      if (v > 1.0f) *c = real_cell(1.0f);
      if (v < -1.0f) *c = real_cell(-1.0f);
    }
    ++ip;
    NEXT();
  }
  L_PULSE : {
    CHECK2(ip->b, ip->c);
    const float secs = as_real(CELL(ip->c));
    if (!(secs >= 0.012f) || secs > 2.0e9f) FAIL(krl::Err::PulseRange, std::to_string(secs));
    const std::int32_t addr = as_int(CELL(ip->a));
    const bool level = CELL(ip->b) != 0;
    std::erase_if(pulses_, [&](const Pulse& p) { return p.addr == addr; });
    if (pulses_.size() >= 16) FAIL(krl::Err::PulseRange, "more than 16 pulses at once");
    std::uint32_t* c = cell_at(addr);
    if (c != nullptr) {
      *c = level ? 1 : 0;
      *valid_at(addr) = 1;
      note_write(addr);
    }
    // Manual 5.4: the length is rounded to the nearest tenth of a second (below 0.05 s the
    // shortest pulse, 0.012 s and more, is kept as programmed).
    double len = std::round(static_cast<double>(secs) * 10.0) / 10.0;
    if (len < 0.1) len = static_cast<double>(secs);
    pulses_.push_back(Pulse{
        addr, level, clock_.now() + static_cast<system::RobotTimeNs>(std::llround(len * 1e9))});
    ++ip;
    NEXT();
  }
  L_TRIGGER : {
    CHECK2(ip->b, ip->c);
    SYNC();
    if (hooks_ == nullptr) FAIL(krl::Err::NotExecutedYet, "TRIGGER (no robot)");
    const TriggerDecl& td = img_.triggers[static_cast<std::size_t>(ip->a)];
    if (td.code < 0) FAIL(krl::Err::NotExecutedYet, td.unsupported);
    if (ip->d == 1) {  // TRIGGER WHEN PATH
      const RobotHooks::Result r =
          hooks_->trigger_path(*this, ip->a, static_cast<double>(as_real(CELL(ip->b))),
                               static_cast<double>(as_real(CELL(ip->c))));
      if (r == RobotHooks::Result::kError) LEAVE(status_);
      ++ip;
      NEXT();
    }
    const std::int32_t dist = as_int(CELL(ip->b));
    if (dist != 0 && dist != 1) FAIL(krl::Err::MotionValueInvalid, "DISTANCE must be 0 or 1");
    const RobotHooks::Result r =
        hooks_->trigger(*this, ip->a, dist, static_cast<double>(as_real(CELL(ip->c))));
    if (r == RobotHooks::Result::kError) LEAVE(status_);
    ++ip;
    NEXT();
  }
  L_CONFIRM:
    CHECK1(ip->a);
    if (window_ != nullptr) window_->confirm(as_int(CELL(ip->a)));
    ++ip;
    NEXT();
  L_UNSUPPORTED : {
    const auto k = static_cast<std::size_t>(ip->a);
    FAIL(krl::Err::NotExecutedYet, k < img_.unsupported.size() ? img_.unsupported[k] : "");
  }
  }
out_of_budget:
  SYNC();
  executed_ += budget - left;
  return status_;
#undef LEAVE
#undef DISPATCH
#undef NEXT
#undef PC
#undef TARGET
#undef CELL
#undef SEL
#undef VALID
#undef SET
#undef SET_F
#undef SYNC
#undef CODE
#undef COPY_RESULT
#undef PLAIN_RETURN
#undef INTO_CALLER
#undef RELOAD
#undef ENTER_FRAME
#undef INVALID_OPERAND
#undef CHECK1
#undef CHECK2
#undef FAIL
}

void Interpreter::arm_step() {
  step_hit_ = false;
  step_moves_ = moves_;
  if (frames_.empty()) return;
  const Frame& f = frames_.back();
  step_code_ = &img_.codes[static_cast<std::size_t>(f.code)];
  step_line_ = f.pc < step_code_->pos.size() ? step_code_->pos[f.pc].line : 0;
  step_depth_ = frames_.size();
}

bool Interpreter::step_boundary(const Code& code, std::uint32_t pc) const {
  const std::uint32_t line = pc < code.pos.size() ? code.pos[pc].line : 0;
  if (&code == step_code_ && line == step_line_ && frames_.size() == step_depth_) return false;
  if (in_eval_) return false;
  switch (step_mode_) {
    case StepMode::Go:
      return false;
    case StepMode::IStep:
      return true;
    case StepMode::PStep:
      return frames_.size() <= step_depth_;
    case StepMode::MStep:
    case StepMode::CStep:
      return moves_ != step_moves_;
  }
  return false;
}

}  // namespace krcell::vm
