// Subcommands of the krcell program. Each takes the arguments after its name (argv[0] is
// "krcell <name>") and returns the process exit code: 0 success, 1 findings (e.g. compile
// errors), 2 usage errors; commands define further codes in their --help.
#pragma once

#include <string_view>

namespace krcell::cli {

struct Command {
  std::string_view name;
  std::string_view summary;
  int (*main)(int argc, char** argv);
};

int check_main(int argc, char** argv);
int serve_main(int argc, char** argv);
int init_main(int argc, char** argv);
int errors_main(int argc, char** argv);
int run_main(int argc, char** argv);
int disasm_main(int argc, char** argv);
#ifdef KRCELL_WITH_VISION
int vision_main(int argc, char** argv);
int camera_main(int argc, char** argv);
int calibrate_main(int argc, char** argv);
#endif

}  // namespace krcell::cli
