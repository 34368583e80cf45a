// A program run on the virtual clock, tick by tick, for the controller, dialog, interrupt, stop
// and DIGIN tests: load a program from text, step it, read its values; RunFixture adds an event
// log of $OUT changes with the time.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vm/program_run.h"

namespace krcell::vm::testing {

/// Records the changes of $OUT[1..n] with robot time.
class OutLog : public TickObserver {
 public:
  struct Event {
    double t = 0;
    int out = 0;
    bool value = false;
  };
  explicit OutLog(int n = 16) : last_(static_cast<std::size_t>(n), false) {}
  void tick(const ProgramRun& r) override {
    const StaticVar* o = r.image().find_static("$OUT");
    const auto& cells = r.interpreter().statics();
    for (std::size_t k = 0; k < last_.size(); ++k) {
      const bool v = cells[o->first + k] != 0;
      if (v != last_[k]) {
        events.push_back(Event{r.robot_time_s(), static_cast<int>(k + 1), v});
        last_[k] = v;
      }
    }
  }
  /// Time of the first change of output `out` to `value`, or -1.
  double first(int out, bool value = true) const {
    for (const Event& e : events) {
      if (e.out == out && e.value == value) return e.t;
    }
    return -1;
  }
  std::vector<Event> events;

 private:
  std::vector<bool> last_;
};

class ProgramFixture : public ::testing::Test {
 protected:
  /// `dat`: the program's data list ("" for none).
  std::unique_ptr<ProgramRun> load(const std::string& name, const std::string& src,
                                   const std::string& dat = {}) {
    dir_ = std::filesystem::temp_directory_path() /
           ("krcell-rt-" + std::to_string(::getpid()) + "-" + name);
    std::filesystem::create_directories(dir_);
    const auto f = dir_ / (name + ".src");
    std::ofstream(f) << src;
    if (!dat.empty()) std::ofstream(dir_ / (name + ".dat")) << dat;
    krl::DiagnosticSink diags;
    auto run = ProgramRun::load(f.string(), {}, checked_, diags);
    if (run == nullptr) {
      std::string why;
      if (checked_) {
        for (const auto& d : checked_->user_diagnostics()) {
          why += std::to_string(d.loc.line) + ":" + std::to_string(d.number()) + " " + d.message() +
                 "\n";
        }
      }
      for (const auto& d : diags.all())
        why += std::to_string(d.number()) + " " + d.message() + "\n";
      ADD_FAILURE() << "does not compile:\n" << why;
    }
    return run;
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  /// Steps until `done` holds (checked before each tick) or max_ticks; true if it held.
  static bool step_until(ProgramRun& r, const std::function<bool()>& done, int max_ticks = 5000) {
    for (int i = 0; i < max_ticks; ++i) {
      if (done()) return true;
      r.step();
    }
    return done();
  }
  static void steps(ProgramRun& r, int n) {
    for (int i = 0; i < n; ++i) r.step();
  }
  static double value(const ProgramRun& r, const std::string& path) {
    const auto v = r.value_json(path);
    if (!v || *v == "null") return std::nan("");
    if (*v == "true") return 1;
    if (*v == "false") return 0;
    return std::stod(*v);
  }
  static void set_input(ProgramRun& r, std::uint32_t index, bool v) {
    InputEvent ev;
    ev.index = index;
    ev.value = v ? 1.0f : 0.0f;
    r.inject_input(ev);
  }
  static bool out(const ProgramRun& r, std::uint32_t index) {
    const StaticVar* o = r.image().find_static("$OUT");
    return r.interpreter().statics()[o->first + index - 1] != 0;
  }
  /// A system variable's first cell (e.g. "$STOPMESS").
  static std::uint32_t cell(const ProgramRun& r, const char* name) {
    const StaticVar* v = r.image().find_static(name);
    EXPECT_NE(v, nullptr) << name;
    return v ? v->first : 0;
  }
  std::unique_ptr<krl::CheckResult> checked_;
  std::filesystem::path dir_;
};

class RunFixture : public ProgramFixture {
 protected:
  RunOptions options() {
    RunOptions o;
    o.observer = &log_;
    return o;
  }
  OutLog log_;
};

}  // namespace krcell::vm::testing
