// Interrupt handling of the interpreter that is not on the instruction fast path (manual
// chapter 7): the position at which an interrupt was triggered ($POS_INT/$AXIS_INT) and the
// unwinding of RESUME.
#include <algorithm>
#include <bit>
#include <cmath>

#include "vm/interpreter.h"

namespace krcell::vm {

RobotHooks::Result RobotHooks::trigger_path(Interpreter& vm, std::int32_t, double, double) {
  vm.fail(krl::Err::NotExecutedYet, "TRIGGER WHEN PATH (no robot)");
  return Result::kError;
}

namespace {

/// Cell index of a static variable (or -1) and its cell count.
std::int32_t static_first(const Image& img, std::string_view name, std::uint32_t& count) {
  const StaticVar* v = img.find_static(name);
  if (v == nullptr) return -1;
  count = v->count;
  return static_cast<std::int32_t>(v->first);
}

}  // namespace

void Interpreter::save_interrupt_position(IntSlot& slot) {
  if (!int_pos_.init) {
    int_pos_.init = true;
    std::uint32_t n_act = 0, n_int = 0, a_act = 0, a_int = 0;
    int_pos_.pos_act = static_first(img_, "$POS_ACT", n_act);
    int_pos_.pos_int = static_first(img_, "$POS_INT", n_int);
    int_pos_.axis_act = static_first(img_, "$AXIS_ACT", a_act);
    int_pos_.axis_int = static_first(img_, "$AXIS_INT", a_int);
    int_pos_.pos_n = std::min<std::uint32_t>({n_act, n_int, 16});
    int_pos_.axis_n = std::min<std::uint32_t>({a_act, a_int, 12});
  }
  if (int_pos_.pos_act >= 0) {
    for (std::uint32_t k = 0; k < int_pos_.pos_n; ++k) {
      slot.pos[k] = statics_[static_cast<std::size_t>(int_pos_.pos_act) + k];
    }
  }
  if (int_pos_.axis_act >= 0) {
    for (std::uint32_t k = 0; k < int_pos_.axis_n; ++k) {
      slot.axis[k] = statics_[static_cast<std::size_t>(int_pos_.axis_act) + k];
    }
  }
}

void Interpreter::load_interrupt_position(const IntSlot& slot) {
  if (!int_pos_.init) return;
  if (int_pos_.pos_int >= 0 && int_pos_.pos_act >= 0) {
    for (std::uint32_t k = 0; k < int_pos_.pos_n; ++k) {
      const auto c = static_cast<std::size_t>(int_pos_.pos_int) + k;
      statics_[c] = slot.pos[k];
      statics_valid_[c] = statics_valid_[static_cast<std::size_t>(int_pos_.pos_act) + k];
    }
  }
  if (int_pos_.axis_int >= 0 && int_pos_.axis_act >= 0) {
    for (std::uint32_t k = 0; k < int_pos_.axis_n; ++k) {
      const auto c = static_cast<std::size_t>(int_pos_.axis_int) + k;
      statics_[c] = slot.axis[k];
      statics_valid_[c] = statics_valid_[static_cast<std::size_t>(int_pos_.axis_act) + k];
    }
  }
}

std::ptrdiff_t Interpreter::innermost_interrupt_frame() const {
  for (std::size_t i = frames_.size(); i-- > 0;) {
    if (frames_[i].int_prio != 0) return static_cast<std::ptrdiff_t>(i);
  }
  return -1;
}

bool Interpreter::resume_unwind(bool check_only) {
  const std::ptrdiff_t k = innermost_interrupt_frame();
  if (k < 0) {
    fail(krl::Err::NotInInterrupt, "RESUME");
    return false;
  }
  const std::size_t level = frames_[static_cast<std::size_t>(k)].int_level;
  if (level == 0) {
    fail(krl::Err::NotInInterrupt, "RESUME in a trigger subprogram");
    return false;
  }
  // The interrupted program's innermost frame (the advance-run pointer) must be below the
  // declaring routine.
  if (static_cast<std::size_t>(k) <= level) {
    fail(krl::Err::ResumeAtDeclLevel,
         "interrupt declared in " + std::string(frame(level - 1).routine));
    return false;
  }
  if (check_only) return true;
  while (frames_.size() > level) {
    if (frames_.back().int_prio != 0 && !int_running_.empty()) int_running_.pop_back();
    frames_.pop_back();
  }
  // Interrupts declared in the cancelled subprograms are no longer valid.
  for (IntSlot& s : ints_) {
    if (s.declared && !s.global && s.level > level) s = IntSlot{};
  }
  status_ = RunStatus::Ready;
  return true;
}

void Interpreter::bind_outer(std::uint32_t fp, const InterruptDecl& d, std::uint32_t outer_fp) {
  std::uint32_t k = 0;
  for (const auto& [cell, by_ref] : d.outer) {
    const std::uint32_t at = outer_fp + cell;
    stack_[fp + k] = by_ref ? stack_[at] : at;
    stack_valid_[fp + k] = 1;
    ++k;
  }
}

void Interpreter::drop_interrupts_of_level(std::size_t level) {
  for (IntSlot& s : ints_) {
    if (s.declared && !s.global && s.level == level) s = IntSlot{};
  }
  local_int_levels_ &= ~(1u << level);
}

bool Interpreter::init_switched_on(std::int32_t first, std::int32_t last) {
  for (std::int32_t p = first; p <= last; ++p) {
    IntSlot& slot = ints_[static_cast<std::size_t>(p)];
    if (!slot.on || slot.init || slot.decl < 0) continue;
    const InterruptDecl& d = img_.interrupts[static_cast<std::size_t>(slot.decl)];
    bool c = false;
    if (!eval_condition(d.cond_code, c, true, &d, decl_fp(slot))) return false;
    slot.last = c;
    slot.init = true;
  }
  return true;
}

bool Interpreter::routines_due() const {
  if (!trig_pending_.empty()) return true;
  for (const IntSlot& s : ints_) {
    if (s.on && s.enabled && s.pending) return true;
  }
  return false;
}

void Interpreter::apply_anout_delay(CyclicSlot& c, bool forecast) {
  // The cyclic code has just written this cycle's value into the channel.
  if (c.key >= statics_.size()) return;
  const float v = std::bit_cast<float>(statics_[c.key]);
  const system::RobotTimeNs now = clock_.now();
  float out = v;
  if (c.delay_s > 0) {
    // Delayed: the value computed `delay` earlier, from a ring of the cycles' values (its
    // length follows from the cycle seen between the first two evaluations).
    if (c.history.empty()) {
      if (c.last_t < 0) {
        c.last_t = now;
        c.last = v;
        return;  // the first value: nothing older exists
      }
      const double dt = static_cast<double>(now - c.last_t) * 1e-9;
      const auto n = static_cast<std::size_t>(std::llround(c.delay_s / std::max(dt, 1e-4)));
      c.history.assign(std::max<std::size_t>(n, 1), c.last);
      c.filled = c.history.size();
      c.head = 0;
    }
    out = c.history[c.head];
    c.history[c.head] = v;
    c.head = (c.head + 1) % c.history.size();
  } else if (forecast) {
    // Set early from the main run's plan: the code has just read the $VEL_ACT of `|delay|`
    // ahead (tick_pulses()). Extrapolation, if the forecast ends, starts afresh.
    c.last_t = -1;
  } else {
    // Set early, another control element: the value extrapolated `|delay|` ahead from the
    // change over the last cycle (exact while it changes linearly; it cannot anticipate a
    // change that has not begun yet).
    if (c.last_t >= 0 && now > c.last_t) {
      const double dt = static_cast<double>(now - c.last_t) * 1e-9;
      out = static_cast<float>(v + (v - c.last) / dt * -c.delay_s);
    }
    c.last = v;
    c.last_t = now;
  }
  if (c.anout) out = std::clamp(out, -1.0f, 1.0f);
  statics_[c.key] = std::bit_cast<std::uint32_t>(out);
}

// ---- stops: $STOPMESS / $ALARM_STOP interrupts (manual 7, "Special cases") ---------------------

void Interpreter::set_stopped(bool on) {
  if (on && !stopped_) stop_base_ = int_running_.size();
  stopped_ = on;
}

bool Interpreter::code_reads(std::int32_t code, std::string_view var) const {
  const StaticVar* v = img_.find_static(std::string(var));
  if (v == nullptr || code < 0 || static_cast<std::size_t>(code) >= img_.codes.size()) return false;
  for (const Instr& in : img_.codes[static_cast<std::size_t>(code)].instrs) {
    const std::string_view fmt = op_info(in.op).format;
    const std::int32_t ops[4] = {in.a, in.b, in.c, in.d};
    for (std::size_t k = 0; k < 4 && k < fmt.size(); ++k) {
      if (fmt[k] == 'R' && is_static(ops[k]) && static_index(ops[k]) == v->first) return true;
    }
  }
  return false;
}

bool Interpreter::stop_class(const IntSlot& slot) const {
  if (slot.decl < 0 || static_cast<std::size_t>(slot.decl) >= img_.interrupts.size()) return false;
  if (stop_class_.size() != img_.interrupts.size()) stop_class_.assign(img_.interrupts.size(), -1);
  std::int8_t& known = stop_class_[static_cast<std::size_t>(slot.decl)];
  if (known < 0) {
    // The condition's code reads the cell of $STOPMESS or $ALARM_STOP (directly, or through a
    // function it calls: not followed, the manual's conditions are the variables themselves).
    const std::int32_t code = img_.interrupts[static_cast<std::size_t>(slot.decl)].cond_code;
    known = code_reads(code, "$STOPMESS") || code_reads(code, "$ALARM_STOP") ? 1 : 0;
  }
  return known == 1;
}

bool Interpreter::stop_routines_due() const {
  if (!stopped_ || frames_.empty()) return false;
  if (int_running_.size() > stop_base_) return true;
  const std::size_t limit = int_running_.empty() ? ints_.size() : int_running_.back();
  for (std::size_t p = 1; p < limit; ++p) {
    const IntSlot& s = ints_[p];
    if (s.on && s.enabled && s.pending && stop_class(s)) return true;
  }
  return false;
}

void Interpreter::start_pending_interrupt(std::size_t limit, bool stop_class_only) {
  for (std::size_t p = 1; p < limit; ++p) {
    IntSlot& slot = ints_[p];
    if (!(slot.on && slot.enabled && slot.pending)) continue;
    if (stop_class_only && !stop_class(slot)) continue;
    if (frames_.size() + 2 > kMaxDepth) return;
    slot.pending = false;
    load_interrupt_position(slot);
    const InterruptDecl& d = img_.interrupts[static_cast<std::size_t>(slot.decl)];
    const std::uint32_t outer_fp = decl_fp(slot);
    push_interrupt_frame(d.action_code, static_cast<std::uint8_t>(p), slot.level);
    if (!d.outer.empty()) bind_outer(frames_.back().fp, d, outer_fp);
    return;
  }
}

RunStatus Interpreter::back_to_stop(const Frame& done) {
  // The routine that ran during the stop has returned: the program stays where it was stopped
  // (a WAIT SEC keeps its end time) until the Start key.
  wait_end_ = done.saved_wait_end;
  return status_ = done.saved_status;
}

}  // namespace krcell::vm
