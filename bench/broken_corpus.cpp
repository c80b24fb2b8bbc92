// bench_broken_corpus: how fast `coverit info` refuses each broken file (the figure:
// exit code 1 within 1 s, also in the AddressSanitizer build). The baseline row is a
// good file of the same size class (the unit cube), timed the same way.
// Usage: bench_broken_corpus PATH_TO_COVERIT [LIMIT_MS]
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/mesh/mesh_io.hpp"
#include "tests/support/broken_corpus.hpp"

namespace fs = std::filesystem;

namespace {
struct Run {
  int code;
  double ms;
};
Run run(const std::string& coverit, const fs::path& file) {
  const std::string cmd = "'" + coverit + "' info '" + file.string() + "' --json >/dev/null 2>&1";
  const auto t0 = std::chrono::steady_clock::now();
  const int status = std::system(cmd.c_str());
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), ms};
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_broken_corpus PATH_TO_COVERIT [LIMIT_MS]\n");
    return 2;
  }
  const std::string coverit = argv[1];
  const double limit = argc > 2 ? std::atof(argv[2]) : 1000.0;
  const fs::path dir = fs::temp_directory_path() / "coverit-bench-broken";
  fs::create_directories(dir);
  coverit::Mesh cube;
  cube.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  cube.faces = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  coverit::save_mesh(cube, dir / "good_cube.stl");
  const Run base = run(coverit, dir / "good_cube.stl");
  std::printf("%-22s %6s %10s %8s %s\n", "file", "exit", "ms", "ratio", "verdict");
  std::printf("%-22s %6d %10.1f %8s %s\n", "good_cube.stl (base)", base.code, base.ms, "1.0x", "baseline");
  bool ok = base.code == 0;
  double worst = 0;
  for (const auto& c : coverit::test::broken_corpus()) {
    const fs::path p = dir / c.file;
    std::ofstream(p, std::ios::binary) << c.bytes;
    const Run r = run(coverit, p);
    const bool pass = r.code == 1 && r.ms < limit;
    ok = ok && pass;
    worst = std::max(worst, r.ms);
    std::printf("%-22s %6d %10.1f %7.1fx %s\n", c.file.c_str(), r.code, r.ms, r.ms / base.ms, pass ? "PASS" : "FAIL");
  }
  std::printf("worst %.1f ms (limit %.0f ms): %s\n", worst, limit, ok ? "PASS" : "FAIL");
  fs::remove_all(dir);
  return ok ? 0 : 1;
}
