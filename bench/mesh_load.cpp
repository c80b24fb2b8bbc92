// bench_mesh_load: how fast meshes load, against a baseline measured in the same run.
//
// The baseline is the textbook reader: std::ifstream >> for every number and a
// std::map<position, index> to weld STL corners. The figure: bunny00.off (75k
// faces) loads in under 1 s. Usage: bench_mesh_load [DATA_DIR] (default: data/).
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/mesh/mesh_io.hpp"
#include "core/mesh/validate.hpp"

using namespace coverit;
namespace fs = std::filesystem;

namespace {

double median_ms(const std::function<std::size_t()>& f, int runs, std::size_t* faces) {
  std::vector<double> t;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    *faces = f();
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// Baseline OFF: iostream extraction.
std::size_t baseline_off(const fs::path& p) {
  std::ifstream in(p);
  std::string head;
  in >> head;
  std::size_t nv, nf, ne;
  in >> nv >> nf >> ne;
  std::vector<std::array<double, 3>> v(nv);
  for (auto& x : v) in >> x[0] >> x[1] >> x[2];
  std::vector<std::array<unsigned, 3>> f;
  for (std::size_t i = 0; i < nf; ++i) {
    unsigned n, a, b, c;
    in >> n >> a >> b >> c;
    f.push_back({a, b, c});
  }
  return f.size();
}

// Baseline OBJ: getline + istringstream.
std::size_t baseline_obj(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::vector<std::array<double, 3>> v;
  std::vector<std::array<unsigned, 3>> f;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string k;
    ss >> k;
    if (k == "v") {
      std::array<double, 3> x;
      ss >> x[0] >> x[1] >> x[2];
      v.push_back(x);
    } else if (k == "f") {
      std::array<unsigned, 3> t;
      ss >> t[0] >> t[1] >> t[2];
      f.push_back(t);
    }
  }
  return f.size();
}

// Baseline binary STL: fread per facet, weld through std::map.
std::size_t baseline_stl(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  char header[80];
  in.read(header, 80);
  std::uint32_t n = 0;
  in.read(reinterpret_cast<char*>(&n), 4);
  std::map<std::array<float, 3>, unsigned> index;
  std::vector<std::array<unsigned, 3>> f;
  for (std::uint32_t i = 0; i < n; ++i) {
    float d[12];
    std::uint16_t attr;
    in.read(reinterpret_cast<char*>(d), 48);
    in.read(reinterpret_cast<char*>(&attr), 2);
    std::array<unsigned, 3> t;
    for (int c = 0; c < 3; ++c) {
      const std::array<float, 3> key{d[3 + 3 * c], d[4 + 3 * c], d[5 + 3 * c]};
      t[c] = index.emplace(key, unsigned(index.size())).first->second;
    }
    f.push_back(t);
  }
  return f.size();
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path data = argc > 1 ? fs::path(argv[1]) : fs::path("data");
  const fs::path bunny00 = data / "meshes/cgal/bunny00.off";
  if (!fs::exists(bunny00)) {
    std::fprintf(stderr, "bench_mesh_load: %s is missing: run scripts/setup.sh\n", bunny00.string().c_str());
    return 1;
  }
  const fs::path tmp = fs::temp_directory_path() / "coverit-bench-mesh-load";
  fs::create_directories(tmp);
  const Mesh big = load_mesh(bunny00).mesh;
  save_mesh(big, tmp / "bunny00.stl");
  SaveOptions ascii;
  ascii.binary = false;
  save_mesh(big, tmp / "bunny00_ascii.stl", ascii);
  save_mesh(big, tmp / "bunny00.ply");
  save_mesh(big, tmp / "bunny00.3mf");
  save_mesh(big, tmp / "bunny00.obj");

  struct Row {
    std::string name;
    fs::path path;
    std::function<std::size_t(const fs::path&)> baseline;
    double limit_ms;  // 0 = none
  };
  const std::vector<Row> rows = {
      {"bunny00.off", bunny00, baseline_off, 1000},
      {"elephant.off", data / "meshes/cgal/elephant.off", baseline_off, 0},
      {"bunny.obj (npm)", data / "meshes/bunny.obj", baseline_obj, 0},
      {"bunny00.obj", tmp / "bunny00.obj", baseline_obj, 0},
      {"bunny00.stl (binary)", tmp / "bunny00.stl", baseline_stl, 0},
      {"bunny00.stl (ascii)", tmp / "bunny00_ascii.stl", nullptr, 0},
      {"bunny00.ply (binary)", tmp / "bunny00.ply", nullptr, 0},
      {"bunny00.3mf", tmp / "bunny00.3mf", nullptr, 0},
  };
  std::printf("%-22s %8s %12s %12s %8s %s\n", "file", "faces", "coverit_ms", "baseline_ms", "ratio", "limit");
  bool ok = true;
  for (const Row& r : rows) {
    std::size_t faces = 0, bfaces = 0;
    const double ms = median_ms([&] { return load_mesh(r.path).mesh.num_faces(); }, 5, &faces);
    std::string limit = "-";
    if (r.limit_ms > 0) {
      const bool pass = ms < r.limit_ms;
      ok = ok && pass;
      limit = std::string(pass ? "PASS" : "FAIL") + " (<" + std::to_string(int(r.limit_ms)) + " ms)";
    }
    if (r.baseline) {
      const double bms = median_ms([&] { return r.baseline(r.path); }, 3, &bfaces);
      std::printf("%-22s %8zu %12.1f %12.1f %7.1fx %s\n", r.name.c_str(), faces, ms, bms, bms / ms, limit.c_str());
    } else {
      std::printf("%-22s %8zu %12.1f %12s %8s %s\n", r.name.c_str(), faces, ms, "-", "-", limit.c_str());
    }
  }
  fs::remove_all(tmp);

  // Validation of the loaded mesh (what `coverit info` does after loading).
  std::printf("\n%-34s %8s %12s\n", "validate bunny00.off", "faces", "ms");
  for (bool si : {false, true}) {
    ValidateOptions vo;
    vo.self_intersections = si;
    std::size_t faces = 0;
    const double ms = median_ms([&] { return validate(big, vo).faces; }, 5, &faces);
    std::printf("%-34s %8zu %12.1f\n", si ? "with self-intersections" : "topology only", faces, ms);
  }
  return ok ? 0 : 1;
}
