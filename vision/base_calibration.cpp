#include "vision/base_calibration.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "vision/json.h"
#include "vision/pose.h"

namespace krcell::vision {
namespace {

struct Obs {
  int view;
  const TagDetection* det;
  const BoardTag* tag;
  std::array<Eigen::Vector2d, 4> normalised;
};

// Per-tag RMS (focal-scaled normalised units, ~px) of an observation for a board pose.
double obs_rms(const Obs& o, const Eigen::Isometry3d& T_cam_world, const Eigen::Isometry3d& T_wb,
               double f) {
  const auto c = tag_corners(o.tag->size_mm);
  double ss = 0;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d p = T_cam_world * (T_wb * (o.tag->T_board_tag * c[k]));
    if (p.z() <= 0) return std::numeric_limits<double>::infinity();
    const Eigen::Vector2d e(p.x() / p.z() - o.normalised[k].x(),
                            p.y() / p.z() - o.normalised[k].y());
    ss += f * f * e.squaredNorm();
  }
  return std::sqrt(ss / 4);
}

// Per-tag RMS in real (distorted) pixels.
double obs_rms_px(const CameraModel& cam, const Obs& o, const Eigen::Isometry3d& T_cam_world,
                  const Eigen::Isometry3d& T_wb) {
  return tag_reprojection_rms(cam, *o.det, o.tag->size_mm, T_cam_world * T_wb * o.tag->T_board_tag);
}

}  // namespace

