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

bool MessageWindow::answer(std::int32_t handle, std::int32_t key) {
  for (Message& m : list_) {
    if (m.handle != handle || m.kind != MessageKind::Dialog || m.answer != 0) continue;
    if (key < 1 || key > 7) return false;
    m.answer = key;
    ++revision_;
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
  if (list_.empty()) return;
  list_.clear();
  ++revision_;
}

}  // namespace krcell::system
