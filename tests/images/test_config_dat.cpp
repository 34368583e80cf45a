// BASE_DATA[n] in $CONFIG.DAT: one line changes, missing element lines are inserted in index
// order, errors leave the file byte for byte, a killed writer never leaves a partial file.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "system/atomic_file.h"
#include "vision/config_dat.h"
#include "vision/error.h"

namespace krcell::vision {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
void write(const fs::path& p, const std::string& t) {
  std::ofstream(p, std::ios::binary) << t;
}
fs::path shipped_config_dat() {
  return fs::path(KRCELL_KRL_SYSTEM_DIR) / "$CONFIG.DAT";
}
std::vector<std::string> lines(const std::string& t) {
  std::vector<std::string> v;
  std::istringstream in(t);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

class ConfigDat : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("krcell_config_dat_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    file_ = dir_ / "$CONFIG.DAT";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_, file_;
  const motion::Frame f_{412.5, -33.25, 12.0625, 15.5, -0.25, 179.75};
};

TEST_F(ConfigDat, FrameTextRoundTrips) {
  EXPECT_EQ(krl_frame_text(f_), "{X 412.5,Y -33.25,Z 12.0625,A 15.5,B -0.25,C 179.75}");
  EXPECT_EQ(krl_frame_text({1e-7, -1e-6, 0, 0, 0, -0.0}), "{X 0.0,Y 0.0,Z 0.0,A 0.0,B 0.0,C 0.0}");
  const auto p = parse_krl_frame(" {X 1.5, y -2,Z 3e1,A 4,B 5,C 6} ");
  ASSERT_TRUE(p);
  EXPECT_TRUE(motion::same_pose(*p, {1.5, -2, 30, 4, 5, 6}, 1e-12, 1e-12));
  EXPECT_FALSE(parse_krl_frame("{X 1,X 2}"));
  EXPECT_FALSE(parse_krl_frame("{A1 0.0,A2 1.0}"));  // an AXIS, not a FRAME
  EXPECT_FALSE(parse_krl_frame("{X 1"));
}

// The shipped $CONFIG.DAT: the new file differs from the old one in exactly that line.
TEST_F(ConfigDat, ShippedFileChangesOnlyThatLine) {
  const std::string old = read(shipped_config_dat());
  ASSERT_FALSE(old.empty());
  write(file_, old);
  const BaseDataWrite w = write_base_data(file_, 3, f_);
  EXPECT_TRUE(w.changed);
  EXPECT_FALSE(w.inserted);
  EXPECT_EQ(w.old_value, "{X 0.0,Y 0.0,Z 0.0,A 0.0,B 0.0,C 0.0}");
  const auto a = lines(old), b = lines(read(file_));
  ASSERT_EQ(a.size(), b.size());
  int differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] == b[i]) continue;
    ++differing;
    EXPECT_EQ(static_cast<int>(i + 1), w.line);
    EXPECT_EQ(b[i], "BASE_DATA[3]=" + krl_frame_text(f_));
  }
  EXPECT_EQ(differing, 1);
  const auto back = read_base_data(file_, 3);
  ASSERT_TRUE(back);
  EXPECT_TRUE(motion::same_pose(*back, f_, 1e-9, 1e-9));
  // Writing the same value again changes nothing.
  const std::string now = read(file_);
  EXPECT_FALSE(write_base_data(file_, 3, f_).changed);
  EXPECT_EQ(read(file_), now);
  EXPECT_FALSE(fs::exists(system::atomic_temp_path(file_)));
}

