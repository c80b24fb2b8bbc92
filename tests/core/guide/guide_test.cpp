// Pasting guides on the bunny (segment + flatten) and on a small capped cylinder: colour
// contrast, the glb read back (first frame flat, last frame on the mesh) and checked by
// the Khronos validator, the assembly order, and the assembly sheet rendered by poppler.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>

#include "core/export/assembly_sheet.hpp"
#include "core/export/gltf.hpp"
#include "core/flatten/flatten.hpp"
#include "core/guide/guide.hpp"
#include "core/material/material.hpp"
#include "core/mesh/mesh_io.hpp"
#include "core/project/project.hpp"
#include "core/segment/segment.hpp"
#include "tests/support/standin_charts.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;
using nlohmann::json;

namespace {

struct Pipeline {
  Mesh mesh;
  FlattenResult flat;
  Guide guide;
};

Pipeline run_bunny() {
  Pipeline p;
  LoadOptions lo;
  lo.size_mm = 150;
  p.mesh = load_mesh(test::mesh_path("bunny.obj"), lo).mesh;
  const Material mat = find_material("felt");
  const SegmentContext ctx = prepare_segmentation(p.mesh);
  const SegmentResult seg = segment(ctx, {}, segment_options_for(mat));
  p.flat = flatten(Charts{p.mesh, std::vector<int>(seg.chart_of_face.begin(), seg.chart_of_face.end())});
  p.guide = make_guide(p.mesh, p.flat);
  return p;
}

const Pipeline& bunny() {
  static const Pipeline p = run_bunny();
  return p;
}

std::uint32_t u32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(s[at + static_cast<std::size_t>(i)]);
  return v;
}

struct Glb {
  json doc;
  std::string bin;
  std::vector<float> floats(int accessor) const {
    const json& a = doc["accessors"][static_cast<std::size_t>(accessor)];
    const json& v = doc["bufferViews"][a["bufferView"].get<std::size_t>()];
    const std::size_t comps = a["type"] == "VEC3" ? 3 : 1;
    std::vector<float> out(a["count"].get<std::size_t>() * comps);
    std::memcpy(out.data(), bin.data() + v["byteOffset"].get<std::size_t>(), out.size() * sizeof(float));
    return out;
  }
};

Glb parse_glb(const std::string& s) {
  Glb g;
  EXPECT_EQ(u32(s, 0), 0x46546C67u);
  EXPECT_EQ(u32(s, 4), 2u);
  EXPECT_EQ(u32(s, 8), s.size());
  const std::uint32_t jl = u32(s, 12);
  EXPECT_EQ(u32(s, 16), 0x4E4F534Au);
  g.doc = json::parse(s.substr(20, jl));
  const std::size_t b = 20 + jl;
  if (b < s.size()) {
    EXPECT_EQ(u32(s, b + 4), 0x004E4942u);
    g.bin = s.substr(b + 8, u32(s, b));
  }
  return g;
}

// Largest distance of points from their least-squares plane, mm.
double plane_deviation(const std::vector<Eigen::Vector3d>& pts) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : pts) c += p;
  c /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - c) * (p - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Eigen::Vector3d n = es.eigenvectors().col(0);
  double d = 0;
  for (const auto& p : pts) d = std::max(d, std::abs(n.dot(p - c)));
  return d;
}

