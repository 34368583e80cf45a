// The controller's message window: notifications, status, acknowledgement and dialog messages
// with number, source, time and text (manual 4.5; KSS 8 Set_KrlMsg, Set_KrlDlg). Acknowledgement
// messages stay until acknowledged (CONFIRM, the operator, or Clear_KrlMsg); status messages until
// their cause is gone; notifications until the operator removes them (here: kept, newest last,
// at most kCapacity entries); dialogs until answered with one of their soft keys (the operator,
// the DDS command CMD_DIALOG_ANSWER) or cleared. Not thread-safe: the tick thread owns it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "system/clock.h"

namespace krcell::system {

enum class MessageKind : std::uint8_t { Notify, State, Ack, Dialog };
const char* message_kind_name(MessageKind k);  ///< "notify", "state", "ack", "dialog"

struct Message {
  std::int32_t handle = 0;  ///< administration number (CONFIRM, Clear_KrlMsg), > 0
  MessageKind kind = MessageKind::Notify;
  std::int32_t number = 0;  ///< message number (KRL error number or the program's own)
  std::string source;       ///< module or subsystem ("DEMO", "Appl", "canopen")
  RobotTimeNs time = 0;
  std::string text;
  bool acknowledged = false;
  /// Dialog: the number of the soft key pressed (1..7) once answered, 0 while open.
  std::int32_t answer = 0;
  /// Dialog soft keys by position: softkeys[k] is soft key k+1, "" = not shown (at most 7).
  std::vector<std::string> softkeys;
  /// Removed by a program reset or deselect (KrlMsgOpt_T.Clear_P_Reset).
  bool clear_on_reset = false;
};

/// Where a dialog is (Exists_KrlDlg): open in the window, answered (gone from the window, the
/// answer kept for the program), or unknown (never existed, cleared, or dropped).
enum class DialogState : std::uint8_t { Unknown, Open, Answered };

class MessageWindow {
 public:
  static constexpr std::size_t kCapacity = 200;

  /// Adds a message and returns its handle.
  std::int32_t add(MessageKind kind, std::int32_t number, std::string source, RobotTimeNs time,
                   std::string text);
  /// Removes a message (status message cleared, Clear_KrlMsg); false if there is none.
  bool remove(std::int32_t handle);
  /// Acknowledges an acknowledgement (or status) message by handle: it is removed. False if no
  /// such message waits for acknowledgement.
  bool confirm(std::int32_t handle);
  /// Acknowledges every acknowledgement message (the operator's "Ack all").
  std::size_t confirm_all();
  static constexpr std::size_t kMaxSoftkeys = 7;
  /// Shows a dialog (KSS 8 Set_KrlDlg) with soft keys by position (softkeys[k] is key k+1,
  /// "" = not shown). Returns its handle, or -1 if it cannot be shown: no soft key with a text,
  /// more than kMaxSoftkeys, or another dialog is still open (one dialog at a time).
  std::int32_t add_dialog(std::int32_t number, std::string source, RobotTimeNs time,
                          std::string text, std::vector<std::string> softkeys);
  /// Answers an open dialog with soft key `key` (1..7, a key that is shown): the dialog leaves
  /// the window, its answer stays readable through dialog_state() (the program's Exists_KrlDlg).
  /// False if there is no open dialog `id` or the key is not one of its soft keys.
  bool answer_dialog(std::int32_t id, int key);
  /// The state of dialog `id`; for Answered, `*answer` receives the key (if answer != null).
  DialogState dialog_state(std::int32_t id, std::int32_t* answer = nullptr) const;
  /// The open dialog, or null (at most one is open).
  const Message* open_dialog() const;
  /// Program reset or deselect: removes the messages marked clear_on_reset and forgets the
  /// answers of dialogs. Returns the number of messages removed.
  std::size_t clear_program_messages();
  /// Marks message `handle` to be removed by clear_program_messages(); false if there is none.
  bool set_clear_on_reset(std::int32_t handle, bool on = true);
  const Message* find(std::int32_t handle) const;
  bool exists(std::int32_t handle) const { return find(handle) != nullptr; }
  /// True if an acknowledgement message is pending (moving commands are refused).
  bool ack_pending() const;
  const std::vector<Message>& messages() const { return list_; }
  /// Incremented on every change (observers publish when it moves).
  std::uint64_t revision() const { return revision_; }
  void clear();

 private:
  /// Answered dialogs whose answer the program may still read (oldest first, bounded).
  static constexpr std::size_t kAnsweredKept = 16;
  std::vector<Message> answered_;
  std::vector<Message> list_;
  std::int32_t next_handle_ = 1;
  std::uint64_t revision_ = 0;
};

}  // namespace krcell::system
