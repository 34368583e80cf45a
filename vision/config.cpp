#include "vision/config.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "vision/error.h"

namespace krcell::vision {
namespace {

[[noreturn]] void fail(const YAML::Node& n, const std::string& file, const std::string& msg) {
  const auto m = n.Mark();
  throw VisionError(VisionErrc::kConfigInvalid, file, m.line + 1, m.column + 1, msg);
}

template <typename T>
void get(const YAML::Node& parent, const char* key, const std::string& file, T& out) {
  const YAML::Node n = parent[key];
  if (!n) return;
  try {
    out = n.as<T>();
  } catch (const YAML::Exception&) {
    fail(n, file, std::string("'") + key + "' has the wrong type");
  }
}

void check_keys(const YAML::Node& node, const std::string& file,
                std::initializer_list<const char*> keys) {
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string k = it->first.as<std::string>();
    bool ok = false;
    for (const char* a : keys) ok = ok || k == a;
    if (!ok) fail(it->first, file, "unknown key '" + k + "'");
  }
}

}  // namespace

DetectorConfig detector_from_yaml(const YAML::Node& node, const std::string& file) {
  DetectorConfig d;
  if (!node) return d;
  if (!node.IsMap()) fail(node, file, "detector must be a map");
  check_keys(node, file,
             {"family", "decimate", "sigma", "threads", "refine_edges", "decode_sharpening",
              "max_hamming", "min_decision_margin"});
  get(node, "family", file, d.family);
  get(node, "decimate", file, d.decimate);
  get(node, "sigma", file, d.sigma);
  get(node, "threads", file, d.threads);
  get(node, "refine_edges", file, d.refine_edges);
  get(node, "decode_sharpening", file, d.decode_sharpening);
  get(node, "max_hamming", file, d.max_hamming);
  get(node, "min_decision_margin", file, d.min_decision_margin);
  if (!(d.decimate >= 1) || !(d.sigma >= 0) || d.threads < 1) {
    fail(node, file, "detector: decimate >= 1, sigma >= 0, threads >= 1 required");
  }
  return d;
}

QualityLimits limits_from_yaml(const YAML::Node& node, const std::string& file) {
  QualityLimits l;
  if (!node) return l;
  if (!node.IsMap()) fail(node, file, "limits must be a map");
  check_keys(node, file,
             {"max_rms_px", "outlier_px", "hypothesis_px", "min_tags", "max_position_sigma_mm",
              "max_rotation_sigma_deg", "max_ambiguity", "max_rejected", "require_majority",
              "min_corner_sigma_px"});
  get(node, "max_rms_px", file, l.max_rms_px);
  get(node, "outlier_px", file, l.outlier_px);
  get(node, "hypothesis_px", file, l.hypothesis_px);
  get(node, "min_tags", file, l.min_tags);
  get(node, "max_position_sigma_mm", file, l.max_position_sigma_mm);
  get(node, "max_rotation_sigma_deg", file, l.max_rotation_sigma_deg);
  get(node, "max_ambiguity", file, l.max_ambiguity);
  get(node, "max_rejected", file, l.max_rejected);
  get(node, "require_majority", file, l.require_majority);
  get(node, "min_corner_sigma_px", file, l.min_corner_sigma_px);
  return l;
}

SourceConfig source_from_yaml(const YAML::Node& s, const std::string& path,
                              const std::string& dir) {
  namespace fs = std::filesystem;
  auto resolve = [&](const std::string& p) {
    const fs::path q = p;
    return (q.is_relative() ? fs::path(dir) / q : q).lexically_normal().string();
  };
  SourceConfig c;
  if (!s.IsMap()) fail(s, path, "'source' must be a map");
  check_keys(s, path,
             {"sequence", "video", "camera", "fps", "width", "height", "calibration_frames"});
  int kinds = 0;
  for (const char* k : {"sequence", "video", "camera"}) {
    if (s[k]) ++kinds;
  }
  if (kinds != 1) fail(s, path, "source: give exactly one of sequence, video, camera");
  if (s["sequence"]) {
    c.kind = SourceConfig::Kind::kSequence;
    c.path = resolve(s["sequence"].as<std::string>());
  } else if (s["video"]) {
    c.kind = SourceConfig::Kind::kVideo;
    c.path = resolve(s["video"].as<std::string>());
  } else {
    c.kind = SourceConfig::Kind::kCamera;
    c.path = s["camera"].as<std::string>();
  }
  get(s, "fps", path, c.fps);
  get(s, "width", path, c.width);
  get(s, "height", path, c.height);
  get(s, "calibration_frames", path, c.calibration_frames);
  if (!(c.fps > 0) || c.width < 0 || c.height < 0 || c.calibration_frames < 1) {
    fail(s, path, "source: fps > 0, width/height >= 0, calibration_frames >= 1 required");
  }
  return c;
}

