// Advance-run planner and main-run interpolator (see main_run.h and docs/motion.md, "Main run").
//
// Every block is a geometry (PTP: a straight line in axis space; LIN/CIRC: a TCP path in its
// $BASE) driven by a BlockProfile s(t) in the block's local program time. Program time advances
// by (scale * IPO cycle) per tick, where scale is the rate-limited product of $OV_PRO, the T1
// speed limit and the stop ramp: override and stop change speed, never geometry.
//
// Approximate positioning is superposition: from the approximation start t_b of block A the next
// block B runs as well, and the setpoint is A(s_A) + (B(s_B) - B(0)) (Cartesian for CP-CP, axis
// space when a PTP block is involved) until A ends. A decelerates linearly from t_b to its end
// in L = 2 (1 - s_A(t_b)) / v_A(t_b); B accelerates during the same L with at most v_B/L (so the
// sum of the two speed magnitudes, linear in time, never exceeds the larger of them).
#include "motion/main_run.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include "motion/block_profile.h"
#include "motion/correction.h"
#include "motion/follower.h"
#include "motion/path.h"
#include "motion/ptp.h"

namespace krcell::motion {

const char* to_string(PlanError e) {
  switch (e) {
    case PlanError::kOk:
      return "ok";
    case PlanError::kParameterMissing:
      return "motion parameter not programmed";
    case PlanError::kFirstMotionNotDefined:
      return "first motion must be a PTP with a complete position";
    case PlanError::kCpToAxisTarget:
      return "CP motion to an axis-specific position";
    case PlanError::kUnreachable:
      return "target unreachable";
    case PlanError::kSoftwareLimit:
      return "software limit switch";
    case PlanError::kDegenerateCircle:
      return "start, auxiliary and end point define no circle";
    case PlanError::kInvalidValue:
      return "invalid value";
    case PlanError::kPathUnreachable:
      return "point on the path unreachable";
  }
  return "unknown";
}

namespace {

constexpr int kMaxCpSamples = 1000;
constexpr double kMaxSampleStepDeg = 30;    // larger axis step between path samples: a jump
constexpr double kMinSpeedFraction = 0.01;  // axis-speed reduction below this: refuse
// CP blocks: share of an axis' acceleration limit kept for the curvature part q''(s) (ds/dt)^2
// (the plan bounds it with sampled d2q/ds2); the tangential part q'(s) d2s/dt2 gets the rest.
constexpr double kCpCurvatureShare = 0.5;
constexpr double kCurvatureMargin = 1.5;  // sampled d2q/ds2 may miss the peak between samples
constexpr double kCpBlendMargin = 0.99;   // share of an axis' limit for a blend with a CP block
// $CP_VEL_TYPE #CONSTANT: path samples this close to a singularity do not lower the path speed.
constexpr double kNearWristSingularityDeg = 5.0;  // |A5|
constexpr double kNearExtendedDeg = 3.0;          // |A3 - phi|
constexpr double kNearOverheadMm = 100.0;         // wrist root point from the A1 axis

bool finite(double v) {
  return std::isfinite(v);
}

std::string axis_side(int axis, bool positive) {
  std::string d = "A";
  d += static_cast<char>('1' + axis);
  d += positive ? " +" : " -";
  return d;
}

/// First axis of q outside the software limits, as "A3 +"; empty if all inside.
std::string limit_detail(const RobotModel& m, const AxisVector& q) {
  for (int i = 0; i < kAxisCount; ++i) {
    if (q[i] > m.axes[i].soft_max_deg) return axis_side(i, true);
    if (q[i] < m.axes[i].soft_min_deg) return axis_side(i, false);
  }
  return {};
}

/// An axis changes its sign between a and b (Turn bit, Status bit 2 for A5); values within
/// 1e-6 degrees of 0 count as either sign (numerical noise at exactly 0).
bool sign_changes(double a, double b) {
  constexpr double kEps = 1e-6;
  if (std::abs(a) < kEps || std::abs(b) < kEps) return false;
  return (a < 0) != (b < 0);
}

bool same(const Frame& a, const Frame& b) {
  return a.x == b.x && a.y == b.y && a.z == b.z && a.a == b.a && a.b == b.b && a.c == b.c;
}

bool same(const Target& a, const Target& b) {
  return a.kind == b.kind && a.v == b.v && a.has == b.has && a.s == b.s && a.t == b.t;
}

/// Everything of two requests that plan_ptp()/plan_cp() read (not src, not `missing`, which
/// plan() checks before). Exact comparison: a hit reproduces the plan bit for bit.
bool same_plan_input(const MotionRequest& a, const MotionRequest& b) {
  const MotionParams &p = a.params, &q = b.params;
  // A new MotionParams member must be added here (and to the size below: two arrays, ten
  // doubles, three enums padded to 8, three frames, two ints, the vector; x86-64 layout).
  // (cp_vel_reduce: one bool padded to 8.)
  static_assert(sizeof(MotionParams) == 6 * 8 * 2 + 10 * 8 + 8 + 3 * 6 * 8 + 2 * 4 + 8 + 24,
                "MotionParams changed: update same_plan_input()");
  return a.kind == b.kind && a.relative == b.relative && a.relative_tool == b.relative_tool &&
         a.entry == b.entry && p.cp_vel_reduce == q.cp_vel_reduce && same(a.target, b.target) &&
         a.aux.has_value() == b.aux.has_value() && (!a.aux || same(*a.aux, *b.aux)) &&
         a.ca == b.ca && a.approx == b.approx && p.vel_axis_pct == q.vel_axis_pct &&
         p.acc_axis_pct == q.acc_axis_pct && p.vel_cp == q.vel_cp && p.vel_ori1 == q.vel_ori1 &&
         p.vel_ori2 == q.vel_ori2 && p.acc_cp == q.acc_cp && p.acc_ori1 == q.acc_ori1 &&
         p.acc_ori2 == q.acc_ori2 && p.apo_cdis == q.apo_cdis && p.apo_cori == q.apo_cori &&
         p.apo_cvel == q.apo_cvel && p.apo_cptp == q.apo_cptp && p.ori == q.ori &&
         p.circ == q.circ && p.ipo == q.ipo && same(p.tool, q.tool) && same(p.base, q.base) &&
         same(p.robroot, q.robroot) && p.singul_pos1 == q.singul_pos1 &&
         p.singul_pos3 == q.singul_pos3;
}

bool turn_changes(const AxisVector& a, const AxisVector& b) {
  for (int i = 0; i < kAxisCount; ++i) {
    if (sign_changes(a[i], b[i])) return true;
  }
  return false;
}

}  // namespace

struct Block {
  std::uint32_t id = 0;
  MotionKind kind = MotionKind::kPtp;
  SourceRef src;
  Approx approx = Approx::kNone;
  // Frames of the block.
  Eigen::Isometry3d robroot = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d pre = Eigen::Isometry3d::Identity();  // robroot^-1 * base
  Eigen::Isometry3d tool_inv = Eigen::Isometry3d::Identity();
  Frame tool_f, base_f;
  // Geometry.
  AxisVector q_start{}, q_end{}, dq{};  // PTP: q = q_start + dq * s
  AxisVector tan_start{}, tan_end{};    // dq/ds at both ends (axis space), for blend limits
  AxisVector acc_limit{};               // axis accelerations allowed in a blend, deg/s^2
  AxisVector curv_dd{};                 // CP: largest sampled |d2q/ds2| per axis, deg
  AxisVector dqds_max{};                // largest |dq/ds| per axis, deg (PTP: |dq|)
  // PTP ... C_PTP C_DIS|C_ORI|C_VEL: how a following CP block is entered (manual 3.5.4), with
  // the $APO values of this statement; a CP block keeps $APO.CPTP for entering a following PTP.
  Approx entry = Approx::kDis;
  double entry_cdis = 0, entry_cori = 0, entry_cvel = 0, entry_cptp = 0;
  double ori_angle_deg = 0;       // CP: the dominant orientation angle (C_ORI), degrees
  bool bco = false;               // the BCO run (exact stop, reduced velocity)
  bool entered_from_ptp = false;  // a CP block entered through a PTP-CP contour
  CpMotion cp;
  bool ipo_tcp = false;    // $IPO_MODE #TCP
  bool circ_path = false;  // $CIRC_TYPE #PATH (orientation follows the circle)
  bool ori_const = false;
  // $ORI_TYPE #JOINT: the TCP position follows the path, A4..A6 run linearly from w0 to w1,
  // A1..A3 are solved for the position (fixed-point iteration seeded with the last solution).
  bool ori_joint = false;
  const Kinematics* kin = nullptr;
  int joint_status = 0;
  std::array<double, 3> w0{}, w1{};
  mutable AxisVector joint_seed{};
  Eigen::Isometry3d flange_start = Eigen::Isometry3d::Identity();  // flange_at(0)
  Eigen::Quaterniond q_rel0 = Eigen::Quaterniond::Identity(),
                     q_rel1 = Eigen::Quaterniond::Identity();
  // #PATH #VAR: the orientation relative to the circle frame turns by rel_angle (rad) about
  // rel_axis (in the start orientation's frame) from q_rel0 to q_rel1.
  Eigen::Vector3d rel_axis = Eigen::Vector3d::UnitZ();
  double rel_angle = 0;
  // Profile.
  double v_lim = 0, a_lim = 0;  // ds/dt, d2s/dt2 limits (programmed, possibly reduced)
  double rate = 2.0;            // 1/s: allowed change of the time scale
  double rate_fast = 6.0;       // 1/s: the same for BRAKE F (machine-data deceleration)
  double tcp_max_mm_s = 0;      // largest TCP speed at 100 %
  BlockProfile prof;
  bool zero = false;
  // Approximation.
  double s_crit = 0;  // approximation start: remaining s
  double cvel = 0;    // C_VEL: fraction of v_lim, 0 = not used
  bool wants_approx = false;
  bool decided = false;  // linked, or known to end with an exact stop
  bool linked = false;
  bool report_napo = false;  // emit kApproxNotPossible at t_crit
  // CP blocks: the configuration changes on the path (S or T, or an axis turns more than 180
  // degrees), so a CP-PTP approximation out of this block is not possible (manual 3.5.x);
  // cfg_detail says what changes. napo_detail: the detail of the kApproxNotPossible event.
  bool cfg_change = false;
  const char* cfg_detail = "";
  const char* napo_detail = "";
  double t_crit = 0;  // local time where the approximation would start at the earliest
  double t_b = 0, overlap = 0;
  // Ends of the block's own path segment (for $POS_BACK/$POS_FOR): its start point or the end
  // of the contour it is entered through, its end point or the start of the contour it leaves
  // through (axes; the flange pose in $ROBROOT).
  AxisVector entry_axes{}, exit_axes{};
  // Execution.
  bool started = false;
  double t0 = 0;  // program time of the local time origin
  std::vector<BlockAction> actions;
  std::vector<char> fired;

