// `krcell monitor`: a terminal dashboard over DDS for any number of cells.
#pragma once

namespace krcell::dds {

// argv[0] is "monitor". See the usage text in monitor.cpp (`krcell monitor --help`).
int monitor_main(int argc, char** argv);

}  // namespace krcell::dds
