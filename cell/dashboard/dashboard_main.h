// `krcell dashboard`: the monitoring dashboard process (docs/dashboard.md).
#pragma once

namespace krcell::dashboard {

/// Entry point of `krcell dashboard [--port 8080] ...`. argv[0] is the program name shown in
/// messages. Returns 0 after a clean shutdown (SIGINT/SIGTERM), 1 on start-up failure (port in
/// use, DDS participant refused), 2 on usage errors.
int dashboard_main(int argc, char** argv);

}  // namespace krcell::dashboard
