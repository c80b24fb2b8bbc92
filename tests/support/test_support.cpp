#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace coverit::test {

std::filesystem::path data_dir() { return COVERIT_DATA_DIR; }

std::filesystem::path mesh_path(const std::string& rel) {
  const auto p = data_dir() / "meshes" / rel;
  EXPECT_TRUE(std::filesystem::exists(p)) << p << " is missing: run scripts/setup.sh";
  return p;
}

std::filesystem::path bin_dir() { return COVERIT_BIN_DIR; }

std::filesystem::path temp_dir() {
  static std::atomic<int> counter{0};
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "test";
  for (char& c : name)
    if (c == '/') c = '_';
  auto p = std::filesystem::temp_directory_path() /
           ("coverit-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + "-" + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

Mesh unit_cube() {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  m.faces = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
             {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  return m;
}

Mesh tetrahedron() {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.faces = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  return m;
}

static std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

RunResult run_bin(const std::string& program, const std::string& args) {
  const auto dir = temp_dir();
  const auto out = dir / "stdout";
  const auto err = dir / "stderr";
  const std::string cmd = "'" + (bin_dir() / program).string() + "' " + args + " >'" + out.string() +
                          "' 2>'" + err.string() + "' </dev/null";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  r.out = slurp(out);
  r.err = slurp(err);
  std::filesystem::remove_all(dir);
  return r;
}

SharedRun shared_run(const std::string& key, const std::string& program, const std::string& args_with_OUT) {
  const auto bin = bin_dir() / program;
  std::error_code ec;
  const auto size = std::filesystem::file_size(bin, ec);
  const auto mtime = std::filesystem::last_write_time(bin, ec).time_since_epoch().count();
  const auto root = bin_dir().parent_path() / "test-cache";
  std::filesystem::create_directories(root);
  const std::string stem = key + "-" + std::to_string(size) + "-" + std::to_string(mtime);
  SharedRun s;
  s.dir = root / stem;
  const auto lock_path = root / (stem + ".lock");
  const int fd = ::open(lock_path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (fd >= 0) ::flock(fd, LOCK_EX);  // without a lock the run simply happens here
  const auto done = s.dir / ".shared-run";
  if (std::filesystem::exists(done)) {
    std::ifstream in(done);
    in >> s.result.exit_code;
    s.result.err = slurp(s.dir / ".shared-run.err");
    s.result.out = slurp(s.dir / ".shared-run.out");
  } else {
    std::filesystem::remove_all(s.dir);
    std::filesystem::create_directories(s.dir);
    std::string args = args_with_OUT;
    const std::string quoted = "'" + s.dir.string() + "'";
    for (std::size_t at = args.find("OUT"); at != std::string::npos; at = args.find("OUT", at + quoted.size()))
      args.replace(at, 3, quoted);
    s.result = run_bin(program, args);
    std::ofstream(s.dir / ".shared-run.err") << s.result.err;
    std::ofstream(s.dir / ".shared-run.out") << s.result.out;
    std::ofstream(done) << s.result.exit_code << "\n";
  }
  if (fd >= 0) {
    ::flock(fd, LOCK_UN);
    ::close(fd);
  }
  return s;
}

}  // namespace coverit::test
