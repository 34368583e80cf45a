// krcell: an open robot controller for KUKA KRL programs. Git-style subcommands.
#include <cstring>
#include <iostream>
#include <span>
#include <string>

#include "commands.h"
#ifdef KRCELL_WITH_EDIT
#include "edit/usage.h"
#endif
#ifdef KRCELL_WITH_DDS
#include "dds/monitor.h"
#include "dds/security.h"
#endif
#ifdef KRCELL_WITH_DASHBOARD
#include "dashboard/dashboard_main.h"
#endif

namespace krcell::cli {
namespace {

constexpr Command kCommands[] = {
    {"check", "check KRL files like the controller's compiler and linker", check_main},
    {"run", "run a KRL program on the default cell (virtual clock with --fast)", run_main},
    {"disasm", "print the bytecode of KRL programs", disasm_main},
    {"errors", "list the error numbers (--markdown for docs/errors.md)", errors_main},
    {"serve", "run a cell: program, plugins and DDS (--config CELL.yaml)", serve_main},
    {"init", "create a new cell directory (cell.yaml and a robot root R1)", init_main},
#ifdef KRCELL_WITH_EDIT
    {"edit", krcell::edit::kEditSummary, krcell::edit::edit_main},
#endif
#ifdef KRCELL_WITH_DDS
    {"monitor", "terminal dashboard of the cells on DDS", krcell::dds::monitor_main},
    {"security", "DDS Security: 'init DIR' creates CA, identities, governance, permissions",
     krcell::dds::security_main},
#endif
#ifdef KRCELL_WITH_DASHBOARD
    {"dashboard", "web dashboard over DDS for any number of cells",
     krcell::dashboard::dashboard_main},
#endif
#ifdef KRCELL_WITH_VISION
    {"vision", "AprilTag detection and tracking (detect, track)", vision_main},
    {"camera", "camera calibration and hand-eye placement (calibrate, handeye)", camera_main},
    {"calibrate", "calibrate a base frame from AprilTag images", calibrate_main},
#endif
};

void usage(std::ostream& os) {
  os << "usage: krcell <command> [options] [args]\n\n"
        "An open robot controller that runs KUKA KRL programs.\n\ncommands:\n";
  for (const Command& c : kCommands) {
    os << "  " << c.name << std::string(10 - std::min<std::size_t>(9, c.name.size()), ' ')
       << c.summary << "\n";
  }
  os << "\nRun 'krcell <command> --help' for the options of a command.\n";
}

}  // namespace
}  // namespace krcell::cli

int main(int argc, char** argv) {
  using namespace krcell::cli;
  if (argc < 2) {
    usage(std::cerr);
    return 2;
  }
  const std::string_view name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    usage(std::cout);
    return 0;
  }
  if (name == "--version") {
    std::cout << "krcell " << KRCELL_VERSION << "\n";
    return 0;
  }
  for (const Command& c : kCommands) {
    if (c.name == name) {
      std::string prog = std::string("krcell ") + argv[1];
      argv[1] = prog.data();
      return c.main(argc - 1, argv + 1);
    }
  }
  std::cerr << "krcell: unknown command '" << name << "'\n";
  usage(std::cerr);
  return 2;
}
