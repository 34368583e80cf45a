// The controller's message window: notifications, status, acknowledgement and dialog messages
// with number, source, time and text (manual 4.5; KSS 8 Set_KrlMsg). Acknowledgement messages
// stay until acknowledged (CONFIRM, the operator, or Clear_KrlMsg); status messages until
// their cause is gone; notifications until the operator removes them (here: kept, newest last,
// at most kCapacity entries).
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
  /// Dialog: the answer key (1..7) once answered, 0 while open.
  std::int32_t answer = 0;
  std::vector<std::string> keys;  ///< dialog soft keys
};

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
  /// Answers a dialog with key 1..7.
  bool answer(std::int32_t handle, std::int32_t key);
  const Message* find(std::int32_t handle) const;
  bool exists(std::int32_t handle) const { return find(handle) != nullptr; }
  /// True if an acknowledgement message is pending (moving commands are refused).
  bool ack_pending() const;
  const std::vector<Message>& messages() const { return list_; }
  /// Incremented on every change (observers publish when it moves).
  std::uint64_t revision() const { return revision_; }
  void clear();

 private:
  std::vector<Message> list_;
  std::int32_t next_handle_ = 1;
  std::uint64_t revision_ = 0;
};

}  // namespace krcell::system
