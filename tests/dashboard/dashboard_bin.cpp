// `krcell dashboard` as a test executable, until the CLI links the dashboard library.
#include "dashboard/dashboard_main.h"

int main(int argc, char** argv) {
  return krcell::dashboard::dashboard_main(argc, argv);
}
