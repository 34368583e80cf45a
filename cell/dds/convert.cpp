#include "convert.h"

#include <chrono>
#include <cmath>
#include <numbers>

namespace krcell::dds {

namespace m = krcell::msg;

std::string_view to_string(Mode v) noexcept {
  switch (v) {
    case Mode::T1:
      return "T1";
    case Mode::T2:
      return "T2";
    case Mode::AUT:
      return "AUT";
    case Mode::EX:
      return "EX";
  }
  return "?";
}

std::string_view to_string(ProgramState v) noexcept {
  switch (v) {
    case ProgramState::None:
      return "none";
    case ProgramState::Selected:
      return "selected";
    case ProgramState::Running:
      return "running";
    case ProgramState::Stopped:
      return "stopped";
    case ProgramState::Ended:
      return "ended";
    case ProgramState::Error:
      return "error";
  }
  return "?";
}

std::string_view to_string(CommandKind k) noexcept {
  static constexpr std::string_view names[] = {
      "select_program", "start",         "stop",           "reset",
      "cancel",         "set_override",  "acknowledge",    "block_selection",
      "write_variable", "set_sim_input", "calibrate_base", "hotedit",
      "hotedit_undo",   "hotedit_save",  "dialog_answer"};
  const auto i = static_cast<std::size_t>(k);
  return i < std::size(names) ? names[i] : "?";
}

std::string_view to_string(Result r) noexcept {
  static constexpr std::string_view names[] = {"ok",
                                               "invalid_argument",
                                               "unknown_command",
                                               "refused_mode",
                                               "refused_ack_pending",
                                               "refused_state",
                                               "not_supported",
                                               "busy",
                                               "failed"};
  const auto i = static_cast<std::size_t>(r);
  return i < std::size(names) ? names[i] : "?";
}

std::string_view to_string(m::OperatingMode v) noexcept {
  return static_cast<std::uint32_t>(v) <= 3 ? to_string(static_cast<Mode>(v)) : "?";
}
std::string_view to_string(m::ProgramState v) noexcept {
  return static_cast<std::uint32_t>(v) <= 5 ? to_string(static_cast<ProgramState>(v)) : "?";
}
std::string_view to_string(m::ResultCode v) noexcept {
  return to_string(static_cast<Result>(v));
}

std::int64_t wall_now_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

m::Time to_time(std::int64_t ns) {
  m::Time t;
  t.sec(static_cast<std::int32_t>(ns / 1000000000));
  t.nanosec(static_cast<std::uint32_t>(ns % 1000000000));
  return t;
}

namespace {

void frame(const Frame& f, m::Frame& o) {
  o.x(f.x);
  o.y(f.y);
  o.z(f.z);
  o.a(f.a);
  o.b(f.b);
  o.c(f.c);
}

template <std::size_t N>
void str(const FixedString<N>& s, std::string& o) {
  o.assign(s.view());
}

}  // namespace

void to_msg(const CellSnapshot& s, bool ack_pending, m::CellState& o) {
  o.seq(s.seq);
  o.robot_time_s(s.robot_time_s);
  o.stamp(to_time(s.wall_ns));
  for (std::size_t i = 0; i < 6; ++i) o.axes()[i] = s.axes_deg[i];
  frame(s.tcp_world, o.tcp_world());
  frame(s.tcp_base, o.tcp_base());
  o.path_velocity_m_s(s.path_velocity_m_s);
  o.override_percent(s.override_percent);
  o.mode(static_cast<m::OperatingMode>(s.mode));
  o.program_state(static_cast<m::ProgramState>(s.program_state));
  str(s.program, o.program());
  str(s.main_run.module, o.main_run().module_name());
  o.main_run().line(s.main_run.line);
  str(s.advance_run.module, o.advance_run().module_name());
  o.advance_run().line(s.advance_run.line);
  const std::size_t depth = std::min<std::size_t>(s.call_depth, s.call_stack.size());
  o.call_stack().resize(depth);
  for (std::size_t i = 0; i < depth; ++i) {
    str(s.call_stack[i].routine, o.call_stack()[i].routine());
    str(s.call_stack[i].module, o.call_stack()[i].module_name());
    o.call_stack()[i].line(s.call_stack[i].line);
  }
  o.tool_number(s.tool_number);
  frame(s.tool, o.tool());
  o.base_number(s.base_number);
  frame(s.base, o.base());
  o.ack_pending(ack_pending);
}

void to_msg(const IoSnapshot& s, m::IoState& o) {
  o.input_count(s.input_count);
  o.output_count(s.output_count);
  const auto words = [](std::uint32_t bits) {
    return std::min<std::size_t>((bits + 63) / 64, IoSnapshot::kWords);
  };
  o.inputs().assign(s.inputs.begin(), s.inputs.begin() + words(s.input_count));
  o.outputs().assign(s.outputs.begin(), s.outputs.begin() + words(s.output_count));
  o.analog_inputs().assign(s.analog_in.begin(),
                           s.analog_in.begin() + std::min<std::size_t>(s.analog_in_count, 32));
  o.analog_outputs().assign(s.analog_out.begin(),
                            s.analog_out.begin() + std::min<std::size_t>(s.analog_out_count, 32));
  const std::size_t n = std::min<std::size_t>(s.range_count, s.ranges.size());
  o.validity().resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto& r = o.validity()[i];
    r.kind(static_cast<m::IoKind>(s.ranges[i].kind));
    r.first(s.ranges[i].first);
    r.last(s.ranges[i].last);
    r.valid(s.ranges[i].valid);
    str(s.ranges[i].owner, r.owner());
  }
}

