// The dashboard's HTTP and WebSocket server (Boost.Beast): serves the static page from a web
// root, a JSON snapshot at /api/snapshot, and live updates plus commands over /ws.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include "dashboard/model.h"

namespace krcell::dashboard {

struct ServerOptions {
  std::string address = "0.0.0.0";  ///< listen address; "127.0.0.1" for local-only
  unsigned short port = 8080;       ///< 0 = any free port (see DashboardServer::port())
  std::string web_root;             ///< folder with index.html, app.js ... and vendor/
  double max_rate_hz = 30;          ///< upper bound of updates per second sent to one client
  int threads = 1;                  ///< I/O threads
};

/// Lifecycle: construct, start() (binds; throws std::system_error naming address and port),
/// then run() on the calling thread or run_in_background(); stop() from any thread.
class DashboardServer {
 public:
  DashboardServer(DashboardModel& model, ServerOptions options);
  ~DashboardServer();
  DashboardServer(const DashboardServer&) = delete;
  DashboardServer& operator=(const DashboardServer&) = delete;

  void start();
  unsigned short port() const;  ///< the bound port (after start())
  void run();                   ///< blocks until stop()
  void run_in_background();     ///< starts options.threads I/O threads
  void stop();                  ///< closes the listener and all clients, joins threads

  std::size_t client_count() const;  ///< WebSocket clients connected now

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The web root used when none is given: $KRCELL_DASHBOARD_WEB, else <exe dir>/../share/krcell/
/// dashboard if it has an index.html, else the build tree's copy (compiled in).
std::string default_web_root();

}  // namespace krcell::dashboard
