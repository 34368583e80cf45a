// Interrupts on the robot (manual chapter 7) with the controller driven tick by tick on the
// virtual clock: the manual's programs INTERRUPT (SAVEPOS) and SEARCH (BRAKE + RESUME) with
// inputs from a "sensor" that sees a part when the TCP passes it, BRAKE / BRAKE F, $POS_INT,
// interrupt conditions on runtime variables and the restrictions of interrupt routines.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "run_fixture.h"
#include "vm/program_run.h"

namespace {

namespace fs = std::filesystem;
using krcell::vm::InputEvent;
using krcell::vm::ProgramRun;
using krcell::vm::ProgramState;

constexpr double kIpo = 0.012;  // s, the default IPO cycle

/// One output change as the event log records it: robot time, output, value, TCP ($POS_ACT).
struct OutEvent {
  double t = 0;
  int out = 0;
  bool value = false;
  double x = 0, y = 0, z = 0;
};

/// Records $OUT[1..16] changes and the TCP of every tick.
class EventLog : public krcell::vm::TickObserver {
 public:
  void tick(const ProgramRun& r) override {
    const auto* o = r.image().find_static("$OUT");
    const auto& cells = r.interpreter().statics();
    const auto& tcp = r.motion()->state().tcp_base;
    for (int k = 0; k < 16; ++k) {
      const bool v = cells[o->first + static_cast<std::uint32_t>(k)] != 0;
      if (v != last_[static_cast<std::size_t>(k)]) {
        events.push_back(OutEvent{r.robot_time_s(), k + 1, v, tcp.x, tcp.y, tcp.z});
        last_[static_cast<std::size_t>(k)] = v;
      }
    }
    trace.push_back({tcp.x, tcp.y, tcp.z, r.motion()->state().path_velocity_m_s, r.robot_time_s(),
                     r.motion()->state().axes});
  }
  std::vector<OutEvent> events;
  struct Sample {
    double x, y, z, v, t;
    std::array<double, 6> axes;
  };
  std::vector<Sample> trace;