// Real-controller style: CRLF, GLOBAL, indentation, comments after values, gaps.
TEST_F(ConfigDat, RealStyleFileKeepsCommentsAndInsertsMissingLinesInOrder) {
  const std::string old =
      "&ACCESS RVP\r\n&REL 1\r\nDEFDAT  $CONFIG PUBLIC\r\n"
      ";FOLD BASE\r\n"
      "  DECL GLOBAL FRAME BASE_DATA[32]\r\n"
      "  BASE_DATA[1]={X 1.0,Y 2.0,Z 3.0,A 0.0,B 0.0,C 0.0} ; table\r\n"
      "  BASE_DATA[2]={X 0.0,Y 0.0,Z 0.0,A 0.0,B 0.0,C 0.0}\r\n"
      "  BASE_DATA[7]={X 7.0,Y 0.0,Z 0.0,A 0.0,B 0.0,C 0.0}\r\n"
      "  DECL CHAR BASE_NAME[32,24]\r\n"
      ";ENDFOLD\r\nENDDAT\r\n";
  write(file_, old);
  // Existing line with a comment: the value changes, the comment stays.
  write_base_data(file_, 1, f_);
  std::string t = read(file_);
  EXPECT_NE(t.find("  BASE_DATA[1]=" + krl_frame_text(f_) + " ; table\r\n"), std::string::npos)
      << t;
  // Missing element 5: after BASE_DATA[2] (largest smaller index), same indent and CRLF.
  const BaseDataWrite w5 = write_base_data(file_, 5, f_);
  EXPECT_TRUE(w5.inserted);
  t = read(file_);
  const std::string l2 = "  BASE_DATA[2]={X 0.0,Y 0.0,Z 0.0,A 0.0,B 0.0,C 0.0}\r\n";
  EXPECT_NE(t.find(l2 + "  BASE_DATA[5]=" + krl_frame_text(f_) + "\r\n  BASE_DATA[7]="),
            std::string::npos)
      << t;
  EXPECT_EQ(w5.line, 8);
  EXPECT_EQ(lines(t)[7], "  BASE_DATA[5]=" + krl_frame_text(f_) + "\r");
  // Everything else unchanged: removing the two edits gives the old text back.
  std::string undone = t;
  const std::string new1 = "BASE_DATA[1]=" + krl_frame_text(f_);
  undone.replace(undone.find(new1), new1.size(),
                 "BASE_DATA[1]={X 1.0,Y 2.0,Z 3.0,A 0.0,B 0.0,C 0.0}");
  const std::string ins5 = "  BASE_DATA[5]=" + krl_frame_text(f_) + "\r\n";
  undone.erase(undone.find(ins5), ins5.size());
  EXPECT_EQ(undone, old);
  const auto v5 = read_base_data(file_, 5);
  ASSERT_TRUE(v5);
  EXPECT_TRUE(motion::same_pose(*v5, f_, 1e-9, 1e-9));
  EXPECT_FALSE(read_base_data(file_, 6));  // no line: no value
}

TEST_F(ConfigDat, NoElementLinesInsertsAfterTheDeclaration) {
  write(file_, "DEFDAT $CONFIG\n\tdecl frame base_data[4] ; bases\nDECL INT N=1\nENDDAT");
  write_base_data(file_, 2, f_);
  EXPECT_EQ(read(file_), "DEFDAT $CONFIG\n\tdecl frame base_data[4] ; bases\n\tBASE_DATA[2]=" +
                             krl_frame_text(f_) + "\nDECL INT N=1\nENDDAT");
  // A smaller index than every existing line also goes right after the declaration.
  write_base_data(file_, 1, f_);
  const auto l = lines(read(file_));
  EXPECT_EQ(l[2], "\tBASE_DATA[1]=" + krl_frame_text(f_));
  EXPECT_EQ(l[3], "\tBASE_DATA[2]=" + krl_frame_text(f_));
}

