// A stand-alone `krcell edit` for the CLI-level tests (the same entry the krcell program uses).
#include <string>
#include <vector>

#include "edit/usage.h"

int main(int argc, char** argv) {
  std::vector<char*> args(argv, argv + argc);
  static char name[] = "edit";
  args[0] = name;
  return krcell::edit::edit_main(static_cast<int>(args.size()), args.data());
}
