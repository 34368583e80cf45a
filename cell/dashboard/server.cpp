#include "dashboard/server.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <set>
#include <system_error>
#include <thread>
#include <vector>

#include "dashboard/json_value.h"

namespace krcell::dashboard {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

namespace {

constexpr std::size_t kMaxCommandBytes = 16 * 1024;
constexpr std::size_t kMaxOutbox = 256;  // queued replies per client before it is dropped

const char* mime_type(std::string_view path) {
  const auto ends = [&](std::string_view ext) {
    return path.size() >= ext.size() && path.substr(path.size() - ext.size()) == ext;
  };
  if (ends(".html")) return "text/html; charset=utf-8";
  if (ends(".js") || ends(".mjs")) return "text/javascript; charset=utf-8";
  if (ends(".css")) return "text/css; charset=utf-8";
  if (ends(".json")) return "application/json";
  if (ends(".png")) return "image/png";
  if (ends(".svg")) return "image/svg+xml";
  if (ends(".ico")) return "image/x-icon";
  return "application/octet-stream";
}

// Maps a request target to a file below the web root, or "" if the target is not acceptable.
std::string resolve_path(const std::string& root, std::string_view target) {
  target = target.substr(0, target.find_first_of("?#"));
  if (target.empty() || target[0] != '/') return {};
  if (target == "/") target = "/index.html";
  // No "..", no backslashes, no NUL: the page only uses plain relative names.
  if (target.find("..") != std::string_view::npos || target.find('\\') != std::string_view::npos ||
      target.find('\0') != std::string_view::npos) {
    return {};
  }
  return root + std::string(target);
}

// Reads "rate=N" from a query string.
double query_rate(std::string_view target, double fallback) {
  const auto q = target.find('?');
  if (q == std::string_view::npos) return fallback;
  const std::string query(target.substr(q + 1));
  const auto p = query.find("rate=");
  if (p == std::string::npos) return fallback;
  const double v = std::strtod(query.c_str() + p + 5, nullptr);
  return std::isfinite(v) && v > 0 ? v : fallback;
}

std::string reply_json(double id, const CommandReply& r) {
  char idbuf[32];
  std::snprintf(idbuf, sizeof idbuf, "%.17g", id);
  return std::string(R"({"type":"reply","id":)") + idbuf + R"(,"code":)" + std::to_string(r.code) +
         R"(,"text":)" + json_quote(r.text) + "}";
}

// Validates the arguments of a page command; returns the canonical args object or an error.
bool validate_args(const std::string& name, const JsonValue* args, std::string& canonical,
                   std::string& error) {
  if (args != nullptr && !args->is_object()) {
    error = "args must be an object";
    return false;
  }
  const auto expect_no_args = [&]() {
    if (args != nullptr && !args->members().empty()) {
      error = "'" + name + "' takes no arguments";
      return false;
    }
    canonical = "{}";
    return true;
  };
  if (name == "start" || name == "stop" || name == "reset") return expect_no_args();
  if (name == "override") {
    const JsonValue* p = args ? args->find("percent") : nullptr;
    if (p == nullptr || !p->is_number() || p->as_number() < 0 || p->as_number() > 100 ||
        args->members().size() != 1) {
      error = "override needs {\"percent\": 0..100}";
      return false;
    }
    canonical = R"({"percent":)" + p->dump() + "}";
    return true;
  }
  if (name == "ack") {
    const JsonValue* m = args ? args->find("message") : nullptr;
    if (m == nullptr || !m->is_number() || m->as_number() < 0 ||
        m->as_number() != std::floor(m->as_number()) || m->as_number() > 4294967295.0 ||
        args->members().size() != 1) {
      error = "ack needs {\"message\": <message id, integer >= 0>}";
      return false;
    }
    canonical = R"({"message":)" + m->dump() + "}";
    return true;
  }
  if (name == "answer") {  // a dialog's soft key (Set_KrlDlg): {"message": id, "key": 1..7}
    const JsonValue* m = args ? args->find("message") : nullptr;
    const JsonValue* k = args ? args->find("key") : nullptr;
    if (m == nullptr || !m->is_number() || m->as_number() < 1 ||
        m->as_number() != std::floor(m->as_number()) || m->as_number() > 4294967295.0 ||
        k == nullptr || !k->is_number() || k->as_number() < 1 || k->as_number() > 7 ||
        k->as_number() != std::floor(k->as_number()) || args->members().size() != 2) {
      error = "answer needs {\"message\": <message id, integer >= 1>, \"key\": 1..7}";
      return false;
    }
    canonical = R"({"message":)" + m->dump() + R"(,"key":)" + k->dump() + "}";
    return true;
  }
  error = "unknown command '" + name + "'";
  return false;
}

}  // namespace

struct DashboardServer::Impl {
  DashboardModel& model;
  ServerOptions options;
  asio::io_context ioc;
  tcp::acceptor acceptor{ioc};
  std::vector<std::thread> threads;
  std::atomic<std::size_t> clients{0};
  std::atomic<bool> stopped{false};

