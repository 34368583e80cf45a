// The dashboard's DDS adapter: discovers every cell and robot on the domain by topic name
// (krcell/<cell>/<robot>/<leaf>), subscribes to its topics with the types of cell/idl, feeds the
// DashboardModel with JSON (layout in docs/dashboard.md), and sends page commands as
// CommandRequest samples, matching CommandReply samples by (client_id, request_id).
#pragma once

#include <memory>
#include <string>

#include "dashboard/model.h"

namespace krcell::dashboard {

struct DdsSourceOptions {
  int domain = 0;
  std::string cell_filter;       ///< only this cell; empty = every cell
  std::string programs_dir;      ///< KRL sources (<module>.src, searched recursively) or empty
  std::string profile_xml;       ///< Fast DDS XML profile file, or empty
  std::string discovery_server;  ///< "host:port[;...]" or empty (simple discovery)
  std::string security_dir;      ///< `krcell security init` directory, or empty (no security)
  std::string security_identity = "operator";  ///< operator or monitor
  bool localhost_only = false;                 ///< UDP on 127.0.0.1 only (tests, one host)
  double reply_timeout_s = 5;                  ///< command replies later than this time out
  /// A robot whose state samples stop for this long is shown offline, even while its writer is
  /// still matched (a killed cell stays matched until its DDS participant lease expires).
  double stale_after_s = 2;
};

class DdsSource : public CommandSink {
 public:
  DdsSource(DashboardModel& model, DdsSourceOptions options);
  ~DdsSource() override;
  DdsSource(const DdsSource&) = delete;
  DdsSource& operator=(const DdsSource&) = delete;

  /// Creates the participant and starts discovery. Throws std::runtime_error with the reason.
  void start();
  /// Deletes every DDS entity; pending commands get a timeout reply. Idempotent.
  void stop();

  /// False if command writers cannot be created (e.g. a monitor identity under DDS Security).
  /// Known after the first robot was discovered; true before.
  bool commands_possible() const;

  /// Non-blocking: writes the request and returns; `done` runs on the reply, a refusal, or
  /// after reply_timeout_s.
  void submit(const Command& command, std::function<void(CommandReply)> done) override;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace krcell::dashboard
