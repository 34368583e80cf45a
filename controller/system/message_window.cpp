#include "system/message_window.h"

#include <algorithm>

namespace krcell::system {

const char* message_kind_name(MessageKind k) {
  switch (k) {
    case MessageKind::Notify:
      return "notify";
    case MessageKind::State:
      return "state";
    case MessageKind::Ack:
      return "ack";
    case MessageKind::Dialog:
      return "dialog";
  }
  return "?";
}

std::int32_t MessageWindow::add(MessageKind kind, std::int32_t number, std::string source,
                                RobotTimeNs time, std::string text) {
  if (list_.size() >= kCapacity) {
    // Make room: the oldest notification first, else the oldest message.
    auto it = std::find_if(list_.begin(), list_.end(),
                           [](const Message& m) { return m.kind == MessageKind::Notify; });
    list_.erase(it != list_.end() ? it : list_.begin());
  }
  Message m;
  m.handle = next_handle_++;
  if (next_handle_ <= 0) next_handle_ = 1;
  m.kind = kind;
  m.number = number;
  m.source = std::move(source);
  m.time = time;
  m.text = std::move(text);
  list_.push_back(std::move(m));
  ++revision_;
  return list_.back().handle;
}

bool MessageWindow::remove(std::int32_t handle) {
  const auto it = std::find_if(list_.begin(), list_.end(),
                               [&](const Message& m) { return m.handle == handle; });
  if (it == list_.end()) return false;
  list_.erase(it);
  ++revision_;
  return true;
}

bool MessageWindow::confirm(std::int32_t handle) {
  const Message* m = find(handle);
  if (m == nullptr || (m->kind != MessageKind::Ack && m->kind != MessageKind::State)) return false;
  return remove(handle);
}

std::size_t MessageWindow::confirm_all() {
  const std::size_t before = list_.size();
  std::erase_if(list_, [](const Message& m) { return m.kind == MessageKind::Ack; });
  if (list_.size() != before) ++revision_;
  return before - list_.size();
}

std::int32_t MessageWindow::add_dialog(std::int32_t number, std::string source, RobotTimeNs time,
                                       std::string text, std::vector<std::string> softkeys) {
  if (softkeys.size() > kMaxSoftkeys || open_dialog() != nullptr) return -1;
  if (std::none_of(softkeys.begin(), softkeys.end(),
                   [](const std::string& k) { return !k.empty(); })) {
    return -1;
  }
  while (!softkeys.empty() && softkeys.back().empty()) softkeys.pop_back();
  const std::int32_t h = add(MessageKind::Dialog, number, std::move(source), time, std::move(text));
  list_.back().softkeys = std::move(softkeys);
  return h;
}

bool MessageWindow::answer_dialog(std::int32_t id, int key) {
  const auto it = std::find_if(list_.begin(), list_.end(), [&](const Message& m) {
    return m.handle == id && m.kind == MessageKind::Dialog;
  });
  if (it == list_.end() || key < 1 || static_cast<std::size_t>(key) > it->softkeys.size() ||
      it->softkeys[static_cast<std::size_t>(key - 1)].empty()) {
    return false;
  }
  Message m = std::move(*it);
  list_.erase(it);
  m.answer = key;
  if (answered_.size() >= kAnsweredKept) answered_.erase(answered_.begin());
  answered_.push_back(std::move(m));
  ++revision_;
  return true;
}

DialogState MessageWindow::dialog_state(std::int32_t id, std::int32_t* answer) const {
  for (const Message& m : list_) {
    if (m.handle == id && m.kind == MessageKind::Dialog) return DialogState::Open;
  }
  for (const Message& m : answered_) {
    if (m.handle != id) continue;
    if (answer != nullptr) *answer = m.answer;
    return DialogState::Answered;
  }
  return DialogState::Unknown;
}

const Message* MessageWindow::open_dialog() const {
  for (const Message& m : list_) {
    if (m.kind == MessageKind::Dialog) return &m;
  }
  return nullptr;
}

std::size_t MessageWindow::clear_program_messages() {
  const std::size_t before = list_.size();
  std::erase_if(list_, [](const Message& m) { return m.clear_on_reset; });
  answered_.clear();
  if (list_.size() != before) ++revision_;
  return before - list_.size();
}

bool MessageWindow::set_clear_on_reset(std::int32_t handle, bool on) {
  for (Message& m : list_) {
    if (m.handle != handle) continue;
    m.clear_on_reset = on;
    return true;
  }
  return false;
}

const Message* MessageWindow::find(std::int32_t handle) const {
  for (const Message& m : list_) {
    if (m.handle == handle) return &m;
  }
  return nullptr;
}

bool MessageWindow::ack_pending() const {
  return std::any_of(list_.begin(), list_.end(),
                     [](const Message& m) { return m.kind == MessageKind::Ack; });
}

void MessageWindow::clear() {
  answered_.clear();
  if (list_.empty()) return;
  list_.clear();
  ++revision_;
}

}  // namespace krcell::system
