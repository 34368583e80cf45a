// VISION_CALIB_BASE(n) (issue 8): the vision plugin's KRL function.
//
// * CalibBaseFunction on its own: Pending while the worker runs, Done with the status and the
//   BASE_DATA write, busy (9620) while an earlier (cancelled) calibration still runs, wrong
//   calls. The worker is held by the service's on_result hook, so every step is deterministic.
// * End to end: `STATUS = VISION_CALIB_BASE(n)` in a KRL program run through vm::ProgramRun
//   with the plugin host (production loader, krcell_plugin_vision.so) on the virtual clock,
//   against a recorded image fixture (the first frames of the drifting-workpiece set, board at
//   its nominal base). Accepted: BASE_DATA[1] of the (temporary) $CONFIG.DAT holds the true
//   frame within the accuracy targets after the program ends (written by the controller's
//   data-list persistence). Rejected: the status comes back and $CONFIG.DAT is byte-identical.
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "cell_rig.h"
#include "vision/config_dat.h"
#include "vision/error.h"
#include "vision/plugin/calib_function.h"
#include "vision/synth/drift.h"

namespace krcell::vision {
namespace {

using namespace test;
using namespace std::chrono_literals;

// Accuracy targets of a 4-tag board base (worst case over the pose sweep): 2 mm, 0.3 degrees.
constexpr double kPosTolMm = 2.0;
constexpr double kRotTolDeg = 0.3;

synth::DriftSpec fixture_spec() {
  synth::DriftSpec s;
  s.duration_s = 0.2;  // 6 frames, all at the nominal base (the drift starts at 0.5 s)
  return s;
}

double rotation_error_deg(const motion::Frame& a, const motion::Frame& b) {
  const Eigen::Matrix3d d =
      motion::to_isometry(a).linear().transpose() * motion::to_isometry(b).linear();
  return Eigen::AngleAxisd(d).angle() * 180.0 / M_PI;
}

class CalibBaseKrl : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("krcell_calib_krl_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    synth::write_drift_sequence(dir_.string(), fixture_spec());
    // The cell: base 1 as generated; base 2 the same board with limits no image can meet.
    YAML::Node root = YAML::LoadFile((dir_ / "cell.yaml").string());
    YAML::Node b2 = YAML::Clone(root["vision"]["bases"][0]);
    b2["base"] = 2;
    b2["limits"]["max_rms_px"] = 0.001;
    root["vision"]["bases"].push_back(b2);
    root["vision"]["source"]["calibration_frames"] = 3;
    YAML::Emitter e;
    e << root;
    write_file_bytes(dir_ / "cell.yaml", e.c_str());
    // The checked-in system $CONFIG.DAT (BASE_DATA[1] = the null frame), kept as the original.
    fs::copy_file(fs::path(KRCELL_KRL_SYSTEM_DIR) / "$CONFIG.DAT", dir_ / "CONFIG.orig",
                  fs::copy_options::overwrite_existing);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  void SetUp() override {
    // Each test starts from the original data list.
    fs::copy_file(dir_ / "CONFIG.orig", config_dat(), fs::copy_options::overwrite_existing);
  }
  static fs::path config_dat() { return dir_ / "R1" / "System" / "$CONFIG.DAT"; }

  struct Outcome {
    std::string error;  // load/compile/run failure
    vm::RunEnd end = vm::RunEnd::Error;
    std::string status;  // STATUS of the program's data list (JSON text)
    std::vector<std::string> messages;
  };

  // Runs `src` (module CAL with a data list holding STATUS) with the plugins of cell.yaml.
  static Outcome run(const std::string& src) {
    Outcome out;
    write_file_bytes(dir_ / "R1" / "Program" / "CAL.SRC", src);
    write_file_bytes(dir_ / "R1" / "Program" / "CAL.DAT",
                     "DEFDAT CAL\nDECL INT STATUS=-1\nENDDAT\n");
    io::HostOptions ho;
    ho.plugin_dirs = {io::build_plugin_dir()};
    ho.cycle_time = 12ms;
    io::PluginHost host(ho);
    out.error = load_plugins(host, dir_ / "cell.yaml");
    if (!out.error.empty()) return out;
    std::unique_ptr<krl::CheckResult> checked;
    krl::DiagnosticSink diags;
    {
      auto r = vm::ProgramRun::load((dir_ / "R1" / "Program" / "CAL.SRC").string(),
                                    {config_dat().string()}, checked, diags, host.krl_functions());
      if (!r) {
        out.error = "compile errors";
        for (const auto& d : checked->user_diagnostics()) {
          out.error += "\n" + krl::format_diagnostic(checked->sources, d);
        }
        for (const auto& d : diags.all()) out.error += "\n" + d.message();
        host.shutdown();
        return out;
      }
      HostIoLink link(host, r->image());
      vm::RunOptions o;
      o.persist = true;  // the controller writes BASE_DATA[n] into $CONFIG.DAT
      // Robot time passes while the worker computes in real time: a generous limit.
      o.max_time = 100'000'000'000'000;
      o.io = &link;
      out.end = r->run(o);
      if (out.end != vm::RunEnd::Ended) {
        out.error = std::string("run ") + vm::run_end_name(out.end) + ": " + r->error_place() +
                    " " + r->error().message();
      }
      out.status = r->value_json("STATUS").value_or("?");
      out.messages = r->messages();
    }
    io::IoMessage m;
    while (host.messages().try_pop(m)) out.messages.emplace_back(m.text_view());
    host.shutdown();
    return out;
  }

  static fs::path dir_;
};
fs::path CalibBaseKrl::dir_;

TEST_F(CalibBaseKrl, AcceptedCalibrationReachesBaseDataThroughThePersistence) {
  const Outcome o =
      run("DEF CAL()\n"
          "STATUS = VISION_CALIB_BASE(1)\n"
          "END\n");
  ASSERT_TRUE(o.error.empty()) << o.error;
  EXPECT_EQ(o.status, "0");
  const auto f = read_base_data(config_dat(), 1);
  ASSERT_TRUE(f.has_value());
  const motion::Frame truth = fixture_spec().base;
  const double dp = std::hypot(f->x - truth.x, f->y - truth.y, f->z - truth.z);
  const double dr = rotation_error_deg(*f, truth);
  EXPECT_LE(dp, kPosTolMm) << krl_frame_text(*f);
  EXPECT_LE(dr, kRotTolDeg) << krl_frame_text(*f);
  std::printf("BASE_DATA[1]=%s: %.3f mm, %.3f deg from the truth\n", krl_frame_text(*f).c_str(), dp,
              dr);
  // Only BASE_DATA[1] changed (the rest of the file is the controller's own text).
  const std::string before = read_file_bytes(dir_ / "CONFIG.orig");
  const std::string after = read_file_bytes(config_dat());
  EXPECT_NE(before, after);
  const auto b2 = read_base_data(config_dat(), 2), o2 = read_base_data(dir_ / "CONFIG.orig", 2);
  ASSERT_TRUE(b2 && o2);
  EXPECT_EQ(krl_frame_text(*b2), krl_frame_text(*o2));
}

TEST_F(CalibBaseKrl, TheProgramUsesTheNewBaseRightAfterTheCall) {
  // The write lands before the function's value: the next statement sees BASE_DATA[1].
  const Outcome o =
      run("DEF CAL()\n"
          "STATUS = VISION_CALIB_BASE(1)\n"
          "IF (STATUS == 0) AND (ABS(BASE_DATA[1].A - 15) < 0.3) THEN\n"
          "  STATUS = 1\n"
          "ENDIF\n"
          "END\n");
  ASSERT_TRUE(o.error.empty()) << o.error;
  EXPECT_EQ(o.status, "1");
}

TEST_F(CalibBaseKrl, RejectedCalibrationReturnsItsStatusAndLeavesConfigDatByteIdentical) {
  const std::string before = read_file_bytes(config_dat());
  const Outcome o =
      run("DEF CAL()\n"
          "STATUS = VISION_CALIB_BASE(2)\n"
          "END\n");
  ASSERT_TRUE(o.error.empty()) << o.error;
  EXPECT_EQ(o.status, std::to_string(static_cast<int>(VisionErrc::kCalibrationRejected)));
  EXPECT_EQ(read_file_bytes(config_dat()), before);
  // The reason reaches the message window (plugin message with the status number).
  bool reason = false;
  for (const auto& m : o.messages) reason = reason || m.find("VISION_CALIB_BASE(2)") == 0;
  EXPECT_TRUE(reason);
}

TEST_F(CalibBaseKrl, BaseWithoutBoardIsAStatusNotAnErrorStop) {
  const std::string before = read_file_bytes(config_dat());
  const Outcome o =
      run("DEF CAL()\n"
          "STATUS = VISION_CALIB_BASE(7)\n"
          "END\n");
  ASSERT_TRUE(o.error.empty()) << o.error;
  EXPECT_EQ(o.status, std::to_string(static_cast<int>(VisionErrc::kConfigInvalid)));
  EXPECT_EQ(read_file_bytes(config_dat()), before);
}

TEST_F(CalibBaseKrl, CalibrationOnlyInstanceOffersTheFunctionWithoutChannels) {
  YAML::Node root = YAML::LoadFile((dir_ / "cell.yaml").string());
  const YAML::Node saved = YAML::Clone(root);
  YAML::Node pl = root["plugins"][0];
  pl.remove("owns");
  pl.remove("params");  // as in the demo cell: name and type only
  {
    YAML::Emitter e;
    e << root;
    write_file_bytes(dir_ / "cell.yaml", e.c_str());
  }
  const Outcome o =
      run("DEF CAL()\n"
          "STATUS = VISION_CALIB_BASE(1)\n"
          "END\n");
  {
    YAML::Emitter e;
    e << saved;
    write_file_bytes(dir_ / "cell.yaml", e.c_str());
  }
  ASSERT_TRUE(o.error.empty()) << o.error;
  EXPECT_EQ(o.status, "0");
  const auto f = read_base_data(config_dat(), 1);
  ASSERT_TRUE(f.has_value());
  EXPECT_LE(std::hypot(f->x - 40, f->y + 25, f->z), kPosTolMm);
}

TEST_F(CalibBaseKrl, TrackingParametersWithoutChannelsAreAConfigError) {
  YAML::Node root = YAML::LoadFile((dir_ / "cell.yaml").string());
  const YAML::Node saved = YAML::Clone(root);
  root["plugins"][0]["params"].remove("channels");
  {
    YAML::Emitter e;
    e << root;
    write_file_bytes(dir_ / "cell.yaml", e.c_str());
  }
  io::HostOptions ho;
  ho.plugin_dirs = {io::build_plugin_dir()};
  io::PluginHost host(ho);
  const std::string err = load_plugins(host, dir_ / "cell.yaml");
  host.shutdown();
  {
    YAML::Emitter e;
    e << saved;
    write_file_bytes(dir_ / "cell.yaml", e.c_str());
  }
  EXPECT_NE(err.find("without 'channels'"), std::string::npos) << err;
}

// ---- CalibBaseFunction on its own ----

class Gate {
 public:
  void wait() {
    std::unique_lock<std::mutex> l(m_);
    cv_.wait(l, [&] { return open_; });
  }
  void open() {
    {
      std::lock_guard<std::mutex> l(m_);
      open_ = true;
    }
    cv_.notify_all();
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  bool open_ = false;
};

vm::HostValue int_arg(int v) {
  vm::HostValue h;
  h.kind = vm::HostValue::Kind::Int;
  h.i = v;
  return h;
}

// Polls until Done (the worker is real time; each poll is one tick's worth).
vm::HostReply poll_until_done(CalibBaseFunction& f) {
  for (;;) {
    vm::HostReply r = f.poll();
    if (r.status != vm::HostReply::Status::Pending) return r;
    std::this_thread::yield();
  }
}

TEST_F(CalibBaseKrl, FunctionPendingDoneBusyAndCancel) {
  auto svc =
      std::make_shared<CalibrationService>(VisionConfig::load((dir_ / "cell.yaml").string()));
  Gate gate;
  svc->on_result([&](const CalibrationOutcome&) { gate.wait(); });  // holds the worker
  std::vector<int> notified;
  CalibBaseFunction f(svc, [&](const CalibrationOutcome& o) { notified.push_back(o.status); });
  EXPECT_FALSE(svc->persist()) << "never writes $CONFIG.DAT itself";
  EXPECT_EQ(f.prototype(), "EXTFCT INT VISION_CALIB_BASE(INT:IN)");
  const std::string before = read_file_bytes(config_dat());

  // Pending while the worker is held.
  ASSERT_EQ(f.call({int_arg(1)}).status, vm::HostReply::Status::Pending);
  EXPECT_EQ(f.poll().status, vm::HostReply::Status::Pending);
  EXPECT_TRUE(f.busy());
  // A second call while pending is a programming error of the host.
  EXPECT_EQ(f.call({int_arg(1)}).status, vm::HostReply::Status::Error);
  // Cancel: the worker goes on; a new call meanwhile answers busy as a status.
  f.cancel();
  const vm::HostReply busy = f.call({int_arg(1)});
  ASSERT_EQ(busy.status, vm::HostReply::Status::Done);
  EXPECT_EQ(busy.value.i, static_cast<int>(VisionErrc::kBusy));
  EXPECT_TRUE(busy.writes.empty());
  ASSERT_EQ(notified, std::vector<int>{static_cast<int>(VisionErrc::kBusy)});
  EXPECT_EQ(f.poll().status, vm::HostReply::Status::Error) << "poll without a pending call";
  gate.open();
  while (f.busy()) std::this_thread::yield();
  // The cancelled result was dropped; a new call runs.
  ASSERT_EQ(f.call({int_arg(1)}).status, vm::HostReply::Status::Pending);
  const vm::HostReply ok = poll_until_done(f);
  ASSERT_EQ(ok.status, vm::HostReply::Status::Done);
  EXPECT_EQ(ok.value.i, 0);
  ASSERT_EQ(ok.writes.size(), 1u);
  EXPECT_EQ(ok.writes[0].first, "BASE_DATA[1]");
  const auto f1 = parse_krl_frame(ok.writes[0].second);
  ASSERT_TRUE(f1.has_value()) << ok.writes[0].second;
  EXPECT_LE(std::hypot(f1->x - 40, f1->y + 25, f1->z), kPosTolMm);
  // Rejected: the status, no write.
  ASSERT_EQ(f.call({int_arg(2)}).status, vm::HostReply::Status::Pending);
  const vm::HostReply rej = poll_until_done(f);
  EXPECT_EQ(rej.value.i, static_cast<int>(VisionErrc::kCalibrationRejected));
  EXPECT_TRUE(rej.writes.empty());
  EXPECT_EQ(notified.size(), 3u);
  // The function never touched the file.
  EXPECT_EQ(read_file_bytes(config_dat()), before);
}

TEST_F(CalibBaseKrl, FunctionRejectsWrongArguments) {
  auto svc =
      std::make_shared<CalibrationService>(VisionConfig::load((dir_ / "cell.yaml").string()));
  CalibBaseFunction f(svc);
  vm::HostValue r;
  r.kind = vm::HostValue::Kind::Real;
  r.r = 1;
  for (const auto& args : {std::vector<vm::HostValue>{}, std::vector<vm::HostValue>{r},
                           std::vector<vm::HostValue>{int_arg(1), int_arg(2)}}) {
    const vm::HostReply e = f.call(args);
    EXPECT_EQ(e.status, vm::HostReply::Status::Error);
    EXPECT_EQ(e.error, static_cast<int>(VisionErrc::kKrlCallInvalid));
    EXPECT_FALSE(e.text.empty());
  }
  EXPECT_FALSE(f.busy());
}

}  // namespace
}  // namespace krcell::vision
