// Helpers of the editor-tool tests: sample programs, temporary copies, file reading.
#pragma once

#include <gtest/gtest.h>

#include <unistd.h>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace krcell::edit::testing {

inline std::string samples() {
  return KRCELL_EDIT_SAMPLES;
}
inline std::string robots_dir() {
  return KRCELL_ROBOTS_DIR;
}

inline std::string read(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  EXPECT_TRUE(in.good()) << p;
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline void write(const std::filesystem::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
}

/// A fresh directory under the system temp dir, removed at destruction.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> n{0};
    path_ = std::filesystem::temp_directory_path() /
            ("krcell-edit-test-" + std::to_string(::getpid()) + "-" + std::to_string(n++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  /// Copies samples/<rel> (a file) into the directory; returns the copy's path.
  std::string copy(const std::string& rel) const {
    const std::filesystem::path src = std::filesystem::path(samples()) / rel;
    const std::filesystem::path dst = path_ / src.filename();
    std::filesystem::copy_file(src, dst, std::filesystem::copy_options::overwrite_existing);
    return dst.string();
  }

 private:
  std::filesystem::path path_;
};

/// LF -> CRLF.
inline std::string to_crlf(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '\n') out += '\r';
    out += c;
  }
  return out;
}

}  // namespace krcell::edit::testing