TEST_F(ConfigDat, ErrorsLeaveTheFileUnchanged) {
  auto expect_error = [&](const std::string& text, int n, VisionErrc code) {
    write(file_, text);
    try {
      write_base_data(file_, n, f_);
      ADD_FAILURE() << "no error for BASE_DATA[" << n << "] in:\n" << text;
    } catch (const VisionError& e) {
      EXPECT_EQ(e.code(), code) << e.what();
      EXPECT_NE(std::string(e.what()).find("error " + std::to_string(e.number())),
                std::string::npos);
    }
    EXPECT_EQ(read(file_), text);
  };
  expect_error("DEFDAT $CONFIG\nDECL FRAME TOOL_DATA[16]\nENDDAT\n", 1,
               VisionErrc::kBaseDataInvalid);  // not declared
  expect_error("DEFDAT $CONFIG\nDECL FRAME BASE_DATA[32]\nENDDAT\n", 33,
               VisionErrc::kBaseDataInvalid);  // outside the declared size
  expect_error("DEFDAT $CONFIG\nDECL FRAME BASE_DATA[32]\nENDDAT\n", 0,
               VisionErrc::kBaseDataInvalid);
  expect_error(
      "DEFDAT $CONFIG\nDECL FRAME BASE_DATA[32]\nBASE_DATA[2]={X 0.0,Y 0.0,\n"
      "Z 0.0,A 0.0,B 0.0,C 0.0}\nENDDAT\n",
      2, VisionErrc::kBaseDataInvalid);  // value over two lines
  expect_error("DEFDAT $CONFIG\nDECL FRAME BASE_DATA[32]\nBASE_DATA[I]={X 0.0}\nENDDAT\n", 4,
               VisionErrc::kBaseDataInvalid);  // computed index
  EXPECT_THROW(
      {
        try {
          write_base_data(dir_ / "missing.dat", 1, f_);
        } catch (const VisionError& e) {
          EXPECT_EQ(e.code(), VisionErrc::kConfigDatUnreadable);
          throw;
        }
      },
      VisionError);
  // The atomic write fails (its temporary name is taken by a directory): 9617, file unchanged.
  const std::string ok = "DEFDAT $CONFIG\nDECL FRAME BASE_DATA[32]\nENDDAT\n";
  write(file_, ok);
  fs::create_directories(system::atomic_temp_path(file_));
  try {
    write_base_data(file_, 1, f_);
    ADD_FAILURE() << "the write did not fail";
  } catch (const VisionError& e) {
    EXPECT_EQ(e.code(), VisionErrc::kBaseDataWriteFailed) << e.what();
  }
  EXPECT_EQ(read(file_), ok);
}

// A writer killed with SIGKILL at arbitrary points: the file is always one complete version.
TEST_F(ConfigDat, KilledWriterNeverLeavesAPartialFile) {
  const std::string base = read(shipped_config_dat());
  const motion::Frame fa{100, 0, 0, 0, 0, 0}, fb{-200.125, 33, 7, 90, -45, 10};
  // The two complete versions the file may hold.
  write(file_, base);
  write_base_data(file_, 9, fa);
  const std::string va = read(file_);
  write_base_data(file_, 9, fb);
  const std::string vb = read(file_);
  ASSERT_NE(va, vb);
  for (int round = 0; round < 4; ++round) {
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::close(fds[0]);
      for (int i = 0;; ++i) {
        try {
          write_base_data(file_, 9, i % 2 ? fa : fb);
        } catch (const std::exception&) {  // the child reports failure by its exit status
          ::_exit(3);
        }
        const char c = 'w';
        if (::write(fds[1], &c, 1) != 1) ::_exit(4);
      }
    }
    ::close(fds[1]);
    // Let the child complete a number of writes that differs per round, then kill it mid-way.
    for (int k = 0; k < 5 + 7 * round; ++k) {
      char c;
      ASSERT_EQ(::read(fds[0], &c, 1), 1) << "child stopped writing";
    }
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ::close(fds[0]);
    EXPECT_TRUE(WIFSIGNALED(status));
    const std::string now = read(file_);
    EXPECT_TRUE(now == va || now == vb)
        << "round " << round << ": partial file of " << now.size() << " bytes";
  }
  // The next write (a new value, so the file changes) succeeds even over a temporary file the
  // killed writer may have left, and leaves none.
  const motion::Frame fc{1, 2, 3, 4, 5, 6};
  write_base_data(file_, 9, fc);
  const auto back = read_base_data(file_, 9);
  ASSERT_TRUE(back);
  EXPECT_TRUE(motion::same_pose(*back, fc, 1e-9, 1e-9));
  EXPECT_FALSE(fs::exists(system::atomic_temp_path(file_)));
}

}  // namespace
}  // namespace krcell::vision
