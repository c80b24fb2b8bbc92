// glTF 2.0 binary container and JSON, written here (nlohmann-json for the JSON).
#include "core/export/gltf.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>

namespace coverit {
namespace {

using nlohmann::json;

constexpr int kFloat = 5126, kUint = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

struct Builder {
  std::string bin;
  json views = json::array(), accessors = json::array();

  void align() {
    while (bin.size() % 4) bin.push_back('\0');
  }
  int view(const void* data, std::size_t bytes, int target) {
    align();
    json v{{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes}};
    if (target) v["target"] = target;
    bin.append(static_cast<const char*>(data), bytes);
    views.push_back(v);
    return static_cast<int>(views.size()) - 1;
  }
  // Float accessor of `comps` components with exact min/max of the stored floats.
  int floats(const std::vector<float>& v, int comps, const char* type, int target) {
    const std::size_t count = v.size() / static_cast<std::size_t>(comps);
    std::vector<float> lo(static_cast<std::size_t>(comps), std::numeric_limits<float>::max());
    std::vector<float> hi(static_cast<std::size_t>(comps), std::numeric_limits<float>::lowest());
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::size_t c = i % static_cast<std::size_t>(comps);
      lo[c] = std::min(lo[c], v[i]);
      hi[c] = std::max(hi[c], v[i]);
    }
    const int bv = view(v.data(), v.size() * sizeof(float), target);
    accessors.push_back({{"bufferView", bv}, {"componentType", kFloat}, {"count", count}, {"type", type}, {"min", lo}, {"max", hi}});
    return static_cast<int>(accessors.size()) - 1;
  }
  int indices(const std::vector<std::uint32_t>& v) {
    const int bv = view(v.data(), v.size() * sizeof(std::uint32_t), kElementArrayBuffer);
    const std::uint32_t lo = v.empty() ? 0 : *std::min_element(v.begin(), v.end());
    const std::uint32_t hi = v.empty() ? 0 : *std::max_element(v.begin(), v.end());
    accessors.push_back({{"bufferView", bv}, {"componentType", kUint}, {"count", v.size()}, {"type", "SCALAR"}, {"min", {lo}}, {"max", {hi}}});
    return static_cast<int>(accessors.size()) - 1;
  }
};

void push3(std::vector<float>& out, const Vec3& p) {
  out.push_back(static_cast<float>(p.x));
  out.push_back(static_cast<float>(p.y));
  out.push_back(static_cast<float>(p.z));
}

// Keyframes with strictly increasing times (a key at an existing time replaces it).
struct Track {
  std::vector<float> t, v;
  int comps = 1;
  void key(double time, std::initializer_list<double> value) {
    const float tf = static_cast<float>(time);
    if (!t.empty() && tf <= t.back()) {
      v.resize(v.size() - static_cast<std::size_t>(comps));
    } else {
      t.push_back(tf);
    }
    for (double x : value) v.push_back(static_cast<float>(x));
  }
};

void append_u32(std::string& s, std::uint32_t x) {
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((x >> (8 * i)) & 0xFF));
}

}  // namespace

