// Client side of a cell, for tools and tests: follows one cell's topics and sends commands
// with correlation ids, waiting for the matching reply.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "krcell.h"
#include "participant.h"

namespace krcell::dds {

class CellClient {
 public:
  // with_commands: also create the request writer (fails with DdsError where the security
  // permissions do not allow it, e.g. for a monitor identity).
  CellClient(eprosima::fastdds::dds::DomainParticipant* participant, const std::string& cell,
             const std::string& robot, const std::string& client_id, bool with_commands);
  ~CellClient();
  CellClient(const CellClient&) = delete;
  CellClient& operator=(const CellClient&) = delete;

  using StatePred = std::function<bool(const krcell::msg::CellState&)>;
  // Waits until a state sample satisfying pred arrives (or the latest one already does).
  std::optional<krcell::msg::CellState> wait_state(const StatePred& pred,
                                                   std::chrono::milliseconds timeout);
  std::optional<krcell::msg::CellConfig> wait_config(std::chrono::milliseconds timeout);
  std::optional<krcell::msg::MessageWindow> wait_messages(
      const std::function<bool(const krcell::msg::MessageWindow&)>& pred,
      std::chrono::milliseconds timeout);
  // Every datalist change and calibration received so far (first match of pred, in order).
  std::optional<krcell::msg::DatalistChange> wait_datalist(
      const std::function<bool(const krcell::msg::DatalistChange&)>& pred,
      std::chrono::milliseconds timeout);
  std::optional<krcell::msg::BaseCalibration> wait_calibration(
      const std::function<bool(const krcell::msg::BaseCalibration&)>& pred,
      std::chrono::milliseconds timeout);
  std::optional<krcell::msg::PluginsState> latest_plugins();
  std::optional<krcell::msg::PluginsState> wait_plugins(
      const std::function<bool(const krcell::msg::PluginsState&)>& pred,
      std::chrono::milliseconds timeout);
  // The selected program's text (krcell/<cell>/<robot>/program, TRANSIENT_LOCAL).
  std::optional<krcell::msg::ProgramText> wait_program(
      const std::function<bool(const krcell::msg::ProgramText&)>& pred,
      std::chrono::milliseconds timeout);
  std::optional<krcell::msg::IoState> latest_io();
  std::optional<krcell::msg::IoState> wait_io(
      const std::function<bool(const krcell::msg::IoState&)>& pred,
      std::chrono::milliseconds timeout);
  // The predicates of the wait_* functions run under the client's lock: they must not call
  // other members of the client.
  std::uint64_t states_received() const;
  // Waits until at least n state samples were received; returns whether they were.
  bool wait_states_received(std::uint64_t n, std::chrono::milliseconds timeout);

  // Sends a command (client_id and request_id are filled in) and waits for its reply.
  // Waits first for the request writer to match the cell's reader (within timeout).
  std::optional<krcell::msg::CommandReply> command(krcell::msg::CommandRequest request,
                                                   std::chrono::milliseconds timeout);
  // Number of cell readers matched by the request writer.
  int request_matches() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

krcell::msg::CommandRequest make_request(krcell::msg::CommandKind kind,
                                         const std::string& name = {}, double real_value = 0,
                                         std::int64_t number = 0, const std::string& value = {},
                                         bool flag = false);

}  // namespace krcell::dds
