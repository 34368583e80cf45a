// The geometry of the editor tools: mirror in the X-Z plane of $ROBROOT, shifts in BASE, TCP,
// WORLD and axis coordinates, 2-point and 6-point reference shifts, TCP and base adjust, and the
// Status/Turn bookkeeping that keeps a moved point on a consistent axis configuration.
// Units: mm and degrees (KRL) at every function here.
#pragma once

#include <optional>

#include <Eigen/Geometry>

#include "motion/frame.h"
#include "motion/kinematics.h"

namespace krcell::edit {

using motion::AxisVector;
using motion::Frame;

/// A Cartesian motion point: frame and the optional Status and Turn of a POS/E6POS.
struct CartPoint {
  Frame frame;
  std::optional<int> s, t;
};

/// Reflection in the X-Z plane (y -> -y) of a pose, as a proper rigid transform: M * T * M with
/// M = diag(1, -1, 1). For KRL values it is {X, -Y, Z, -A, B, -C} (mirror_frame).
Eigen::Isometry3d reflect_xz(const Eigen::Isometry3d& t);
Frame mirror_frame(const Frame& f);

/// Axis angles of the mirrored configuration: the OPW joint angles of A1, A4 and A6 change sign
/// (the others stay). With offset 0 (all shipped KUKA models) that is A1, A4, A6 negated:
/// KRL A' = -A - 2*offset/sign. Exact for arms without lateral offset (OPW b = 0).
AxisVector mirror_axes(const motion::RobotModel& model, const AxisVector& a);

/// The frame of three taught points: origin p0, X axis towards p1, X-Y plane through p2
/// (the 3-point base method). nullopt if the points are (nearly) coincident or collinear.
std::optional<Eigen::Isometry3d> base_from_points(const Eigen::Vector3d& p0,
                                                  const Eigen::Vector3d& p1,
                                                  const Eigen::Vector3d& p2);

/// Tts: the tool-based moving frame of HotEdit (manual 10.6.2.1; edit/hotedit_online.h); only
/// online corrections take it (shift_frame leaves the point unchanged).
enum class ShiftSystem { Base, Tcp, World, Joint, Tts };

/// The TTS frame (manual 10.6.2.1) in the coordinates of the points: X along the path tangent,
/// Y perpendicular to the plane of the tangent and the tool direction (Y = tool x tangent),
/// Z = X x Y (the tool direction's part perpendicular to the path). nullopt when the tool
/// direction is (nearly) parallel to the tangent or the tangent is zero.
std::optional<Eigen::Matrix3d> tts_frame(const Eigen::Vector3d& tangent,
                                         const Eigen::Vector3d& tool_direction);

/// Unit tangent of the circle through s, a, e at the point `at` (one of them), in the direction
/// of travel s -> a -> e; nullopt for a degenerate circle.
std::optional<Eigen::Vector3d> circle_tangent(const Eigen::Vector3d& s, const Eigen::Vector3d& a,
                                              const Eigen::Vector3d& e, const Eigen::Vector3d& at);

/// Cartesian shift of a point given in $BASE:
///   Base:  P' = O * P   (offset and rotation relative to the base, about its origin)
///   World: P' = B^-1 * O * B * P (B = the base in WORLD)
///   Tcp:   P' = P * O   (in the point's own tool frame; X of the offset ignored, manual 10.5.2)
Frame shift_frame(const Frame& p, ShiftSystem sys, const Frame& offset, const Frame& base_in_world);

/// 2-point shift from two reference points (manual 10.7.2, offset vector X, Y, C): the plane
/// motion that takes r1 to r2: translation by (r2 - r1) in X and Y and rotation about the
/// vertical by the difference of the points' A angles, about r1. Z is not changed.
Frame two_point_offset(const Frame& r1, const Frame& r2);

/// TCP adjust: the same flange pose with a new tool: P' = P * T_old^-1 * T_new.
Frame adjust_tool(const Frame& p, const Frame& old_tool, const Frame& new_tool);
/// Base adjust: the same pose in WORLD with a new base: P' = B_new^-1 * B_old * P.
Frame adjust_base(const Frame& p, const Frame& old_base, const Frame& new_base);

/// The flange in $ROBROOT for a TCP point in $BASE ($ROBROOT = WORLD).
Eigen::Isometry3d flange_of(const Frame& p, const Frame& tool, const Frame& base);
/// The TCP point in $BASE of a flange pose.
Frame point_of_flange(const Eigen::Isometry3d& flange, const Frame& tool, const Frame& base);

/// Turn of an axis vector, keeping the bit of `previous` for axes within 1e-6 deg of 0 (there the
/// sign is numerical noise of the inverse kinematics, and both values reach the same pose).
int turn_keeping_zeros(const AxisVector& axes_deg, int previous);

/// Axis angles of a point with its Status and Turn; nullopt if out of reach for them.
std::optional<AxisVector> axes_of(const motion::Kinematics& k, const CartPoint& p,
                                  const Frame& tool, const Frame& base);

}  // namespace krcell::edit