const BaseConfig* VisionConfig::find_base(int n) const {
  for (const auto& b : bases) {
    if (b.base == n) return &b;
  }
  return nullptr;
}

VisionConfig VisionConfig::load(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw VisionError(VisionErrc::kConfigInvalid, path, "cannot read configuration file");
  } catch (const YAML::ParserException& e) {
    throw VisionError(VisionErrc::kConfigInvalid, path, e.mark.line + 1, e.mark.column + 1, e.msg);
  }
  return from_yaml(root, path, std::filesystem::path(path).parent_path().string());
}

VisionConfig VisionConfig::from_yaml(const YAML::Node& root, const std::string& path,
                                     const std::string& dir) {
  if (!root.IsMap()) fail(root, path, "configuration must be a map");
  std::string robot_dir;
  get(root, "robot_dir", path, robot_dir);
  if (root["vision"]) return from_section(root["vision"], path, dir, robot_dir);
  // A vision file of its own: the vision keys at the top level (robot_dir allowed beside them).
  YAML::Node v = YAML::Clone(root);
  v.remove("robot_dir");
  return from_section(v, path, dir, robot_dir);
}

VisionConfig VisionConfig::from_section(const YAML::Node& v, const std::string& path,
                                        const std::string& dir, const std::string& robot_dir) {
  namespace fs = std::filesystem;
  auto resolve = [&](const std::string& p) {
    const fs::path q = p;
    return (q.is_relative() ? fs::path(dir) / q : q).lexically_normal().string();
  };
  VisionConfig c;
  c.file = path;
  if (!v.IsMap()) fail(v, path, "vision configuration must be a map");
  check_keys(v, path,
             {"camera", "detector", "placement", "bases", "tracking", "source", "config_dat"});
  if (!v["camera"]) fail(v, path, "vision: 'camera' (calibration file) is required");
  c.camera_file = resolve(v["camera"].as<std::string>());
  c.camera = CameraModel::load(c.camera_file);
  c.detector = detector_from_yaml(v["detector"], path);
  if (const YAML::Node p = v["placement"]) {
    check_keys(p, path, {"mode", "pose"});
    get(p, "mode", path, c.placement_mode);
    if (c.placement_mode != "fixed" && c.placement_mode != "handeye") {
      fail(p["mode"], path, "placement mode must be 'fixed' or 'handeye'");
    }
    if (!p["pose"]) fail(p, path, "placement needs 'pose' (camera frame in $WORLD, mm/deg)");
    c.T_world_cam = motion::to_isometry(frame_from_yaml(p["pose"], path));
    c.has_placement = true;
  }
  if (const YAML::Node bs = v["bases"]) {
    if (!bs.IsSequence()) fail(bs, path, "'bases' must be a list");
    for (const auto& b : bs) {
      BaseConfig bc;
      check_keys(b, path, {"base", "board", "limits"});
      get(b, "base", path, bc.base);
      if (bc.base < 1 || bc.base > 32) fail(b, path, "'base' must be 1..32 (BASE_DATA index)");
      if (c.find_base(bc.base)) fail(b, path, "base " + std::to_string(bc.base) + " twice");
      bc.board = Board::from_yaml(b["board"], path);
      bc.limits = limits_from_yaml(b["limits"], path);
      c.bases.push_back(bc);
    }
  }
  if (const YAML::Node t = v["tracking"]) {
    check_keys(t, path, {"base", "full_scale_mm", "latency_ms", "max_gap_s"});
    get(t, "base", path, c.tracking.base);
    get(t, "full_scale_mm", path, c.tracking.full_scale_mm);
    get(t, "latency_ms", path, c.tracking.latency_ms);
    get(t, "max_gap_s", path, c.tracking.max_gap_s);
    if (!(c.tracking.full_scale_mm > 0)) fail(t, path, "full_scale_mm must be > 0");
  }
  if (const YAML::Node s = v["source"]) c.source = source_from_yaml(s, path, dir);
  if (const YAML::Node d = v["config_dat"]) {
    c.config_dat = resolve(d.as<std::string>());
  } else if (!robot_dir.empty()) {
    const fs::path rd = resolve(robot_dir);
    const fs::path sys = rd / "System" / "$CONFIG.DAT";
    const fs::path flat = rd / "$CONFIG.DAT";
    c.config_dat = (!fs::exists(sys) && fs::exists(flat) ? flat : sys).string();
  }
  return c;
}

}  // namespace krcell::vision