// Checks frames of every patch node: first frame (weight 0, translation of the first
// key) flat; last frame (weight 1, last translation) on the mesh within 0.01 mm.
void check_frames(const Mesh& m, const FlattenResult& r, const Glb& g, double* worst_last, double* worst_flat) {
  *worst_last = 0;
  *worst_flat = 0;
  std::map<std::size_t, std::map<std::string, int>> channel_of;  // node → path → sampler
  for (const json& c : g.doc["animations"][0]["channels"])
    channel_of[c["target"]["node"].get<std::size_t>()][c["target"]["path"].get<std::string>()] = c["sampler"].get<int>();
  const json& samplers = g.doc["animations"][0]["samplers"];
  std::size_t patches_seen = 0;
  for (std::size_t ni = 0; ni < g.doc["nodes"].size(); ++ni) {
    const json& node = g.doc["nodes"][ni];
    const std::string name = node["name"];
    if (name.rfind("patch ", 0) != 0) continue;
    const std::size_t pid = std::stoul(name.substr(6));
    const Patch& p = r.patches[pid];
    const json& prim = g.doc["meshes"][node["mesh"].get<std::size_t>()]["primitives"][0];
    const std::vector<float> base = g.floats(prim["attributes"]["POSITION"]);
    const std::vector<float> delta = g.floats(prim["targets"][0]["POSITION"]);
    ASSERT_EQ(base.size(), 3 * p.vertices.size());
    const auto& ch = channel_of[ni];
    ASSERT_TRUE(ch.count("translation") && ch.count("weights"));
    const json& ts = samplers[static_cast<std::size_t>(ch.at("translation"))];
    const std::vector<float> tr = g.floats(ts["output"]);
    const json& ws = samplers[static_cast<std::size_t>(ch.at("weights"))];
    const std::vector<float> w = g.floats(ws["output"]);
    EXPECT_EQ(w.front(), 0.0f);
    EXPECT_EQ(w.back(), 1.0f);
    std::vector<Eigen::Vector3d> first;
    for (std::size_t v = 0; v < p.vertices.size(); ++v) {
      Eigen::Vector3d f, l;
      for (int c = 0; c < 3; ++c) {
        const std::size_t k = 3 * v + static_cast<std::size_t>(c);
        f[c] = double(base[k] + w.front() * delta[k] + tr[static_cast<std::size_t>(c)]);
        l[c] = double(base[k] + w.back() * delta[k] + tr[tr.size() - 3 + static_cast<std::size_t>(c)]);
      }
      first.push_back(f);
      const Vec3 target = m.vertices[p.vertices[v]];
      *worst_last = std::max(*worst_last, (l - Eigen::Vector3d(target.x, target.y, target.z)).norm());
    }
    *worst_flat = std::max(*worst_flat, plane_deviation(first));
    ++patches_seen;
  }
  EXPECT_EQ(patches_seen, r.patches.size());
}

int run(const std::string& cmd, std::string* out = nullptr) {
  FILE* f = popen(cmd.c_str(), "r");
  if (!f) return -1;
  char buf[4096];
  std::string s;
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  if (out) *out = s;
  const int rc = pclose(f);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string q(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

}  // namespace

TEST(GuideBunny, AdjacentPatchesDifferByAtLeast20) {
  const Pipeline& b = bunny();
  ASSERT_GT(b.flat.patches.size(), 3u);
  const Adjacency adj = patch_adjacency(b.flat);
  double worst = 1e9;
  std::size_t pairs = 0;
  for (std::size_t i = 0; i < adj.size(); ++i)
    for (int j : adj[i]) {
      worst = std::min(worst, ciede2000(srgb_to_lab(b.guide.colour[i]), srgb_to_lab(b.guide.colour[static_cast<std::size_t>(j)])));
      ++pairs;
    }
  ASSERT_GT(pairs, 0u);
  EXPECT_GE(worst, 20.0) << b.flat.patches.size() << " patches";
  EXPECT_NEAR(worst, b.guide.min_adjacent_delta_e, 1e-9);
  for (const Rgb8& c : b.guide.colour) EXPECT_LE(srgb_to_lab(c).L, 85.0);
  std::cout << "bunny: " << b.flat.patches.size() << " patches, " << pairs / 2 << " adjacent pairs, min CIEDE2000 "
            << worst << "\n";
}

TEST(GuideBunny, AssemblyOrderListsEveryPatchOnceAndGrowsAlongSeams) {
  const Pipeline& b = bunny();
  const auto& steps = b.guide.steps;
  ASSERT_EQ(steps.size(), b.flat.patches.size());
  std::set<int> seen;
  for (const AssemblyStep& s : steps) EXPECT_TRUE(seen.insert(s.patch).second);
  // The first is the largest patch; every later step meets an earlier one (the bunny is one piece).
  double largest = 0;
  int largest_id = -1;
  for (const Patch& p : b.flat.patches)
    if (p.distortion.area_3d > largest) { largest = p.distortion.area_3d; largest_id = p.id; }
  EXPECT_EQ(steps.front().patch, largest_id);
  for (std::size_t k = 1; k < steps.size(); ++k) EXPECT_FALSE(steps[k].meets_placed.empty()) << "step " << k + 1;
}

TEST(GuideBunny, GlbFramesAndValidator) {
  const Pipeline& b = bunny();
  const std::string glb = write_guide_glb(b.mesh, b.flat, b.guide);
  const Glb g = parse_glb(glb);
  double last = 0, flat = 0;
  check_frames(b.mesh, b.flat, g, &last, &flat);
  EXPECT_LE(last, 0.01) << "last frame off the mesh";
  EXPECT_LE(flat, 1e-3) << "first frame not flat";
  std::cout << "bunny glb: " << glb.size() << " bytes, last frame worst " << last << " mm, first frame off-plane " << flat
            << " mm\n";

  const auto dir = test::temp_dir();
  write_file_atomically(dir / "guide.glb", glb);
  std::ofstream(dir / "validate.js") << "const v = require(process.argv[2]);\n"
                                        "const data = new Uint8Array(require('fs').readFileSync(process.argv[3]));\n"
                                        "v.validateBytes(data).then(r => {\n"
                                        "  console.log(JSON.stringify({errors: r.issues.numErrors, warnings: r.issues.numWarnings,\n"
                                        "    messages: r.issues.messages.slice(0, 10)}));\n"
                                        "  process.exit(r.issues.numErrors === 0 ? 0 : 1);\n"
                                        "}, e => { console.log('failed: ' + e); process.exit(2); });\n";
  const auto validator = test::data_dir() / "npm" / "node_modules" / "gltf-validator";
  ASSERT_TRUE(std::filesystem::exists(validator)) << "run scripts/setup.sh (npm gltf-validator)";
  std::string out;
  const int rc = run("node " + q(dir / "validate.js") + " " + q(validator) + " " + q(dir / "guide.glb") + " 2>&1", &out);
  EXPECT_EQ(rc, 0) << out;
  std::cout << "validator: " << out;
}

TEST(GuideBunny, AssemblySheetRendersAndListsEveryPatchOnce) {
  const Pipeline& b = bunny();
  const auto dir = test::temp_dir();
  write_file_atomically(dir / "assembly.pdf", write_assembly_pdf(b.mesh, b.flat, b.guide));
  ASSERT_EQ(run("pdftoppm -r 15 -png " + q(dir / "assembly.pdf") + " " + q(dir / "page") + " 2>&1"), 0)
      << "pdftoppm (poppler-utils) failed";
  std::size_t pages = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".png") ++pages;
  EXPECT_EQ(pages, b.flat.patches.size() + 1);
  std::string txt;
  ASSERT_EQ(run("pdftotext " + q(dir / "assembly.pdf") + " - 2>&1", &txt), 0);
  std::map<int, int> listed;
  const std::regex step(R"(Step (\d+) of (\d+): patch (\d+))");
  for (auto it = std::sregex_iterator(txt.begin(), txt.end(), step); it != std::sregex_iterator(); ++it)
    ++listed[std::stoi((*it)[3])];
  EXPECT_EQ(listed.size(), b.flat.patches.size());
  for (const Patch& p : b.flat.patches) EXPECT_EQ(listed[p.id], 1) << "patch " << p.id;
}

