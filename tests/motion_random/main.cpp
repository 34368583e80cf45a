// krcell_motion_random: seeded random KRL motion programs run through `krcell run --fast`, with
// the trace properties of issue 4 checked on every cycle (see motion_random.h).
//
//   krcell_motion_random --krcell build/bin/krcell --count 40 --seed 1
//       [--robot kr6-2 --robot kr6-r900-sixx] [--blocks 12] [--work DIR] [--keep]
//
// Program i uses seed S + i and robot i mod (number of robots). A failure prints the seed, the
// robot, every violated property and the program text; the exit code is then 1.
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "motion_random.h"

namespace fs = std::filesystem;
using namespace krcell;

namespace {

int usage() {
  std::cerr << "usage: krcell_motion_random --krcell PATH [--count N] [--seed S] [--robot NAME]..."
               " [--blocks B] [--work DIR] [--keep]\n";
  return 2;
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') {
      q += "'\\''";
    } else {
      q += c;
    }
  }
  return q + "'";
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  std::string krcell_bin, work;
  std::uint64_t seed = 1;
  long count = 20;
  int blocks = 12;
  bool keep = false;
  std::vector<std::string> robots;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--krcell") {
      krcell_bin = value();
    } else if (a == "--count") {
      count = std::stol(value());
    } else if (a == "--seed") {
      seed = std::stoull(value());
    } else if (a == "--robot") {
      robots.push_back(value());
    } else if (a == "--blocks") {
      blocks = std::stoi(value());
    } else if (a == "--work") {
      work = value();
    } else if (a == "--keep") {
      keep = true;
    } else {
      return usage();
    }
  }
  if (krcell_bin.empty() || count < 1 || blocks < 2) return usage();
  if (robots.empty()) robots = {"kr6-2", "kr6-r900-sixx"};
  const char* env_dir = std::getenv("KRCELL_ROBOTS_DIR");
  const fs::path robots_dir = env_dir && *env_dir ? fs::path(env_dir) : fs::path(KRCELL_ROBOTS_DIR);
  std::vector<motion::RobotModel> models;
  for (const std::string& r : robots) {
    try {
      models.push_back(motion::find_robot_model(robots_dir, r));
    } catch (const motion::RobotModelError& e) {
      std::cerr << "--robot " << r << ": " << e.what() << "\n";
      return 2;
    }
  }
  if (work.empty()) {
    work = (fs::temp_directory_path() / ("krcell_motion_random_" + std::to_string(::getpid())))
               .string();
  }
  fs::create_directories(work);

  long failed = 0, rows_total = 0;
  for (long n = 0; n < count; ++n) {
    const std::uint64_t s = seed + static_cast<std::uint64_t>(n);
    const motion::RobotModel& model = models[static_cast<std::size_t>(n) % models.size()];
    const motion_random::GenProgram prog = motion_random::generate(model, s, blocks);
    const fs::path dir = fs::path(work) / std::to_string(s);
    fs::create_directories(dir);
    const fs::path src = dir / (prog.name + ".src");
    {
      std::ofstream out(src);
      out << prog.text;
    }
    const fs::path trace = dir / "trace.csv", events = dir / "events.jsonl", log = dir / "log.txt";
    const std::string cmd =
        quote(krcell_bin) + " run --fast --no-persist --mode AUT --max-time 900" + " --robot " +
        quote(model.name) + " --trace " + quote(trace.string()) + " --events " +
        quote(events.string()) + " " + quote(src.string()) + " > " + quote(log.string()) + " 2>&1";
    const int st = std::system(cmd.c_str());
    std::vector<std::string> fails;
    if (st == -1 || !WIFEXITED(st) || WEXITSTATUS(st) != 0) {
      fails.push_back("krcell run exit status " +
                      std::to_string(WIFEXITED(st) ? WEXITSTATUS(st) : -1) + ": " + slurp(log));
    }
    std::vector<motion_random::TraceRow> rows;
    std::vector<motion_random::TraceEvent> evs;
    std::string err;
    if (!motion_random::read_trace(trace.string(), rows, err) ||
        !motion_random::read_events(events.string(), evs, err)) {
      fails.push_back(err);
    } else {
      rows_total += static_cast<long>(rows.size());
      const std::vector<std::string> f =
          motion_random::check_trace(model, prog, rows, evs, motion_random::CheckLimits{});
      fails.insert(fails.end(), f.begin(), f.end());
    }
    if (!fails.empty()) {
      ++failed;
      std::cout << "FAIL seed " << s << " robot " << model.name << " (files in " << dir.string()
                << ")\n";
      for (const std::string& f : fails) std::cout << "  " << f << "\n";
      std::cout << "---- program " << src.filename().string() << " ----\n" << prog.text << "----\n";
    } else if (!keep) {
      fs::remove_all(dir);
    }
  }
  std::cout << count - failed << " of " << count << " random programs passed (seeds " << seed
            << ".." << seed + static_cast<std::uint64_t>(count) - 1 << ", " << rows_total
            << " IPO cycles checked)\n";
  if (failed == 0 && !keep) fs::remove_all(work);
  return failed == 0 ? 0 : 1;
}