  bool is_cp() const { return kind != MotionKind::kPtp; }

  Eigen::Isometry3d tcp_base_at(double s) const noexcept {
    if (!circ_path) return cp.pose_at_s(s);
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    const double sc = std::clamp(s, 0.0, 1.0);
    t.translation() = cp.position_at_s(sc);
    t.linear() = Eigen::AngleAxisd(cp.sweep_rad() * sc, cp.normal()).toRotationMatrix() *
                 rel_at(sc).toRotationMatrix();
    return t;
  }
  /// #PATH #VAR: the relative change q_rel0 -> q_rel1 as one rotation. Normally the shorter
  /// one (as slerp). A change of (nearly) 180 degrees has two equally short directions; take
  /// the one whose orientation in $BASE turns less on the way (half-way point compared), so
  /// that e.g. a half circle with the start orientation as end orientation (CIRC_REL without
  /// A, B, C) turns the relative orientation against the circle instead of turning the tool a
  /// full revolution with it.
  void choose_rel_rotation() noexcept {
    Eigen::Quaterniond d = (q_rel0.conjugate() * q_rel1).normalized();
    if (d.w() < 0) d.coeffs() = -d.coeffs();
    const Eigen::AngleAxisd aa(d);
    rel_angle = aa.angle();
    rel_axis = aa.axis();
    if (ori_const || rel_angle < 1e-12) {
      rel_angle = 0;
      return;
    }
    constexpr double kTieRad = 1e-3;  // within 0.06 deg of 180: both directions
    if (kPi - rel_angle > kTieRad) return;
    const Eigen::Quaterniond base0 = Eigen::Quaterniond(tcp_base_at(0).linear());
    const double keep = base0.angularDistance(Eigen::Quaterniond(tcp_base_at(0.5).linear()));
    const Eigen::Vector3d axis = rel_axis;
    const double angle = rel_angle;
    rel_axis = -axis;
    rel_angle = 2 * kPi - angle;
    const double flip = base0.angularDistance(Eigen::Quaterniond(tcp_base_at(0.5).linear()));
    if (!(flip < keep)) rel_axis = axis, rel_angle = angle;
  }
  /// #PATH: orientation relative to the circle frame at s in [0, 1].
  Eigen::Quaterniond rel_at(double s) const noexcept {
    if (ori_const || rel_angle == 0) return q_rel0;
    if (s >= 1.0) return q_rel1;
    return q_rel0 * Eigen::Quaterniond(Eigen::AngleAxisd(rel_angle * s, rel_axis));
  }
  /// Flange in $ROBROOT at s (CP blocks).
  Eigen::Isometry3d flange_at(double s) const noexcept {
    return ori_joint ? joint_flange(s) : flange_of(tcp_base_at(s));
  }
  Eigen::Isometry3d joint_flange(double s) const noexcept {
    const double sc = std::clamp(s, 0.0, 1.0);
    const Eigen::Vector3d p = pre * cp.position_at_s(sc);  // TCP in $ROBROOT
    AxisVector q = joint_seed;
    for (int i = 0; i < 3; ++i) q[3 + i] = w0[i] + (w1[i] - w0[i]) * sc;
    for (int it = 0; it < 40; ++it) {
      Eigen::Isometry3d f = kin->forward(q);
      f.translation() = p - f.linear() * tool.translation();
      const IkResult r = kin->solve_nearest(f, joint_status, q, SingularityPolicy::kKeepReference);
      if (r.status != IkStatus::kOk) break;  // the follower reports the pose
      double d = 0;
      for (int i = 0; i < 3; ++i) {
        d = std::max(d, std::abs(r.axes[i] - q[i]));
        q[i] = r.axes[i];
      }
      if (d < 1e-8) break;  // deg: the TCP within ~1e-6 mm of the path
    }
    joint_seed = q;
    return kin->forward(q);
  }
  /// Flange in $ROBROOT for a programmed pose. #BASE: the TCP ($TOOL on the flange) in $BASE.
  /// #TCP: the external TCP ($BASE, fixed in $WORLD) seen from the workpiece ($TOOL on the
  /// flange), so the programmed pose enters inverted.
  Eigen::Isometry3d flange_of(const Eigen::Isometry3d& pose) const noexcept {
    return ipo_tcp ? Eigen::Isometry3d(pre * pose.inverse() * tool_inv) : pre * pose * tool_inv;
  }
  /// Programmed pose ($POS_ACT) of a flange pose.
  Eigen::Isometry3d pose_of(const Eigen::Isometry3d& flange) const noexcept {
    const Eigen::Isometry3d x = pre.inverse() * flange * tool;
    return ipo_tcp ? Eigen::Isometry3d(x.inverse()) : x;
  }
  AxisVector axes_at(double s) const noexcept {
    AxisVector q;
    for (int i = 0; i < kAxisCount; ++i) q[i] = q_start[i] + dq[i] * s;
    return q;
  }
};

struct PendingAction {
  double time = 0;  // program time
  std::uint32_t block = 0, tag = 0;
  SourceRef src;
};

enum class Mode : std::uint8_t { kIdle, kPtp, kCp, kPtpPtp, kCpCp, kPtpCp, kCpPtp };

struct MainRun::Impl {
  Impl(const RobotModel& m, double ipo_s)
      : model(m),
        kin(model),
        ipo(ipo_s),
        out_f(follower({})),
        aux_f(follower({})),
        corr({model.techin_max_offset_mm, model.techin_max_rate_mm_s}, ipo_s) {
    events.reserve(64);
    late.reserve(64);
  }

  RobotModel model;
  Kinematics kin;
  double ipo;
  /// A follower of the main run: axis speed and acceleration monitored with $VEL_ACT_MA and
  /// $ACC_ACT_MA of the model.
  CartesianFollower follower(const AxisVector& start) const {
    return CartesianFollower(kin, start, ipo, model.vel_act_ma_percent / 100.0,
                             model.acc_act_ma_percent / 100.0);
  }
  std::deque<Block> q;
  std::uint32_t next_id = 1;
  AxisVector axes{}, adv_axes{};
  bool configured = false;
  bool selected = false;     // reset() since start-up: the BCO run may be a CP motion
  bool bco_reduced = true;   // set_bco_reduced()
  bool bco_running = false;  // the BCO block is queued or executing
  bool on_path = false;      // $ON_PATH
  bool stop_req = false;
  bool fast_stop = false;  // BRAKE F
  double tau = 0, scale = 0;
  double last_max_tcp = 0;  // max_tcp_mm_s of the last tick (used by plan())
  double last_ov = 100;     // override of the last tick (predict_path_velocity())
  CartesianFollower out_f, aux_f;
  Mode mode = Mode::kIdle;
  // Plans of recent requests (see plan()): request, start axes, the planned block.
  struct PlanCacheEntry {
    bool used = false;
    AxisVector start{};
    MotionRequest request;
    Block block;
  };
  // A copy of the run (predict_path_velocity()'s scratch run, which only ticks) starts with an
  // empty cache instead of copying 16 blocks every cycle; the cache holds no state of the run.
  struct PlanCache {
    std::array<PlanCacheEntry, 16> entries;
    std::size_t next = 0;
    PlanCache() = default;
    PlanCache(const PlanCache&) {}
    PlanCache& operator=(const PlanCache&) { return *this; }
  };
  PlanCache plan_cache;
  // $TECHIN: the request (mm in the executing CP block's $BASE) and the applied correction,
  // kept in $ROBROOT coordinates so that it is continuous across blocks with other bases.
  Eigen::Vector3d techin_req = Eigen::Vector3d::Zero();
  PathCorrection corr;
  bool corr_on = false;  // corr.offset_mm() != 0
  MotionState st;
  std::vector<MotionEvent> events;
  std::vector<PendingAction> late;
  Eigen::Vector3d last_tcp = Eigen::Vector3d::Zero();
  bool have_last_tcp = false;
  bool cur_ipo_tcp = false;
  Eigen::Isometry3d cur_robroot = Eigen::Isometry3d::Identity(),
                    cur_base = Eigen::Isometry3d::Identity(),
                    cur_tool = Eigen::Isometry3d::Identity();