 private:
  std::array<bool, 16> last_{};
};

class Interrupts : public krcell::vm::testing::ProgramFixture {
 protected:
  bool begin(ProgramRun& r, const char* mode_op = "T1") {
    krcell::vm::RunOptions o;
    o.observer = &log_;
    o.mode_op = mode_op;
    return r.begin(o) && r.start();
  }
  /// Ticks until the program ends (or stops with an error); `each` runs before every tick.
  static bool run_to_end(ProgramRun& r, const std::function<void()>& each = {},
                         int max_ticks = 20000) {
    for (int i = 0; i < max_ticks; ++i) {
      if (r.state() == ProgramState::Ended || r.state() == ProgramState::Error) break;
      if (each) each();
      r.step();
    }
    return r.state() == ProgramState::Ended;
  }
  EventLog log_;
};

// ---- manual 7.2: INTERRUPT with SAVEPOS ---------------------------------------------------

// The manual's program, named INTERRUPT1 (INTERRUPT is a keyword). One line is added (marked):
// INTERRUPT OFF is executed by the advance run, which would otherwise switch the interrupts off
// right after planning the search LIN, before the robot moves along it.
constexpr const char* kInterruptSrc = R"(DEF  INTERRUPT1 ( )
EXT  BAS (BAS_COMMAND :IN,REAL :IN )
DECL  AXIS HOME
INT  I
BAS (#INITMOV,0 )
HOME={AXIS: A1 0,A2 -90,A3 90,A4 0,A5 30,A6 0}
FOR I=1 TO 16
    $OUT[I]=FALSE
ENDFOR
INTERRUPT DECL 10 WHEN $IN[1]==TRUE DO SAVEPOS (1 )
INTERRUPT DECL 11 WHEN $IN[2]==TRUE DO SAVEPOS (2 )
PTP  HOME
PTP  {X 1320,Y 100,Z 1000,A -13,B 78,C -102}
INTERRUPT ON
LIN  {X 1320,Y 662,Z 1000,A -13,B 78,C -102}
WAIT SEC 0 ; added for krcell, see the test
INTERRUPT OFF 10
INTERRUPT OFF 11
PTP  HOME
FOR I=1 TO 2
    IF $OUT[I] THEN
        LIN PART[I]
        $OUT[I]=FALSE
        PTP HOME
    ENDIF
ENDFOR
END

DEF  SAVEPOS (NO :IN )
INT  NO
$OUT[NO]=TRUE
PART[NO]=$POS_INT
END
)";
constexpr const char* kInterruptDat = "DEFDAT INTERRUPT1\nDECL E6POS PART[2]\nENDDAT\n";

TEST_F(Interrupts, ManualSavePosRecordsThePartsAndMovesBackToThem) {
  auto r = load("interrupt1", kInterruptSrc, kInterruptDat);
  ASSERT_TRUE(r && begin(*r));
  // Sensor 1 sees a part at Y 300, sensor 2 one at Y 500 (while the TCP passes, inputs for
  // 5 cycles).
  const double part_y[2] = {300, 500};
  int seen[2] = {-1, -1};
  double edge_t[2] = {0, 0};
  int tick = 0;
  bool ok = run_to_end(*r, [&] {
    ++tick;
    const auto& p = r->motion()->state().tcp_base;
    for (int k = 0; k < 2; ++k) {
      if (seen[k] < 0 && std::abs(p.x - 1320) < 0.5 && p.y >= part_y[k] && p.y < part_y[k] + 100) {
        seen[k] = tick;
        edge_t[k] = r->robot_time_s();
        set_input(*r, static_cast<std::uint32_t>(k + 1), true);
      } else if (seen[k] >= 0 && tick == seen[k] + 5) {
        set_input(*r, static_cast<std::uint32_t>(k + 1), false);
      }
    }
  });
  ASSERT_TRUE(ok) << r->interpreter().error().message() << " at " << r->error_place();
  ASSERT_GE(seen[0], 0);
  ASSERT_GE(seen[1], 0);
  // Event log: $OUT[1] on near Y 300, $OUT[2] near Y 500 (within one cycle of the edge: the
  // LIN's speed times 12 ms), each off again at its part's position.
  ASSERT_EQ(log_.events.size(), 4u);
  const double vmax = 2000.0;  // mm/s, $VEL.CP of BAS(#INITMOV)
  const double one_cycle = vmax * kIpo;
  EXPECT_EQ(log_.events[0].out, 1);
  EXPECT_TRUE(log_.events[0].value);
  EXPECT_NEAR(log_.events[0].y, part_y[0], 2 * one_cycle);
  EXPECT_EQ(log_.events[1].out, 2);
  EXPECT_TRUE(log_.events[1].value);
  EXPECT_NEAR(log_.events[1].y, part_y[1], 2 * one_cycle);
  // Interrupt reaction: the routine ran in the tick of the input edge.
  EXPECT_NEAR(log_.events[0].t, edge_t[0], 1e-9);
  EXPECT_NEAR(log_.events[1].t, edge_t[1], 1e-9);
  // $POS_INT: the position when the edge was recognised (the setpoint of that tick).
  const double p1 = value(*r, "PART[1].Y"), p2 = value(*r, "PART[2].Y");
  EXPECT_GE(p1, part_y[0]);
  EXPECT_LE(p1, part_y[0] + one_cycle + 1e-3);
  EXPECT_GE(p2, part_y[1]);
  EXPECT_LE(p2, part_y[1] + one_cycle + 1e-3);
  EXPECT_NEAR(value(*r, "PART[1].X"), 1320, 0.01);
  EXPECT_NEAR(value(*r, "PART[1].Z"), 1000, 0.01);
  // The outputs go off after LIN PART[I] reached the part.
  EXPECT_EQ(log_.events[2].out, 1);
  EXPECT_FALSE(log_.events[2].value);
  EXPECT_NEAR(log_.events[2].y, p1, 0.01);
  EXPECT_EQ(log_.events[3].out, 2);
  EXPECT_FALSE(log_.events[3].value);
  EXPECT_NEAR(log_.events[3].y, p2, 0.01);
  // The interrupt did not stop the search motion: it reached Y 662.
  double ymax = -1e9;
  for (const auto& s : log_.trace) ymax = std::max(ymax, s.y);
  EXPECT_NEAR(ymax, 662, 0.01);
}

// ---- manual 7.4: SEARCH with BRAKE and RESUME ------------------------------------------------

// The manual's program (I[1] and POSITION[] are its "predefined" counter and positions, here in
// the program's data list; POSITION[I] is written POSITION[I[1]]).
constexpr const char* kSearchSrc = R"(DEF SEARCH ( )
EXT BAS (BAS_COMMAND :IN,REAL :IN )
DECL AXIS HOME
INTERRUPT DECL 3 WHEN $STOPMESS==TRUE DO IR_STOPM ( )
INTERRUPT ON 3
BAS (#INITMOV,0 )
HOME={AXIS: A1 0,A2 -90,A3 90,A4 0,A5 30,A6 0}
INTERRUPT DECL 11 WHEN $IN[1] DO IR_PROG ( )
I[1]=0
PTP HOME
INTERRUPT ON 11
MOVEP ( )
$ADVANCE=3
INTERRUPT OFF 11
GRIP ( )
PTP HOME
END

DEF MOVEP ( )
PTP {X 1232,Y -263,Z 1000,A 0,B 67,C -90}
LIN {X 1232,Y 608,Z 1000,A 0,B 67,C -90}
$ADVANCE=0
END

DEF IR_PROG ( )
I[1]=I[1]+1
POSITION[I[1]]=$POS_INT
IF I[1]==4 THEN
BRAKE_AT = $POS_ACT.Y
BRAKE
STOPPED_AT = $POS_ACT.Y
RESUME
ENDIF
END

DEF GRIP ( )
INT POS_NO
FOR POS_NO=I[1] TO 1 STEP -1
POSITION[POS_NO].Z=POSITION[POS_NO].Z+200
LIN POSITION[POS_NO]
LIN_REL {Z -200}
LIN POSITION[POS_NO]
LIN {X 634,Y 1085,Z 1147,A 49,B 67,C -90}
ENDFOR
END
)";
constexpr const char* kSearchDat =
    "DEFDAT SEARCH\nDECL INT I[1]\nDECL E6POS POSITION[8]\nREAL BRAKE_AT, STOPPED_AT\n"
    "ENDDAT\n";

TEST_F(Interrupts, ManualSearchBrakesAndResumesAfterFourParts) {
  auto r = load("search", kSearchSrc, kSearchDat);
  ASSERT_TRUE(r && begin(*r));
  // Parts at Y -100, 0, 100, 200 and 580: the sensor ($IN[1]) is TRUE for 3 cycles at each.
  // The fifth lies beyond where the robot brakes to a stop after the fourth (at 2 m/s with the
  // programmed deceleration).
  const double parts[5] = {-100, 0, 100, 200, 580};
  int next = 0, on_since = -1, tick = 0;
  double y_prev = -1e9;
  bool ok = run_to_end(*r, [&] {
    ++tick;
    const auto& p = r->motion()->state().tcp_base;
    if (on_since >= 0 && tick >= on_since + 3) {
      set_input(*r, 1, false);
      on_since = -1;
    }
    if (next < 5 && std::abs(p.x - 1232) < 0.5 && std::abs(p.z - 1000) < 0.5 &&
        y_prev < parts[next] && p.y >= parts[next]) {
      set_input(*r, 1, true);
      on_since = tick;
      ++next;
    }
    y_prev = p.y;
  });
  ASSERT_TRUE(ok) << r->interpreter().error().message() << " at " << r->error_place();
  EXPECT_EQ(value(*r, "I[1]"), 4);
  const double one_cycle = 2000.0 * kIpo;
  for (int k = 0; k < 4; ++k) {
    const std::string p = "POSITION[" + std::to_string(k + 1) + "]";
    EXPECT_GE(value(*r, p + ".Y"), parts[k]) << k;
    EXPECT_LE(value(*r, p + ".Y"), parts[k] + one_cycle + 1e-3) << k;
    // GRIP raised the saved position by 200 mm and moved there.
    EXPECT_NEAR(value(*r, p + ".Z"), 1200, 0.01) << k;
  }
  // BRAKE stopped the search path after the fourth part; RESUME dropped its rest, so the robot
  // never got to the fifth part or to the path's end at 608.
  const double brake_at = value(*r, "BRAKE_AT"), stopped_at = value(*r, "STOPPED_AT");
  EXPECT_GE(brake_at, parts[3]);
  EXPECT_GT(stopped_at, brake_at);
  EXPECT_LT(stopped_at, parts[4]);
  double ymax_search = -1e9;
  for (const auto& s : log_.trace) {
    if (std::abs(s.x - 1232) < 0.5 && std::abs(s.z - 1000) < 0.5) {
      ymax_search = std::max(ymax_search, s.y);
    }
  }
  EXPECT_NEAR(ymax_search, stopped_at, 0.5);
  EXPECT_EQ(next, 4);  // the fifth part was never passed
  // GRIP went down to each saved part (Z 1000 at its X, Y).
  for (int k = 0; k < 4; ++k) {
    const double py = value(*r, "POSITION[" + std::to_string(k + 1) + "].Y");
    double best = 1e9;
    for (const auto& s : log_.trace) {
      best = std::min(best, std::hypot(s.x - 1232, s.y - py, s.z - 1000));
    }
    EXPECT_LT(best, 0.01) << k;
  }
}

// ---- BRAKE and BRAKE F ---------------------------------------------------------------------

// A LIN at constant speed; $FLAG[1] (set from the test) calls an interrupt routine that brakes
// and records where the robot stands, then returns: the LIN is resumed to its end.
std::string brake_program(const char* name, const char* brake) {
  return std::string("DEF ") + name + "()\n" +
         std::string(
             "  BAS(#INITMOV,0)\n"
             "  $FLAG[1]=FALSE\n"
             "  PTP {AXIS: A1 0,A2 -80,A3 100,A4 0,A5 30,A6 0}\n"
             "  LIN {X 1000,Y -300,Z 1300,A 180,B 40,C 180}\n"
             "  INTERRUPT DECL 5 WHEN $FLAG[1] DO STOPIT()\n"
             "  INTERRUPT ON 5\n"
             "  LIN {X 1000,Y 300,Z 1300,A 180,B 40,C 180}\n"
             "  DONE_Y = $POS_ACT.Y\n"
             "END\n"
             "DEF STOPIT()\n"
             "  AT_INT = $POS_INT.Y\n"
             "  ") +
         brake +
         "\n"
         "  STOP_Y = $POS_ACT.Y\n"
         "  STOP_V = $VEL_ACT\n"
         "END\n";
}
constexpr const char* kBrakeDat = "\nREAL AT_INT, STOP_Y, STOP_V, DONE_Y\nENDDAT\n";

struct BrakeResult {
  double at_int, stop_y, stop_v, done_y, unused;
};

BrakeResult run_brake(ProgramRun& r) {
  bool armed = false, flagged = false;
  const auto* flag = r.image().find_static("$FLAG");
  for (int i = 0; i < 5000 && r.state() == ProgramState::Running; ++i) {
    const auto& p = r.motion()->state().tcp_base;
    if (std::abs(p.x - 1000) < 0.5 && p.y < -299) armed = true;
    if (armed && !flagged && p.y > 0) {
      r.interpreter_mut().statics()[flag->first] = 1;
      flagged = true;
    }
    r.step();
  }
  auto get = [&](const char* n) {
    const auto v = r.value_json(n);
    return v && *v != "null" ? std::stod(*v) : std::nan("");
  };
  return BrakeResult{get("AT_INT"), get("STOP_Y"), get("STOP_V"), get("DONE_Y"), 0};
}

TEST_F(Interrupts, BrakeStopsOnThePathAndTheMotionResumesAfterTheRoutine) {
  double dist[2] = {0, 0}, brake_worst[2] = {0, 0};
  const char* kinds[2] = {"BRAKE", "BRAKE F"};
  for (int k = 0; k < 2; ++k) {
    const char* name = k == 0 ? "brk" : "brkf";
    auto r = load(name, brake_program(name, kinds[k]), std::string("DEFDAT ") + name + kBrakeDat);
    ASSERT_TRUE(r && begin(*r));
    const BrakeResult b = run_brake(*r);
    ASSERT_EQ(r->state(), ProgramState::Ended) << r->interpreter().error().message();
    EXPECT_GT(b.at_int, 0) << kinds[k];
    EXPECT_LT(b.at_int, 2000 * kIpo + 1e-3) << kinds[k];
    EXPECT_GT(b.stop_y, b.at_int) << kinds[k];  // braked after the interrupt, on the path
    EXPECT_LT(b.stop_y, 300) << kinds[k];
    EXPECT_NEAR(b.stop_v, 0, 1e-6) << kinds[k];    // the routine went on at standstill
    EXPECT_NEAR(b.done_y, 300, 0.01) << kinds[k];  // and the LIN was completed afterwards
    dist[k] = b.stop_y - b.at_int;
    // While braking (from the first slower cycle to standstill): the largest axis acceleration
    // against kr6-2's machine data. BRAKE F brakes with the machine data's deceleration.
    double worst = 0;
    std::size_t first_slow = 0;
    for (std::size_t i = 1; i < log_.trace.size(); ++i) {
      if (first_slow == 0 && log_.trace[i].y > 0 && log_.trace[i].v < log_.trace[i - 1].v - 1e-4) {
        first_slow = i;
      }
    }
    constexpr double kMaxAcc[6] = {390, 390, 390, 840, 890, 1620};
    for (std::size_t i = first_slow + 1; first_slow > 0 && i + 1 < log_.trace.size(); ++i) {
      if (log_.trace[i].v < 1e-9) break;
      for (int a = 0; a < 6; ++a) {
        const auto ax = static_cast<std::size_t>(a);
        const double acc =
            (log_.trace[i + 1].axes[ax] - 2 * log_.trace[i].axes[ax] + log_.trace[i - 1].axes[ax]) /
            (kIpo * kIpo);
        worst = std::max(worst, std::abs(acc) / kMaxAcc[a]);
      }
    }
    ASSERT_GT(first_slow, 0u) << kinds[k];
    if (k == 1) {
      EXPECT_LE(worst, 1.05) << kinds[k];  // within the machine data (discrete differences)
      EXPECT_GE(worst, 0.6) << kinds[k];   // and close to it: not a fixed factor of the ramp
    }
    brake_worst[k] = worst;
    // Stayed on the path while braking: X and Z constant on the whole trace.
    bool on_lin = false;
    for (const auto& s : log_.trace) {
      if (std::abs(s.x - 1000) < 0.01 && s.y < -299.99) on_lin = true;
      if (on_lin) {
        EXPECT_NEAR(s.x, 1000, 0.01);
        EXPECT_NEAR(s.z, 1300, 0.01);
      }
    }
    log_ = EventLog{};
  }
  // BRAKE F stops in a shorter distance, with larger axis decelerations.
  EXPECT_LT(dist[1], 0.6 * dist[0]);
  EXPECT_GT(brake_worst[1], brake_worst[0]);
}

// The advance run has reached END while the robot still runs the last motion: an input edge
// then still triggers its interrupt (the program runs until the robot has finished).
TEST_F(Interrupts, AnInterruptAfterTheAdvanceRunReachedEndStillRuns) {
  auto r = load("late",
                "DEF late()\n"
                "  BAS(#INITMOV,0)\n"
                "  PTP {AXIS: A1 0,A2 -80,A3 100,A4 0,A5 30,A6 0}\n"
                "  INTERRUPT DECL 5 WHEN $IN[5] DO SEEN()\n"
                "  INTERRUPT ON 5\n"
                "  PTP {AXIS: A1 60,A2 -80,A3 100,A4 0,A5 30,A6 0}\n"
                "END\n"
                "DEF SEEN()\n"
                "  $OUT[3] = TRUE\n"
                "END\n");
  ASSERT_TRUE(r && begin(*r));
  bool sent = false;
  double sent_t = 0;
  ASSERT_TRUE(run_to_end(*r, [&] {
    // The interpreter is at END, the robot moves towards A1 60.
    if (!sent && r->interpreter().status() == krcell::vm::RunStatus::Ended &&
        r->motion()->state().axes[0] > 20 && r->motion()->state().axes[0] < 40) {
      set_input(*r, 5, true);
      sent = true;
      sent_t = r->robot_time_s();
    }
  })) << r->interpreter().error().message();
  ASSERT_TRUE(sent);
  ASSERT_EQ(log_.events.size(), 1u);
  EXPECT_EQ(log_.events[0].out, 3);
  EXPECT_TRUE(log_.events[0].value);
  EXPECT_LE(log_.events[0].t - sent_t, 2 * kIpo + 1e-9);  // within the cycle after the edge
}

// ---- manual 8.2: TRIG (Fig. 50) -------------------------------------------------------------

// The manual's program; its last PATH trigger's action "$OUT[8]" is written "$OUT[8]=TRUE",
// and the positions are declared in the data list. $IN[1] is TRUE (so SP1 sets its output).
constexpr const char* kTrigSrc = R"(DEF TRIG ( )
EXT BAS (BAS_COMMAND :IN,REAL :IN)
DECL AXIS HOME
INT I
SIGNAL ADHESIVE $OUT[3]
INTERRUPT DECL 3 WHEN $STOPMESS==TRUE DO IR_STOPM ( )
INTERRUPT ON 3
BAS (#INITMOV,0 )
$APO.CDIS=35
HOME={AXIS: A1 0,A2 -90,A3 90,A4 0,A5 30,A6 0}
POS0={POS: X 1564,Y -114,Z 713,A 128,B 85,C 22,S 6,T 50}
POS1={X 1383,Y -14,Z 713,A 128,B 85,C 22}
POS2={X 1383,Y 200,Z 713,A 128,B 85,C 22}
POS3={X 1527,Y 200,Z 713,A 128,B 85,C 22}
POS4={X 1527,Y 352,Z 713,A 128,B 85,C 22}
FOR I=1 TO 16
    $OUT[I]=FALSE
ENDFOR
PTP HOME
LIN POS0
TRIGGER WHEN DISTANCE=0 DELAY=40 DO $OUT[1]=TRUE
TRIGGER WHEN PATH=-30 DELAY=0 DO SP1(2) PRIO=-1
LIN POS1
TRIGGER WHEN DISTANCE=1 DELAY=-50 DO ADHESIVE=TRUE
TRIGGER WHEN PATH=180 DELAY=55 DO PULSE($OUT[4],TRUE,0.9)
TRIGGER WHEN PATH=0 DELAY=40 DO $OUT[6]=TRUE
LIN POS2 C_DIS
TRIGGER WHEN DISTANCE=0 DELAY=40 DO PULSE ($OUT[5],TRUE,1.4 )
TRIGGER WHEN PATH=-20 DELAY=-15 DO $OUT[8]=TRUE
LIN POS3 C_DIS
TRIGGER WHEN DISTANCE=1 DELAY=-15 DO SP1 (7) PRIO=-1
LIN POS4
PTP HOME
END
DEF SP1 (NO :IN )
INT NO
IF $IN[1]==TRUE THEN
    $OUT[NO]=TRUE
ENDIF
END
)";
constexpr const char* kTrigDat =
    "DEFDAT TRIG\nDECL POS POS0\nDECL POS POS1\nDECL POS POS2\nDECL POS POS3\nDECL POS POS4\n"
    "ENDDAT\n";

/// Distance of a point from the segment a-b and its position along it (mm from a).
struct Along {
  double off, at;
};
Along along(double x, double y, double ax, double ay, double bx, double by) {
  const double dx = bx - ax, dy = by - ay, l = std::hypot(dx, dy);
  const double t = ((x - ax) * dx + (y - ay) * dy) / l;
  return {std::abs((x - ax) * dy - (y - ay) * dx) / l, t};
}

TEST_F(Interrupts, ManualTrigSwitchesAtTheProgrammedPoints) {
  auto r = load("trig", kTrigSrc, kTrigDat);
  ASSERT_TRUE(r && begin(*r));
  set_input(*r, 1, true);
  ASSERT_TRUE(run_to_end(*r)) << r->interpreter().error().message() << " at " << r->error_place();
  auto first_on = [&](int out) -> const OutEvent* {
    for (const auto& e : log_.events) {
      if (e.out == out && e.value) return &e;
    }
    return nullptr;
  };
  auto first_off = [&](int out) -> const OutEvent* {
    for (const auto& e : log_.events) {
      if (e.out == out && !e.value) return &e;
    }
    return nullptr;
  };
  std::string log;
  for (const auto& e : log_.events) {
    log += std::to_string(e.t) + " $OUT[" + std::to_string(e.out) + "]=" + (e.value ? "T" : "F") +
           " at " + std::to_string(e.x) + "," + std::to_string(e.y) + "\n";
  }
  for (int out : {1, 2, 3, 4, 5, 6, 7, 8}) ASSERT_NE(first_on(out), nullptr) << out << "\n" << log;
  const double cycle_mm = 2000.0 * kIpo;  // at most $VEL.CP times one cycle
  // $OUT[2] (SP1(2), PATH=-30 before the exact point POS1): 30 mm before POS1 on POS0-POS1.
  {
    const OutEvent& e = *first_on(2);
    const Along a = along(e.x, e.y, 1564, -114, 1383, -14);
    const double len = std::hypot(1383 - 1564, -14 + 114);
    EXPECT_LT(a.off, 0.01);
    EXPECT_GE(a.at, len - 30 - 1e-6);
    EXPECT_LE(a.at, len - 30 + cycle_mm);
  }
  // $OUT[8] (PATH=-20 DELAY=-15 before POS3, approximated with 35 mm): 20 mm before POS3
  // less 15 ms of travel, i.e. already on the approximation contour near POS2-POS3.
  {
    const OutEvent& e = *first_on(8);
    const Along a = along(e.x, e.y, 1383, 200, 1527, 200);
    EXPECT_LT(a.off, 3.0);
    EXPECT_LT(a.at, 144 - 20);
    EXPECT_GT(a.at, 144 - 20 - 15e-3 * 2000 - cycle_mm);
  }
  // Order along the path: 1 (start of POS0-POS1 + 40 ms), 2, 3 and 6 around the corner POS2,
  // 5 after the corner, 8 before POS3, 4 (180 mm after POS2, past POS3), 7 just before POS4.
  auto t_on = [&](int out) { return first_on(out)->t; };
  EXPECT_LT(t_on(1), t_on(2));
  EXPECT_LT(t_on(2), t_on(3));
  EXPECT_LT(t_on(3), t_on(6));
  EXPECT_LT(t_on(5), t_on(6));  // the approximation start (+40 ms) is before its middle
  EXPECT_LT(t_on(6), t_on(8));
  EXPECT_LT(t_on(8), t_on(4));
  EXPECT_LT(t_on(4), t_on(7));
  // ADHESIVE 50 ms before and $OUT[6] 40 ms after the approximation middle at POS2.
  EXPECT_NEAR(t_on(6) - t_on(3), 0.090, kIpo + 1e-9);
  // $OUT[1] 40 ms after the start of LIN POS1 (the robot left POS0 then).
  EXPECT_LT(std::hypot(first_on(1)->x - 1564, first_on(1)->y + 114), 1.0);
  // $OUT[4] lies on POS3-POS4 (180 mm from POS2 = 144 mm to POS3 and 36 mm on), delayed 55 ms.
  {
    const OutEvent& e = *first_on(4);
    const Along a = along(e.x, e.y, 1527, 200, 1527, 352);
    EXPECT_LT(a.off, 3.0);  // near the approximation contour of POS3
    EXPECT_GT(a.at, 36);
    EXPECT_LT(a.at, 36 + 55e-3 * 2000 + cycle_mm);
  }
  // $OUT[7] (SP1(7), 15 ms before the exact point POS4): near POS4.
  {
    const OutEvent& e = *first_on(7);
    EXPECT_LT(std::hypot(e.x - 1527, e.y - 352), 15e-3 * 2000 + cycle_mm);
  }
  // The pulses last their time within one cycle.
  ASSERT_NE(first_off(4), nullptr);
  ASSERT_NE(first_off(5), nullptr);
  EXPECT_NEAR(first_off(4)->t - t_on(4), 0.9, kIpo + 1e-9);
  EXPECT_NEAR(first_off(5)->t - t_on(5), 1.4, kIpo + 1e-9);
}

// Timing property: a PATH trigger fires within the distance the path covers in one cycle of
// the requested point, for distances back from an exact point and forward through an
// approximated one.
TEST_F(Interrupts, PathTriggerWithinOneCycleOfThePoint) {
  for (int d : {-250, -120, -33, -5, 0}) {
    auto r = load("pathprop",
                  "DEF PATHPROP()\n"
                  "  BAS(#INITMOV,0)\n"
                  "  $OUT[1]=FALSE\n"
                  "  PTP {AXIS: A1 0,A2 -80,A3 100,A4 0,A5 30,A6 0}\n"
                  "  LIN {X 1000,Y -300,Z 1300,A 180,B 40,C 180}\n"
                  "  TRIGGER WHEN PATH=" +
                      std::to_string(d) +
                      " DELAY=0 DO $OUT[1]=TRUE\n"
                      "  LIN {X 1000,Y 300,Z 1300,A 180,B 40,C 180}\n"
                      "END\n");
    ASSERT_TRUE(r && begin(*r));
    ASSERT_TRUE(run_to_end(*r)) << r->interpreter().error().message();
    ASSERT_EQ(log_.events.size(), 1u) << d;
    const OutEvent& e = log_.events[0];
    const double want = 300.0 + d;
    // Switched in the first cycle at or after the point: 0 .. one cycle's travel beyond it.
    double v_cycle = 0;
    for (std::size_t k = 1; k < log_.trace.size(); ++k) {
      if (log_.trace[k].y >= want && log_.trace[k - 1].y < want) {
        v_cycle = log_.trace[k].y - log_.trace[k - 1].y;
      }
    }
    EXPECT_GE(e.y, want - 1e-6) << d;
    EXPECT_LE(e.y, want + v_cycle + 1e-6) << d;
    log_ = EventLog{};
  }
}

TEST_F(Interrupts, PathTriggerOnPtpIsRefusedWhenTheMotionRuns) {
  auto r = load("pathptp",
                "DEF PATHPTP()\n"
                "  BAS(#INITMOV,0)\n"
                "  PTP {AXIS: A1 0,A2 -80,A3 100,A4 0,A5 30,A6 0}\n"
                "  TRIGGER WHEN PATH=-10 DELAY=0 DO $OUT[1]=TRUE\n"
                "  PTP {AXIS: A1 10,A2 -80,A3 100,A4 0,A5 30,A6 0}\n"
                "END\n");
  ASSERT_TRUE(r && begin(*r));
  EXPECT_FALSE(run_to_end(*r));
  EXPECT_EQ(static_cast<int>(r->error().code), 9039);
  EXPECT_EQ(r->error().pos.line, 5u);
}

// Manual 8.2 "Canceling a motion": a reset drops the switching actions not executed yet.
TEST_F(Interrupts, ResetDeletesPendingTriggers) {
  auto r = load("trigcancel",
                "DEF TRIGCANCEL()\n"
                "  BAS(#INITMOV,0)\n"
                "  $OUT[1]=FALSE\n"
                "  PTP {AXIS: A1 0,A2 -80,A3 100,A4 0,A5 30,A6 0}\n"
                "  TRIGGER WHEN DISTANCE=1 DELAY=0 DO $OUT[1]=TRUE\n"
                "  PTP {AXIS: A1 60,A2 -80,A3 100,A4 0,A5 30,A6 0}\n"
                "END\n");
  ASSERT_TRUE(r && begin(*r));
  for (int i = 0; i < 5000 && r->motion()->state().axes[0] < 20; ++i) r->step();
  ASSERT_GT(r->motion()->state().axes[0], 20);
  ASSERT_TRUE(r->stop());
  ASSERT_TRUE(r->reset());
  for (int i = 0; i < 300; ++i) r->step();
  EXPECT_TRUE(log_.events.empty());
}

// ---- manual 7.5: complex events with $CYCFLAG ------------------------------------------------

// $CYCFLAG[3] = $IN[1] AND ($IN[2] OR $IN[3]) is updated every cycle; the interrupt on it
// triggers on each rise of the combination, within the cycle of the input change that makes
// it TRUE, and not while it stays TRUE through a change of its parts.
TEST_F(Interrupts, CycflagCombinesInputsForAnInterrupt) {
  auto r = load("cycev",
                "DEF CYCEV()\n"
                "  $TIMER[1]=0\n"
                "  $CYCFLAG[3] = $IN[1] AND ($IN[2] OR $IN[3])\n"
                "  INTERRUPT DECL 10 WHEN $CYCFLAG[3] DO IR_PROG()\n"
                "  INTERRUPT ON 10\n"
                "  WAIT SEC 2\n"
                "END\n"
                "DEF IR_PROG()\n"
                "  $TIMER[1]=$TIMER[1]+1\n"
                "  $OUT[1]=NOT $OUT[1]\n"
                "END\n");
  ASSERT_TRUE(r && begin(*r));
  struct Step {
    double t;
    int in;
    bool v;
  };
  // t (s), input, value: 1 alone; +2 -> rise; 3 on, 2 off -> stays TRUE; 1 off -> FALSE;
  // 1 on (3 still on) -> rise; 3 off -> FALSE; 2 on -> rise.
  const Step steps[] = {{0.1, 1, true},  {0.2, 2, true}, {0.3, 3, true},  {0.35, 2, false},
                        {0.5, 1, false}, {0.6, 1, true}, {0.8, 3, false}, {1.0, 2, true}};
  std::vector<double> rises;
  std::size_t k = 0;
  const auto* flag = r->image().find_static("$CYCFLAG");
  ASSERT_NE(flag, nullptr);
  ASSERT_TRUE(run_to_end(*r, [&] {
    while (k < std::size(steps) && r->robot_time_s() >= steps[k].t - 1e-9) {
      set_input(*r, static_cast<std::uint32_t>(steps[k].in), steps[k].v);
      if (k == 1 || k == 5 || k == 7) rises.push_back(r->robot_time_s());
      ++k;
    }
  }));
  EXPECT_EQ(value(*r, "$TIMER[1]"), 3);
  ASSERT_EQ(log_.events.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(log_.events[i].t, rises[i], 1e-9) << i;  // in the cycle of the change
  }
}

// ---- manual 7.2: motions in interrupt routines -----------------------------------------------

// The routine's motion waits until the motions the interrupted program has planned are done;
// the routine runs line by line (its approximated PTP stops exactly, the statement after it
// runs at the end point); then the interrupted program goes on.
TEST_F(Interrupts, MotionInARoutineWaitsForTheAdvanceRunAndRunsLineByLine) {
  auto r = load("irmove",
                "DEF IRMOVE()\n"
                "  BAS(#INITMOV,0)\n"
                "  $FLAG[1]=FALSE\n"
                "  PTP {AXIS: A1 0,A2 -80,A3 100,A4 0,A5 30,A6 0}\n"
                "  INTERRUPT DECL 5 WHEN $FLAG[1] DO GOAWAY()\n"
                "  INTERRUPT ON 5\n"
                "  PTP {AXIS: A1 40,A2 -80,A3 100,A4 0,A5 30,A6 0}\n"
                "  PTP {AXIS: A1 60,A2 -80,A3 100,A4 0,A5 30,A6 0}\n"
                "  PTP {AXIS: A1 0,A2 -80,A3 100,A4 0,A5 30,A6 0}\n"
                "  A1_END = $AXIS_ACT.A1\n"
                "END\n"
                "DEF GOAWAY()\n"
                "  A1_AT_START = $AXIS_ACT.A1\n"
                "  PTP {AXIS: A1 -30,A2 -80,A3 100,A4 0,A5 30,A6 0} C_PTP\n"
                "  A1_AFTER = $AXIS_ACT.A1\n"
                "  V_AFTER = $VEL_ACT\n"
                "END\n",
                "DEFDAT IRMOVE\nREAL A1_AT_START, A1_AFTER, V_AFTER, A1_END\nENDDAT\n");
  ASSERT_TRUE(r && begin(*r));
  bool flagged = false;
  double a1_max = -1e9, a1_at_routine_motion = std::nan(""), a1_prev = 0;
  const auto* flag = r->image().find_static("$FLAG");
  ASSERT_TRUE(run_to_end(*r, [&] {
    const double a1 = r->motion()->state().axes[0];
    if (!flagged && a1 > 10) {
      r->interpreter_mut().statics()[flag->first] = 1;
      flagged = true;
    }
    a1_max = std::max(a1_max, a1);
    // The first cycle in which A1 heads for -30 (below the program's lowest point 0).
    if (std::isnan(a1_at_routine_motion) && a1 < -1e-9) a1_at_routine_motion = a1_prev;
    a1_prev = a1;
  })) << r->interpreter().error().message();
  EXPECT_GT(value(*r, "A1_AT_START"), 10);  // the routine started during the first PTP
  EXPECT_LT(value(*r, "A1_AT_START"), 40);
  EXPECT_NEAR(a1_max, 60, 1e-6);                  // the planned PTPs to 40 and 60 ran first
  EXPECT_NEAR(value(*r, "A1_AFTER"), -30, 1e-3);  // line by line: at its end point
  EXPECT_NEAR(value(*r, "V_AFTER"), 0, 1e-9);
  // The program's motions had all been executed before the routine's; after the return it
  // reads where the routine left the robot.
  EXPECT_NEAR(value(*r, "A1_END"), -30, 1e-3);
  EXPECT_NEAR(a1_at_routine_motion, 0, 1e-6);  // the routine's PTP started at the last point
}

// ---- manual 5.5: ANSIG (ANIN ON into $TECHIN, ANOUT ON with DELAY) ------------------------

// The manual's program; its positions are declared in the data list. $ANIN[1] is 0.5 (so the
// adhesive branch runs) and the path sensor CORRECTION ($ANIN[5]) reads 0.2.
constexpr const char* kAnsigSrc = R"(DEF ANSIG ( )
EXT BAS (BAS_COMMAND :IN,REAL :IN )
DECL AXIS HOME
INT I
SIGNAL ADHESIVE $ANOUT[1]
SIGNAL CORRECTION $ANIN[5]
BAS (#INITMOV,0 )
HOME={AXIS: A1 0,A2 -90,A3 90,A4 0,A5 0,A6 0}
FOR I=1 TO 16
$ANOUT[I]=0
ENDFOR
PTP HOME
$ANOUT[3] = 0.7
IF $ANIN[1] >= 0 THEN
PTP POS1
ANIN ON $TECHIN[1] = 1 * CORRECTION + 0.1
ANOUT ON ADHESIVE = 0.5 * $VEL_ACT + 0.2 DELAY = -0.12
LIN POS2
CIRC INTERMEDPOS,POS3
ANOUT OFF ADHESIVE
ANIN OFF CORRECTION
PTP POS4
ENDIF
PTP HOME
END
)";
constexpr const char* kAnsigDat =
    "DEFDAT ANSIG\n"
    "DECL POS POS1={X 1000,Y -300,Z 1300,A 180,B 40,C 180}\n"
    "DECL POS POS2={X 1000,Y 300,Z 1300,A 180,B 40,C 180}\n"
    "DECL POS INTERMEDPOS={X 1050,Y 350,Z 1300,A 180,B 40,C 180}\n"
    "DECL POS POS3={X 1100,Y 300,Z 1300,A 180,B 40,C 180}\n"
    "DECL AXIS POS4={A1 20,A2 -80,A3 100,A4 0,A5 30,A6 0}\n"
    "ENDDAT\n";

TEST_F(Interrupts, ManualAnsigVelocityProportionalAdhesiveSetEarly) {
  auto r = load("ansig", kAnsigSrc, kAnsigDat);
  ASSERT_TRUE(r && begin(*r, "AUT"));  // at full speed (no T1 limit)
  InputEvent a1;
  a1.analog = true;
  a1.index = 1;
  a1.value = 0.5f;
  r->inject_input(a1);
  InputEvent a5 = a1;
  a5.index = 5;
  a5.value = 0.2f;
  r->inject_input(a5);
  struct S {
    double t, adhesive, v, techin, out3;
  };
  std::vector<S> log;
  const auto* anout = r->image().find_static("$ANOUT");
  const auto* techin = r->image().find_static("$TECHIN");
  ASSERT_TRUE(anout && techin);
  ASSERT_TRUE(run_to_end(*r,
                         [&] {
                           const auto& c = r->interpreter().statics();
                           log.push_back({r->robot_time_s(), std::bit_cast<float>(c[anout->first]),
                                          r->motion()->state().path_velocity_m_s,
                                          std::bit_cast<float>(c[techin->first]),
                                          std::bit_cast<float>(c[anout->first + 2])});
                         }))
      << r->interpreter().error().message() << " at " << r->error_place();
  // $ANOUT[3] = 0.7 stays; $TECHIN[1] = 1 * 0.2 + 0.1 while ANIN ON runs.
  EXPECT_NEAR(log.back().out3, 0.7, 1e-6);
  bool saw_techin = false;
  for (const S& x : log) saw_techin |= std::abs(x.techin - 0.3) < 1e-6;
  EXPECT_TRUE(saw_techin);
  // ADHESIVE leads 0.5 * $VEL_ACT + 0.2 by 120 ms: it equals the value computed from the
  // velocity 10 cycles later, taken from the main run's plan, in every cycle while ANOUT ON is
  // active (ADHESIVE above 0.2) -- also where the velocity starts or stops changing inside the
  // window, which no extrapolation from the past could know.
  const std::size_t lead = 10;  // 120 ms / 12 ms
  int compared = 0, unforeseeable = 0;
  for (std::size_t k = 2; k + lead + 1 < log.size(); ++k) {
    if (log[k].adhesive <= 0.2 + 1e-6 || log[k + lead].adhesive <= 0.2 + 1e-6) continue;
    // Not linear over [k-2, k+lead]: the second differences change in the window.
    bool linear = true;
    const double a0 = (log[k].v - log[k - 1].v);
    for (std::size_t j = k - 1; j <= k + lead; ++j) {
      linear &= std::abs((log[j].v - log[j - 1].v) - a0) < 1e-6;
    }
    ++compared;
    unforeseeable += linear ? 0 : 1;
    EXPECT_NEAR(log[k].adhesive, std::min(1.0, 0.5 * log[k + lead].v + 0.2), 1e-4) << k;
  }
  EXPECT_GT(compared, 40);
  EXPECT_GT(unforeseeable, 10);
}

// ANOUT ... DELAY=+t: the output follows the computed value t later (exactly, cycle by cycle).
TEST_F(Interrupts, AnoutDelayedFollowsTheValueLater) {
  auto r = load("anoutdel",
                "DEF ANOUTDEL()\n"
                "  SIGNAL GLUE $ANOUT[2]\n"
                "  BAS(#INITMOV,0)\n"
                "  PTP {AXIS: A1 0,A2 -80,A3 100,A4 0,A5 30,A6 0}\n"
                "  LIN {X 1000,Y -300,Z 1300,A 180,B 40,C 180}\n"
                "  ANOUT ON GLUE = 0.5 * $VEL_ACT + 0.1 DELAY=0.12 MAXIMUM=0.9\n"
                "  LIN {X 1000,Y 300,Z 1300,A 180,B 40,C 180}\n"
                "  ANOUT OFF GLUE\n"
                "END\n");
  ASSERT_TRUE(r && begin(*r, "AUT"));
  std::vector<std::pair<double, double>> log;  // (GLUE, $VEL_ACT) per tick
  const auto* anout = r->image().find_static("$ANOUT");
  ASSERT_TRUE(run_to_end(*r, [&] {
    log.emplace_back(std::bit_cast<float>(r->interpreter().statics()[anout->first + 1]),
                     r->motion()->state().path_velocity_m_s);
  })) << r->interpreter().error().message();
  std::size_t on = 0;
  while (on < log.size() && log[on].first < 0.1 - 1e-6) ++on;
  ASSERT_LT(on + 40, log.size());
  int compared = 0;
  for (std::size_t k = on + 12; k < log.size(); ++k) {
    if (log[k].first == log.back().first && k + 1 == log.size()) break;
    EXPECT_NEAR(log[k].first, std::min(0.9, 0.5 * log[k - 10].second + 0.1), 1e-4) << k;
    ++compared;
  }
  EXPECT_GT(compared, 30);
}

// ---- manual 5.4: PULSIG ------------------------------------------------------------------------

constexpr const char* kPulsigSrc = R"(DEF PULSIG ( )
EXT BAS (BAS_COMMAND :IN,REAL :IN )
DECL AXIS HOME
INT I
SIGNAL OTTO $OUT[13]
BAS (#INITMOV,0 )
HOME={AXIS: A1 0,A2 -90,A3 90,A4 0,A5 0,A6 0}
FOR I=1 TO 16
$OUT[I]=FALSE
ENDFOR
PULSE ($OUT[1],TRUE,2.1)
PTP HOME
OTTO=TRUE
PTP {A3 45,A5 30}
PULSE (OTTO,FALSE,1.7)
WAIT SEC 2
FOR I=1 TO 4
PULSE ($OUT[I],TRUE,1)
WAIT SEC 1
ENDFOR
TRIGGER WHEN DISTANCE=0 DELAY=50 DO PULSE ($OUT[8],TRUE,1.8)
LIN {X 1391,Y -319,Z 1138,A -33,B -28,C -157}
PTP HOME
CONTINUE
PULSE ($OUT[15],TRUE,3)
PULSE ($OUT[16],TRUE,3)
END
)";

TEST_F(Interrupts, ManualPulsigPulsesAtTheirTimesAndLengths) {
  auto r = load("pulsig", kPulsigSrc);
  ASSERT_TRUE(r && begin(*r, "AUT"));
  ASSERT_TRUE(run_to_end(*r)) << r->interpreter().error().message() << " at " << r->error_place();
  auto edges = [&](int out) {
    std::vector<OutEvent> v;
    for (const auto& e : log_.events) {
      if (e.out == out) v.push_back(e);
    }
    return v;
  };
  // $OUT[1]: at once for 2.1 s (before the BCO run), later once more for 1 s in the sequence.
  const auto o1 = edges(1);
  ASSERT_GE(o1.size(), 4u);
  EXPECT_TRUE(o1[0].value);
  EXPECT_LT(o1[0].t, 0.05);
  EXPECT_NEAR(o1[1].t - o1[0].t, 2.1, kIpo + 1e-9);
  // OTTO: TRUE after the BCO run, then a LOW pulse of 1.7 s only after the PTP has ended.
  const auto o13 = edges(13);
  ASSERT_EQ(o13.size(), 3u);
  EXPECT_TRUE(o13[0].value);
  EXPECT_FALSE(o13[1].value);
  EXPECT_TRUE(o13[2].value);
  EXPECT_NEAR(o13[2].t - o13[1].t, 1.7, kIpo + 1e-9);
  // Outputs 1-4 in sequence, 1 s each, the next starting when the previous ends.
  double prev_end = -1;
  for (int out = 1; out <= 4; ++out) {
    auto e = edges(out);
    ASSERT_GE(e.size(), 2u) << out;
    const OutEvent& on = e[e.size() - 2];
    const OutEvent& off = e.back();
    EXPECT_TRUE(on.value);
    EXPECT_NEAR(off.t - on.t, 1.0, kIpo + 1e-9) << out;
    if (prev_end >= 0) {
      EXPECT_NEAR(on.t, prev_end, kIpo + 1e-9) << out;
    }
    prev_end = off.t;
    EXPECT_GT(on.t, o13[2].t - kIpo);  // after the WAIT SEC 2 that follows the OTTO pulse
  }
  // $OUT[8]: 50 ms into the LIN, while moving, for 1.8 s.
  const auto o8 = edges(8);
  ASSERT_EQ(o8.size(), 2u);
  EXPECT_GT(o8[0].t, prev_end);
  EXPECT_NEAR(o8[1].t - o8[0].t, 1.8, kIpo + 1e-9);
  // $OUT[15] comes in the advance run (CONTINUE) before the robot is home; $OUT[16] only after
  // the HOME run, and it is still set at END.
  const auto o15 = edges(15), o16 = edges(16);
  ASSERT_GE(o15.size(), 1u);
  ASSERT_EQ(o16.size(), 1u);
  EXPECT_TRUE(o16[0].value);
  EXPECT_LT(o15[0].t, o16[0].t - 0.1);
  // $OUT[15] while the robot still had the HOME run ahead, $OUT[16] at HOME.
  const auto& home = log_.trace.back();
  EXPECT_GT(std::hypot(o15[0].x - home.x, o15[0].y - home.y, o15[0].z - home.z), 100.0);
  EXPECT_LT(std::hypot(o16[0].x - home.x, o16[0].y - home.y, o16[0].z - home.z), 1e-6);
  EXPECT_EQ(r->value_json("$OUT[16]").value_or(""), "true");
}

// ---- restrictions ----------------------------------------------------------------------------

struct Negative {
  const char* name;
  const char* src;
  int number;
  std::uint32_t line;
};

class InterruptErrors : public Interrupts, public ::testing::WithParamInterface<Negative> {};

TEST_P(InterruptErrors, StopWithTheirNumberAndPlace) {
  const Negative& n = GetParam();
  auto r = load(n.name, n.src);
  ASSERT_TRUE(r && begin(*r));
  EXPECT_FALSE(run_to_end(*r, [&] {
    if (r->robot_time_s() > 0.2) {
      const auto* flag = r->image().find_static("$FLAG");
      r->interpreter_mut().statics()[flag->first] = 1;
    }
  }));
  ASSERT_EQ(r->state(), ProgramState::Error);
  EXPECT_EQ(static_cast<int>(r->error().code), n.number) << r->error().message();
  EXPECT_EQ(r->error().pos.line, n.line) << r->error().message();
  EXPECT_GT(r->error().pos.col, 0u);
}

INSTANTIATE_TEST_SUITE_P(
    Restrictions, InterruptErrors,
    ::testing::Values(
        Negative{"brake_main", "DEF BRAKE_MAIN()\n  BRAKE\nEND\n", 9036, 2},
        Negative{"brakef_sub", "DEF BRAKEF_SUB()\n  SUB()\nEND\nDEF SUB()\n  BRAKE F\nEND\n", 9036,
                 5},
        Negative{"resume_main", "DEF RESUME_MAIN()\n  INT I\n  I = 1\n  RESUME\nEND\n", 9036, 4},
        // The interrupt is declared in the main program and the advance run is there too.
        Negative{"resume_level",
                 "DEF RESUME_LEVEL()\n  $FLAG[1]=FALSE\n  INTERRUPT DECL 5 WHEN $FLAG[1] DO IR()\n"
                 "  INTERRUPT ON 5\n  WAIT SEC 1\nEND\nDEF IR()\n  RESUME\nEND\n",
                 9037, 8},
        Negative{"advance_ir",
                 "DEF ADVANCE_IR()\n  $FLAG[1]=FALSE\n  INTERRUPT DECL 5 WHEN $FLAG[1] DO IR()\n"
                 "  INTERRUPT ON 5\n  WAIT SEC 1\nEND\nDEF IR()\n  $ADVANCE=1\nEND\n",
                 9038, 8}),
    [](const ::testing::TestParamInfo<Negative>& i) { return std::string(i.param.name); });

}  // namespace
