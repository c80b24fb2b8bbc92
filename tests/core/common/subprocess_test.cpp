// run_subprocess(): pipes read without deadlock, exit and signal status, deadline and
// cancel kill the whole process group.
#include "core/common/subprocess.hpp"

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <fstream>
#include <string>

#include "tests/support/test_support.hpp"

using namespace coverit;

namespace {

const std::string kSh = "/bin/sh";

bool alive(long pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  if (!stat) return false;
  std::string s;
  std::getline(stat, s);
  const auto close = s.rfind(')');
  return close != std::string::npos && close + 2 < s.size() && s[close + 2] != 'Z';
}

}  // namespace

TEST(Subprocess, ReadsBothPipesInFullWithoutDeadlock) {
  // Far more than a pipe buffer (64 KiB) on each pipe, interleaved.
  std::size_t out_lines = 0, err_lines = 0;
  bool out_ok = true, err_ok = true;
  SubprocessOptions o;
  o.timeout_s = 60;
  o.on_line = [&](std::string_view l, bool err) {
    if (err) {
      err_ok = err_ok && l == "e" + std::to_string(err_lines);
      ++err_lines;
    } else {
      out_ok = out_ok && l == "o" + std::to_string(out_lines);
      ++out_lines;
    }
  };
  const auto r = run_subprocess({kSh, "-c", "i=0; while [ $i -lt 20000 ]; do echo o$i; echo e$i >&2; i=$((i+1)); done"}, o);
  EXPECT_EQ(r.end, SubprocessEnd::Exited);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(out_lines, 20000u);
  EXPECT_EQ(err_lines, 20000u);
  EXPECT_TRUE(out_ok);
  EXPECT_TRUE(err_ok);
}

TEST(Subprocess, ReportsExitCodesSignalsAndSpawnFailures) {
  EXPECT_EQ(run_subprocess({kSh, "-c", "exit 7"}).exit_code, 7);
  const auto s = run_subprocess({kSh, "-c", "kill -SEGV $$"});
  EXPECT_EQ(s.end, SubprocessEnd::Signalled);
  EXPECT_EQ(s.signal, SIGSEGV);
  EXPECT_EQ(signal_name(s.signal), "SIGSEGV");
  const auto m = run_subprocess({"/nonexistent/program"});
  EXPECT_EQ(m.end, SubprocessEnd::SpawnFailed);
  EXPECT_EQ(m.spawn_errno, ENOENT);
  EXPECT_THROW(run_subprocess({}), std::invalid_argument);
  SubprocessOptions zero;
  zero.timeout_s = 0;
  EXPECT_THROW(run_subprocess({kSh}, zero), std::invalid_argument);
}

TEST(Subprocess, SplitsCarriageReturnsAndLongLinesAndKeepsTheLastPartialLine) {
  std::vector<std::string> lines;
  SubprocessOptions o;
  o.max_line_bytes = 4;
  o.on_line = [&](std::string_view l, bool) { lines.emplace_back(l); };
  run_subprocess({kSh, "-c", "printf 'ab\\rcd\\r\\nabcdefgh\\nxy'"}, o);
  EXPECT_EQ(lines, (std::vector<std::string>{"ab", "cd", "abcd", "efgh", "xy"}));
}

TEST(Subprocess, WorkingDirAndEnvironment) {
  const auto dir = test::temp_dir();
  std::string out;
  SubprocessOptions o;
  o.working_dir = dir;
  o.unset_env = {"COVERIT_TEST_VAR"};
  o.on_line = [&](std::string_view l, bool) { out += std::string(l) + "|"; };
  ::setenv("COVERIT_TEST_VAR", "visible", 1);
  ::setenv("COVERIT_TEST_OTHER", "kept", 1);
  run_subprocess({kSh, "-c", "pwd; echo \"${COVERIT_TEST_VAR:-unset}\"; echo $COVERIT_TEST_OTHER"}, o);
  EXPECT_EQ(out, std::filesystem::canonical(dir).string() + "|unset|kept|");
}

TEST(Subprocess, DeadlineKillsTheWholeGroup) {
  const auto dir = test::temp_dir();
  const std::string pids = (dir / "pids").string();
  SubprocessOptions o;
  o.timeout_s = 0.5;
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = run_subprocess({kSh, "-c", "echo $$ > " + pids + "; sleep 60 & echo $! >> " + pids + "; wait"}, o);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.end, SubprocessEnd::TimedOut);
  EXPECT_LT(took, 0.5 + 5.0) << "the deadline was not kept (the child sleeps 60 s)";
  std::ifstream in(pids);
  long pid = 0;
  int n = 0;
  while (in >> pid) {
    ++n;
    EXPECT_FALSE(alive(pid)) << pid;
  }
  EXPECT_EQ(n, 2);
}

TEST(Subprocess, ChildThatLeavesAHelperHoldingThePipeStillEnds) {
  // The leader exits at once; its background helper keeps stdout open. The run must end
  // with the leader's status and the helper must be gone.
  const auto dir = test::temp_dir();
  const std::string pidfile = (dir / "helper").string();
  SubprocessOptions o;
  o.timeout_s = 30;
  const auto r = run_subprocess({kSh, "-c", "sleep 60 & echo $! > " + pidfile + "; echo done; exit 4"}, o);
  EXPECT_EQ(r.end, SubprocessEnd::Exited);
  EXPECT_EQ(r.exit_code, 4);
  EXPECT_LT(r.elapsed_s, 25.0);
  long pid = 0;
  std::ifstream(pidfile) >> pid;
  ASSERT_GT(pid, 0);
  EXPECT_FALSE(alive(pid));
}

TEST(Subprocess, CancelKillsAtOnce) {
  int polls = 0;
  SubprocessOptions o;
  o.timeout_s = 60;
  o.keep_going = [&] { return ++polls < 5; };
  const auto r = run_subprocess({kSh, "-c", "sleep 60"}, o);
  EXPECT_EQ(r.end, SubprocessEnd::Cancelled);
  EXPECT_EQ(polls, 5);
  EXPECT_LT(r.elapsed_s, 30.0);
}

TEST(Subprocess, FindsProgramsOnPath) {
  EXPECT_FALSE(find_on_path("sh").empty());
  EXPECT_TRUE(find_on_path("surely-no-such-program-xyz").empty());
  EXPECT_EQ(find_on_path("/bin/sh"), std::filesystem::path("/bin/sh"));
}