std::string write_guide_glb(const Mesh& m, const FlattenResult& r, const Guide& g, const GltfGuideOptions& o) {
  Builder b;
  json materials = json::array(), meshes = json::array(), nodes = json::array();
  json scene_nodes = json::array(), samplers = json::array(), channels = json::array();
  const std::size_t n = r.patches.size();

  for (std::size_t i = 0; i < n; ++i) {
    const Rgb8 c = i < g.colour.size() ? g.colour[i] : Rgb8{200, 200, 200};
    materials.push_back({{"name", "patch " + std::to_string(i)},
                         {"doubleSided", true},
                         {"pbrMetallicRoughness",
                          {{"baseColorFactor", {srgb_to_linear(c[0]), srgb_to_linear(c[1]), srgb_to_linear(c[2]), 1.0}},
                           {"metallicFactor", 0.0},
                           {"roughnessFactor", 0.8}}}});
  }

  // The reference model: one primitive per patch, in its colour.
  if (o.include_model && n > 0) {
    json prims = json::array();
    for (std::size_t i = 0; i < n; ++i) {
      const Patch& p = r.patches[i];
      if (p.triangles.empty()) continue;
      std::vector<float> pos;
      for (VertexIndex v : p.vertices) push3(pos, m.vertices[v]);
      std::vector<std::uint32_t> idx;
      for (const Triangle& t : p.triangles) idx.insert(idx.end(), t.begin(), t.end());
      prims.push_back({{"attributes", {{"POSITION", b.floats(pos, 3, "VEC3", kArrayBuffer)}}},
                       {"indices", b.indices(idx)},
                       {"material", i}});
    }
    const BoundingBox bb = bounding_box(m);
    meshes.push_back({{"name", "model"}, {"primitives", prims}});
    nodes.push_back({{"name", "model"}, {"mesh", meshes.size() - 1}, {"translation", {o.model_offset_fraction * bb.size().x, 0.0, 0.0}}});
    scene_nodes.push_back(nodes.size() - 1);
  }

  // Step of each patch.
  std::vector<std::size_t> step_of(n, 0);
  for (std::size_t k = 0; k < g.steps.size(); ++k)
    if (g.steps[k].patch >= 0 && static_cast<std::size_t>(g.steps[k].patch) < n) step_of[static_cast<std::size_t>(g.steps[k].patch)] = k;
  const double T = o.seconds_per_patch;
  const double total = T * static_cast<double>(std::max<std::size_t>(n, 1));

  for (std::size_t i = 0; i < n; ++i) {
    const Patch& p = r.patches[i];
    if (p.triangles.empty() || i >= g.poses.size()) continue;
    const FoldPose& pose = g.poses[i];
    std::vector<float> base, delta;
    for (std::size_t v = 0; v < pose.flat.size(); ++v) {
      push3(base, pose.flat[v]);
      // The target is stored so that base + delta is the mesh position as exactly as
      // float arithmetic allows.
      for (int c = 0; c < 3; ++c) {
        const float bf = base[base.size() - 3 + static_cast<std::size_t>(c)];
        delta.push_back(static_cast<float>(pose.folded[v][c] - static_cast<double>(bf)));
      }
    }
    std::vector<std::uint32_t> idx;
    for (const Triangle& t : p.triangles) idx.insert(idx.end(), t.begin(), t.end());
    const int pos_acc = b.floats(base, 3, "VEC3", kArrayBuffer);
    const int tgt_acc = b.floats(delta, 3, "VEC3", kArrayBuffer);
    meshes.push_back({{"name", "patch " + std::to_string(i)},
                      {"primitives", json::array({{{"attributes", {{"POSITION", pos_acc}}},
                                                   {"indices", b.indices(idx)},
                                                   {"material", i},
                                                   {"targets", json::array({{{"POSITION", tgt_acc}}})}}})},
                      {"weights", {0.0}},
                      {"extras", {{"targetNames", {"folded"}}}}});
    const Vec3 lift = pose.mean_normal * pose.lift_mm;
    nodes.push_back({{"name", "patch " + std::to_string(i)},
                     {"mesh", meshes.size() - 1},
                     {"translation", {lift.x, lift.y, lift.z}},
                     {"extras", {{"step", step_of[i] + 1}}}});
    const std::size_t node = nodes.size() - 1;
    scene_nodes.push_back(node);

    const double t0 = T * static_cast<double>(step_of[i]);
    const double t1 = t0 + o.descend_fraction * T, t2 = t0 + T;
    Track tr{{}, {}, 3}, we{{}, {}, 1}, sc{{}, {}, 3};
    tr.key(0, {lift.x, lift.y, lift.z});
    tr.key(t0, {lift.x, lift.y, lift.z});
    tr.key(t1, {0, 0, 0});
    tr.key(total, {0, 0, 0});
    we.key(0, {0});
    we.key(t1, {0});
    we.key(t2, {1});
    we.key(total, {1});
    if (t0 > 0) sc.key(0, {0, 0, 0});
    sc.key(t0, {1, 1, 1});
    sc.key(total, {1, 1, 1});
    auto add = [&](const Track& k, const char* type, const char* path, const char* interp) {
      const int in = b.floats(k.t, 1, "SCALAR", 0);
      const int out = b.floats(k.v, k.comps, type, 0);
      samplers.push_back({{"input", in}, {"output", out}, {"interpolation", interp}});
      channels.push_back({{"sampler", samplers.size() - 1}, {"target", {{"node", node}, {"path", path}}}});
    };
    add(tr, "VEC3", "translation", "LINEAR");
    add(we, "SCALAR", "weights", "LINEAR");
    add(sc, "VEC3", "scale", "STEP");
  }
  b.align();

  json doc;
  doc["asset"] = {{"version", "2.0"}, {"generator", "Cover-it guide"}};
  doc["scene"] = 0;
  doc["scenes"] = json::array({{{"name", "guide"}, {"nodes", scene_nodes}}});
  doc["nodes"] = nodes;
  doc["meshes"] = meshes;
  doc["materials"] = materials;
  doc["accessors"] = b.accessors;
  doc["bufferViews"] = b.views;
  doc["buffers"] = json::array({{{"byteLength", b.bin.size()}}});
  if (!channels.empty()) doc["animations"] = json::array({{{"name", "fold"}, {"samplers", samplers}, {"channels", channels}}});
  if (meshes.empty()) doc.erase("meshes");
  if (nodes.empty()) doc.erase("nodes");
  if (materials.empty()) doc.erase("materials");
  if (b.accessors.empty()) doc.erase("accessors");
  if (b.views.empty()) doc.erase("bufferViews");
  if (b.bin.empty()) doc.erase("buffers");

  std::string js = doc.dump();
  while (js.size() % 4) js.push_back(' ');
  std::string out;
  const std::size_t total_len = 12 + 8 + js.size() + (b.bin.empty() ? 0 : 8 + b.bin.size());
  append_u32(out, 0x46546C67u);  // "glTF"
  append_u32(out, 2);
  append_u32(out, static_cast<std::uint32_t>(total_len));
  append_u32(out, static_cast<std::uint32_t>(js.size()));
  append_u32(out, 0x4E4F534Au);  // "JSON"
  out += js;
  if (!b.bin.empty()) {
    append_u32(out, static_cast<std::uint32_t>(b.bin.size()));
    append_u32(out, 0x004E4942u);  // "BIN\0"
    out += b.bin;
  }
  return out;
}

}  // namespace coverit