  // ---- planning ----
  PlanResult plan(const MotionRequest& r);
  PlanResult plan_ptp(const MotionRequest& r, Block& b);
  PlanResult plan_cp(const MotionRequest& r, Block& b);
  void finish_profile(Block& b, double l0, double a0);
  void start_bco(Block& b);
  double entry_limit(const Block& a, const Block& b) const;
  /// A path sample close to a singularity ($CP_VEL_TYPE): |A5| below kNearWristSingularityDeg,
  /// A3 within kNearExtendedDeg of the extended position, or the wrist root point within
  /// kNearOverheadMm of the A1 axis.
  bool near_singularity(const AxisVector& q) const;
  void compute_crit(Block& b);
  void try_link(Block& a, Block& b);
  /// Axes of block b at path parameter s (CP: IK with the Status of `near`, nearest turns).
  AxisVector path_axes(const Block& b, double s, const AxisVector& near) const;
  // $POS_BACK/$POS_FOR were computed for this executing block, contour state and link count.
  std::uint32_t pp_block = 0, links = 0, pp_links = 0;
  bool pp_blend = false;
  /// A PathPoint of the given axes in the current $BASE/$TOOL.
  void path_point(const AxisVector& axes, PathPoint& out) const;

  Eigen::Isometry3d resolve_pose(const Target& t, bool relative, const Eigen::Isometry3d& start,
                                 bool in_tool = false);

