#include "dashboard/model.h"

#include <algorithm>
#include <cstdio>

namespace krcell::dashboard {

bool is_known_topic(std::string_view topic) {
  return std::find(std::begin(kTopics), std::end(kTopics), topic) != std::end(kTopics);
}

bool is_known_command(std::string_view name) {
  return std::find(std::begin(kCommandNames), std::end(kCommandNames), name) !=
         std::end(kCommandNames);
}

namespace {

// Length of a valid UTF-8 sequence starting at s[i], or 0.
std::size_t utf8_length(std::string_view s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  const std::size_t n = c >= 0xF0 && c <= 0xF4 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 && c <= 0xDF ? 2 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((b(i + k) & 0xC0) != 0x80) return 0;
  }
  return n;
}

}  // namespace

std::string json_quote(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  out += '"';
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c == '"') {
      out += "\\\"";
    } else if (c == '\\') {
      out += "\\\\";
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else if (c >= 0x80) {
      if (const std::size_t n = utf8_length(s, i)) {
        out.append(s.substr(i, n));
        i += n - 1;
      } else {  // Latin-1 byte
        out += static_cast<char>(0xC0 | (c >> 6));
        out += static_cast<char>(0x80 | (c & 0x3F));
      }
    } else {
      out += static_cast<char>(c);
    }
  }
  out += '"';
  return out;
}

void DashboardModel::store(Key key, std::string envelope) {
  auto text = std::make_shared<const std::string>(std::move(envelope));
  {
    std::lock_guard lock(mutex_);
    const std::uint64_t s = seq_.load(std::memory_order_relaxed) + 1;
    Entry& e = entries_[std::move(key)];
    e.seq = s;
    e.envelope.swap(text);  // the old text is freed after the lock is released
    seq_.store(s, std::memory_order_release);
  }
}

void DashboardModel::publish(std::string_view cell, std::string_view robot, std::string_view topic,
                             std::string_view data_json) {
  std::string env;
  env.reserve(data_json.size() + cell.size() + robot.size() + 64);
  env += R"({"type":"topic","cell":)";
  env += json_quote(cell);
  env += R"(,"robot":)";
  env += json_quote(robot);
  env += R"(,"topic":)";
  env += json_quote(topic);
  env += R"(,"data":)";
  env += data_json;
  env += '}';
  // The presence entry only changes when the robot was not online yet.
  bool was_online = false;
  {
    std::lock_guard lock(mutex_);
    auto it = online_.find(RobotId{std::string(cell), std::string(robot)});
    was_online = it != online_.end() && it->second;
  }
  if (!was_online) set_online(cell, robot, true);
  store(Key{std::string(cell), std::string(robot), std::string(topic)}, std::move(env));
}

void DashboardModel::set_online(std::string_view cell, std::string_view robot, bool online) {
  std::string env = R"({"type":"presence","cell":)" + json_quote(cell) + R"(,"robot":)" +
                    json_quote(robot) + R"(,"online":)" + (online ? "true" : "false") + "}";
  {
    std::lock_guard lock(mutex_);
    online_[RobotId{std::string(cell), std::string(robot)}] = online;
  }
  // Key with an empty topic = presence (no topic is empty).
  store(Key{std::string(cell), std::string(robot), std::string()}, std::move(env));
}

void DashboardModel::remove(std::string_view cell, std::string_view robot) {
  std::string env = R"({"type":"presence","cell":)" + json_quote(cell) + R"(,"robot":)" +
                    json_quote(robot) + R"(,"online":false,"removed":true})";
  {
    std::lock_guard lock(mutex_);
    online_.erase(RobotId{std::string(cell), std::string(robot)});
    for (auto it = entries_.begin(); it != entries_.end();) {
      const auto& [c, r, t] = it->first;
      if (c == cell && r == robot && !t.empty()) {
        it = entries_.erase(it);
      } else {
        ++it;
      }
    }
  }
  store(Key{std::string(cell), std::string(robot), std::string()}, std::move(env));
}

std::uint64_t DashboardModel::collect_since(std::uint64_t since, std::vector<Entry>& out) const {
  std::lock_guard lock(mutex_);
  std::uint64_t newest = since;
  // Presence entries sort before the topics of their robot (empty topic first), so a client
  // learns about a robot before its data.
  for (const auto& [key, e] : entries_) {
    if (e.seq > since) {
      out.push_back(e);
      newest = std::max(newest, e.seq);
    }
  }
  return newest;
}

std::string DashboardModel::snapshot_json() const {
  std::vector<Entry> all;
  collect_since(0, all);
  std::string out = "[";
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (i) out += ',';
    out += *all[i].envelope;
  }
  out += ']';
  return out;
}

void DashboardModel::set_operator(bool allowed, std::string identity) {
  {
    std::lock_guard lock(mutex_);
    identity_ = std::move(identity);
  }
  operator_.store(allowed, std::memory_order_release);
}

void DashboardModel::set_file(std::string url, std::string path) {
  std::lock_guard lock(mutex_);
  files_[std::move(url)] = std::move(path);
}

std::string DashboardModel::file_for(std::string_view url) const {
  std::lock_guard lock(mutex_);
  auto it = files_.find(url);
  return it == files_.end() ? std::string() : it->second;
}

std::string DashboardModel::identity() const {
  std::lock_guard lock(mutex_);
  return identity_;
}

}  // namespace krcell::dashboard
