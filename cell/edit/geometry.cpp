#include "edit/geometry.h"

#include <cmath>

namespace krcell::edit {

using motion::compose;
using motion::from_isometry;
using motion::inverse;
using motion::to_isometry;

Eigen::Isometry3d reflect_xz(const Eigen::Isometry3d& t) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(1, 1) = -1;
  Eigen::Isometry3d r;
  r.matrix() = m * t.matrix() * m;
  return r;
}

Frame mirror_frame(const Frame& f) {
  return Frame{f.x, -f.y, f.z, -f.a, f.b, -f.c};
}

AxisVector mirror_axes(const motion::RobotModel& model, const AxisVector& a) {
  AxisVector out = a;
  for (int i : {0, 3, 5}) {
    const motion::AxisData& ad = model.axes[i];
    out[i] = -a[i] - 2.0 * ad.offset_deg / ad.sign;
    if (out[i] == 0.0) out[i] = 0.0;  // no negative zero
  }
  return out;
}

std::optional<Eigen::Isometry3d> base_from_points(const Eigen::Vector3d& p0,
                                                  const Eigen::Vector3d& p1,
                                                  const Eigen::Vector3d& p2) {
  const Eigen::Vector3d dx = p1 - p0;
  if (dx.norm() < 1e-3) return std::nullopt;
  const Eigen::Vector3d x = dx.normalized();
  const Eigen::Vector3d zc = x.cross(p2 - p0);
  if (zc.norm() < 1e-3 * std::max(1.0, (p2 - p0).norm())) return std::nullopt;
  const Eigen::Vector3d z = zc.normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = x;
  t.linear().col(1) = y;
  t.linear().col(2) = z;
  t.translation() = p0;
  return t;
}

Frame shift_frame(const Frame& p, ShiftSystem sys, const Frame& offset, const Frame& base) {
  switch (sys) {
    case ShiftSystem::Base:
      return compose(offset, p);
    case ShiftSystem::World:
      return compose(compose(inverse(base), compose(offset, base)), p);
    case ShiftSystem::Tcp: {
      Frame o = offset;
      o.x = 0;
      return compose(p, o);
    }
    case ShiftSystem::Joint:
    case ShiftSystem::Tts:
      break;
  }
  return p;
}

std::optional<Eigen::Matrix3d> tts_frame(const Eigen::Vector3d& tangent,
                                         const Eigen::Vector3d& tool_direction) {
  if (tangent.norm() < 1e-9 || tool_direction.norm() < 1e-9) return std::nullopt;
  const Eigen::Vector3d x = tangent.normalized();
  const Eigen::Vector3d y_raw = tool_direction.normalized().cross(x);
  if (y_raw.norm() < 1e-6) return std::nullopt;  // tool direction parallel to the path
  const Eigen::Vector3d y = y_raw.normalized();
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = x.cross(y);
  return r;
}

std::optional<Eigen::Vector3d> circle_tangent(const Eigen::Vector3d& s, const Eigen::Vector3d& a,
                                              const Eigen::Vector3d& e, const Eigen::Vector3d& at) {
  const Eigen::Vector3d u = a - s, v = e - s;
  const Eigen::Vector3d n = u.cross(v);
  if (n.norm() < 1e-9 * std::max(1.0, u.norm() * v.norm())) return std::nullopt;
  // Centre of the circumcircle.
  const Eigen::Vector3d c =
      s + (u.squaredNorm() * v.cross(n) + v.squaredNorm() * n.cross(u)) / (2 * n.squaredNorm());
  // With n = (a - s) x (e - s) the travel s -> a -> e turns positively about n.
  const Eigen::Vector3d t = n.normalized().cross(at - c);
  if (t.norm() < 1e-9) return std::nullopt;
  return t.normalized();
}

Frame two_point_offset(const Frame& r1, const Frame& r2) {
  const Frame to{r2.x, r2.y, 0, r2.a - r1.a, 0, 0};
  const Frame from{-r1.x, -r1.y, 0, 0, 0, 0};
  return compose(to, from);
}

Frame adjust_tool(const Frame& p, const Frame& old_tool, const Frame& new_tool) {
  return compose(compose(p, inverse(old_tool)), new_tool);
}

Frame adjust_base(const Frame& p, const Frame& old_base, const Frame& new_base) {
  return compose(compose(inverse(new_base), old_base), p);
}

Eigen::Isometry3d flange_of(const Frame& p, const Frame& tool, const Frame& base) {
  return motion::flange_in_robroot(Eigen::Isometry3d::Identity(), to_isometry(base), to_isometry(p),
                                   to_isometry(tool));
}

Frame point_of_flange(const Eigen::Isometry3d& flange, const Frame& tool, const Frame& base) {
  return from_isometry(motion::tcp_in_base(Eigen::Isometry3d::Identity(), to_isometry(base), flange,
                                           to_isometry(tool)));
}

int turn_keeping_zeros(const AxisVector& a, int previous) {
  int t = 0;
  for (int i = 0; i < motion::kAxisCount; ++i) {
    const bool neg = std::fabs(a[i]) <= 1e-6 ? ((previous >> i) & 1) != 0 : a[i] < 0;
    if (neg) t |= 1 << i;
  }
  return t | (previous & ~0x3F);
}

std::optional<AxisVector> axes_of(const motion::Kinematics& k, const CartPoint& p,
                                  const Frame& tool, const Frame& base) {
  if (!p.s || !p.t) return std::nullopt;
  const motion::IkResult r = k.solve(flange_of(p.frame, tool, base), *p.s, *p.t);
  if (r.status != motion::IkStatus::kOk) return std::nullopt;
  return r.axes;
}

}  // namespace krcell::edit