  // ---- main run ----
  void tick(double ov, double max_tcp);
  void emit(MotionEvent::Kind k, const Block& b, std::uint32_t tag = 0) {
    MotionEvent& e = events.emplace_back();
    e.kind = k;
    e.block = b.id;
    e.src = b.src;
    e.tag = tag;
  }
  double action_time(const Block& b, const BlockAction& a) const {
    double local = 0;
    if (a.at == BlockAction::At::kEnd) {
      local = b.linked ? b.t_b + 0.5 * b.overlap : b.prof.duration();
    } else if (a.at == BlockAction::At::kPath) {
      return b.t0 + path_action_local(b, a);
    }
    local = std::max(0.0, local + a.delay_s);
    return b.t0 + local;
  }
  /// Block-local time of a PATH action (manual 8.2); see BlockAction::kPath.
  double path_action_local(const Block& b, const BlockAction& a) const {
    const double dur = b.prof.duration();
    const double len = b.is_cp() ? b.cp.length_mm() : 0.0;
    const bool to_ptp = b.linked && q.size() > 1 && &q.front() == &b && !q[1].is_cp();
    // End of the switching range: the exact end point, the approximation start if the robot
    // goes on as PTP, else (approximated into a CP block) the end of this block's share.
    const double t_ref = b.linked ? b.t_b + 0.5 * b.overlap : dur;
    const double range_end = !b.linked ? dur : to_ptp ? b.t_b : dur;
    double local = 0;
    if (a.from_start) {
      local = len > 1e-9 ? b.prof.time_at(std::min(1.0, a.path_mm / len)) : 0.0;
    } else if (a.path_mm <= 0) {
      local = len > 1e-9 ? b.prof.time_at(std::max(0.0, 1.0 + a.path_mm / len)) : dur;
      if (b.linked) local = std::min(local, t_ref);
    } else {
      local = b.linked && !to_ptp ? dur + 1e9 : range_end;  // carried on at the end (below)
    }
    if (local < 1e8) {
      // Entered through a PTP-CP contour (manual 8.2): the contour is a PTP motion, so a PATH
      // action switches at the end of it at the earliest.
      const double range_start = b.entered_from_ptp ? std::min(b.prof.phase0_end(), range_end) : 0;
      local = std::clamp(local + a.delay_s, range_start, range_end);
    }
    return local;
  }
  void fire_actions(Block& b, bool ending);
  /// One cycle of the $TECHIN correction: towards the request (in the $BASE of the newest
  /// executing block, rotated to $ROBROOT) while that block is a LIN/CIRC in #BASE mode,
  /// towards 0 while it is a PTP (or a #TCP block). Called only while the robot moves.
  void step_correction() noexcept {
    if (!corr_on && techin_req.isZero(0.0)) return;
    const Block& lead = q.size() > 1 && q[1].started ? q[1] : q.front();
    Eigen::Vector3d want = Eigen::Vector3d::Zero();
    if (lead.is_cp() && !lead.ipo_tcp) want = lead.pre.linear() * techin_req;
    corr.step(want);
    corr_on = !corr.offset_mm().isZero(0.0);
  }
  bool compute_output(AxisVector& out, std::string& err);
  void error_stop(const Block& b, const std::string& detail);
  void update_state();
};

// ------------------------------------------------------------------------------------------
// Planning

Eigen::Isometry3d MainRun::Impl::resolve_pose(const Target& t, bool relative,
                                              const Eigen::Isometry3d& start, bool in_tool) {
  if (relative && in_tool) {
    Frame off;
    double* o[6] = {&off.x, &off.y, &off.z, &off.a, &off.b, &off.c};
    for (int i = 0; i < 6; ++i) {
      if (t.has[i]) *o[i] = t.v[i];
    }
    return start * to_isometry(off);
  }
  Frame f = from_isometry(start);
  double* c[6] = {&f.x, &f.y, &f.z, &f.a, &f.b, &f.c};
  for (int i = 0; i < 6; ++i) {
    if (!t.has[i]) continue;
    *c[i] = relative ? *c[i] + t.v[i] : t.v[i];
  }
  return to_isometry(f);
}

PlanResult MainRun::Impl::plan(const MotionRequest& r) {
  PlanResult res;
  const MotionParams& p = r.params;
  const bool ptp = r.kind == MotionKind::kPtp;
  // Parameters the block needs.
  for (const std::string& name : p.missing) {
    const bool axis_param = name.rfind("$VEL_AXIS", 0) == 0 || name.rfind("$ACC_AXIS", 0) == 0;
    const bool cp_param = !axis_param && (name.rfind("$VEL", 0) == 0 || name.rfind("$ACC", 0) == 0);
    const bool apo_param = name.rfind("$APO", 0) == 0 && r.approx != Approx::kNone;
    const bool axis_target =
        r.target.kind == TargetKind::kAxis || r.target.kind == TargetKind::kE6Axis;
    const bool frame_param = (name == "$TOOL" || name == "$BASE") && !(ptp && axis_target);
    if ((ptp && axis_param) || (!ptp && cp_param) || apo_param || frame_param) {
      return {PlanError::kParameterMissing, name, 0};
    }
  }
  for (int i = 0; i < 6; ++i) {
    if (r.target.has[i] && !finite(r.target.v[i])) {
      return {PlanError::kInvalidValue, "target component " + std::to_string(i + 1), 0};
    }
  }
  if (ptp) {
    for (int i = 0; i < kAxisCount; ++i) {
      if (!(p.vel_axis_pct[i] > 0 && p.vel_axis_pct[i] <= 100)) {
        return {PlanError::kInvalidValue, "$VEL_AXIS[" + std::to_string(i + 1) + "]", 0};
      }
      if (!(p.acc_axis_pct[i] > 0 && p.acc_axis_pct[i] <= 100)) {
        return {PlanError::kInvalidValue, "$ACC_AXIS[" + std::to_string(i + 1) + "]", 0};
      }
    }
  } else {
    if (!(p.vel_cp > 0 && finite(p.vel_cp))) return {PlanError::kInvalidValue, "$VEL.CP", 0};
    if (!(p.acc_cp > 0 && finite(p.acc_cp))) return {PlanError::kInvalidValue, "$ACC.CP", 0};
    if (!(p.vel_ori1 > 0 && finite(p.vel_ori1))) return {PlanError::kInvalidValue, "$VEL.ORI1", 0};
    if (!(p.acc_ori1 > 0 && finite(p.acc_ori1))) return {PlanError::kInvalidValue, "$ACC.ORI1", 0};
    if (!(p.vel_ori2 > 0 && finite(p.vel_ori2))) return {PlanError::kInvalidValue, "$VEL.ORI2", 0};
    if (!(p.acc_ori2 > 0 && finite(p.acc_ori2))) return {PlanError::kInvalidValue, "$ACC.ORI2", 0};
    if (p.ori == OriMode::kJoint && p.ipo == IpoMode::kTcp) {
      return {PlanError::kInvalidValue, "$ORI_TYPE #JOINT with $IPO_MODE #TCP", 0};
    }
  }
  if (!(p.apo_cdis >= 0 && p.apo_cori >= 0 && p.apo_cvel >= 0 && p.apo_cvel <= 100 &&
        p.apo_cptp >= 0 && p.apo_cptp <= 100)) {
    return {PlanError::kInvalidValue, "$APO", 0};
  }

  // First motion after start-up: a PTP with a complete position. After a program reset or a
  // block selection the actual axes define the configuration: the BCO run may be any motion.
  if (!configured && !selected) {
    const Target& t = r.target;
    const bool all = std::all_of(t.has.begin(), t.has.end(), [](bool h) { return h; });
    const bool axis_kind = t.kind == TargetKind::kAxis || t.kind == TargetKind::kE6Axis;
    const bool pos_kind = t.kind == TargetKind::kPos || t.kind == TargetKind::kE6Pos;
    if (!ptp || r.relative || !all || !(axis_kind || (pos_kind && t.s >= 0 && t.t >= 0))) {
      return {PlanError::kFirstMotionNotDefined,
              "the first motion must be a PTP with all axes or a POS with S and T", 0};
    }
  }
  if (!configured && r.kind == MotionKind::kCirc) {
    // BCO run to a CIRC: from an arbitrary start its circle means nothing; run a LIN to the
    // programmed end point.
    MotionRequest lin = r;
    lin.kind = MotionKind::kLin;
    lin.aux.reset();
    lin.ca.reset();
    return plan(lin);
  }

  Block b;
  b.kind = r.kind;
  b.src = r.src;
  b.approx = r.approx;
  b.robroot = to_isometry(p.robroot);
  b.base = to_isometry(p.base);
  b.tool = to_isometry(p.tool);
  b.pre = b.robroot.inverse() * b.base;
  b.tool_inv = b.tool.inverse();
  b.ipo_tcp = p.ipo == IpoMode::kTcp;
  b.tool_f = p.tool;
  b.base_f = p.base;
  b.q_start = adv_axes;
  // A program loop plans the same blocks from the same start again and again: reuse the
  // result of an identical earlier plan (the CP path check is the expensive part).
  PlanCacheEntry* hit = nullptr;
  for (PlanCacheEntry& e : plan_cache.entries) {
    if (e.used && e.start == adv_axes && same_plan_input(e.request, r)) {
      hit = &e;
      break;
    }
  }
  if (hit) {
    const SourceRef src = b.src;
    b = hit->block;
    b.src = src;
  } else {
    res = ptp ? plan_ptp(r, b) : plan_cp(r, b);
    if (res.error != PlanError::kOk) return res;
    PlanCacheEntry& e = plan_cache.entries[plan_cache.next];
    plan_cache.next = (plan_cache.next + 1) % plan_cache.entries.size();
    e.used = true;
    e.start = adv_axes;
    e.request = r;
    e.request.params.missing.clear();
    e.block = b;
  }

  // T1: plan the block's velocity for the TCP limit of the last tick (accelerations stay); the
  // time scale of tick() covers changes of the limit after planning.
  if (last_max_tcp > 0 && b.tcp_max_mm_s > last_max_tcp) {
    b.v_lim *= last_max_tcp / b.tcp_max_mm_s;
    b.tcp_max_mm_s = last_max_tcp;
    finish_profile(b, 0, 0);
  }
  if (!configured) start_bco(b);
  b.id = next_id++;
  res.block = b.id;
  b.entry_axes = b.q_start;
  b.exit_axes = b.q_end;
  // A block cannot be approximated past a block that was ended by no_successor().
  if (!q.empty()) try_link(q.back(), b);
  q.push_back(std::move(b));
  adv_axes = q.back().q_end;
  configured = true;
  return res;
}

void MainRun::Impl::start_bco(Block& b) {
  // Block coincidence already holds when the robot stands at the end point: no BCO run.
  bool there = true;
  for (int i = 0; i < kAxisCount; ++i) there = there && std::abs(b.q_end[i] - axes[i]) < 1e-6;
  if (b.zero || there) {
    on_path = true;
    return;
  }
  b.bco = true;
  b.wants_approx = false;  // an advance-run stop follows: exact stop at the end point
  bco_running = true;
  on_path = false;
  if (!bco_reduced) return;
  // Reduced velocity: the TCP speed and every axis speed of the block at its peak ds/dt.
  double f = 1.0;
  if (b.tcp_max_mm_s > model.bco_max_tcp_mm_s) f = model.bco_max_tcp_mm_s / b.tcp_max_mm_s;
  for (int i = 0; i < kAxisCount; ++i) {
    const double peak = b.dqds_max[i] * b.v_lim;  // deg/s
    const double lim = model.bco_axis_percent / 100.0 * model.axes[i].max_velocity_deg_s;
    if (peak > lim) f = std::min(f, lim / peak);
  }
  if (f < 1.0) {
    b.v_lim *= f;
    b.tcp_max_mm_s *= f;
    finish_profile(b, 0, 0);
  }
}

PlanResult MainRun::Impl::plan_ptp(const MotionRequest& r, Block& b) {
  const MotionParams& p = r.params;
  const Target& t = r.target;
  AxisVector target = adv_axes;
  if (t.kind == TargetKind::kAxis || t.kind == TargetKind::kE6Axis) {
    for (int i = 0; i < kAxisCount; ++i) {
      if (!t.has[i]) continue;
      target[i] = r.relative ? adv_axes[i] + t.v[i] : t.v[i];
    }
    const std::string lim = limit_detail(model, target);
    if (!lim.empty()) return {PlanError::kSoftwareLimit, lim, 0};
  } else {
    const Eigen::Isometry3d start_tcp = b.pose_of(kin.forward(adv_axes));
    const Eigen::Isometry3d pose = resolve_pose(t, r.relative, start_tcp, r.relative_tool);
    const Eigen::Isometry3d flange = b.flange_of(pose);
    const SingularityPolicy pol = (p.singul_pos3 == 1 || p.singul_pos1 == 1)
                                      ? SingularityPolicy::kKeepReference
                                      : SingularityPolicy::kDefaultZero;
    const bool has_s = t.s >= 0 && !r.relative && t.kind != TargetKind::kFrame;
    const bool has_t = t.t >= 0 && !r.relative && t.kind != TargetKind::kFrame;
    const int status = has_s ? t.s : kin.status_of(adv_axes);
    IkResult ik = has_t ? kin.solve(flange, status, t.t, pol, adv_axes)
                        : kin.solve_nearest(flange, status, adv_axes, pol);
    switch (ik.status) {
      case IkStatus::kOk:
        break;
      case IkStatus::kUnreachable:
        return {PlanError::kUnreachable, "target out of the workspace", 0};
      case IkStatus::kNoMatchingStatus:
        return {PlanError::kUnreachable, "no solution with Status " + std::to_string(status), 0};
      case IkStatus::kOutOfLimits: {
        // Name the axis: the raw solution with this Status, with the Turn applied.
        const IkSolutions all = kin.inverse_all(flange);
        std::string detail;
        for (int k = 0; k < 8 && detail.empty(); ++k) {
          if (!all.valid[k] || kin.status_of(all.axes[k]) != status) continue;
          AxisVector qq = all.axes[k];
          for (int i = 0; i < kAxisCount; ++i) {
            if (has_t) {
              qq[i] = apply_turn_bit(qq[i], (t.t >> i) & 1);
            } else {
              double o;
              const AxisData& ad = model.axes[i];
              if (nearest_turn(qq[i], adv_axes[i], ad.soft_min_deg, ad.soft_max_deg, o)) qq[i] = o;
            }
          }
          detail = limit_detail(model, qq);
        }
        return {PlanError::kSoftwareLimit, detail.empty() ? "software limit" : detail, 0};
      }
    }
    target = ik.axes;
  }
  b.q_end = target;
  const PtpLimits lim = ptp_limits(model, p.vel_axis_pct, p.acc_axis_pct);
  double v = std::numeric_limits<double>::infinity(), a = v;
  double s_crit = 0.5;
  bool moves = false;
  for (int i = 0; i < kAxisCount; ++i) {
    b.dq[i] = b.q_end[i] - b.q_start[i];
    b.dqds_max[i] = std::abs(b.dq[i]);
    b.tan_start[i] = b.tan_end[i] = b.dq[i];
    b.acc_limit[i] = lim.max_acceleration_deg_s2[i];
    const double d = std::abs(b.dq[i]);
    if (d < 1e-12) continue;
    moves = true;
    v = std::min(v, lim.max_velocity_deg_s[i] / d);
    a = std::min(a, lim.max_acceleration_deg_s2[i] / d);
    s_crit = std::min(s_crit, p.apo_cptp / 100.0 * model.axes[i].apo_dis_ptp_deg / d);
  }
  b.zero = !moves;
  b.v_lim = moves ? v : 1;
  b.a_lim = moves ? a : 1;
  b.wants_approx = r.approx != Approx::kNone && s_crit > 0 && moves;
  b.s_crit = s_crit;
  b.entry = r.entry == Approx::kNone || r.entry == Approx::kPtp ? Approx::kDis : r.entry;
  b.entry_cdis = p.apo_cdis;
  b.entry_cori = p.apo_cori;
  b.entry_cvel = p.apo_cvel;
  // Largest TCP speed at 100 % (for the T1 limit and the time-scale rate), sampled.
  if (moves) {
    double max_ds = 0;
    Eigen::Vector3d prev = b.pose_of(kin.forward(b.q_start)).translation();
    constexpr int kN = 48;
    for (int k = 1; k <= kN; ++k) {
      const Eigen::Vector3d x =
          b.pose_of(kin.forward(b.axes_at(static_cast<double>(k) / kN))).translation();
      max_ds = std::max(max_ds, (x - prev).norm() * kN);
      prev = x;
    }
    b.tcp_max_mm_s = max_ds * b.v_lim * 1.02;
  }
  finish_profile(b, 0, 0);
  return {};
}

PlanResult MainRun::Impl::plan_cp(const MotionRequest& r, Block& b) {
  const MotionParams& p = r.params;
  const Target& t = r.target;
  if (t.kind == TargetKind::kAxis || t.kind == TargetKind::kE6Axis) {
    return {PlanError::kCpToAxisTarget, "LIN/CIRC needs a POS, E6POS or FRAME target", 0};
  }
  const Eigen::Isometry3d start = b.pose_of(kin.forward(adv_axes));
  const Eigen::Isometry3d end = resolve_pose(t, r.relative, start, r.relative_tool);
  // #VAR: swivel and rotation (CpMotion's kSwivelRotation); #JOINT plans its position path
  // with kVar (the orientation comes from the wrist axes).
  const OriType ori = p.ori == OriMode::kConstant ? OriType::kConstant
                      : p.ori == OriMode::kVar    ? OriType::kSwivelRotation
                                                  : OriType::kVar;
  CpLimits lim;
  lim.vel_cp_m_s = p.vel_cp;
  lim.acc_cp_m_s2 = p.acc_cp;
  lim.vel_ori_deg_s = p.vel_ori1;
  lim.acc_ori_deg_s2 = p.acc_ori1;
  lim.vel_ori2_deg_s = p.vel_ori2;
  lim.acc_ori2_deg_s2 = p.acc_ori2;
  PathStatus ps;
  if (r.kind == MotionKind::kLin) {
    ps = CpMotion::plan_lin(start, end, ori, lim, ipo, b.cp);
  } else {
    if (!r.aux) return {PlanError::kInvalidValue, "CIRC without auxiliary point", 0};
    if (r.aux->kind == TargetKind::kAxis || r.aux->kind == TargetKind::kE6Axis) {
      return {PlanError::kCpToAxisTarget, "CIRC auxiliary point must be Cartesian", 0};
    }
    Target aux = *r.aux;
    for (int i = 3; i < 6; ++i) aux.has[i] = false;  // only X, Y, Z of the auxiliary point
    for (int i = 0; i < 3; ++i) {
      if (aux.has[i] && !finite(aux.v[i])) return {PlanError::kInvalidValue, "auxiliary point", 0};
    }
    const Eigen::Vector3d auxp =
        resolve_pose(aux, r.relative, start, r.relative_tool).translation();
    if (r.ca && !finite(*r.ca)) return {PlanError::kInvalidValue, "CA", 0};
    ps = CpMotion::plan_circ(start, auxp, end, r.ca, ori, lim, ipo, b.cp);
    if (ps == PathStatus::kOk && p.circ == CircMode::kPath) {
      // Orientation relative to the rotating circle frame: start orientation R0, end R1 seen
      // back-rotated by the sweep.
      b.circ_path = true;
      b.ori_const = p.ori == OriMode::kConstant;
      b.q_rel0 = Eigen::Quaterniond(start.linear()).normalized();
      const Eigen::Matrix3d back =
          Eigen::AngleAxisd(-b.cp.sweep_rad(), b.cp.normal()).toRotationMatrix();
      b.q_rel1 = Eigen::Quaterniond(back * end.linear()).normalized();
      b.choose_rel_rotation();
    }
  }
  switch (ps) {
    case PathStatus::kOk:
      break;
    case PathStatus::kDegenerateCircle:
      return {PlanError::kDegenerateCircle, "start, auxiliary and end point", 0};
    case PathStatus::kNonFinite:
      return {PlanError::kInvalidValue, "non-finite pose", 0};
    case PathStatus::kInvalidLimit:
    case PathStatus::kInvalidCycle:
      return {PlanError::kInvalidValue, to_string(ps), 0};
  }
  const double len = b.cp.length_mm();
  // Orientation components: (angle deg, speed, acceleration). #VAR (not #PATH): swivel with
  // $VEL.ORI1/$ACC.ORI1 and rotation with $VEL.ORI2/$ACC.ORI2; otherwise one angle with ORI1.
  double ori_comp[2][3] = {{b.cp.orientation_angle_deg(), p.vel_ori1, p.acc_ori1},
                           {0.0, p.vel_ori2, p.acc_ori2}};
  if (b.circ_path) {
    ori_comp[0][0] = b.ori_const ? 0.0 : rad_to_deg(b.q_rel0.angularDistance(b.q_rel1));
  } else if (ori == OriType::kSwivelRotation) {
    ori_comp[0][0] = b.cp.swivel_angle_deg();
    ori_comp[1][0] = std::abs(b.cp.rotation_angle_deg());
  }
  // The largest angle (sampling), and the dominant one (the longer at its own speed: C_ORI and
  // the entry into the block).
  const double ang = std::max(ori_comp[0][0], ori_comp[1][0]);
  const int dom = ori_comp[1][0] * ori_comp[0][1] > ori_comp[0][0] * ori_comp[1][1] ? 1 : 0;
  b.ori_angle_deg = ori_comp[dom][0];
  const bool moves = len > 1e-9 || ang > 1e-9;
  double v = std::numeric_limits<double>::infinity(), a = v;
  if (len > 1e-9) {
    v = std::min(v, p.vel_cp * 1000.0 / len);
    a = std::min(a, p.acc_cp * 1000.0 / len);
  }
  for (const auto& c : ori_comp) {
    if (!(c[0] > 1e-9)) continue;
    v = std::min(v, c[1] / c[0]);
    a = std::min(a, c[2] / c[0]);
  }
  const double v_prog = v;
  // Follow the path at plan time: reachability, limits, end axes (S and T from the start), and
  // the axis-speed reduction near singularities (like $CP_VEL_TYPE #VAR_ALL).
  b.q_end = adv_axes;
  if (p.ori == OriMode::kJoint && moves) {
    const IkResult e = kin.solve_nearest(b.flange_of(b.tcp_base_at(1.0)), kin.status_of(adv_axes),
                                         adv_axes, SingularityPolicy::kKeepReference);
    if (e.status == IkStatus::kOk) {
      b.ori_joint = true;
      b.kin = &kin;
      b.joint_status = kin.status_of(adv_axes);
      for (int i = 0; i < 3; ++i) b.w0[i] = adv_axes[3 + i], b.w1[i] = e.axes[3 + i];
      b.joint_seed = adv_axes;
    }  // else: the end point check below reports it
  }
  if (moves) {
    // The end point first (S and T from the start), so that its errors are named as such.
    const IkResult e = kin.solve_nearest(b.flange_at(1.0), kin.status_of(adv_axes), adv_axes,
                                         SingularityPolicy::kKeepReference);
    if (e.status == IkStatus::kUnreachable || e.status == IkStatus::kNoMatchingStatus) {
      return {PlanError::kUnreachable, "end point out of reach with the start Status", 0};
    }
    if (e.status == IkStatus::kOutOfLimits) {
      return {PlanError::kSoftwareLimit, "end point outside the software limits", 0};
    }
    b.joint_seed = adv_axes;
    const int n =
        std::clamp(static_cast<int>(std::ceil(std::max(len / 1.0, ang / 0.5))), 16, kMaxCpSamples);
    CartesianFollower f(kin, adv_axes, ipo, 1e12);
    const int s0 = kin.status_of(adv_axes);
    AxisVector prev = adv_axes, prev_d{};
    const double ds = 1.0 / n;
    for (int k = 1; k <= n; ++k) {
      const double s = static_cast<double>(k) / n;
      AxisVector qk;
      const FollowStatus fs = f.step(b.flange_at(s), qk);
      if (fs != FollowStatus::kOk) {
        const bool last = k == n;
        if (fs == FollowStatus::kOutOfLimits) {
          const std::string lim_d = limit_detail(model, qk);
          if (last) return {PlanError::kSoftwareLimit, lim_d.empty() ? "software limit" : lim_d, 0};
          return {PlanError::kPathUnreachable,
                  "software limit " + (lim_d.empty() ? std::string("switch") : lim_d) +
                      " on the path at " + std::to_string(static_cast<int>(s * 100)) + " %",
                  0};
        }
        if (last)
          return {PlanError::kUnreachable, "end point out of reach with the start Status", 0};
        return {PlanError::kPathUnreachable,
                "path out of reach at " + std::to_string(static_cast<int>(s * 100)) + " %", 0};
      }
      // $CP_VEL_TYPE: the reduction of the path speed for samples near a singularity only
      // where the type allows it (see near_singularity()).
      const bool keep_speed = !p.cp_vel_reduce && (near_singularity(qk) || near_singularity(prev));
      for (int i = 0; i < kAxisCount; ++i) {
        // A jump between neighbouring samples: the axis ran into its software limit and the
        // follower took the other turn, or a singularity swings it around.
        if (std::abs(qk[i] - prev[i]) > kMaxSampleStepDeg) {
          const AxisData& ad = model.axes[i];
          const bool at_min = prev[i] - ad.soft_min_deg < kMaxSampleStepDeg;
          const bool at_max = ad.soft_max_deg - prev[i] < kMaxSampleStepDeg;
          const std::string where =
              " on the path at " + std::to_string(static_cast<int>(s * 100)) + " %";
          if (at_min || at_max) {
            return {PlanError::kPathUnreachable, "software limit " + axis_side(i, at_max) + where,
                    0};
          }
          return {PlanError::kPathUnreachable,
                  axis_side(i, true).substr(0, 2) + " too fast (singularity)" + where, 0};
        }
        const double d = (qk[i] - prev[i]) / ds;  // deg per unit s
        const AxisData& ad = model.axes[i];
        b.dqds_max[i] = std::max(b.dqds_max[i], std::abs(d));
        if (keep_speed) {
          // $CP_VEL_TYPE #CONSTANT near a singularity: no reduction (the main run's axis
          // monitoring stops the motion if an axis gets too fast).
        } else if (std::abs(d) > 1e-9) {
          v = std::min(v, 0.95 * ad.max_velocity_deg_s / std::abs(d));
          a = std::min(a, 0.5 * ad.max_acceleration_deg_s2 / std::abs(d));
        }
        if (k > 1) {
          const double dd = std::abs(d - prev_d[i]) / ds;  // deg per unit s^2
          if (!keep_speed) b.curv_dd[i] = std::max(b.curv_dd[i], dd);
          if (dd > 1e-9 && !keep_speed) {
            v = std::min(v, std::sqrt(0.5 * ad.max_acceleration_deg_s2 / dd));
          }
        }
        if (k == 1) b.tan_start[i] = d;
        if (k == n) b.tan_end[i] = d;
        prev_d[i] = d;
      }
      prev = qk;
      if (!b.cfg_change) {
        if (((kin.status_of(qk) ^ s0) & 0b011) != 0 || sign_changes(adv_axes[4], qk[4])) {
          b.cfg_change = true;
          b.cfg_detail = "CP/PTP approximation not possible: Status S changes in the CP block";
        } else if (turn_changes(adv_axes, qk)) {
          b.cfg_change = true;
          b.cfg_detail = "CP/PTP approximation not possible: Turn T changes in the CP block";
        } else {
          for (int i = 0; i < kAxisCount; ++i) {
            if (std::abs(qk[i] - adv_axes[i]) > 180) {
              b.cfg_change = true;
              b.cfg_detail =
                  "CP/PTP approximation not possible: an axis turns more than 180 degrees in "
                  "the CP block";
            }
          }
        }
      }
    }
    b.q_end = prev;
    b.joint_seed = adv_axes;
    if (v < kMinSpeedFraction * v_prog) {
      return {PlanError::kPathUnreachable, "axis speed: the path passes too close to a singularity",
              0};
    }
  }
  for (int i = 0; i < kAxisCount; ++i) b.acc_limit[i] = model.axes[i].max_acceleration_deg_s2;
  b.flange_start = b.ori_joint ? kin.forward(adv_axes) : b.flange_at(0);
  b.zero = !moves;
  b.v_lim = moves ? v : 1;
  b.a_lim = moves ? a : 1;
  b.tcp_max_mm_s = moves ? b.v_lim * len * 1.02 : 0;
  // Approximation criterion as remaining s.
  double s_crit = 0.5;
  switch (r.approx) {
    case Approx::kNone:
      break;
    case Approx::kDis:
    case Approx::kPtp:
      if (len > 1e-9) s_crit = p.apo_cdis / len;
      break;
    case Approx::kOri:
      if (b.ori_angle_deg > 1e-9) s_crit = p.apo_cori / b.ori_angle_deg;
      break;
    case Approx::kVel:
      b.cvel = p.apo_cvel / 100.0;
      break;
  }
  b.s_crit = std::min(s_crit, 0.5);
  b.entry_cptp = p.apo_cptp;
  b.wants_approx =
      r.approx != Approx::kNone && moves && (r.approx == Approx::kVel ? b.cvel > 0 : b.s_crit > 0);
  finish_profile(b, 0, 0);
  return {};
}

void MainRun::Impl::finish_profile(Block& b, double l0, double a0) {
  b.prof = BlockProfile::build(a0, l0, b.a_lim, b.v_lim, b.a_lim, b.zero);
  b.rate = std::clamp(b.a_lim / b.v_lim, 0.5, 50.0);
  // BRAKE F: the deceleration every axis can do by its machine data (100 %, not the
  // programmed $ACC), along the block's path: d2s/dt2 <= max_acc_i / |dq_i/ds|.
  double a_md = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kAxisCount; ++i) {
    if (b.dqds_max[i] > 1e-9)
      a_md = std::min(a_md, model.axes[i].max_acceleration_deg_s2 / b.dqds_max[i]);
  }
  b.rate_fast = std::isfinite(a_md) ? std::max(b.rate, std::clamp(a_md / b.v_lim, 0.5, 200.0))
                                    : b.rate * MainRun::kFastBrakeFactor;
  compute_crit(b);
}

