// The dashboard's data model: the latest JSON document per cell, robot and topic, fanned out to
// any number of WebSocket clients, and the path of page commands to a CommandSink.
//
// Producers (the DDS adapter, the test feeder) call publish()/set_online() from any thread.
// These calls build the envelope text outside any lock and then swap one shared pointer under a
// mutex held for a few instructions: they never wait for a client, a socket or the network.
// Consumers (one per WebSocket client) ask for everything newer than the sequence number they
// last saw; a slow client therefore skips intermediate samples instead of queueing them.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

namespace krcell::dashboard {

/// Topics a cell publishes for each robot (the last part of `krcell/<cell>/<robot>/<topic>`).
/// The JSON layout of each `data` document is described in docs/dashboard.md.
inline constexpr std::string_view kTopics[] = {"state",       "io",        "messages", "plugins",
                                               "calibration", "datalists", "config",   "program"};

/// True if `topic` is one of kTopics.
bool is_known_topic(std::string_view topic);

/// A command from the page, addressed to one robot of one cell.
struct Command {
  std::string cell;
  std::string robot;
  std::string name;       ///< one of kCommandNames
  std::string args_json;  ///< the JSON object of arguments, "{}" if none (already validated)
};

/// Page commands the dashboard accepts and forwards; anything else is refused by the server.
inline constexpr std::string_view kCommandNames[] = {"start",    "stop", "reset",
                                                     "override", "ack",  "answer"};

/// True if `name` is one of kCommandNames.
bool is_known_command(std::string_view name);

/// Result of a command as the cell (or the dashboard itself) answers it.
struct CommandReply {
  /// 0 = accepted/done; the cell's result codes otherwise. Codes the dashboard itself produces:
  /// kRefusedPermission, kRefusedUnknown, kRefusedNoSink, kRefusedBadArgs, kTimeout, kFailed.
  int code = 0;
  std::string text;

  static constexpr int kRefusedPermission = 4001;  ///< dashboard identity has no operator right
  static constexpr int kRefusedUnknown = 4002;     ///< unknown command, cell or robot
  static constexpr int kRefusedNoSink = 4003;      ///< no command path configured (read-only)
  static constexpr int kRefusedBadArgs = 4004;     ///< malformed or out-of-range arguments
  static constexpr int kTimeout = 4005;            ///< no reply from the cell in time
  static constexpr int kFailed = 4006;             ///< the request could not be sent
};

/// Where page commands go. Implemented by the DDS adapter (request/reply topics) and by test
/// feeders. submit() MUST NOT block: it starts the request and returns; `done` is called exactly
/// once, from any thread, with the reply (or an error reply on timeout). `done` is cheap and
/// thread-safe.
class CommandSink {
 public:
  virtual ~CommandSink() = default;
  virtual void submit(const Command& command, std::function<void(CommandReply)> done) = 0;
};

/// One stored document, ready to send: the full envelope text (see docs/dashboard.md).
struct Entry {
  std::uint64_t seq = 0;
  std::shared_ptr<const std::string> envelope;
};

class DashboardModel {
 public:
  DashboardModel() = default;
  DashboardModel(const DashboardModel&) = delete;
  DashboardModel& operator=(const DashboardModel&) = delete;

  /// Stores the latest document of a topic; `data_json` must be one JSON value (normally an
  /// object). Thread-safe, non-blocking (see the file comment). Marks the robot online.
  void publish(std::string_view cell, std::string_view robot, std::string_view topic,
               std::string_view data_json);

  /// Marks a robot online (a writer of its topics is alive) or offline (cell gone). The page
  /// keeps the last data of an offline robot and shows it as stale.
  void set_online(std::string_view cell, std::string_view robot, bool online);

  /// Forgets a robot entirely (the page removes it).
  void remove(std::string_view cell, std::string_view robot);

  /// Sequence number of the newest change (0 before the first one).
  std::uint64_t seq() const { return seq_.load(std::memory_order_acquire); }

  /// Appends every entry changed after `since` to `out` and returns the newest sequence number
  /// included (or `since` if nothing changed). since = 0 gives the full current picture.
  std::uint64_t collect_since(std::uint64_t since, std::vector<Entry>& out) const;

  /// The same as one JSON array text (for the HTTP snapshot endpoint and tests).
  std::string snapshot_json() const;

  /// Whether this dashboard may send moving/changing commands (operator permission of its DDS
  /// identity; false for a monitor-only identity). Shown on the page, enforced by the server.
  void set_operator(bool allowed, std::string identity);
  bool operator_allowed() const { return operator_.load(std::memory_order_acquire); }
  std::string identity() const;

  /// Files the page may load (e.g. annotated calibration images): `url` must start with
  /// "/files/"; the server answers GET url with the file at `path`. Only registered URLs are
  /// served. Thread-safe.
  void set_file(std::string url, std::string path);
  /// The path registered for `url`, or "".
  std::string file_for(std::string_view url) const;

  /// The command path; nullptr = read-only dashboard. The sink must outlive the model's use.
  void set_command_sink(CommandSink* sink) { sink_.store(sink, std::memory_order_release); }
  CommandSink* command_sink() const { return sink_.load(std::memory_order_acquire); }

 private:
  using Key = std::tuple<std::string, std::string, std::string>;  // cell, robot, topic
  void store(Key key, std::string envelope);

  mutable std::mutex mutex_;  // guards entries_ and identity_; held only to swap pointers
  std::map<Key, Entry> entries_;
  using RobotId = std::pair<std::string, std::string>;  // cell, robot
  std::map<RobotId, bool> online_;
  std::map<std::string, std::string, std::less<>> files_;  // url -> path
  std::atomic<std::uint64_t> seq_{0};
  std::atomic<bool> operator_{false};
  std::string identity_;
  std::atomic<CommandSink*> sink_{nullptr};
};

/// Quotes `s` as a JSON string literal (UTF-8 passes, other bytes are read as Latin-1).
std::string json_quote(std::string_view s);

}  // namespace krcell::dashboard