  class WsSession;
  std::mutex sessions_mutex;
  std::set<std::weak_ptr<WsSession>, std::owner_less<std::weak_ptr<WsSession>>> sessions;

  Impl(DashboardModel& m, ServerOptions o) : model(m), options(std::move(o)) {}

  void accept();
};

// One WebSocket client: a fan-out timer at the client's rate, a reader for commands, and one
// write in flight at a time (replies first, then the newest state batch).
class DashboardServer::Impl::WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(Impl& server, tcp::socket socket, double rate_hz)
      : server_(server),
        ws_(std::move(socket)),
        timer_(ws_.get_executor()),
        period_(std::chrono::nanoseconds(static_cast<long long>(1e9 / rate_hz))) {}

  ~WsSession() { server_.clients.fetch_sub(1); }

  void start(http::request<http::string_body> req) {
    server_.clients.fetch_add(1);
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(kMaxCommandBytes);
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return;
      self->on_open();
    });
  }

  void close() {
    asio::post(ws_.get_executor(), [self = shared_from_this()] {
      self->closing_ = true;
      self->timer_.cancel();
      beast::error_code ignored;
      beast::get_lowest_layer(self->ws_).socket().shutdown(tcp::socket::shutdown_both, ignored);
      beast::get_lowest_layer(self->ws_).socket().close(ignored);
    });
  }

  /// Queues a reply (any thread).
  void send_reply(std::string text) {
    asio::post(ws_.get_executor(), [self = shared_from_this(), text = std::move(text)]() mutable {
      if (self->outbox_.size() >= kMaxOutbox) {
        std::cerr << "krcell dashboard: client does not read its replies; closing it\n";
        self->close();
        return;
      }
      self->outbox_.push_back(std::move(text));
      self->pump();
    });
  }

 private:
  void on_open() {
    const std::string caps = R"({"type":"hello","operator":)" +
                             std::string(server_.model.operator_allowed() ? "true" : "false") +
                             R"(,"identity":)" + json_quote(server_.model.identity()) +
                             R"(,"commands_enabled":)" +
                             (server_.model.command_sink() ? "true" : "false") + R"(,"rate_hz":)" +
                             std::to_string(1e9 / period_.count()) + "}";
    outbox_.push_back(caps);
    pump();
    read();
    tick();
  }

  void tick() {
    if (closing_) return;
    state_due_ = true;
    pump();
    timer_.expires_after(period_);
    timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
      if (!ec) self->tick();
    });
  }

  void pump() {
    if (writing_ || closing_) return;
    if (!outbox_.empty()) {
      current_ = std::move(outbox_.front());
      outbox_.pop_front();
    } else if (state_due_ && server_.model.seq() > last_seq_) {
      state_due_ = false;
      entries_.clear();
      last_seq_ = server_.model.collect_since(last_seq_, entries_);
      std::size_t bytes = 32;
      for (const Entry& e : entries_) bytes += e.envelope->size() + 1;
      current_.clear();
      current_.reserve(bytes);
      current_ += R"({"type":"batch","items":[)";
      for (std::size_t i = 0; i < entries_.size(); ++i) {
        if (i) current_ += ',';
        current_ += *entries_[i].envelope;
      }
      current_ += "]}";
      entries_.clear();
    } else {
      return;
    }
    writing_ = true;
    ws_.text(true);
    ws_.async_write(asio::buffer(current_),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) {
                      self->writing_ = false;
                      if (ec) {
                        self->closing_ = true;
                        self->timer_.cancel();
                        return;
                      }
                      self->pump();
                    });
  }

  void read() {
    ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        self->closing_ = true;
        self->timer_.cancel();
        return;
      }
      const std::string text = beast::buffers_to_string(self->in_.data());
      self->in_.consume(self->in_.size());
      self->on_message(text);
      self->read();
    });
  }

  void on_message(const std::string& text) {
    std::string error;
    const auto doc = JsonValue::parse(text, error);
    double id = 0;
    if (doc && doc->find("id") && doc->find("id")->is_number()) id = doc->find("id")->as_number();
    const auto refuse = [&](int code, std::string why) {
      outbox_.push_back(reply_json(id, CommandReply{code, std::move(why)}));
      pump();
    };
    if (!doc || !doc->is_object()) {
      return refuse(CommandReply::kRefusedBadArgs, "malformed message: " + error);
    }
    const JsonValue* type = doc->find("type");
    if (type == nullptr || !type->is_string() || type->as_string() != "command") {
      return refuse(CommandReply::kRefusedBadArgs, "unknown message type");
    }
    const JsonValue* cell = doc->find("cell");
    const JsonValue* robot = doc->find("robot");
    const JsonValue* name = doc->find("command");
    if (!cell || !cell->is_string() || !robot || !robot->is_string() || !name ||
        !name->is_string()) {
      return refuse(CommandReply::kRefusedBadArgs, "command needs cell, robot and command");
    }
    if (!is_known_command(name->as_string())) {
      return refuse(CommandReply::kRefusedUnknown, "unknown command '" + name->as_string() + "'");
    }
    std::string args;
    if (!validate_args(name->as_string(), doc->find("args"), args, error)) {
      return refuse(CommandReply::kRefusedBadArgs, error);
    }
    if (!server_.model.operator_allowed()) {
      return refuse(CommandReply::kRefusedPermission,
                    "this dashboard's identity has no operator permission");
    }
    CommandSink* sink = server_.model.command_sink();
    if (sink == nullptr) return refuse(CommandReply::kRefusedNoSink, "read-only dashboard");
    Command cmd{cell->as_string(), robot->as_string(), name->as_string(), args};
    std::weak_ptr<WsSession> weak = weak_from_this();
    sink->submit(cmd, [weak, id](CommandReply reply) {
      if (auto self = weak.lock()) self->send_reply(reply_json(id, reply));
    });
  }

  Impl& server_;
  websocket::stream<beast::tcp_stream> ws_;
  asio::steady_timer timer_;
  std::chrono::nanoseconds period_;
  beast::flat_buffer in_;
  std::deque<std::string> outbox_;
  std::string current_;
  std::vector<Entry> entries_;
  std::uint64_t last_seq_ = 0;
  bool writing_ = false;
  bool state_due_ = false;
  bool closing_ = false;
};

