// `krcell monitor` as a stand-alone executable for the tests (the krcell CLI calls the same
// monitor_main).
#include "monitor.h"

int main(int argc, char** argv) {
  return krcell::dds::monitor_main(argc, argv);
}
