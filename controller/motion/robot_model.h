// Robot models: OPW geometry, axis conventions, limits and speeds, loaded from
// configs/robots/*.yaml (reference: docs/motion.md).
#pragma once

#include <array>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace krcell::motion {

constexpr int kAxisCount = 6;

/// Name of the default robot model (configs/robots/kr6-2.yaml).
inline constexpr std::string_view kDefaultRobotModel = "kr6-2";

/// OPW geometry (Brandstoetter et al. 2014, "An analytical solution of the inverse kinematics
/// problem of industrial serial manipulators with an ortho-parallel basis and a spherical
/// wrist"). All values in mm. In the OPW zero position the upper arm and the forearm point
/// straight up; a2 < 0 puts the A4 axis above the A3 axis when the forearm is horizontal.
struct OpwParameters {
  double a1 = 0;  // mm, A1 axis to A2 axis, horizontal
  double a2 = 0;  // mm, A3 axis to the A4 axis line, perpendicular to the forearm
  double b = 0;   // mm, lateral offset of the arm plane
  double c1 = 0;  // mm, $ROBROOT to A2 axis, vertical
  double c2 = 0;  // mm, A2 axis to A3 axis (upper arm)
  double c3 = 0;  // mm, A3 axis to the wrist root point along the forearm
  double c4 = 0;  // mm, wrist root point to the flange
};

/// Machine data of one axis. Angles are KRL axis angles in degrees (as in E6AXIS).
struct AxisData {
  /// OPW joint angle = sign * (KRL axis angle) + offset_deg.
  double offset_deg = 0;
  int sign = 1;                        // +1 or -1
  double soft_min_deg = -180;          // $SOFTN_END
  double soft_max_deg = 180;           // $SOFTP_END
  double max_velocity_deg_s = 0;       // 100 % of $VEL_AXIS
  double max_acceleration_deg_s2 = 0;  // 100 % of $ACC_AXIS
  double apo_dis_ptp_deg = 90;         // $APO_DIS_PTP, 100 % of C_PTP
};

struct RobotModel {
  std::string name;
  std::filesystem::path source;  // file it was loaded from (empty if built in code)
  OpwParameters opw;
  std::array<AxisData, kAxisCount> axes;
  /// Wrist singularity band in degrees around A5 = 0 (manual: +-0.01812 deg).
  double wrist_singularity_deg = 0.01812;
  /// $TECHIN path correction limits (optional YAML `techin: {max_offset: mm, max_rate: mm/s}`):
  /// largest total correction and largest change of the applied correction.
  double techin_max_offset_mm = 50;
  double techin_max_rate_mm_s = 100;
  /// BCO run (manual, "BCO": "executed ... at automatically reduced velocity"; optional YAML
  /// `bco: {max_tcp: mm/s, axis_percent: %}`): the first motion after start-up, a program reset
  /// or a block selection runs with its TCP speed at most bco_max_tcp_mm_s and every axis at
  /// most bco_axis_percent % of its machine-data speed.
  double bco_max_tcp_mm_s = 250;
  double bco_axis_percent = 10;
  /// Axis monitoring of CP motions ($VEL_ACT_MA, $ACC_ACT_MA; optional YAML
  /// `monitoring: {vel_act_ma: %, acc_act_ma: %}`): the main run stops with an error where an
  /// axis setpoint exceeds vel_act_ma % of its machine-data speed or acc_act_ma % of its
  /// machine-data acceleration (where $CP_VEL_TYPE #CONSTANT keeps the speed near a singularity).
  double vel_act_ma_percent = 120;
  double acc_act_ma_percent = 250;
  /// $DIGIN1..6 machine data (manual 5.6; optional YAML `digin:` list of
  /// `{channel: 1..6, first_in: n, bits: 1..32, code: SIGNED|UNSIGNED, strobe: $OUT number,
  /// strobe_level: HIGH|LOW}`): the input range, $DIGINnCODE, $STROBEn and $STROBEnLEV the
  /// controller uses when no I/O plugin serves the channel. bits == 0: not configured.
  struct Digin {
    std::uint32_t first_in = 0;  ///< SIGNAL $DIGINn $IN[first_in] TO $IN[first_in + bits - 1]
    std::uint32_t bits = 0;      ///< 1..32; 0: not configured
    bool is_signed = false;      ///< $DIGINnCODE: #SIGNED (two's complement) or #UNSIGNED
    std::uint32_t strobe = 0;    ///< SIGNAL $STROBEn $OUT[strobe]; 0: no strobe output
    bool strobe_high = true;     ///< $STROBEnLEV: TRUE = high pulse, FALSE = low pulse
  };
  std::array<Digin, 6> digin{};
};

/// A bad model file. what() reads "<file>: <key>: <problem>".
class RobotModelError : public std::runtime_error {
 public:
  RobotModelError(std::filesystem::path file, std::string key, const std::string& problem);
  const std::filesystem::path& file() const { return file_; }
  const std::string& key() const { return key_; }

 private:
  std::filesystem::path file_;
  std::string key_;
};

/// Loads and validates one model file. Throws RobotModelError (file, key) on any problem:
/// missing or unknown keys, wrong types, sign not +-1, soft_min >= soft_max, non-positive
/// speeds, c2/c3 not positive.
RobotModel load_robot_model(const std::filesystem::path& file);

/// Finds the model whose `name` is `name` among the *.yaml files of `dir` (first by file name
/// `<name>.yaml`, then by scanning). Throws RobotModelError if none matches.
RobotModel find_robot_model(const std::filesystem::path& dir, std::string_view name);

/// Names of all loadable models in `dir`, sorted. Files that fail to load throw.
std::vector<std::string> list_robot_models(const std::filesystem::path& dir);

/// Validates a model built in code; throws RobotModelError with file = model.source.
void validate_robot_model(const RobotModel& model);

}  // namespace krcell::motion