namespace {

// One HTTP connection: static files and the snapshot; hands WebSocket upgrades to WsSession.
template <class ServerImpl, class Ws>
class HttpSession : public std::enable_shared_from_this<HttpSession<ServerImpl, Ws>> {
 public:
  HttpSession(ServerImpl& server, tcp::socket socket)
      : server_(server), stream_(std::move(socket)) {}

  void start() { read(); }

 private:
  void read() {
    req_ = {};
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(stream_, buffer_, req_,
                     [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
                       if (ec) return;  // closed or timed out: nothing to answer
                       self->handle();
                     });
  }

  void handle() {
    if (websocket::is_upgrade(req_)) {
      const std::string target(req_.target());
      if (target.substr(0, target.find('?')) != "/ws") return send_status(http::status::not_found);
      const double rate = std::clamp(query_rate(target, server_.options.max_rate_hz), 0.5,
                                     server_.options.max_rate_hz);
      stream_.expires_never();
      auto ws = std::make_shared<Ws>(server_, stream_.release_socket(), rate);
      {
        std::lock_guard lock(server_.sessions_mutex);
        for (auto it = server_.sessions.begin(); it != server_.sessions.end();) {
          it = it->expired() ? server_.sessions.erase(it) : std::next(it);
        }
        server_.sessions.insert(ws);
      }
      ws->start(std::move(req_));
      return;
    }
    if (req_.method() != http::verb::get && req_.method() != http::verb::head) {
      return send_status(http::status::method_not_allowed);
    }
    const std::string target(req_.target());
    const std::string path = target.substr(0, target.find('?'));
    if (path == "/api/snapshot")
      return send_text(server_.model.snapshot_json(), "application/json");
    if (path == "/api/health") {
      return send_text(R"({"ok":true,"clients":)" + std::to_string(server_.clients.load()) + "}",
                       "application/json");
    }
    if (path == "/favicon.ico") return send_status(http::status::no_content);
    const bool registered = path.rfind("/files/", 0) == 0;
    const std::string file =
        registered ? server_.model.file_for(path) : resolve_path(server_.options.web_root, target);
    if (file.empty()) {
      return send_status(registered ? http::status::not_found : http::status::bad_request);
    }
    beast::error_code ec;
    http::file_body::value_type body;
    body.open(file.c_str(), beast::file_mode::scan, ec);
    if (ec) return send_status(http::status::not_found);
    const auto size = body.size();
    auto res = std::make_shared<http::response<http::file_body>>(
        std::piecewise_construct, std::make_tuple(std::move(body)),
        std::make_tuple(http::status::ok, req_.version()));
    res->set(http::field::content_type, mime_type(file));
    res->set(http::field::cache_control, "no-cache");
    res->content_length(size);
    res->keep_alive(req_.keep_alive());
    if (req_.method() == http::verb::head) {
      auto head =
          std::make_shared<http::response<http::empty_body>>(http::status::ok, req_.version());
      head->set(http::field::content_type, mime_type(file));
      head->content_length(size);
      head->keep_alive(req_.keep_alive());
      return write(head);
    }
    write(res);
  }