void to_msg(const MessageList& s, m::MessageWindow& o) {
  const std::size_t n = std::min<std::size_t>(s.count, s.entries.size());
  o.messages().resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const MessageEntry& e = s.entries[i];
    auto& r = o.messages()[i];
    r.id(e.id);
    r.number(e.number);
    str(e.source, r.source());
    r.stamp(to_time(e.wall_ns));
    str(e.text, r.text());
    r.kind(static_cast<m::MessageKind>(e.kind));
    r.acknowledged(e.acknowledged);
    r.softkeys().resize(e.softkey_count);
    for (std::size_t k = 0; k < e.softkey_count && k < e.softkeys.size(); ++k)
      str(e.softkeys[k], r.softkeys()[k]);
  }
}

void to_msg(const PluginHealthList& s, m::PluginsState& o) {
  const std::size_t n = std::min<std::size_t>(s.plugin_count, s.plugins.size());
  o.plugins().resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const PluginHealth& p = s.plugins[i];
    auto& r = o.plugins()[i];
    str(p.name, r.name());
    str(p.kind, r.kind());
    str(p.state, r.state());
    r.error_count(p.error_count);
    r.timeout_count(p.timeout_count);
    str(p.last_error, r.last_error());
    r.devices().clear();
  }
  const std::size_t nd = std::min<std::size_t>(s.device_count, s.devices.size());
  for (std::size_t i = 0; i < nd; ++i) {
    const DeviceHealth& d = s.devices[i];
    if (d.plugin_index >= n) continue;
    m::DeviceHealth r;
    str(d.name, r.name());
    r.node_id(d.node_id);
    str(d.state, r.state());
    r.error_count(d.error_count);
    str(d.last_error, r.last_error());
    o.plugins()[d.plugin_index].devices().push_back(std::move(r));
  }
}

void to_msg(const Calibration& s, m::BaseCalibration& o) {
  o.base_number(s.base_number);
  frame(s.frame, o.base_in_world());
  o.residual_mm(s.residual_mm);
  o.residual_deg(s.residual_deg);
  o.rms_px(s.rms_px);
  o.stamp(to_time(s.wall_ns != 0 ? s.wall_ns : wall_now_ns()));
  str(s.image_path, o.image_path());
}

void to_msg(const DatalistChange& s, m::DatalistChange& o) {
  o.seq(s.seq);
  o.robot_time_s(s.robot_time_s);
  str(s.module, o.module_name());
  str(s.variable, o.variable());
  str(s.value, o.value());
}

void to_msg(const CellConfig& s, m::CellConfig& o) {
  o.robot_model(s.robot_model);
  auto& p = o.opw();
  p.a1(s.a1);
  p.a2(s.a2);
  p.b(s.b);
  p.c1(s.c1);
  p.c2(s.c2);
  p.c3(s.c3);
  p.c4(s.c4);
  for (std::size_t i = 0; i < 6; ++i) {
    p.offsets()[i] = s.offsets_deg[i];
    p.signs()[i] = s.signs[i];
    o.axis_limits()[i].min_deg(s.limits[i].min_deg);
    o.axis_limits()[i].max_deg(s.limits[i].max_deg);
    o.axis_limits()[i].max_speed_deg_s(s.limits[i].max_speed_deg_s);
  }
  auto frames = [](const std::vector<NumberedFrame>& in, std::vector<m::NumberedFrame>& out) {
    out.resize(in.size());
    for (std::size_t i = 0; i < in.size(); ++i) {
      out[i].number(in[i].number);
      out[i].name(in[i].name);
      frame(in[i].frame, out[i].value());
    }
  };
  frames(s.tools, o.tools());
  frames(s.bases, o.bases());
  o.ipo_period_us(s.ipo_period_us);
  o.io_size(s.io_size);
#ifdef KRCELL_VERSION
  o.version(KRCELL_VERSION);
#endif
}

Quaternion abc_to_quaternion(double a_deg, double b_deg, double c_deg) noexcept {
  constexpr double k = std::numbers::pi / 360.0;  // half angle in rad per degree
  const double cy = std::cos(a_deg * k), sy = std::sin(a_deg * k);
  const double cp = std::cos(b_deg * k), sp = std::sin(b_deg * k);
  const double cr = std::cos(c_deg * k), sr = std::sin(c_deg * k);
  return {sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy,
          cr * cp * cy + sr * sp * sy};
}

void to_joint_state(const CellSnapshot& s, sensor_msgs::msg::dds_::JointState_& o) {
  const m::Time t = to_time(s.wall_ns);
  o.header().stamp().sec(t.sec());
  o.header().stamp().nanosec(t.nanosec());
  if (o.name().size() != 6) o.name() = {"A1", "A2", "A3", "A4", "A5", "A6"};
  o.position().resize(6);
  for (std::size_t i = 0; i < 6; ++i) o.position()[i] = s.axes_deg[i] * std::numbers::pi / 180.0;
}

void to_tcp_pose(const CellSnapshot& s, geometry_msgs::msg::dds_::PoseStamped_& o) {
  const m::Time t = to_time(s.wall_ns);
  o.header().stamp().sec(t.sec());
  o.header().stamp().nanosec(t.nanosec());
  if (o.header().frame_id().empty()) o.header().frame_id("world");
  o.pose().position().x(s.tcp_world.x / 1000.0);
  o.pose().position().y(s.tcp_world.y / 1000.0);
  o.pose().position().z(s.tcp_world.z / 1000.0);
  const Quaternion q = abc_to_quaternion(s.tcp_world.a, s.tcp_world.b, s.tcp_world.c);
  o.pose().orientation().x(q.x);
  o.pose().orientation().y(q.y);
  o.pose().orientation().z(q.z);
  o.pose().orientation().w(q.w);
}

}  // namespace krcell::dds