void MainRun::Impl::compute_crit(Block& b) {
  double t = b.prof.time_at(1.0 - b.s_crit);
  if (b.cvel > 0) {
    const double vr = b.cvel * b.v_lim;
    const double t_dec = b.prof.decel_start();
    const double v_dec = b.prof.decel_start_velocity();
    const double tv = v_dec > vr ? t_dec + (v_dec - vr) / b.prof.decel() : t_dec;
    t = std::max(t, tv);
  }
  b.t_crit = std::max(t, b.prof.phase0_end());
}

void MainRun::Impl::try_link(Block& a, Block& b) {
  if (!a.wants_approx || a.decided) return;
  if (b.zero || a.zero) return;  // tick reports the approximation as impossible at t_crit
  if (a.is_cp() && !b.is_cp() && a.cfg_change) {
    // "CP/PTP approximation not possible": A runs to its end point as an individual block.
    a.decided = true;
    a.napo_detail = a.cfg_detail;
    return;
  }
  const double t_now = a.started ? tau - a.t0 : 0.0;
  if (t_now >= a.t_crit) return;  // too late: the approximation would already have started
  // B covers at most entry_limit() of its s during the overlap: the contour joins B's path
  // there at the latest (B ends the overlap at most at its peak speed).
  const double lmax = 2.0 * entry_limit(a, b) / b.prof.peak_velocity();
  double t_b = a.t_crit;
  auto overlap_at = [&](double t) {
    double s, v;
    a.prof.eval(t, s, v);
    return v > 0 ? 2 * (1 - s) / v : std::numeric_limits<double>::infinity();
  };
  if (overlap_at(t_b) > lmax) {
    double lo = t_b, hi = a.prof.duration();
    for (int k = 0; k < 80 && hi - lo > 1e-12; ++k) {
      const double mid = 0.5 * (lo + hi);
      if (overlap_at(mid) > lmax) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    t_b = hi;
  }
  double s_b, v_b;
  a.prof.eval(t_b, s_b, v_b);
  if (!(v_b > 1e-12) || !(1 - s_b > 1e-12)) return;
  const double l = 2 * (1 - s_b) / v_b;
  const double a1 = v_b * v_b / (2 * (1 - s_b));
  // B ends the overlap at the same fraction of its peak speed as A had at t_b: symmetric
  // contour for equal programmed speeds.
  const double frac = std::min(1.0, v_b / a.prof.peak_velocity());
  double a2 = std::min(b.a_lim, frac * b.prof.peak_velocity() / l);
  {
    // The decelerating A and the accelerating B add on each axis (exactly in axis space, to
    // first order through the IK for CP-CP): keep every axis within its acceleration limit
    // (matters where an axis reverses). A CP block's axis acceleration also has a curvature
    // part q''(s) ds/dt^2, which its plan keeps below kCpCurvatureShare of the machine data;
    // the two blocks' parts add to at most that share during the overlap (their speeds add to
    // at most the larger one), so the tangential parts get the rest.
    const bool cp = a.is_cp() || b.is_cp();
    for (int i = 0; i < kAxisCount; ++i) {
      // The curvature part at the blocks' peak speeds (sampled d2q/ds2, with a margin for
      // the samples), at most the share the plan allows.
      const double curv = std::max(a.curv_dd[i] * a.prof.peak_velocity() * a.prof.peak_velocity(),
                                   b.curv_dd[i] * b.v_lim * b.v_lim);
      const double reserve =
          cp ? std::min(kCpCurvatureShare * model.axes[i].max_acceleration_deg_s2,
                        kCurvatureMargin * curv)
             : 0;
      // With a CP block the sum is first order (the CP block's tangent from its first path
      // samples): keep kCpBlendMargin of the limit free.
      const double lim = std::max(
          0.0, std::max(a.acc_limit[i], b.acc_limit[i]) * (cp ? kCpBlendMargin : 1.0) - reserve);
      const double u = std::clamp(-a.tan_end[i] * a1, -lim, lim);  // A alone is within lim
      const double w = b.tan_start[i];
      if (std::abs(w) < 1e-12) continue;
      const double x = w > 0 ? (lim - u) / w : (-lim - u) / w;
      a2 = std::min(a2, std::max(0.0, x));
    }
  }
  a.overlap = a.prof.truncate(t_b);
  if (a.overlap <= 0) return;
  a.t_b = t_b;
  a.linked = true;
  a.decided = true;
  finish_profile(b, a.overlap, a2);
  b.entered_from_ptp = !a.is_cp() && b.is_cp();
  // The contour runs from A's point at t_b to B's point where A ends.
  a.exit_axes = path_axes(a, s_b, a.q_end);
  ++links;
  b.entry_axes = path_axes(b, b.prof.position(a.overlap), b.q_start);
}

bool MainRun::Impl::near_singularity(const AxisVector& q) const {
  if (std::abs(q[4]) < kNearWristSingularityDeg) return true;
  if (std::abs(q[2] - kin.status_phi_deg()) < kNearExtendedDeg) return true;
  const Eigen::Vector3d w = kin.wrist_point(q);
  return std::hypot(w.x(), w.y()) < kNearOverheadMm;
}

double MainRun::Impl::entry_limit(const Block& a, const Block& b) const {
  // Never past the middle of B.
  double lim = 0.5;
  if (!a.is_cp() && b.is_cp()) {
    // PTP-CP (manual 3.5.4): the PTP's second criterion (C_DIS by default) defines the entry
    // into the CP block, with the $APO values of the PTP statement.
    const double len = b.cp.length_mm();
    const double ang = b.ori_angle_deg;
    switch (a.entry) {
      case Approx::kOri:
        if (ang > 1e-9) lim = std::min(lim, a.entry_cori / ang);
        break;
      case Approx::kVel: {
        // The s that B alone covers while accelerating to $APO.CVEL % of its speed.
        const double v = a.entry_cvel / 100.0 * b.v_lim;
        lim = std::min(lim, v * v / (2.0 * b.a_lim));
        break;
      }
      default:
        if (len > 1e-9) lim = std::min(lim, a.entry_cdis / len);
        break;
    }
  } else if (a.is_cp() && !b.is_cp()) {
    // CP-PTP: "the system reverts to $APO.CPTP for the PTP block".
    for (int i = 0; i < kAxisCount; ++i) {
      const double d = std::abs(b.dq[i]);
      if (d > 1e-12) lim = std::min(lim, a.entry_cptp / 100.0 * model.axes[i].apo_dis_ptp_deg / d);
    }
  }
  return std::max(lim, 0.0);
}

AxisVector MainRun::Impl::path_axes(const Block& b, double s, const AxisVector& near) const {
  if (!b.is_cp()) return b.axes_at(s);
  // #JOINT evaluates with the block's running IK seed: keep it for the main run.
  const AxisVector seed = b.joint_seed;
  if (b.ori_joint) b.joint_seed = near;
  const Eigen::Isometry3d f = b.flange_at(s);
  b.joint_seed = seed;
  const IkResult r =
      kin.solve_nearest(f, kin.status_of(near), near, SingularityPolicy::kKeepReference);
  return r.status == IkStatus::kOk ? r.axes : near;
}

// ------------------------------------------------------------------------------------------
// Main run

void MainRun::Impl::fire_actions(Block& b, bool ending) {
  for (std::size_t i = 0; i < b.actions.size(); ++i) {
    if (b.fired[i]) continue;
    const BlockAction& act = b.actions[i];
    if (ending && act.at == BlockAction::At::kPath && b.linked && q.size() > 1 &&
        &q.front() == &b && q[1].is_cp()) {
      // Past the end (approximation middle) of an approximated block: the rest of the distance
      // runs along the successor, measured from its start point.
      const double len = b.is_cp() ? b.cp.length_mm() : 0.0;
      const double rest = act.from_start ? act.path_mm - len : act.path_mm;
      if (rest > 0 && (act.from_start || act.path_mm > 0)) {
        BlockAction carried = act;
        carried.from_start = true;
        carried.path_mm = rest;
        b.fired[i] = 1;
        q[1].actions.push_back(carried);
        q[1].fired.push_back(0);
        continue;
      }
    }
    const double t = action_time(b, act);
    if (t <= tau + 1e-12) {
      b.fired[i] = 1;
      emit(MotionEvent::Kind::kAction, b, b.actions[i].tag);
    } else if (ending) {
      b.fired[i] = 1;
      PendingAction& pa = late.emplace_back();
      pa.time = t;
      pa.block = b.id;
      pa.tag = b.actions[i].tag;
      pa.src = b.src;
    }
  }
}

void MainRun::Impl::error_stop(const Block& b, const std::string& detail) {
  MotionEvent& e = events.emplace_back();
  e.kind = MotionEvent::Kind::kError;
  e.block = b.id;
  e.src = b.src;
  e.detail = detail;
  q.clear();
  late.clear();
  scale = 0;
  bco_running = false;
  adv_axes = axes;  // the corrected position becomes the position (as in reset())
  corr.reset();
  corr_on = false;
  mode = Mode::kIdle;
}

bool MainRun::Impl::compute_output(AxisVector& out, std::string& err) {
  Block& a = q.front();
  Block* b = q.size() > 1 && q[1].started ? &q[1] : nullptr;
  double sa, va, sb = 0, vb;
  a.prof.eval(tau - a.t0, sa, va);
  if (b) b->prof.eval(tau - b->t0, sb, vb);
  Mode m;
  if (!b) {
    m = a.is_cp() ? Mode::kCp : Mode::kPtp;
  } else if (a.is_cp()) {
    m = b->is_cp() ? Mode::kCpCp : Mode::kCpPtp;
  } else {
    m = b->is_cp() ? Mode::kPtpCp : Mode::kPtpPtp;
  }
  if (m != mode) {
    const bool cart_before = mode == Mode::kCp || mode == Mode::kCpCp;
    if ((m == Mode::kCp || m == Mode::kCpCp) && !cart_before) {
      out_f = follower(mode == Mode::kPtpCp ? aux_f.axes() : axes);
    }
    if (m == Mode::kPtpCp) aux_f = follower(b->q_start);
    if (m == Mode::kCpPtp) aux_f = follower(axes);
    mode = m;
  }
  FollowStatus fs = FollowStatus::kOk;
  const CartesianFollower* failed = nullptr;
  switch (m) {
    case Mode::kPtp:
      out = a.axes_at(sa);
      break;
    case Mode::kCp: {
      Eigen::Isometry3d f = a.flange_at(sa);
      if (corr_on) f.translation() += corr.offset_mm();
      fs = out_f.step(f, out);
      failed = &out_f;
      break;
    }
    case Mode::kPtpPtp: {
      out = a.axes_at(sa);
      for (int i = 0; i < kAxisCount; ++i) out[i] += b->dq[i] * sb;
      break;
    }
    case Mode::kCpCp: {
      // Superpose the two TCP displacements (TCP of B's tool), then one IK.
      const Eigen::Isometry3d pa = a.flange_at(sa) * b->tool;
      const Eigen::Isometry3d pb0 = b->flange_start * b->tool;
      const Eigen::Isometry3d pb = b->flange_at(sb) * b->tool;
      Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
      x.translation() = pa.translation() + pb.translation() - pb0.translation();
      x.linear() = pb.linear() * pb0.linear().transpose() * pa.linear();
      if (corr_on) x.translation() += corr.offset_mm();
      fs = out_f.step(x * b->tool_inv, out);
      failed = &out_f;
      break;
    }
    case Mode::kPtpCp: {
      AxisVector qb;
      fs = aux_f.step(b->flange_at(sb), qb);
      failed = &aux_f;
      out = a.axes_at(sa);
      for (int i = 0; i < kAxisCount; ++i) out[i] += qb[i] - b->q_start[i];
      break;
    }
    case Mode::kCpPtp: {
      fs = aux_f.step(a.flange_at(sa), out);
      failed = &aux_f;
      for (int i = 0; i < kAxisCount; ++i) out[i] += b->dq[i] * sb;
      break;
    }
    case Mode::kIdle:
      out = axes;
      break;
  }
  if (fs == FollowStatus::kOk && corr_on && m != Mode::kCp && m != Mode::kCpCp &&
      m != Mode::kIdle) {
    // Axis-space modes: the correction left over from a CP block fades out (target 0, see
    // step_correction()); superposed on the axis setpoint through FK/IK.
    Eigen::Isometry3d f = kin.forward(out);
    f.translation() += corr.offset_mm();
    const IkResult r =
        kin.solve_nearest(f, kin.status_of(out), out, SingularityPolicy::kKeepReference);
    if (r.status != IkStatus::kOk) {
      err = "path correction: corrected point out of reach";
      return false;
    }
    out = r.axes;
  }
  if (fs != FollowStatus::kOk) {
    err = to_string(fs);
    if ((fs == FollowStatus::kAxisTooFast || fs == FollowStatus::kAxisAccel) &&
        failed->fast_axis() >= 0) {
      err += ": A";
      err += static_cast<char>('1' + failed->fast_axis());
    } else if (fs == FollowStatus::kOutOfLimits) {
      err += " " + limit_detail(model, out);
    }
    return false;
  }
  if (!kin.within_limits(out)) {
    err = "software limit switch " + limit_detail(model, out);
    return false;
  }
  return true;
}

void MainRun::Impl::tick(double ov, double max_tcp) {
  events.clear();
  last_max_tcp = max_tcp;
  last_ov = ov;
  // Time scale: override x T1 limit x stop ramp, rate-limited.
  double target = stop_req ? 0.0 : std::clamp(ov, 0.0, 100.0) / 100.0;
  double rate = 0, rate_fast = 0;
  // The executing block(s) and the one an approximation will run into (an exact stop starts
  // the next block from rest, where the scale may jump).
  const std::size_t look = std::min<std::size_t>(q.size(), 3);
  for (std::size_t i = 0; i < look; ++i) {
    const Block& b = q[i];
    if (i > 0 && !b.started && !q[i - 1].linked) break;
    if (max_tcp > 0 && b.tcp_max_mm_s > max_tcp)
      target = std::min(target, max_tcp / b.tcp_max_mm_s);
    rate = rate == 0 ? b.rate : std::min(rate, b.rate);
    rate_fast = rate_fast == 0 ? b.rate_fast : std::min(rate_fast, b.rate_fast);
  }
  if (q.empty() || !q.front().started) {
    scale = target;  // at rest: nothing to ramp
  } else {
    const double step = (stop_req && fast_stop ? rate_fast : rate) * ipo;
    scale = scale < target ? std::min(target, scale + step) : std::max(target, scale - step);
  }
  const double tau_prev = tau;
  tau += scale * ipo;
  if (scale > 0 && !q.empty()) step_correction();

  bool output_done = false;
  for (int guard = 0; guard < 8 && !q.empty(); ++guard) {
    Block& a = q.front();
    if (!a.started) {
      if (scale <= 0) break;
      a.started = true;
      a.t0 = tau_prev;
      mode = Mode::kIdle;
      emit(MotionEvent::Kind::kMotionStart, a);
      if (a.bco) events.back().detail = kBcoRunDetail;
    }
    // The approximation would start now but no successor is linked: exact stop.
    if (a.wants_approx && !a.linked && !a.report_napo &&
        tau - a.t0 >= std::min(a.t_crit, a.prof.duration())) {
      a.decided = true;
      a.report_napo = true;
      emit(MotionEvent::Kind::kApproxNotPossible, a);
      if (*a.napo_detail != '\0') events.back().detail = a.napo_detail;
    }
    if (a.linked && q.size() > 1 && !q[1].started && tau >= a.t0 + a.t_b) {
      Block& b = q[1];
      b.started = true;
      b.t0 = a.t0 + a.t_b;
      emit(MotionEvent::Kind::kApproxStart, a);
      emit(MotionEvent::Kind::kMotionStart, b);
    }
    if (tau >= a.t0 + a.prof.duration()) {
      const bool blended = q.size() > 1 && q[1].started;
      if (!blended) {
        // Exact stop: the setpoint of this tick is the end point.
        std::string err;
        tau = a.t0 + a.prof.duration();
        AxisVector out;
        if (!compute_output(out, err)) {
          error_stop(a, err);
          output_done = true;
          break;
        }
        axes = a.is_cp() || corr_on ? out : a.q_end;
        output_done = true;
      }
      fire_actions(a, true);
      if (blended) emit(MotionEvent::Kind::kApproxEnd, a);
      emit(MotionEvent::Kind::kMotionEnd, a);
      if (a.bco) {
        // Block coincidence: the robot is on the programmed path.
        events.back().detail = kBcoRunDetail;
        bco_running = false;
        on_path = true;
      }
      cur_robroot = a.robroot;
      cur_base = a.base;
      cur_tool = a.tool;
      cur_ipo_tcp = a.ipo_tcp;
      st.tool_c = a.tool_f;
      st.base_c = a.base_f;
      q.pop_front();
      if (!blended) {
        mode = Mode::kIdle;
        break;
      }
      continue;
    }
    break;
  }
  if (!output_done && !q.empty() && q.front().started) {
    Block& a = q.front();
    fire_actions(a, false);
    if (q.size() > 1 && q[1].started) fire_actions(q[1], false);
    AxisVector out;
    std::string err;
    if (compute_output(out, err)) {
      axes = out;
    } else {
      error_stop(a, err);
    }
  } else if (!q.empty() && q.front().started) {
    fire_actions(q.front(), false);
  }
  // Late actions of ended blocks (positive delays).
  for (std::size_t i = 0; i < late.size();) {
    if (late[i].time <= tau + 1e-12) {
      MotionEvent& e = events.emplace_back();
      e.kind = MotionEvent::Kind::kAction;
      e.block = late[i].block;
      e.src = late[i].src;
      e.tag = late[i].tag;
      late[i] = late.back();
      late.pop_back();
    } else {
      ++i;
    }
  }
  update_state();
}

void MainRun::Impl::update_state() {
  if (!q.empty() && q.front().started) {
    const Block& a = q.front();
    cur_robroot = a.robroot;
    cur_base = a.base;
    cur_tool = a.tool;
    cur_ipo_tcp = a.ipo_tcp;
    st.tool_c = a.tool_f;
    st.base_c = a.base_f;
    if (st.main_run) {
      st.main_run->module = a.src.module;
      st.main_run->line = a.src.line;
    } else {
      st.main_run = a.src;
    }
  } else {
    st.main_run.reset();
  }
  st.bco = !q.empty() && q.front().started && q.front().bco;
  st.on_path = on_path;
  st.axes = axes;
  st.flange = kin.forward(axes);
  const Eigen::Isometry3d tw = cur_robroot * st.flange * cur_tool;
  st.tcp_world = from_isometry(tw);
  // $POS_ACT: the TCP in $BASE, or with #TCP the external TCP ($BASE) seen from $TOOL.
  const Eigen::Isometry3d pos = cur_base.inverse() * tw;
  st.tcp_base = from_isometry(cur_ipo_tcp ? Eigen::Isometry3d(pos.inverse()) : pos);
  st.status = kin.status_of(axes);
  st.turn = turn_of(axes);
  // Path velocity of the programmed point: the TCP, or with #TCP the external TCP relative to
  // the workpiece.
  const Eigen::Vector3d p = cur_ipo_tcp ? Eigen::Vector3d(pos.inverse().translation())
                                        : Eigen::Vector3d(tw.translation());
  st.path_velocity_m_s = have_last_tcp ? (p - last_tcp).norm() / ipo / 1000.0 : 0.0;
  last_tcp = p;
  have_last_tcp = true;
  st.moving = st.path_velocity_m_s > 0 || (!q.empty() && q.front().started && scale > 0);
  // $POS_BACK/$POS_FOR: the contour when two blocks run, else the executing block's segment.
  // Recomputed only when the segment changes (another block, a contour begins, a new link).
  if (!q.empty() && q.front().started) {
    const Block& a = q.front();
    const bool blend = q.size() > 1 && q[1].started;
    if (a.id != pp_block || blend != pp_blend || links != pp_links) {
      pp_block = a.id;
      pp_blend = blend;
      pp_links = links;
      path_point(blend ? a.exit_axes : a.entry_axes, st.back);
      path_point(blend ? q[1].entry_axes : a.exit_axes, st.fore);
    }
  }
  // $POS_RET: krcell never leaves the path (stops brake on it; an error stop holds the last
  // setpoint), so the position where the path was left is the setpoint itself.
  st.ret.axes = axes;
  st.ret.pos = st.tcp_base;
  st.ret.status = st.status;
  st.ret.turn = st.turn;
}

void MainRun::Impl::path_point(const AxisVector& a, PathPoint& out) const {
  out.axes = a;
  const Eigen::Isometry3d pos = cur_base.inverse() * cur_robroot * kin.forward(a) * cur_tool;
  out.pos = from_isometry(cur_ipo_tcp ? Eigen::Isometry3d(pos.inverse()) : pos);
  out.status = kin.status_of(a);
  out.turn = turn_of(a);
}

// ------------------------------------------------------------------------------------------
// Public interface

MainRun::MainRun(const RobotModel& model, double ipo_cycle_s)
    : impl_(std::make_unique<Impl>(model, ipo_cycle_s)) {
  impl_->update_state();
  impl_->have_last_tcp = false;
  impl_->path_point(impl_->axes, impl_->st.back);
  impl_->path_point(impl_->axes, impl_->st.fore);
}
MainRun::~MainRun() = default;

void MainRun::set_axes(const AxisVector& axes) {
  if (!idle()) return;
  impl_->axes = axes;
  impl_->adv_axes = axes;
  impl_->corr.reset();
  impl_->corr_on = false;
  impl_->have_last_tcp = false;
  impl_->update_state();
  impl_->have_last_tcp = false;
  impl_->path_point(impl_->axes, impl_->st.back);
  impl_->path_point(impl_->axes, impl_->st.fore);
}

PlanResult MainRun::plan(const MotionRequest& request) {
  return impl_->plan(request);
}

bool MainRun::attach(const BlockAction& action) {
  if (impl_->q.empty()) return false;
  Block& b = impl_->q.back();
  b.actions.push_back(action);
  b.fired.push_back(0);
  return true;
}

std::size_t MainRun::pending() const {
  std::size_t n = 0;
  for (const Block& b : impl_->q) n += b.started ? 0 : 1;
  return n;
}

bool MainRun::idle() const {
  return impl_->q.empty();
}

void MainRun::no_successor() {
  if (impl_->q.empty()) return;
  Block& b = impl_->q.back();
  if (b.wants_approx && !b.decided) b.decided = true;  // tick reports it at t_crit
}

bool MainRun::last_wants_approx() const {
  return !impl_->q.empty() && impl_->q.back().wants_approx;
}

const AxisVector& MainRun::advance_axes() const {
  return impl_->adv_axes;
}

bool MainRun::configured() const {
  return impl_->configured;
}

void MainRun::tick(double override_pct, double max_tcp_mm_s) {
  impl_->tick(override_pct, max_tcp_mm_s);
}

const MotionState& MainRun::state() const {
  return impl_->st;
}

const std::vector<MotionEvent>& MainRun::events() const {
  return impl_->events;
}

void MainRun::predict_path_velocity(int cycles, std::vector<double>& out) const {
  out.clear();
  if (cycles <= 0) return;
  // The copy's followers keep pointing at this run's Kinematics: the same model, alive longer.
  if (!scratch_) {
    scratch_ = std::make_unique<Impl>(*impl_);
  } else {
    *scratch_ = *impl_;
  }
  for (int k = 0; k < cycles; ++k) {
    scratch_->tick(impl_->last_ov, impl_->last_max_tcp);
    out.push_back(scratch_->st.path_velocity_m_s);
  }
}

void MainRun::stop() {
  impl_->stop_req = true;
}

void MainRun::brake(bool fast) {
  impl_->stop_req = true;
  impl_->fast_stop = fast;
}

void MainRun::start() {
  impl_->stop_req = false;
  impl_->fast_stop = false;
}

void MainRun::drop_queue() {
  const bool configured = impl_->configured, on_path = impl_->on_path;
  reset();
  impl_->configured = configured;
  impl_->on_path = on_path;
  impl_->stop_req = false;
  impl_->fast_stop = false;
}

bool MainRun::stopped() const {
  return impl_->stop_req;
}

void MainRun::set_correction(const Eigen::Vector3d& techin_mm) {
  impl_->techin_req = techin_mm;
}

Eigen::Vector3d MainRun::correction_mm() const {
  const Impl& m = *impl_;
  return (m.cur_robroot.inverse() * m.cur_base).linear().transpose() * m.corr.offset_mm();
}

void MainRun::reset() {
  Impl& m = *impl_;
  m.corr.reset();  // the robot stays where it is: the correction becomes part of the position
  m.corr_on = false;
  m.q.clear();
  m.late.clear();
  m.scale = 0;
  m.adv_axes = m.axes;
  m.configured = false;
  m.selected = true;  // the actual axes define the configuration for the BCO run
  m.bco_running = false;
  m.on_path = false;
  m.mode = Mode::kIdle;
}

void MainRun::set_bco_reduced(bool reduced) {
  impl_->bco_reduced = reduced;
}

bool MainRun::bco_running() const {
  return impl_->bco_running;
}

}  // namespace krcell::motion