  void send_text(std::string text, const char* type) {
    auto res =
        std::make_shared<http::response<http::string_body>>(http::status::ok, req_.version());
    res->set(http::field::content_type, type);
    res->set(http::field::cache_control, "no-cache");
    res->body() = std::move(text);
    res->prepare_payload();
    res->keep_alive(req_.keep_alive());
    write(res);
  }

  void send_status(http::status status) {
    auto res = std::make_shared<http::response<http::string_body>>(status, req_.version());
    res->set(http::field::content_type, "text/plain");
    if (status != http::status::no_content) {
      res->body() = std::string(http::obsolete_reason(status)) + "\n";
    }
    res->prepare_payload();
    res->keep_alive(false);
    write(res);
  }

  template <class Response>
  void write(std::shared_ptr<Response> res) {
    http::async_write(stream_, *res,
                      [self = this->shared_from_this(), res](beast::error_code ec, std::size_t) {
                        if (ec) return;
                        if (!res->keep_alive()) {
                          beast::error_code ignored;
                          self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
                          return;
                        }
                        self->read();
                      });
  }

  ServerImpl& server_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  http::request<http::string_body> req_;
};

}  // namespace

void DashboardServer::Impl::accept() {
  acceptor.async_accept(asio::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
    if (ec) {
      if (ec != asio::error::operation_aborted) {
        std::cerr << "krcell dashboard: accept failed: " << ec.message() << "\n";
      }
      if (stopped.load()) return;
    } else {
      std::make_shared<HttpSession<Impl, WsSession>>(*this, std::move(socket))->start();
    }
    if (!stopped.load()) accept();
  });
}

DashboardServer::DashboardServer(DashboardModel& model, ServerOptions options)
    : impl_(std::make_unique<Impl>(model, std::move(options))) {
  if (impl_->options.max_rate_hz <= 0 || !std::isfinite(impl_->options.max_rate_hz)) {
    throw std::invalid_argument("dashboard: max rate must be a positive number of Hz");
  }
  if (impl_->options.threads < 1) impl_->options.threads = 1;
  if (impl_->options.web_root.empty()) impl_->options.web_root = default_web_root();
}

DashboardServer::~DashboardServer() {
  stop();
}

void DashboardServer::start() {
  Impl& d = *impl_;
  beast::error_code ec;
  const auto addr = asio::ip::make_address(d.options.address, ec);
  if (ec) {
    throw std::system_error(ec, "dashboard: bad listen address '" + d.options.address + "'");
  }
  const tcp::endpoint ep(addr, d.options.port);
  const std::string where = d.options.address + ":" + std::to_string(d.options.port);
  d.acceptor.open(ep.protocol(), ec);
  if (!ec) d.acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) d.acceptor.bind(ep, ec);
  if (!ec) d.acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) throw std::system_error(ec, "dashboard: cannot listen on " + where);
  d.accept();
}

unsigned short DashboardServer::port() const {
  beast::error_code ec;
  const auto ep = impl_->acceptor.local_endpoint(ec);
  return ec ? 0 : ep.port();
}

void DashboardServer::run() {
  impl_->ioc.run();
}

void DashboardServer::run_in_background() {
  for (int i = 0; i < impl_->options.threads; ++i) {
    impl_->threads.emplace_back([this] { impl_->ioc.run(); });
  }
}

void DashboardServer::stop() {
  Impl& d = *impl_;
  if (d.stopped.exchange(true)) return;
  asio::post(d.ioc, [&d] {
    beast::error_code ignored;
    d.acceptor.close(ignored);
  });
  {
    std::lock_guard lock(d.sessions_mutex);
    for (const auto& w : d.sessions) {
      if (auto s = w.lock()) s->close();
    }
    d.sessions.clear();
  }
  // Give closing sessions a moment to send their close frames, then end the loop.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
  while (d.clients.load() > 0 && std::chrono::steady_clock::now() < deadline &&
         !d.threads.empty()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  d.ioc.stop();
  for (std::thread& t : d.threads) {
    if (t.joinable()) t.join();
  }
  d.threads.clear();
}

std::size_t DashboardServer::client_count() const {
  return impl_->clients.load();
}

std::string default_web_root() {
  if (const char* env = std::getenv("KRCELL_DASHBOARD_WEB"); env && *env) return env;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = exe.parent_path().parent_path() / "share" / "krcell" / "dashboard";
    if (std::filesystem::exists(installed / "index.html", ec)) return installed.string();
  }
#ifdef KRCELL_DASHBOARD_WEB_ROOT
  return KRCELL_DASHBOARD_WEB_ROOT;
#else
  return "web";
#endif
}

}  // namespace krcell::dashboard