BaseCalibrationResult calibrate_base(const CameraModel& camera, const Board& board,
                                     const std::vector<CalibrationView>& views,
                                     const QualityLimits& limits) {
  BaseCalibrationResult res;
  res.views = static_cast<int>(views.size());
  const double f = camera.mean_focal();
  std::vector<Eigen::Isometry3d> T_cw;
  for (const auto& v : views) T_cw.push_back(v.T_world_cam.inverse());

  // Gather observations of board tags; note the rest.
  std::vector<Obs> obs;
  int detected = 0;
  for (size_t vi = 0; vi < views.size(); ++vi) {
    int last_id = -1;
    for (const auto& d : views[vi].detections) {
      ++detected;
      TagResidual tr;
      tr.view = static_cast<int>(vi);
      tr.id = d.id;
      tr.rms_px = std::numeric_limits<double>::quiet_NaN();
      const BoardTag* bt = board.find(d.id);
      if (!bt) {
        ++res.tags_ignored;
        tr.reason = "id not on the board";
        res.tags.push_back(tr);
        continue;
      }
      if (d.id == last_id) {
        tr.reason = "id detected twice in one image";
        res.tags.push_back(tr);
        ++res.tags_rejected;
        continue;
      }
      last_id = d.id;
      Obs o{static_cast<int>(vi), &d, bt, {}};
      std::vector<cv::Point2d> px(d.corners.begin(), d.corners.end());
      const auto n = camera.undistort(px);
      for (int k = 0; k < 4; ++k) o.normalised[k] = {n[k].x, n[k].y};
      obs.push_back(o);
    }
  }
  if (detected == 0) {
    res.error = VisionErrc::kNoTags;
    res.reason = "no tags of family " + board.family + " detected in any image";
    return res;
  }
  if (obs.empty()) {
    res.error = VisionErrc::kNoBoardTags;
    res.reason = "tags detected, but none of the board's ids";
    return res;
  }

  // Hypotheses: both IPPE solutions of every observation.
  struct Hyp {
    Eigen::Isometry3d T_wb;
    double ambiguity;
  };
  std::vector<Hyp> hyps;
  for (const auto& o : obs) {
    const TagPose tp = estimate_tag_pose(camera, *o.det, o.tag->size_mm);
    if (!tp.valid) continue;
    const Eigen::Isometry3d inv_bt = o.tag->T_board_tag.inverse();
    hyps.push_back({views[o.view].T_world_cam * tp.T_cam_tag * inv_bt, tp.ambiguity()});
    hyps.push_back({views[o.view].T_world_cam * tp.T_cam_tag_alt * inv_bt, tp.ambiguity()});
  }
  if (hyps.empty()) {
    res.error = VisionErrc::kPoseFailed;
    res.reason = "no tag gave a valid pose (degenerate corners)";
    return res;
  }
  int best = -1, best_count = -1;
  double best_cost = std::numeric_limits<double>::infinity();
  for (size_t h = 0; h < hyps.size(); ++h) {
    int count = 0;
    double cost = 0;
    for (const auto& o : obs) {
      const double r = obs_rms(o, T_cw[o.view], hyps[h].T_wb, f);
      if (r < limits.hypothesis_px) {
        ++count;
        cost += r * r;
      }
    }
    if (count > best_count || (count == best_count && cost < best_cost)) {
      best = static_cast<int>(h);
      best_count = count;
      best_cost = cost;
    }
  }
  Eigen::Isometry3d T = hyps[best].T_wb;
  std::vector<bool> inlier(obs.size());
  for (size_t i = 0; i < obs.size(); ++i) {
    inlier[i] = obs_rms(obs[i], T_cw[obs[i].view], T, f) < limits.hypothesis_px;
  }
  PoseFit fit;
  for (int round = 0; round < 6; ++round) {
    std::vector<PointObservation> pts;
    for (size_t i = 0; i < obs.size(); ++i) {
      if (!inlier[i]) continue;
      const auto c = tag_corners(obs[i].tag->size_mm);
      for (int k = 0; k < 4; ++k) {
        pts.push_back({obs[i].view, obs[i].tag->T_board_tag * c[k], obs[i].normalised[k]});
      }
    }
    if (pts.empty()) break;
    fit = refine_object_pose(T_cw, pts, T, f);
    T = fit.T_world_object;
    std::vector<bool> next(obs.size());
    for (size_t i = 0; i < obs.size(); ++i) {
      next[i] = obs_rms(obs[i], T_cw[obs[i].view], T, f) < limits.outlier_px;
    }
    if (next == inlier) break;
    if (std::none_of(next.begin(), next.end(), [](bool b) { return b; })) break;
    inlier = next;
  }

  res.solved = fit.converged;
  res.T_world_base = T;
  res.frame = motion::from_isometry(T);
  // Final residuals in real pixels.
  double ss = 0;
  int npts = 0;
  for (size_t i = 0; i < obs.size(); ++i) {
    TagResidual tr;
    tr.view = obs[i].view;
    tr.id = obs[i].det->id;
    tr.rms_px = obs_rms_px(camera, obs[i], T_cw[obs[i].view], T);
    tr.used = inlier[i];
    if (tr.used) {
      ++res.tags_used;
      ss += 4 * tr.rms_px * tr.rms_px;
      npts += 4;
      res.max_tag_rms_px = std::max(res.max_tag_rms_px, tr.rms_px);
    } else {
      ++res.tags_rejected;
      std::ostringstream s;
      s.precision(3);
      s << "outlier: residual " << tr.rms_px << " px > " << limits.outlier_px << " px";
      tr.reason = s.str();
    }
    res.tags.push_back(tr);
  }
  std::sort(res.tags.begin(), res.tags.end(), [](const TagResidual& a, const TagResidual& b) {
    return a.view != b.view ? a.view < b.view : a.id < b.id;
  });
  res.rms_px = npts ? std::sqrt(ss / npts) : std::numeric_limits<double>::infinity();
  // Covariance was scaled by the residual variance; apply the corner-noise floor.
  {
    const int dof = std::max(2 * npts - 6, 1);
    const double s2 = npts ? fit.rms_px * fit.rms_px * (2.0 * npts) / dof : 0.0;
    const double floor2 = limits.min_corner_sigma_px * limits.min_corner_sigma_px;
    if (s2 > 0 && s2 < floor2) fit.covariance *= floor2 / s2;
  }
  const Eigen::Matrix3d Ct = T.linear() * fit.covariance.block<3, 3>(3, 3) * T.linear().transpose();
  const Eigen::Matrix3d Cr = fit.covariance.block<3, 3>(0, 0);
  const double r2d = 180.0 / M_PI;
  for (int k = 0; k < 3; ++k) {
    res.sigma_position_mm[k] = std::sqrt(std::max(Ct(k, k), 0.0));
    res.sigma_rotation_deg[k] = std::sqrt(std::max(Cr(k, k), 0.0)) * r2d;
  }
  res.sigma_position_norm_mm = std::sqrt(std::max(Ct.trace(), 0.0));
  res.sigma_rotation_norm_deg = std::sqrt(std::max(Cr.trace(), 0.0)) * r2d;
  if (res.tags_used == 1) res.ambiguity = hyps[best].ambiguity;

  // Decision.
  std::vector<std::string> why;
  auto fmt = [](const char* what, double v, const char* op, double lim, const char* unit) {
    std::ostringstream s;
    s.precision(4);
    s << what << " " << v << " " << unit << " " << op << " limit " << lim << " " << unit;
    return s.str();
  };
  if (!fit.converged) why.push_back("pose refinement did not converge");
  if (res.tags_used < limits.min_tags) {
    why.push_back("only " + std::to_string(res.tags_used) + " tag(s) used, need " +
                  std::to_string(limits.min_tags));
  }
  if (limits.max_rejected >= 0 && res.tags_rejected > limits.max_rejected) {
    why.push_back(std::to_string(res.tags_rejected) + " tag(s) rejected, allowed " +
                  std::to_string(limits.max_rejected));
  }
  if (limits.require_majority && res.tags_used > 0 && res.tags_rejected >= res.tags_used) {
    why.push_back("no majority consensus: " + std::to_string(res.tags_used) + " tag(s) used, " +
                  std::to_string(res.tags_rejected) +
                  " rejected (wrong tag size or board layout?)");
  }
  if (!(res.rms_px <= limits.max_rms_px)) {
    why.push_back(fmt("RMS reprojection error", res.rms_px, ">", limits.max_rms_px, "px"));
  }
  if (!(res.sigma_position_norm_mm <= limits.max_position_sigma_mm)) {
    why.push_back(fmt("position uncertainty", res.sigma_position_norm_mm, ">",
                      limits.max_position_sigma_mm, "mm"));
  }
  if (!(res.sigma_rotation_norm_deg <= limits.max_rotation_sigma_deg)) {
    why.push_back(fmt("rotation uncertainty", res.sigma_rotation_norm_deg, ">",
                      limits.max_rotation_sigma_deg, "deg"));
  }
  if (res.tags_used == 1 && res.ambiguity > limits.max_ambiguity) {
    why.push_back(fmt("single-tag pose ambiguity", res.ambiguity, ">", limits.max_ambiguity, ""));
  }
  res.accepted = why.empty();
  if (res.accepted) {
    res.reason = "accepted: " + std::to_string(res.tags_used) + " tag observation(s) in " +
                 std::to_string(res.views) + " view(s) within limits";
  } else {
    res.error = res.tags_used == 0 ? VisionErrc::kNoBoardTags : VisionErrc::kCalibrationRejected;
    res.reason = "rejected: ";
    for (size_t i = 0; i < why.size(); ++i) res.reason += (i ? "; " : "") + why[i];
  }
  return res;
}

