// Child processes for the DDS integration tests: spawn by path, talk over stdin, stop by pid.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace krcell::dds::test {

class Child {
 public:
  Child() = default;
  // Starts `args[0]` with the arguments; stdout goes to `stdout_file` when given.
  explicit Child(std::vector<std::string> args, const std::string& stdout_file = {}) {
    start(std::move(args), stdout_file);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  ~Child() { stop(); }

  void start(std::vector<std::string> args, const std::string& stdout_file = {}) {
    int in[2];
    if (pipe(in) != 0) throw std::runtime_error("pipe failed");
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, in[0], 0);
    posix_spawn_file_actions_addclose(&fa, in[1]);
    if (!stdout_file.empty())
      posix_spawn_file_actions_addopen(&fa, 1, stdout_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                       0644);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int rc = posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    close(in[0]);
    if (rc != 0) {
      close(in[1]);
      pid_ = -1;
      throw std::runtime_error("cannot start " + args[0]);
    }
    stdin_ = in[1];
  }

  pid_t pid() const { return pid_; }
  bool running() const { return pid_ > 0; }

  void send(const std::string& line) {
    const std::string l = line + "\n";
    if (stdin_ < 0 || write(stdin_, l.data(), l.size()) != static_cast<ssize_t>(l.size()))
      throw std::runtime_error("cannot write to child stdin");
  }

  // Waits for the exit (polling waitpid every 5 ms, up to timeout); returns the exit code,
  // 128+signal, or -1 on timeout (the child keeps running).
  int wait(std::chrono::milliseconds timeout) {
    if (pid_ <= 0) return exit_code_;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      int status = 0;
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        pid_ = -1;
        exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        close_stdin();
        return exit_code_;
      }
      if (std::chrono::steady_clock::now() >= deadline) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

  void kill_now() {
    if (pid_ > 0) ::kill(pid_, SIGKILL);
    wait(std::chrono::seconds(10));
  }

  // SIGTERM, then SIGKILL after 5 s.
  void stop() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      if (wait(std::chrono::seconds(5)) < 0) kill_now();
    }
    close_stdin();
  }

 private:
  void close_stdin() {
    if (stdin_ >= 0) close(stdin_);
    stdin_ = -1;
  }
  pid_t pid_ = -1;
  int stdin_ = -1;
  int exit_code_ = -1;
};

}  // namespace krcell::dds::test
