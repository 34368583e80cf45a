// Conversions between the plain seam structs (snapshot.h) and the generated DDS types.
// Publisher-thread side: the DDS samples are reused, so steady state does not allocate.
#pragma once

#include <string>

#include "commands.h"
#include "krcell.h"
#include "ros2_mirrors.h"
#include "snapshot.h"

namespace krcell::dds {

krcell::msg::Time to_time(std::int64_t wall_ns);
std::int64_t wall_now_ns() noexcept;

void to_msg(const CellSnapshot& s, bool ack_pending, krcell::msg::CellState& m);
void to_msg(const IoSnapshot& s, krcell::msg::IoState& m);
void to_msg(const MessageList& s, krcell::msg::MessageWindow& m);
void to_msg(const PluginHealthList& s, krcell::msg::PluginsState& m);
void to_msg(const Calibration& s, krcell::msg::BaseCalibration& m);
void to_msg(const DatalistChange& s, krcell::msg::DatalistChange& m);
void to_msg(const CellConfig& s, krcell::msg::CellConfig& m);

// ROS 2 mirrors: radians; metres and a unit quaternion for R = Rz(A)*Ry(B)*Rx(C).
void to_joint_state(const CellSnapshot& s, sensor_msgs::msg::dds_::JointState_& m);
void to_tcp_pose(const CellSnapshot& s, geometry_msgs::msg::dds_::PoseStamped_& m);
struct Quaternion {
  double x, y, z, w;
};
Quaternion abc_to_quaternion(double a_deg, double b_deg, double c_deg) noexcept;

std::string_view to_string(krcell::msg::OperatingMode m) noexcept;
std::string_view to_string(krcell::msg::ProgramState s) noexcept;
std::string_view to_string(krcell::msg::ResultCode r) noexcept;

}  // namespace krcell::dds
