#include "tests/support/broken_corpus.hpp"

#include <cstdint>
#include <cstring>
#include <limits>

#include "core/mesh/mesh_io.hpp"

namespace coverit::test {
namespace {

Mesh cube() {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  m.faces = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
             {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  return m;
}

std::string garbage(std::size_t n, std::uint32_t seed) {
  std::string s(n, '\0');
  std::uint32_t x = seed;
  for (char& c : s) {
    x = x * 1664525u + 1013904223u;
    c = char(x >> 24);
  }
  return s;
}

}  // namespace

std::vector<BrokenCase> broken_corpus() {
  const Mesh m = cube();
  const std::string stl = write_stl_binary(m);
  std::string wrong_count = stl;
  const std::uint32_t five = 5;
  std::memcpy(wrong_count.data() + 80, &five, 4);
  std::string huge_count = stl;
  const std::uint32_t huge = 0xFFFFFFF0u;
  std::memcpy(huge_count.data() + 80, &huge, 4);
  std::string nan_stl = stl;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan_stl.data() + 84 + 50 * 2 + 16, &nan, 4);
  const std::string ply = write_ply_binary(m);
  const std::string threemf = write_3mf(m);

  std::vector<BrokenCase> c;
  c.push_back({"truncated.stl", stl.substr(0, stl.size() - 17), "truncated"});
  c.push_back({"header_only.stl", stl.substr(0, 84), "truncated"});
  c.push_back({"wrong_count.stl", wrong_count, "disagrees"});
  c.push_back({"huge_count.stl", huge_count, "truncated"});
  c.push_back({"nan.stl", nan_stl, "nan"});
  c.push_back({"nan_ascii.stl", "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex nan 0 0\nvertex 0 1 0\n"
                                "endloop\nendfacet\nendsolid s\n", "not a finite number"});
  c.push_back({"no_endsolid.stl", "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n", "expected"});
  c.push_back({"nan.obj", "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n", "not a finite number"});
  c.push_back({"inf.obj", "v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n", "not a finite number"});
  c.push_back({"index0.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "index 0"});
  c.push_back({"range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n", "out of range"});
  c.push_back({"negative_range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -9\n", "reaches before"});
  c.push_back({"range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n", "out of range"});
  c.push_back({"truncated.off", "OFF\n4 4 0\n0 0 0\n1 0 0\n# " + std::string(100, 'x') + "\n", "truncated"});
  c.push_back({"huge_count.off", "OFF\n2000000000 1 0\n0 0 0\n", "larger than the file"});
  c.push_back({"truncated.ply", ply.substr(0, ply.size() - 9), "truncated"});
  c.push_back({"truncated.3mf", threemf.substr(0, threemf.size() / 2), "3mf"});
  c.push_back({"empty.stl", "", "empty"});
  c.push_back({"empty.obj", "", "empty"});
  c.push_back({"empty.off", "", "empty"});
  c.push_back({"empty.ply", "", "empty"});
  c.push_back({"empty.3mf", "", "empty"});
  c.push_back({"garbage.stl", garbage(4096, 1), "stl"});
  c.push_back({"garbage.obj", garbage(4096, 2), "unknown obj statement"});
  c.push_back({"garbage.off", garbage(4096, 3), "not an off file"});
  c.push_back({"garbage.ply", garbage(4096, 4), "magic"});
  c.push_back({"garbage.3mf", garbage(4096, 5), "zip"});
  c.push_back({"all_degenerate.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\nf 1 3 2\n", "degenerate"});
  return c;
}

}  // namespace coverit::test
