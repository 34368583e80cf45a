// The two data-list numbers of the runtime block that do not stop a program: 9012 (a data-list
// variable whose initial value krcell cannot rewrite in place is not persisted: a warning with
// file, line and column at load) and 9013 (a data list that cannot be written: an error message
// naming the file; the program keeps running and the old file stays as it was).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>

#include "vm/program_run.h"

namespace {

namespace fs = std::filesystem;
using krcell::vm::ProgramRun;
using krcell::vm::ProgramState;
using krcell::vm::RunEnd;
using krcell::vm::RunOptions;

void write(const fs::path& p, const std::string& s) {
  std::ofstream(p, std::ios::binary) << s;
}

class PersistErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("krcell-perr-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::unique_ptr<ProgramRun> load(const std::string& name) {
    krcell::krl::DiagnosticSink cd;
    auto r = ProgramRun::load((dir_ / (name + ".src")).string(), {}, checked_, cd);
    EXPECT_TRUE(r) << "compile errors";
    return r;
  }
  std::unique_ptr<krcell::krl::CheckResult> checked_;
  fs::path dir_;
};

TEST_F(PersistErrors, TwoLinesForOneElementIsWarning9012WithItsPlace) {
  write(dir_ / "two.src", "DEF two( )\n  A[1] = 5\n  N = 7\nEND\n");
  const std::string dat = "DEFDAT TWO\nDECL INT N=0\nDECL INT A[2]\nA[1]=1\n  A[1]=2\nENDDAT\n";
  write(dir_ / "two.dat", dat);
  auto r = load("two");
  ASSERT_TRUE(r);
  RunOptions o;
  o.persist = true;
  o.max_time = 1'000'000'000;
  ASSERT_EQ(r->run(o), RunEnd::Ended);
  ASSERT_EQ(r->messages().size(), 1u);
  const std::string& m = r->messages()[0];
  // file:line:col: warning 9012: ... A is not persisted: two lines for the same element
  EXPECT_TRUE(
      std::regex_search(m, std::regex(R"(two\.dat:5:3: warning 9012: .*\bA\b.*not persisted)")))
      << m;
  // The other variable is persisted; A's lines stay as they were.
  std::ifstream in(dir_ / "two.dat", std::ios::binary);
  const std::string now(std::istreambuf_iterator<char>(in), {});
  EXPECT_EQ(now, "DEFDAT TWO\nDECL INT N=7\nDECL INT A[2]\nA[1]=1\n  A[1]=2\nENDDAT\n");
}

TEST_F(PersistErrors, UnwritableDataListIsError9013AndTheProgramGoesOn) {
  // The data list lives in its own folder, which disappears while the program runs (a removed
  // mount, a full disk): the flush cannot write it.
  fs::create_directories(dir_ / "dl");
  write(dir_ / "dl" / "gone.src",
        "DEF gone( )\n  INT K\n  FOR K = 1 TO 50\n    N = K\n    WAIT SEC 0.012\n  ENDFOR\nEND\n");
  write(dir_ / "dl" / "gone.dat", "DEFDAT GONE\nDECL INT N=0\nENDDAT\n");
  krcell::krl::DiagnosticSink cd;
  auto r = ProgramRun::load((dir_ / "dl" / "gone.src").string(), {}, checked_, cd);
  ASSERT_TRUE(r);
  RunOptions o;
  o.persist = true;
  ASSERT_TRUE(r->begin(o));
  ASSERT_TRUE(r->start());
  for (int i = 0; i < 5; ++i) r->step();
  fs::remove_all(dir_ / "dl");
  for (int i = 0; i < 2000 && r->state() == ProgramState::Running; ++i) r->step();
  EXPECT_EQ(r->state(), ProgramState::Ended);  // not stopped by the write error
  EXPECT_EQ(r->value_json("N").value_or("?"), "50");
  bool found = false;
  for (const std::string& m : r->messages()) {
    if (m.find("gone.dat: error 9013: data list not written") != std::string::npos) found = true;
  }
  EXPECT_TRUE(found) << (r->messages().empty() ? std::string("no messages")
                                               : r->messages().front());
  EXPECT_FALSE(fs::exists(dir_ / "dl" / "gone.dat"));  // nothing half-written appears
}

}  // namespace