std::string base_result_to_json(const BaseCalibrationResult& r, int base_index,
                                const std::function<void(system::JsonWriter&)>& extra) {
  JsonWriter j;
  j.begin_object();
  if (base_index > 0) j.field("base", base_index);
  j.field("solved", r.solved).field("accepted", r.accepted).field("reason", r.reason);
  if (!r.accepted) j.field("error", static_cast<int>(r.error));
  j.key("frame").begin_object();
  j.field("x", r.frame.x).field("y", r.frame.y).field("z", r.frame.z);
  j.field("a", r.frame.a).field("b", r.frame.b).field("c", r.frame.c);
  j.end_object();
  char krl[160];
  std::snprintf(krl, sizeof krl, "{X %.3f,Y %.3f,Z %.3f,A %.4f,B %.4f,C %.4f}", r.frame.x,
                r.frame.y, r.frame.z, r.frame.a, r.frame.b, r.frame.c);
  j.field("krl", std::string(krl));
  j.key("quality").begin_object();
  j.field("rms_px", r.rms_px).field("max_tag_rms_px", r.max_tag_rms_px);
  j.key("sigma_position_mm")
      .numbers({r.sigma_position_mm.x(), r.sigma_position_mm.y(), r.sigma_position_mm.z()});
  j.field("sigma_position_norm_mm", r.sigma_position_norm_mm);
  j.key("sigma_rotation_deg")
      .numbers({r.sigma_rotation_deg.x(), r.sigma_rotation_deg.y(), r.sigma_rotation_deg.z()});
  j.field("sigma_rotation_norm_deg", r.sigma_rotation_norm_deg);
  if (r.tags_used == 1) j.field("ambiguity", r.ambiguity);
  j.field("views", r.views).field("tags_used", r.tags_used);
  j.field("tags_rejected", r.tags_rejected).field("tags_ignored", r.tags_ignored);
  j.end_object();
  j.key("tags").begin_array();
  for (const auto& t : r.tags) {
    j.begin_object();
    j.field("view", t.view).field("id", t.id).field("rms_px", t.rms_px).field("used", t.used);
    if (!t.reason.empty()) j.field("reason", t.reason);
    j.end_object();
  }
  j.end_array();
  if (extra) extra(j);
  j.end_object();
  return j.str();
}

}  // namespace krcell::vision
