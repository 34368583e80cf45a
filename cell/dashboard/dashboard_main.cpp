#include "dashboard/dashboard_main.h"

#include <CLI/CLI.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <exception>
#include <iostream>
#include <memory>
#include <string>

#include "dashboard/model.h"
#include "dashboard/server.h"
#ifdef KRCELL_DASHBOARD_WITH_DDS
#include "dashboard/dds_source.h"
#endif

namespace krcell::dashboard {

int dashboard_main(int argc, char** argv) {
  const std::string prog = argc > 0 ? argv[0] : "krcell dashboard";
  CLI::App app{
      "Monitoring dashboard: joins the DDS domain, discovers every cell and robot and serves a\n"
      "web page with live data over WebSocket. Exit codes: 0 clean shutdown, 1 start-up failure,\n"
      "2 usage.",
      prog};
  ServerOptions server;
  bool read_only = false;
  std::string identity = "dashboard";
#ifdef KRCELL_DASHBOARD_WITH_DDS
  DdsSourceOptions dds;
  app.add_option("--domain", dds.domain, "DDS domain id (default 0)")->check(CLI::Range(0, 232));
  app.add_option("--cell", dds.cell_filter, "show only this cell (default: every cell)");
  app.add_option("--programs", dds.programs_dir,
                 "folder with KRL sources (<module>.src) for cells that do not publish their\n"
                 "program text (the program topic); the published text wins");
  app.add_option("--profile", dds.profile_xml, "Fast DDS XML profile file (QoS, discovery server)");
  app.add_option("--reply-timeout", dds.reply_timeout_s, "seconds to wait for a command reply")
      ->check(CLI::PositiveNumber);
  app.add_option("--stale-after", dds.stale_after_s,
                 "seconds without state samples after which a cell is shown offline (default 2)")
      ->check(CLI::Range(0.1, 3600.0));
  app.add_option("--discovery-server", dds.discovery_server,
                 "Fast DDS discovery server(s) host:port[;host:port] (default: simple discovery)");
  app.add_option("--security", dds.security_dir,
                 "DDS Security directory from `krcell security init` (default: security off)");
  app.add_option("--security-identity", dds.security_identity,
                 "identity in the security directory: operator (default) or monitor");
  app.add_flag("--localhost-only", dds.localhost_only, "DDS over 127.0.0.1 only");
#endif
  app.add_option("--port", server.port, "HTTP port (default 8080, 0 = any free port)");
  app.add_option("--address", server.address, "listen address (default 0.0.0.0)");
  app.add_option("--web-root", server.web_root, "folder of the page (default: the built copy)");
  app.add_option("--max-rate", server.max_rate_hz, "updates per second per page (default 30)")
      ->check(CLI::Range(0.5, 1000.0));
  app.add_option("--threads", server.threads, "I/O threads (default 1)")->check(CLI::Range(1, 64));
  app.add_flag("--read-only", read_only,
               "monitor identity: the page shows control buttons greyed out, commands refused");
  app.add_option("--identity", identity, "name of this dashboard's identity, shown on the page");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

#ifdef KRCELL_DASHBOARD_WITH_DDS
  // A monitor identity may only read: show the page read-only from the start.
  if (!dds.security_dir.empty() && dds.security_identity == "monitor") read_only = true;
#endif
  DashboardModel model;
  model.set_operator(!read_only, identity);
  try {
#ifdef KRCELL_DASHBOARD_WITH_DDS
    auto source = std::make_unique<DdsSource>(model, dds);
    source->start();
    model.set_command_sink(source.get());
#else
    std::cerr << prog
              << ": built without the DDS adapter (cell/idl missing): no cell will appear\n";
#endif
    DashboardServer http(model, server);
    http.start();
    std::cout << "krcell dashboard: http://"
              << (server.address == "0.0.0.0" ? "localhost" : server.address) << ":" << http.port()
              << "/" << std::endl;
    boost::asio::io_context signals_ctx;
    boost::asio::signal_set signals(signals_ctx, SIGINT, SIGTERM);
    signals.async_wait([&](const boost::system::error_code&, int) { http.stop(); });
    http.run_in_background();
    signals_ctx.run();  // returns after the signal handler ran
    model.set_command_sink(nullptr);
#ifdef KRCELL_DASHBOARD_WITH_DDS
    source->stop();
#endif
  } catch (const std::exception& e) {
    std::cerr << prog << ": " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace krcell::dashboard
