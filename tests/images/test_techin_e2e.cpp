// $TECHIN end to end (issue 8): a KRL LIN over the recorded drifting-workpiece sequence
// (tests/images/drift, DriftSpec{}) with the manual's mechanism
//   SIGNAL CORRX $ANIN[10]   ANIN ON $TECHIN[1] = 10 * CORRX
// run through vm::ProgramRun with the vision plugin loaded by the production plugin host, on
// the virtual clock. The same program without the plugin ($ANIN all 0) gives the programmed
// path; the difference of $POS_ACT (in BASE_DATA[1]) between the two runs, tick by tick, is the
// applied correction, which must follow the known drift within 0.5 mm after the latency.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>

#include "cell_rig.h"
#include "vision/config_dat.h"
#include "vision/synth/drift.h"

namespace krcell::vision {
namespace {

using namespace test;
using namespace std::chrono_literals;

constexpr double kTolMm = 0.5;        // the following accuracy
constexpr double kSettleS = 0.1;      // after the LIN starts (channels valid from 40 ms on)
constexpr double kStraightMm = 1e-6;  // the uncorrected LIN is a straight line along base Y

const char* kProgram =
    "DEF DRIFT()\n"
    "DECL E6POS P0, P1\n"
    "SIGNAL CORRX $ANIN[10]\n"
    "SIGNAL CORRY $ANIN[11]\n"
    "BAS(#INITMOV,0)\n"
    "$BASE = BASE_DATA[1]\n"
    "$TOOL = $NULLFRAME\n"
    "PTP {A1 0,A2 -80,A3 100,A4 0,A5 30,A6 0}\n"
    "WAIT SEC 0.25\n"
    "P0 = $POS_ACT\n"
    "P1 = P0\n"
    "P1.Y = P0.Y + 330\n"
    "$VEL.CP = 0.12\n"
    "ANIN ON $TECHIN[1] = 10 * CORRX\n"
    "ANIN ON $TECHIN[2] = 10 * CORRY\n"
    "LIN P1 ; the corrected motion\n"
    "ANIN OFF CORRX\n"
    "ANIN OFF CORRY\n"
    "END\n";

class TechinEndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("krcell_techin_e2e_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    synth::write_drift_sequence(dir_.string(), synth::DriftSpec{});
    // A full $CONFIG.DAT (BAS needs its data) with BASE_DATA[1] = the nominal base, which is
    // also the plugin's reference (reference: base_data).
    const fs::path cfg = dir_ / "R1" / "System" / "$CONFIG.DAT";
    fs::copy_file(fs::path(KRCELL_KRL_SYSTEM_DIR) / "$CONFIG.DAT", cfg,
                  fs::copy_options::overwrite_existing);
    write_base_data(cfg, 1, synth::DriftSpec{}.base);
    write_file_bytes(dir_ / "R1" / "Program" / "DRIFT.SRC", kProgram);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  // Runs the program; with_vision: the plugin host of cell.yaml in the tick's I/O steps.
  static std::vector<TickRow> run(bool with_vision, std::string& error) {
    std::unique_ptr<krl::CheckResult> checked;
    krl::DiagnosticSink diags;
    auto r =
        vm::ProgramRun::load((dir_ / "R1" / "Program" / "DRIFT.SRC").string(),
                             {(dir_ / "R1" / "System" / "$CONFIG.DAT").string()}, checked, diags);
    if (!r) {
      error = "compile errors";
      for (const auto& d : checked->user_diagnostics()) {
        error += "\n" + krl::format_diagnostic(checked->sources, d);
      }
      return {};
    }
    io::HostOptions ho;
    ho.plugin_dirs = {io::build_plugin_dir()};
    ho.cycle_time = 12ms;
    io::PluginHost host(ho);
    std::unique_ptr<HostIoLink> link;
    if (with_vision) {
      error = load_plugins(host, dir_ / "cell.yaml");
      if (!error.empty()) return {};
      link = std::make_unique<HostIoLink>(host, r->image());
    }
    Recorder rec;
    vm::RunOptions o;
    o.max_time = 8'000'000'000;
    // The robot stands at the PTP's target: the BCO run takes no time, so the LIN's timing
    // against the recording does not depend on the PTP profile.
    o.start_axes = {0, -80, 100, 0, 30, 0};
    o.observer = &rec;
    o.io = link.get();
    const vm::RunEnd end = r->run(o);
    host.shutdown();
    if (end != vm::RunEnd::Ended) {
      error = std::string("run ") + vm::run_end_name(end) + " at t " +
              std::to_string(r->robot_time_s()) + " s: " + r->error_place() + " " +
              r->error().message();
    }
    return rec.rows;
  }

  static fs::path dir_;
};
fs::path TechinEndToEnd::dir_;

TEST_F(TechinEndToEnd, LinFollowsTheRecordedDriftWithinHalfAMillimetre) {
  std::string err;
  const std::vector<TickRow> plain = run(false, err);
  ASSERT_TRUE(err.empty()) << err;
  const std::vector<TickRow> corr = run(true, err);
  ASSERT_TRUE(err.empty()) << err;
  ASSERT_EQ(plain.size(), corr.size()) << "the correction changed the path timing";

  const std::uint32_t lin_line = line_of(kProgram, "LIN P1");
  const synth::DriftSpec spec{};
  double t_lin0 = -1, t_lin1 = -1, worst = 0, worst_t = 0, sum2 = 0, max_drift = 0;
  int checked = 0;
  for (std::size_t k = 0; k < corr.size(); ++k) {
    const TickRow& p = plain[k];
    const TickRow& c = corr[k];
    ASSERT_NEAR(p.t, c.t, 1e-9);
    if (p.line != lin_line || !p.moving) continue;
    if (t_lin0 < 0) t_lin0 = p.t;
    t_lin1 = p.t;
    // Reference path: straight along base Y at the start point's X and Z.
    EXPECT_NEAR(p.x, plain[k > 0 ? k - 1 : k].x, kStraightMm) << "t " << p.t;
    if (p.t < t_lin0 + kSettleS) continue;
    const Eigen::Vector3d truth = synth::drift_offset_mm(spec, p.t);
    const double ex = (c.x - p.x) - truth.x(), ey = (c.y - p.y) - truth.y();
    const double e = std::hypot(ex, ey);
    EXPECT_NEAR(c.z - p.z, 0.0, 1e-3) << "no $TECHIN[3]: t " << p.t;
    if (e > worst) {
      worst = e;
      worst_t = p.t;
    }
    sum2 += e * e;
    max_drift = std::max(max_drift, truth.head<2>().norm());
    ++checked;
  }
  ASSERT_GT(t_lin0, 0) << "the LIN never ran";
  // The LIN covers most of the drift: the ramp (0.5 .. 2.5 s) and the sway.
  EXPECT_LT(t_lin0, spec.t_start_s);
  EXPECT_GT(t_lin1 - t_lin0, 2.5);
  EXPECT_GT(max_drift, 7.0) << "the test must see the drift";
  ASSERT_GT(checked, 150);
  EXPECT_LE(worst, kTolMm) << "worst at t " << worst_t;
  RecordProperty("worst_mm", std::to_string(worst));
  RecordProperty("rms_mm", std::to_string(std::sqrt(sum2 / checked)));
  std::printf(
      "LIN %.3f..%.3f s, %d ticks checked: worst %.3f mm at %.3f s, RMS %.3f mm, "
      "drift up to %.2f mm\n",
      t_lin0, t_lin1, checked, worst, worst_t, std::sqrt(sum2 / checked), max_drift);
}

}  // namespace
}  // namespace krcell::vision
