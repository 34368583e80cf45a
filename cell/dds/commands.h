// Commands from DDS to the controller: the interface the controller implements.
#pragma once

#include <cstdint>
#include <string_view>

#include "snapshot.h"

namespace krcell::dds {

// Same order and meaning as krcell::msg::CommandKind in cell/idl/krcell.idl.
enum class CommandKind : std::uint8_t {
  SelectProgram,
  Start,
  Stop,
  Reset,
  Cancel,
  SetOverride,
  Acknowledge,
  BlockSelection,
  WriteVariable,
  SetSimInput,
  CalibrateBase,
  HotEdit,      // name = point, value = "BASE|TCP|WORLD|TTS X,Y,Z,A,B,C" (mm, deg)
  HotEditUndo,  // name = point, "" = all not yet saved
  HotEditSave,
  DialogAnswer,  // number = message id, value = soft key "1".."7"
};
constexpr std::uint32_t kCommandKindCount = 15;
std::string_view to_string(CommandKind k) noexcept;

// Same order and meaning as krcell::msg::ResultCode.
enum class Result : std::uint8_t {
  Ok,
  InvalidArgument,  // malformed or out of range: nothing changed
  UnknownCommand,
  RefusedMode,        // not allowed in the operating mode (remote start needs #EX)
  RefusedAckPending,  // moving command while an acknowledgement message is pending
  RefusedState,       // the controller refused it in its current state
  NotSupported,       // e.g. simulated input without the sim plugin
  Busy,               // command queue full
  Failed,             // tried and failed
};
std::string_view to_string(Result r) noexcept;

struct CommandResult {
  Result code = Result::Ok;
  Text text;
  // The handler started the command and answers later with Bridge::complete(kind, result)
  // (e.g. a base calibration on a worker thread); code and text are ignored. At most one
  // deferred command per kind at a time.
  bool deferred = false;
  static CommandResult later() noexcept {
    CommandResult r;
    r.deferred = true;
    return r;
  }
};

// Implemented by the controller. The bridge calls these from Bridge::poll_commands(), i.e. on
// the thread that calls poll_commands (the controller tick), one command at a time. The bridge
// has already checked the arguments (ranges below), the operating mode for start (#EX) and
// that no acknowledgement is pending for moving commands; the handler checks everything that is
// the controller's business (program state, file exists, variable exists and type fits, ...).
// Each call MUST be non-blocking (it runs inside the IPO tick) and return what happened; on any
// code other than Ok nothing may have changed.
class CommandHandler {
 public:
  virtual ~CommandHandler() = default;
  virtual CommandResult select_program(std::string_view program) = 0;  // module name, non-empty
  virtual CommandResult start() = 0;
  virtual CommandResult stop() = 0;
  virtual CommandResult reset() = 0;
  virtual CommandResult cancel() = 0;
  virtual CommandResult set_override(double percent) = 0;           // 0..100
  virtual CommandResult acknowledge(std::uint32_t message_id) = 0;  // 0 = all acknowledgeable
  virtual CommandResult block_selection(std::string_view module, std::int32_t line) = 0;  // >= 1
  virtual CommandResult write_variable(std::string_view name, std::string_view value) = 0;
  virtual CommandResult set_sim_input(std::uint32_t index, bool value) = 0;  // 1..4096
  virtual CommandResult calibrate_base(std::int32_t base_number) = 0;        // 1..32
  // HotEdit (cell/edit/hotedit_online.h) and dialog answers; the defaults answer NotSupported.
  // `system` is "BASE", "TCP", "WORLD" or "TTS"; the offset is X,Y,Z mm and A,B,C deg (finite).
  virtual CommandResult hotedit(std::string_view point, std::string_view system,
                                const Frame& offset);
  virtual CommandResult hotedit_undo(std::string_view point);  // "" = all not yet saved
  virtual CommandResult hotedit_save();
  virtual CommandResult dialog_answer(std::uint32_t message_id, int key);  // key 1..7
};

// Parses the CMD_HOTEDIT value "BASE|TCP|WORLD|TTS X,Y,Z,A,B,C" (system case-insensitive,
// returned in upper case; one to six finite numbers separated by commas, blanks allowed,
// missing trailing values 0 — the syntax of cell/edit/hotedit_online.h). False if malformed.
bool parse_hotedit_value(std::string_view value, Name& system, Frame& offset) noexcept;

// Whether a command sets the robot in motion (refused while an acknowledgement is pending).
// Only a start does: stop, reset and cancel must always be possible, and a block selection only
// moves the pointer (the approach motion happens at the next start).
constexpr bool is_moving(CommandKind k) noexcept {
  return k == CommandKind::Start;
}

}  // namespace krcell::dds
