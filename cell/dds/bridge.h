// The cell's DDS face: publishes CellSnapshots and the other state of one robot on DDS and
// takes commands from DDS, without DDS types in this header.
//
// Threads:
//  - the controller thread (the IPO tick) calls publish*(), poll_commands(); these are
//    non-blocking, allocation-free and lock-free in steady state (publish_config excepted);
//  - the bridge's publisher thread drains the snapshot buffers and writes to DDS;
//  - Fast DDS's own threads receive commands and queue them.
// publish*() and poll_commands() must be called from the same thread (the tick), because the
// command rules read the mode and the message window of the last published snapshot.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "commands.h"
#include "participant.h"
#include "snapshot.h"

namespace krcell::dds {

struct BridgeConfig {
  std::string cell = "cell";  // topic names: krcell/<cell>/<robot>/...
  std::string robot = "robot";
  ParticipantOptions participant;
  // State, I/O and ROS 2 mirrors are published at most this often; 0 = every snapshot (every
  // IPO tick). Intermediate snapshots are skipped, never queued.
  double publish_rate_hz = 0;
  bool ros2_mirrors = true;
  // SCHED_FIFO priority (1..99) for the publisher thread; 0 = normal scheduling. When the OS
  // refuses it, the bridge runs with normal scheduling and stats().publisher_realtime is false.
  int publisher_rt_priority = 0;
  std::size_t command_queue = 32;  // requests waiting for poll_commands; more get RESULT_BUSY
  std::size_t event_queue = 256;   // datalist changes and calibrations waiting for the thread
};

struct BridgeStats {
  std::uint64_t states_published = 0;
  std::uint64_t commands_received = 0;
  std::uint64_t commands_executed = 0;  // handed to the CommandHandler
  std::uint64_t commands_refused = 0;   // refused by the bridge's rules
  std::uint64_t commands_busy = 0;
  std::uint64_t events_dropped = 0;  // datalist/calibration queue full
  std::uint64_t replies_dropped = 0;
  std::uint64_t write_errors = 0;
  bool publisher_realtime = false;  // the publisher thread runs with SCHED_FIFO
};

// Checks a command against the bridge's rules (arguments, #EX for start, pending
// acknowledgement for moving commands). Ok means: hand it to the controller.
struct Command {
  CommandKind kind = CommandKind::Stop;
  Name name;
  Text value;
  std::int64_t number = 0;
  double real_value = 0;
  bool flag = false;
};
CommandResult check_command(const Command& c, Mode mode, bool ack_pending,
                            std::uint32_t input_count) noexcept;

class Bridge {
 public:
  // Creates the participant, topics, writers and readers and starts the publisher thread.
  // Throws DdsError with the reason.
  explicit Bridge(const BridgeConfig& config);
  ~Bridge();  // stops the thread and deletes all DDS entities
  Bridge(const Bridge&) = delete;
  Bridge& operator=(const Bridge&) = delete;

  // --- tick side: MUST be non-blocking; no allocation, no lock -------------------------------
  // State and I/O of this tick (latest value wins; the publisher thread is woken).
  void publish(const CellSnapshot& state, const IoSnapshot& io) noexcept;
  // Message window / plugin health: call when they changed (latest value wins).
  void publish_messages(const MessageList& messages) noexcept;
  void publish_plugins(const PluginHealthList& plugins) noexcept;
  // Events, queued in order; false (and counted in stats) when the queue is full.
  bool publish_calibration(const Calibration& c) noexcept;
  bool publish_datalist_change(const DatalistChange& c) noexcept;
  // Executes up to max_commands queued commands through the handler and queues their replies.
  // Returns the number of commands taken from the queue.
  int poll_commands(CommandHandler& handler, int max_commands = 8) noexcept;
  // Replies to the deferred command of this kind (CommandResult::later()); false if none waits.
  bool complete(CommandKind kind, const CommandResult& result) noexcept;

  // --- not real-time: start-up or when tools/bases change -------------------------------------
  void publish_config(const CellConfig& config);  // written at once, TRANSIENT_LOCAL
  // The selected program's text (krcell/<cell>/<robot>/program): at start-up, on select and on
  // cancel. Written at once (TRANSIENT_LOCAL); allocates. Throws DdsError.
  void publish_program(const ProgramSource& program);

  BridgeStats stats() const noexcept;
  const BridgeConfig& config() const noexcept;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace krcell::dds
