// bench_nest: nesting density on the ESICUP instances, beside the published reference
// (reference.tsv) and a plain bottom-left-fill baseline run in the same benchmark.
//
// Usage: bench_nest [ESICUP_DIR] [--seconds S] [--threads T] [--seeds N] [--only a,b]
// Defaults: ../shared/data/esicup, 60 s, 2 threads, 3 seeds (the figures).
// Density = total item area / (strip height x used length); every layout is checked
// exactly (check_layout) and the table says whether all were valid.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/mesh/mesh_io.hpp"
#include "core/nest/esicup.hpp"
#include "core/nest/nest.hpp"

using namespace coverit;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  fs::path dir = "../shared/data/esicup";
  double seconds = 60;
  unsigned threads = 2;
  int seeds = 3;
  std::string only;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) { std::fprintf(stderr, "bench_nest: %s needs a value\n", a.c_str()); std::exit(2); }
      return argv[++i];
    };
    if (a == "--seconds") seconds = std::atof(next().c_str());
    else if (a == "--threads") threads = static_cast<unsigned>(std::atoi(next().c_str()));
    else if (a == "--seeds") seeds = std::atoi(next().c_str());
    else if (a == "--only") only = "," + next() + ",";
    else if (a == "-h" || a == "--help") {
      std::puts("usage: bench_nest [ESICUP_DIR] [--seconds S] [--threads T] [--seeds N] [--only a,b]");
      return 0;
    } else dir = a;
  }
  std::map<std::string, double> ref;
  {
    std::ifstream in(dir / "reference.tsv");
    if (!in) { std::fprintf(stderr, "bench_nest: cannot read %s\n", (dir / "reference.tsv").c_str()); return 1; }
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      std::string name;
      double med = 0;
      if (ls >> name >> med) ref[name] = med;
    }
  }
  std::printf("bench_nest: %s, %.0f s x %d seeds, %u threads per run\n\n", dir.c_str(), seconds, seeds, threads);
  std::printf("| instance | ref median %% | ours median %% | ours min..max %% | gap pp | BLF %% | ours/BLF | ours/ref | valid |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  int n = 0, within4 = 0, within2 = 0;
  bool all_valid = true;
  double log_blf = 0, log_ref = 0;
  for (const auto& [name, refd] : ref) {
    if (!only.empty() && only.find("," + name + ",") == std::string::npos) continue;
    const fs::path f = dir / (name + ".json");
    try {
      const nest::Problem p = nest::read_esicup(read_file_bytes(f), f.string());
      const nest::NestResult b = nest::bottom_left_fill(p);
      bool valid = nest::check_layout(p, b.layout).valid;
      std::vector<double> d;
      for (int s = 1; s <= seeds; ++s) {
        nest::NestOptions o;
        o.seconds = seconds;
        o.threads = threads;
        o.seed = static_cast<std::uint64_t>(s);
        const nest::NestResult r = nest::nest(p, o);
        valid = valid && nest::check_layout(p, r.layout).valid && r.placed == r.demanded;
        d.push_back(r.density * 100);
        std::fprintf(stderr, "  %s seed %d: %.2f %% (%zu attempts)\n", name.c_str(), s, r.density * 100, r.attempts);
      }
      std::sort(d.begin(), d.end());
      const double med = d[d.size() / 2];
      const double gap = refd - med;
      ++n;
      within4 += gap <= 4;
      within2 += gap <= 2;
      all_valid = all_valid && valid;
      log_blf += std::log(med / (b.density * 100));
      log_ref += std::log(med / refd);
      std::printf("| %s | %.2f | %.2f | %.2f..%.2f | %.2f | %.2f | %.3f | %.3f | %s |\n", name.c_str(), refd, med,
                  d.front(), d.back(), gap, b.density * 100, med / (b.density * 100), med / refd,
                  valid ? "yes" : "NO");
      std::fflush(stdout);
    } catch (const std::exception& e) {
      std::printf("| %s | %.2f | error: %s |\n", name.c_str(), refd, e.what());
      all_valid = false;
      ++n;
    }
  }
  if (n > 0) {
    std::printf("\nwithin 4 pp of the reference: %d/%d; within 2 pp: %d/%d; all valid: %s\n", within4, n, within2, n,
                all_valid ? "yes" : "NO");
    std::printf("geometric mean ratio: ours/BLF %.3f, ours/ref %.3f\n", std::exp(log_blf / n), std::exp(log_ref / n));
  }
  return all_valid ? 0 : 1;
}
