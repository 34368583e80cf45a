// MotionLink's side of the interrupt statements BRAKE and RESUME (manual 7.3, 7.4).
#include "vm/motion_link.h"

namespace krcell::vm {

RobotHooks::Result MotionLink::brake(Interpreter&, bool fast) {
  // A stationary robot: no effect. Otherwise brake on the path and wait for standstill; the
  // routine goes on with its next statement then.
  if (!braked_) {
    if (main_.idle() || !main_.state().moving) return Result::kDone;
    main_.brake(fast);
    braked_ = true;
  }
  return main_.state().moving ? Result::kWait : Result::kDone;
}

void MotionLink::brake_release(Interpreter&) {
  // Back in the interrupted program: the braked motion is resumed.
  if (!braked_) return;
  braked_ = false;
  main_.start();
}

RobotHooks::Result MotionLink::resume_cancel(Interpreter&) {
  if (braked_) {
    // The robot stands where it braked: the rest of the search path and every planned motion
    // are dropped (with their triggers and $OUT_C), the program goes on from there.
    if (main_.state().moving) return Result::kWait;
    braked_ = false;
    triggers_.clear();
    out_c_on_last_ = 0;
    main_.drop_queue();
    return Result::kDone;
  }
  // RESUME without BRAKE stops the advance run (manual Table 6).
  if (main_.idle()) return Result::kDone;
  main_.no_successor();
  return Result::kWait;
}

RobotHooks::Result MotionLink::trigger_path(Interpreter&, std::int32_t index, double path_mm,
                                            double delay_ms) {
  motion::BlockAction a;
  a.at = motion::BlockAction::At::kPath;
  a.path_mm = path_mm;
  a.delay_s = delay_ms / 1000.0;
  a.tag = kTriggerTag | static_cast<std::uint32_t>(index);
  triggers_.push_back(a);
  return Result::kDone;
}

bool MotionLink::path_triggers_for(Interpreter& vm, const MotionOp& op) {
  bool any = false;
  for (const motion::BlockAction& a : triggers_) any |= a.at == motion::BlockAction::At::kPath;
  if (!any) return true;
  if (static_cast<motion::MotionKind>(op.kind) == motion::MotionKind::kPtp) {
    // Manual 8.2: refused by the interpreter when the motion is executed.
    vm.fail(krl::Err::PathTriggerOnPtp, "PTP in line " + std::to_string(op.line));
    triggers_.clear();
    return false;
  }
  if (!main_.configured()) {
    // BCO run (block selection to a CP motion): its start point is arbitrary, so the PATH
    // triggers all switch at its end point.
    for (motion::BlockAction& a : triggers_) {
      if (a.at != motion::BlockAction::At::kPath) continue;
      a.at = motion::BlockAction::At::kEnd;
      a.delay_s = 0;
    }
  }
  return true;
}

}  // namespace krcell::vm