TEST(GuideSmall, CylinderFoldPoseIsNearAndFlatIsPlanar) {
  const Mesh m = standin::closed_cylinder(20, 40, 32, 6);
  const FlattenResult r = flatten({m, standin::closed_cylinder_charts(m)});
  const Guide g = make_guide(m, r);
  ASSERT_EQ(g.poses.size(), r.patches.size());
  for (const FoldPose& pose : g.poses) {
    // Caps are planar: placed exactly on them.
    const Patch& p = r.patches[static_cast<std::size_t>(pose.patch)];
    if (p.faces.size() < 60) {
      EXPECT_LT(pose.rms_distance_mm, 1e-6);
    }
    EXPECT_GE(pose.lift_mm, 5.0);
    // The placement is an isometry.
    const auto& R = pose.placement.r;
    Eigen::Matrix3d e;
    e << R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8];
    EXPECT_LT((e * e.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  }
  const Glb glb = parse_glb(write_guide_glb(m, r, g));
  double last = 0, flat = 0;
  check_frames(m, r, glb, &last, &flat);
  EXPECT_LE(last, 1e-3);
  EXPECT_LE(flat, 1e-4);
  const std::string ply = write_coloured_ply(m, r.face_patch, g.colour);
  EXPECT_EQ(ply.rfind("ply\nformat ascii 1.0\n", 0), 0u);
}

TEST(GuideSmall, FilesAreWritten) {
  const Mesh m = standin::closed_cylinder(20, 40, 24, 4);
  const FlattenResult r = flatten({m, standin::closed_cylinder_charts(m)});
  const auto dir = test::temp_dir() / "out";
  const GuideFiles f = write_guide_files(m, r, make_guide(m, r), dir);
  for (const auto& p : {f.glb, f.pdf, f.ply}) EXPECT_GT(std::filesystem::file_size(p), 100u) << p;
}

TEST(GuideSmall, CliGuideCommand) {
  const auto dir = test::temp_dir();
  const auto r = test::run_bin("coverit", "guide '" + test::mesh_path("bunny.obj").string() + "' --size-mm 120 --out '" +
                                              (dir / "g").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"guide.glb", "assembly.pdf", "guide_preview.ply"}) EXPECT_TRUE(std::filesystem::exists(dir / "g" / f)) << f;
}
