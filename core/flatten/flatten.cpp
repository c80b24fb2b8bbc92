#include "core/flatten/flatten.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <deque>
#include <limits>
#include <numeric>
#include <optional>
#include <queue>
#include <set>
#include <unordered_map>

#include "core/common/error.hpp"
#include "core/flatten/arap.hpp"
#include "core/flatten/cgal_param.hpp"
#include "core/flatten/simple_polygon.hpp"

namespace coverit {

namespace {

std::uint64_t edge_key(VertexIndex a, VertexIndex b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

std::string fmt(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 4);
  return std::string(buf, r.ptr);
}

// Mesh faces on each side of every edge (the first two; more make the edge non-manifold).
struct EdgeFaces {
  std::unordered_map<std::uint64_t, std::array<std::int64_t, 2>> map;
  explicit EdgeFaces(const Mesh& m) {
    map.reserve(m.num_faces() * 2);
    for (std::size_t f = 0; f < m.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) {
        auto [it, inserted] = map.try_emplace(edge_key(m.faces[f][k], m.faces[f][(k + 1) % 3]),
                                              std::array<std::int64_t, 2>{-1, -1});
        auto& e = it->second;
        if (e[0] < 0) e[0] = static_cast<std::int64_t>(f);
        else if (e[1] < 0) e[1] = static_cast<std::int64_t>(f);
      }
  }
  // The face across edge (a,b) from face f, or −1.
  std::int64_t other(VertexIndex a, VertexIndex b, std::int64_t f) const {
    auto it = map.find(edge_key(a, b));
    if (it == map.end()) return -1;
    return it->second[0] == f ? it->second[1] : it->second[0];
  }
};

struct Work {
  int source = -1;
  std::vector<std::uint32_t> faces;
};

// Edge-connected pieces of a face set.
std::vector<std::vector<std::uint32_t>> components(const Mesh& m, const EdgeFaces& ef,
                                                   const std::vector<std::uint32_t>& faces) {
  std::unordered_map<std::uint32_t, std::size_t> local;
  local.reserve(faces.size());
  for (std::size_t i = 0; i < faces.size(); ++i) local.emplace(faces[i], i);
  std::vector<int> comp(faces.size(), -1);
  std::vector<std::vector<std::uint32_t>> out;
  std::vector<std::size_t> stack;
  for (std::size_t s = 0; s < faces.size(); ++s) {
    if (comp[s] >= 0) continue;
    const int c = static_cast<int>(out.size());
    out.emplace_back();
    comp[s] = c;
    stack.push_back(s);
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      out[c].push_back(faces[i]);
      const Triangle& t = m.faces[faces[i]];
      for (int k = 0; k < 3; ++k) {
        const std::int64_t o = ef.other(t[k], t[(k + 1) % 3], faces[i]);
        if (o < 0) continue;
        auto it = local.find(static_cast<std::uint32_t>(o));
        if (it == local.end() || comp[it->second] >= 0) continue;
        comp[it->second] = c;
        stack.push_back(it->second);
      }
    }
  }
  return out;
}

Vec3 centroid(const Mesh& m, std::uint32_t f) {
  const Triangle& t = m.faces[f];
  return (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]) / 3.0;
}

// Splits a connected face set in two through `worst` (a local index): the level set of
// d_A − d_B (geodesic distances over the dual graph from two far-apart faces) through the
// worst face, kept within the 20–80 % quantiles so both halves are substantial.
std::array<std::vector<std::uint32_t>, 2> split_faces(const Mesh& m, const EdgeFaces& ef,
                                                      const std::vector<std::uint32_t>& faces, std::size_t worst,
                                                      std::vector<std::array<VertexIndex, 2>>& cut) {
  const std::size_t n = faces.size();
  std::unordered_map<std::uint32_t, std::size_t> local;
  local.reserve(n);
  for (std::size_t i = 0; i < n; ++i) local.emplace(faces[i], i);
  std::vector<std::array<std::int64_t, 3>> nb(n);
  std::vector<Vec3> cen(n);
  for (std::size_t i = 0; i < n; ++i) {
    cen[i] = centroid(m, faces[i]);
    const Triangle& t = m.faces[faces[i]];
    for (int k = 0; k < 3; ++k) {
      const std::int64_t o = ef.other(t[k], t[(k + 1) % 3], faces[i]);
      auto it = o < 0 ? local.end() : local.find(static_cast<std::uint32_t>(o));
      nb[i][k] = it == local.end() ? -1 : static_cast<std::int64_t>(it->second);
    }
  }
  const double inf = std::numeric_limits<double>::infinity();
  auto dijkstra = [&](std::size_t src) {
    std::vector<double> d(n, inf);
    using QE = std::pair<double, std::size_t>;
    std::priority_queue<QE, std::vector<QE>, std::greater<>> q;
    d[src] = 0;
    q.push({0, src});
    while (!q.empty()) {
      auto [dist, i] = q.top();
      q.pop();
      if (dist > d[i]) continue;
      for (std::int64_t j : nb[i]) {
        if (j < 0) continue;
        const double nd = dist + norm(cen[i] - cen[static_cast<std::size_t>(j)]);
        if (nd < d[static_cast<std::size_t>(j)]) {
          d[static_cast<std::size_t>(j)] = nd;
          q.push({nd, static_cast<std::size_t>(j)});
        }
      }
    }
    return d;
  };
  auto farthest = [&](const std::vector<double>& d) {
    std::size_t best = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (d[i] != inf && d[i] > d[best]) best = i;
    return best;
  };
  const std::size_t a = farthest(dijkstra(worst));
  const std::vector<double> da = dijkstra(a);
  const std::size_t b = farthest(da);
  const std::vector<double> db = dijkstra(b);
  std::vector<double> key(n);
  for (std::size_t i = 0; i < n; ++i) key[i] = da[i] - db[i];
  std::vector<double> sorted = key;
  std::sort(sorted.begin(), sorted.end());
  const double lo = sorted[n / 5], hi = sorted[std::min(n - 1, (4 * n) / 5)];
  double thr = std::clamp(key[worst], lo, hi);
  std::vector<int> side(n);
  std::size_t count0 = 0;
  for (std::size_t i = 0; i < n; ++i) count0 += (side[i] = key[i] <= thr ? 0 : 1) == 0;
  if (count0 == 0 || count0 == n) {  // all keys equal: split by index order of distance
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return da[x] < da[y]; });
    for (std::size_t k = 0; k < n; ++k) side[order[k]] = k < n / 2 ? 0 : 1;
  }
  // Each side keeps its largest connected piece; smaller pieces go to the other side.
  for (int pass = 0; pass < 2; ++pass) {
    for (int s = 0; s < 2; ++s) {
      std::vector<int> comp(n, -1);
      std::vector<std::size_t> sizes;
      for (std::size_t i = 0; i < n; ++i) {
        if (side[i] != s || comp[i] >= 0) continue;
        const int c = static_cast<int>(sizes.size());
        sizes.push_back(0);
        std::vector<std::size_t> st{i};
        comp[i] = c;
        while (!st.empty()) {
          const std::size_t x = st.back();
          st.pop_back();
          ++sizes[c];
          for (std::int64_t j : nb[x])
            if (j >= 0 && side[static_cast<std::size_t>(j)] == s && comp[static_cast<std::size_t>(j)] < 0) {
              comp[static_cast<std::size_t>(j)] = c;
              st.push_back(static_cast<std::size_t>(j));
            }
        }
      }
      if (sizes.size() <= 1) continue;
      const int keep = static_cast<int>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
      for (std::size_t i = 0; i < n; ++i)
        if (side[i] == s && comp[i] != keep) side[i] = 1 - s;
    }
  }
  std::array<std::vector<std::uint32_t>, 2> out;
  for (std::size_t i = 0; i < n; ++i) out[side[i]].push_back(faces[i]);
  for (std::size_t i = 0; i < n; ++i) {
    const Triangle& t = m.faces[faces[i]];
    for (int k = 0; k < 3; ++k) {
      const std::int64_t j = nb[i][k];
      if (j > static_cast<std::int64_t>(i) && side[static_cast<std::size_t>(j)] != side[i])
        cut.push_back({t[k], t[(k + 1) % 3]});
    }
  }
  return out;
}

// A flattened chart in the making.
struct Flat {
  int source = -1;
  ChartMesh chart;
  std::vector<std::array<VertexIndex, 2>> bedges;  // boundary edges, local, loop order
  std::optional<ArapSolver> solver;       // first pass: ordinary boundary weight
  std::optional<ArapSolver> seam_solver;  // seam phase: strong weight on seam edges
  std::vector<Vec2> raw;  // ARAP output, 3D scale
  std::vector<Vec2> lscm_raw;  // the LSCM start (oriented, roughly true scale), kept as a floor
  double lscm_l2 = std::numeric_limits<double>::infinity();  // its L2 at true scale (inf: flipped)
  double scale = 1;       // raw × scale = true-scale uv (area match)
  std::vector<Vec2> uv;   // mm
  ChartDistortion dist;
  std::vector<TriangleDistortion> tri;
  SimplicityReport simple;
  bool frozen = false;    // held still (lscm_freeze): the seam phase moves its neighbours only
  std::vector<Vec2> first_raw;  // the first pass's result, before any seam matching
  double first_l2 = std::numeric_limits<double>::infinity();  // its L2 (inf: not valid)
};

// keep_within > 0: keep the current scale unless the area ratio leaves 1 ± keep_within.
void rescale_and_measure(Flat& f, double keep_within = 0) {
  double a2 = 0;
  for (const Triangle& t : f.chart.faces) a2 += 0.5 * cross(f.raw[t[1]] - f.raw[t[0]], f.raw[t[2]] - f.raw[t[0]]);
  double a3 = 0;
  for (const Triangle& t : f.chart.faces)
    a3 += 0.5 * norm(cross(f.chart.vertices[t[1]] - f.chart.vertices[t[0]], f.chart.vertices[t[2]] - f.chart.vertices[t[0]]));
  const double ratio = a3 > 0 ? a2 * f.scale * f.scale / a3 : 1;
  if (!(keep_within > 0 && std::abs(ratio - 1) <= keep_within)) f.scale = a2 > 0 && a3 > 0 ? std::sqrt(a3 / a2) : 1;
  f.uv.resize(f.raw.size());
  for (std::size_t i = 0; i < f.raw.size(); ++i) f.uv[i] = f.raw[i] * f.scale;
  f.dist = chart_distortion(f.chart.vertices, f.chart.faces, f.uv, &f.tri);
  std::vector<Vec2> poly;
  poly.reserve(f.chart.boundary_loops.front().size());
  for (VertexIndex v : f.chart.boundary_loops.front()) poly.push_back(f.uv[v]);
  f.simple = check_simple_polygon(poly);
}

// Stretch limits a patch is checked against.
struct Limits {
  double l2 = 1.05, linf = 1.25;
  std::string name;
};

std::string problem_of(const Flat& f, const Limits& lim) {
  if (f.dist.flipped) return std::to_string(f.dist.flipped) + " flipped triangles";
  if (!f.simple.simple) return "self-overlapping outline";
  if (f.dist.linf_stretch > lim.linf)
    return "L-inf stretch " + fmt(f.dist.linf_stretch) + " > " + fmt(lim.linf) + " (" + lim.name + ")";
  if (f.dist.l2_stretch > lim.l2)
    return "L2 stretch " + fmt(f.dist.l2_stretch) + " > " + fmt(lim.l2) + " (" + lim.name + ")";
  return "";
}

// The local face to cut through: at the first overlapping boundary edge, else the most
// stretched triangle.
std::size_t worst_face_of(const Flat& f) {
  if (f.simple.simple) return f.dist.worst_triangle;
  const auto& loop = f.chart.boundary_loops.front();
  const VertexIndex a = loop[f.simple.first_edge], b = loop[(f.simple.first_edge + 1) % loop.size()];
  for (std::size_t t = 0; t < f.chart.faces.size(); ++t)
    for (int c = 0; c < 3; ++c)
      if (f.chart.faces[t][c] == a && f.chart.faces[t][(c + 1) % 3] == b) return t;
  return 0;
}

}  // namespace

FlattenResult flatten(const Charts& charts, const FlattenOptions& o) {
  const Mesh& m = charts.mesh;
  const int k = check_charts(charts);
  if (!(o.stretch_headroom >= 0 && o.stretch_headroom < 1)) throw UserError("flatten options", 0, "stretch_headroom must be in [0, 1)");
  if (!(o.seam_goal_factor > 0 && o.seam_goal_factor <= 1)) throw UserError("flatten options", 0, "seam_goal_factor must be in (0, 1]");
  if (!(o.seam_weight >= 0)) throw UserError("flatten options", 0, "seam_weight must be >= 0");
  if (!(o.seam_scale_slack >= 0)) throw UserError("flatten options", 0, "seam_scale_slack must be >= 0");
  FlattenResult res;
  const EdgeFaces ef(m);
  const Limits final_lim{o.material.stretch_limit, std::max(o.material.stretch_limit, o.material.max_linf_stretch),
                         o.material.name.empty() ? std::string("material") : o.material.name};
  const double keep = 1 - o.stretch_headroom;
  const Limits first_lim{1 + keep * (final_lim.l2 - 1), 1 + keep * (final_lim.linf - 1), final_lim.name + ", first pass"};
  std::deque<Work> queue;
  {
    std::vector<std::vector<std::uint32_t>> by_chart(static_cast<std::size_t>(k));
    for (std::size_t f = 0; f < m.num_faces(); ++f) by_chart[charts.face_chart[f]].push_back(static_cast<std::uint32_t>(f));
    for (int c = 0; c < k; ++c)
      if (!by_chart[c].empty()) queue.push_back({c, std::move(by_chart[c])});
  }
  std::vector<Flat> done;
  std::size_t faces_done = 0;
  const double total_faces = static_cast<double>(std::max<std::size_t>(1, m.num_faces()));

  auto split = [&](Work&& w, std::size_t worst_local, const std::string& why) {
    ChartSplit rec;
    rec.source_chart = w.source;
    rec.faces = w.faces.size();
    rec.reason = why;
    rec.worst_face = w.faces[worst_local];
    auto halves = split_faces(m, ef, w.faces, worst_local, rec.proposed_seam);
    res.splits.push_back(std::move(rec));
    queue.push_front({w.source, std::move(halves[1])});
    queue.push_front({w.source, std::move(halves[0])});
  };

  // LSCM start + ARAP refinement of one disk chart into f; returns an error text when
  // LSCM fails (f is then unusable).
  auto flatten_chart = [&](ChartMesh&& cm, Flat& f, int iterations) -> std::string {
    CgalParamResult init = cgal_lscm(cm.vertices, cm.faces);
    if (!init.ok) return init.error.empty() ? std::string("LSCM failed") : init.error;
    f.chart = std::move(cm);
    const auto& loop = f.chart.boundary_loops.front();
    for (std::size_t i = 0; i < loop.size(); ++i) f.bedges.push_back({loop[i], loop[(i + 1) % loop.size()]});
    f.raw = std::move(init.uv);
    {  // LSCM's orientation and scale are arbitrary: make it positive and roughly true scale.
      double a2 = 0, a3 = 0;
      for (const Triangle& t : f.chart.faces) {
        a2 += 0.5 * cross(f.raw[t[1]] - f.raw[t[0]], f.raw[t[2]] - f.raw[t[0]]);
        a3 += 0.5 * norm(cross(f.chart.vertices[t[1]] - f.chart.vertices[t[0]], f.chart.vertices[t[2]] - f.chart.vertices[t[0]]));
      }
      const double s = a2 != 0 && a3 > 0 ? std::sqrt(a3 / std::abs(a2)) : 1;
      for (Vec2& p : f.raw) p = Vec2{a2 < 0 ? -p.x : p.x, p.y} * s;
    }
    f.lscm_raw = f.raw;
    rescale_and_measure(f);
    if (f.dist.flipped == 0 && f.simple.simple) f.lscm_l2 = f.dist.l2_stretch;
    ArapOptions ao;
    ao.boundary_weight = o.boundary_weight;
    f.solver.emplace(f.chart.vertices, f.chart.faces, f.bedges, ao);
    f.solver->run(f.raw, iterations, o.arap_tolerance);
    rescale_and_measure(f);
    if (f.dist.l2_stretch > f.lscm_l2) {  // the refinement must not end above its own start
      f.raw = f.lscm_raw;
      rescale_and_measure(f);
      ++res.lscm_kept;
    }
    return {};
  };

  // First pass: LSCM + ARAP per chart, split until valid under the first-pass limits.
  auto process_queue = [&] {
    while (!queue.empty()) {
      Work w = std::move(queue.front());
      queue.pop_front();
      report_progress(o.progress, "flatten", 0.7 * std::min(1.0, static_cast<double>(faces_done) / total_faces));
      const bool can_split = w.faces.size() >= 2 && res.splits.size() < o.max_splits;
      ChartMesh cm = extract_chart(m, w.faces);
      if (cm.components > 1) {
        for (auto& piece : components(m, ef, w.faces)) queue.push_front({w.source, std::move(piece)});
        continue;
      }
      if (!cm.is_disk()) {
        if (can_split) {
          split(std::move(w), 0, "not a disk: " + cm.why_not_disk());
          continue;
        }
        res.warnings.push_back("chart " + std::to_string(w.source) + " piece of " + std::to_string(w.faces.size()) +
                               " faces is not a disk (" + cm.why_not_disk() + ") and was left out");
        continue;
      }
      Flat f;
      f.source = w.source;
      const std::string init_error = flatten_chart(std::move(cm), f, o.arap_iterations);
      if (!init_error.empty()) {
        if (can_split) {
          split(std::move(w), 0, init_error);
          continue;
        }
        res.warnings.push_back("chart " + std::to_string(w.source) + ": " + init_error);
        continue;
      }
      const std::string problem = problem_of(f, first_lim);
      if (!problem.empty() && can_split) {
        split(std::move(w), worst_face_of(f), problem);
        continue;
      }
      faces_done += w.faces.size();
      done.push_back(std::move(f));
    }
  };

  // Splitting leaves small pieces; merge each piece under o.merge_below_area (share of the
  // mesh area) into the neighbour it shares the longest boundary with, where the union
  // is still a disk that flattens within the first-pass limits. Smallest first; the
  // adjacency is rebuilt after every merge; failed pairs are not tried again.
  auto merge_pieces = [&] {
    if (!(o.merge_below_area > 0) || done.size() < 2) return;
    double total_area = 0;
    for (const Flat& f : done) total_area += f.dist.area_3d;
    std::set<std::array<std::size_t, 4>> failed;  // (faces, min face) of both sides
    auto ident = [&](const Flat& f) {
      return std::pair<std::size_t, std::size_t>{f.chart.faces.size(), *std::min_element(f.chart.to_global_face.begin(), f.chart.to_global_face.end())};
    };
    std::vector<int> fp(m.num_faces(), -1);
    for (std::size_t trials = 0; trials < o.max_merge_trials;) {
      std::fill(fp.begin(), fp.end(), -1);
      for (std::size_t p = 0; p < done.size(); ++p)
        for (std::uint32_t g : done[p].chart.to_global_face) fp[g] = static_cast<int>(p);
      std::vector<std::size_t> order(done.size());
      std::iota(order.begin(), order.end(), 0);
      std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return done[a].dist.area_3d < done[b].dist.area_3d; });
      bool merged = false;
      for (std::size_t p : order) {
        if (done[p].dist.area_3d >= o.merge_below_area * total_area) break;
        std::unordered_map<int, double> shared;  // neighbour patch -> shared boundary length
        for (std::uint32_t g : done[p].chart.to_global_face)
          for (int c = 0; c < 3; ++c) {
            const VertexIndex a = m.faces[g][c], b = m.faces[g][(c + 1) % 3];
            const std::int64_t h = ef.other(a, b, g);
            if (h >= 0 && fp[static_cast<std::size_t>(h)] >= 0 && fp[static_cast<std::size_t>(h)] != static_cast<int>(p))
              shared[fp[static_cast<std::size_t>(h)]] += norm(m.vertices[a] - m.vertices[b]);
          }
        std::vector<std::pair<double, int>> cands;
        for (const auto& [q, len] : shared) cands.push_back({-len, q});
        std::sort(cands.begin(), cands.end());
        for (const auto& [neg_len, q] : cands) {
          const auto ip = ident(done[p]), iq = ident(done[static_cast<std::size_t>(q)]);
          const std::array<std::size_t, 4> key{std::min(ip, iq).first, std::min(ip, iq).second, std::max(ip, iq).first, std::max(ip, iq).second};
          if (failed.count(key)) continue;
          ++trials;
          std::vector<std::uint32_t> faces = done[static_cast<std::size_t>(q)].chart.to_global_face;
          faces.insert(faces.end(), done[p].chart.to_global_face.begin(), done[p].chart.to_global_face.end());
          ChartMesh cm = extract_chart(m, faces);
          Flat f;
          f.source = done[static_cast<std::size_t>(q)].source;
          if (cm.components == 1 && cm.is_disk() && flatten_chart(std::move(cm), f, o.merge_trial_iterations).empty() &&
              problem_of(f, first_lim).empty()) {
            if (o.arap_iterations > o.merge_trial_iterations) {  // polish the accepted union
              const std::vector<Vec2> before = f.raw;
              f.solver->run(f.raw, o.arap_iterations - o.merge_trial_iterations, o.arap_tolerance);
              rescale_and_measure(f);
              if (!problem_of(f, first_lim).empty() || f.dist.l2_stretch > f.lscm_l2) {
                f.raw = before;
                rescale_and_measure(f);
              }
            }
            done[static_cast<std::size_t>(q)] = std::move(f);
            done.erase(done.begin() + static_cast<std::ptrdiff_t>(p));
            ++res.merged_pieces;
            merged = true;
            break;
          }
          failed.insert(key);
          if (trials >= o.max_merge_trials) break;
        }
        if (merged || trials >= o.max_merge_trials) break;
      }
      if (!merged) break;
    }
  };

  std::vector<std::vector<int>> neighbor, seam_of;
  // Per patch, per boundary edge: the same mesh edge in the patch across ({−1, 0}: none).
  std::vector<std::vector<std::pair<int, std::size_t>>> partner;
  auto build_seams = [&] {
    const std::size_t np = done.size();
    res.seams.clear();
    res.face_patch.assign(m.num_faces(), -1);
    for (std::size_t p = 0; p < np; ++p)
      for (std::uint32_t f : done[p].chart.to_global_face) res.face_patch[f] = static_cast<int>(p);
    neighbor.assign(np, {});
    partner.assign(np, {});
    std::unordered_map<std::uint64_t, std::vector<std::pair<int, std::size_t>>> edge_sides;  // edge -> (patch, edge index)
    std::unordered_map<std::uint64_t, std::uint32_t> owner;
    for (std::size_t p = 0; p < np; ++p) {
      const Flat& f = done[p];
      neighbor[p].assign(f.bedges.size(), -1);
      partner[p].assign(f.bedges.size(), {-1, 0});
      owner.clear();
      for (std::size_t t = 0; t < f.chart.faces.size(); ++t)
        for (int c = 0; c < 3; ++c)
          owner[edge_key(f.chart.faces[t][c], f.chart.faces[t][(c + 1) % 3])] = f.chart.to_global_face[t];
      for (std::size_t e = 0; e < f.bedges.size(); ++e) {
        const VertexIndex ga = f.chart.to_global_vertex[f.bedges[e][0]], gb = f.chart.to_global_vertex[f.bedges[e][1]];
        const std::int64_t other = ef.other(ga, gb, owner[edge_key(f.bedges[e][0], f.bedges[e][1])]);
        neighbor[p][e] = other < 0 ? -1 : res.face_patch[static_cast<std::size_t>(other)];
        edge_sides[edge_key(ga, gb)].push_back({static_cast<int>(p), e});
      }
    }
    seam_of.assign(np, {});
    for (std::size_t p = 0; p < np; ++p) seam_of[p].assign(done[p].bedges.size(), -1);
    for (std::size_t p = 0; p < np; ++p) {
      const auto& nbr = neighbor[p];
      const std::size_t n = nbr.size();
      std::size_t start = 0;
      for (std::size_t e = 0; e < n; ++e)
        if (nbr[e] != nbr[(e + n - 1) % n]) {
          start = e;
          break;
        }
      for (std::size_t c = 0; c < n;) {
        const std::size_t e0 = (start + c) % n;
        const int q = nbr[e0];
        std::vector<std::size_t> run;
        while (c < n && nbr[(start + c) % n] == q) run.push_back((start + c++) % n);
        if (q <= static_cast<int>(p)) continue;  // border, or made from the other side
        Seam s;
        s.id = static_cast<int>(res.seams.size());
        s.patch_a = static_cast<int>(p);
        s.patch_b = q;
        for (std::size_t e : run) {
          const VertexIndex ga = done[p].chart.to_global_vertex[done[p].bedges[e][0]];
          const VertexIndex gb = done[p].chart.to_global_vertex[done[p].bedges[e][1]];
          std::size_t eb = 0;
          bool found = false;
          for (const auto& [pp, idx] : edge_sides[edge_key(ga, gb)])
            if (pp == q) {
              eb = idx;
              found = true;
            }
          if (!found) continue;
          s.edges.push_back({ga, gb});
          s.edges_a.push_back(e);
          s.edges_b.push_back(eb);
          s.length_3d += norm(m.vertices[ga] - m.vertices[gb]);
          seam_of[p][e] = s.id;
          seam_of[static_cast<std::size_t>(q)][eb] = s.id;
          partner[p][e] = {q, eb};
          partner[static_cast<std::size_t>(q)][eb] = {static_cast<int>(p), e};
        }
        if (!s.edges.empty()) res.seams.push_back(std::move(s));
      }
    }
  };
  auto edge_len = [&](std::size_t p, std::size_t e) {
    const Flat& f = done[p];
    return norm(f.uv[f.bedges[e][0]] - f.uv[f.bedges[e][1]]);
  };
  auto measure_seams = [&] {
    double worst = 0;
    for (Seam& s : res.seams) {
      s.length_a = s.length_b = 0;
      for (std::size_t i = 0; i < s.edges_a.size(); ++i) {
        s.length_a += edge_len(static_cast<std::size_t>(s.patch_a), s.edges_a[i]);
        s.length_b += edge_len(static_cast<std::size_t>(s.patch_b), s.edges_b[i]);
      }
      const double mean = 0.5 * (s.length_a + s.length_b);
      s.mismatch = mean > 0 ? std::abs(s.length_a - s.length_b) / mean : 0;
      worst = std::max(worst, s.mismatch);
    }
    return worst;
  };
  // Seam phase: each patch touching a bad seam gets a second ARAP solver (own
  // factorization) with a strong weight on its seam edges; every seam edge is pulled to
  // the mean of its two sides' 2D lengths (so both sides converge to the same length), mesh
  // border edges keep their current length with the ordinary weight. The scale is kept
  // while the area stays within tolerance (re-scaling would undo the matched lengths).
  const double seam_goal = o.seam_goal_factor * o.max_seam_mismatch;
  auto seam_phase = [&] {
    const std::size_t np = done.size();
    for (int round = 0; round < o.seam_rounds; ++round) {
      report_progress(o.progress, "flatten", 0.7 + 0.3 * round / std::max(1, o.seam_rounds));
      if (measure_seams() <= seam_goal) break;
      std::vector<char> touched(np, 0);
      for (const Seam& s : res.seams)
        if (s.mismatch > seam_goal) touched[s.patch_a] = touched[s.patch_b] = 1;
      for (std::size_t p = 0; p < np; ++p)
        if (done[p].frozen) touched[p] = 0;
      // Targets from the lengths before this round (true scale), for every touched patch.
      std::vector<std::vector<double>> all_targets(np);
      for (std::size_t p = 0; p < np; ++p) {
        if (!touched[p]) continue;
        auto& t = all_targets[p];
        t.resize(done[p].bedges.size());
        for (std::size_t e = 0; e < t.size(); ++e) {
          const auto [q, eq] = partner[p][e];
          t[e] = q < 0                                   ? edge_len(p, e)
                 : done[static_cast<std::size_t>(q)].frozen ? edge_len(static_cast<std::size_t>(q), eq)
                                                            : 0.5 * (edge_len(p, e) + edge_len(static_cast<std::size_t>(q), eq));
        }
      }
      for (std::size_t p = 0; p < np; ++p) {
        if (!touched[p]) continue;
        Flat& f = done[p];
        if (!f.seam_solver) {
          ArapOptions ao;
          ao.edge_weights.assign(f.bedges.size(), o.seam_weight);
          for (std::size_t e = 0; e < f.bedges.size(); ++e)
            if (partner[p][e].first < 0) ao.edge_weights[e] = o.boundary_weight;
          f.seam_solver.emplace(f.chart.vertices, f.chart.faces, f.bedges, ao);
        }
        for (double& t : all_targets[p]) t /= f.scale;  // back to the solver's (raw) scale
        f.seam_solver->set_boundary_targets(all_targets[p]);
        f.seam_solver->run(f.raw, o.seam_iterations, 0);
        rescale_and_measure(f, std::min(o.seam_scale_slack, 0.8 * o.area_tolerance));
      }
      ++res.seam_rounds;
    }
    res.max_length_mismatch = measure_seams();
  };
  // Seam matching may leave a patch with more L2 stretch than plain LSCM gives it: move
  // such a patch toward its LSCM start (blend t, then rescale) as far as its seams stay
  // within the mismatch limit, keeping the blend with the lowest L2 that stays valid.
  auto lscm_floor = [&] {
    if (!o.lscm_floor) return;
    for (std::size_t p = 0; p < done.size(); ++p) {
      Flat& f = done[p];
      if (f.frozen || !(f.dist.l2_stretch > f.lscm_l2) || f.lscm_raw.size() != f.raw.size()) continue;
      const std::vector<Vec2> seam_raw = f.raw;
      const double seam_scale = f.scale;
      auto seams_ok = [&] {
        for (std::size_t e = 0; e < f.bedges.size(); ++e)
          if (seam_of[p][e] >= 0) {
            const Seam& s = res.seams[static_cast<std::size_t>(seam_of[p][e])];
            double la = 0, lb = 0;
            for (std::size_t i = 0; i < s.edges_a.size(); ++i) {
              la += edge_len(static_cast<std::size_t>(s.patch_a), s.edges_a[i]);
              lb += edge_len(static_cast<std::size_t>(s.patch_b), s.edges_b[i]);
            }
            const double mean = 0.5 * (la + lb);
            if (mean > 0 && std::abs(la - lb) / mean > o.max_seam_mismatch) return false;
          }
        return true;
      };
      double best_t = 0, best_l2 = f.dist.l2_stretch;
      const bool was_within = problem_of(f, final_lim).empty();
      auto try_blend = [&](double t) {
        for (std::size_t i = 0; i < f.raw.size(); ++i) f.raw[i] = seam_raw[i] * (1 - t) + f.lscm_raw[i] * t;
        f.scale = seam_scale;
        rescale_and_measure(f);
        if (f.dist.flipped == 0 && f.simple.simple && f.dist.l2_stretch < best_l2 && seams_ok() &&
            (!was_within || problem_of(f, final_lim).empty())) {
          best_t = t;
          best_l2 = f.dist.l2_stretch;
          return true;
        }
        return false;
      };
      double failed_above = 0;  // smallest blend tried that did not help (0: none)
      for (double t : {1.0, 0.75, 0.5, 0.25, 0.125, 0.0625, 0.03125, 0.015625})
        if (!try_blend(t) && best_t == 0) failed_above = t;
      // The seams usually bound the blend: bisect between the best blend and the
      // smallest one above it that failed.
      if (best_t < 1 && failed_above > best_t)
        for (int step = 0; step < 6; ++step) {
          const double mid = 0.5 * (best_t + failed_above);
          if (!try_blend(mid)) failed_above = mid;
        }
      for (std::size_t i = 0; i < f.raw.size(); ++i) f.raw[i] = seam_raw[i] * (1 - best_t) + f.lscm_raw[i] * best_t;
      f.scale = seam_scale;
      if (best_t > 0) {
        rescale_and_measure(f);
        ++res.lscm_floored;
      } else {
        rescale_and_measure(f, std::min(o.seam_scale_slack, 0.8 * o.area_tolerance));
      }
    }
    res.max_length_mismatch = measure_seams();
  };

  // A patch the floor could not bring down to its LSCM (its seams bound the blend) is held
  // still and its neighbours match their seams to it; kept only if every seam
  // stays within the limit and no neighbour goes over the material's limits, else undone.
  auto lscm_freeze = [&] {
    if (!o.lscm_floor) return;
    std::vector<std::size_t> over;
    for (std::size_t p = 0; p < done.size(); ++p) {
      const Flat& f = done[p];
      if (!f.frozen && f.dist.l2_stretch > f.lscm_l2 && f.lscm_raw.size() == f.raw.size()) over.push_back(p);
    }
    if (over.empty()) return;
    std::vector<std::vector<Vec2>> saved_raw(done.size());
    std::vector<double> saved_scale(done.size());
    std::vector<char> was_within(done.size());
    for (std::size_t p = 0; p < done.size(); ++p) {
      saved_raw[p] = done[p].raw;
      saved_scale[p] = done[p].scale;
      was_within[p] = problem_of(done[p], final_lim).empty();
    }
    const int rounds_before = res.seam_rounds;
    // Held at its first-pass result when that is below the LSCM (it was, before the seams
    // moved it), else at the LSCM start.
    for (std::size_t p : over) {
      Flat& f = done[p];
      const bool first = f.first_l2 < f.lscm_l2 && f.first_raw.size() == f.raw.size();
      f.raw = first ? f.first_raw : f.lscm_raw;
      rescale_and_measure(f);
      f.frozen = true;
    }
    seam_phase();
    lscm_floor();
    bool ok = res.max_length_mismatch <= o.max_seam_mismatch;
    for (std::size_t p = 0; ok && p < done.size(); ++p) {
      const Flat& f = done[p];
      if (f.dist.flipped != 0 || !f.simple.simple || (was_within[p] && !problem_of(f, final_lim).empty())) ok = false;
      if (!f.frozen && f.dist.l2_stretch > f.lscm_l2 && saved_raw[p] != f.raw) ok = false;  // moved a neighbour above its floor
    }
    if (ok) {
      res.lscm_frozen += static_cast<int>(over.size());
    } else {
      for (std::size_t p = 0; p < done.size(); ++p) {
        done[p].raw = saved_raw[p];
        done[p].scale = saved_scale[p];
        rescale_and_measure(done[p], std::min(o.seam_scale_slack, 0.8 * o.area_tolerance));
      }
      res.seam_rounds = rounds_before;
      res.max_length_mismatch = measure_seams();
    }
    for (std::size_t p : over) done[p].frozen = false;
  };

  process_queue();
  merge_pieces();
  for (int pass = 0;; ++pass) {
    build_seams();
    for (Flat& f : done)
      if (f.first_raw.empty()) {
        f.first_raw = f.raw;
        f.first_l2 = f.dist.flipped == 0 && f.simple.simple && problem_of(f, final_lim).empty()
                         ? f.dist.l2_stretch
                         : std::numeric_limits<double>::infinity();
      }
    seam_phase();
    lscm_floor();
    lscm_freeze();
    if (pass >= o.revalidation_passes) break;
    // Validate again against the material's own limits: split what went over.
    std::vector<Flat> kept;
    kept.reserve(done.size());
    bool any = false;
    for (Flat& f : done) {
      const std::string problem = problem_of(f, final_lim);
      if (!problem.empty() && f.chart.faces.size() >= 2 && res.splits.size() < o.max_splits) {
        const std::size_t worst = worst_face_of(f);
        faces_done -= f.chart.faces.size();
        split(Work{f.source, f.chart.to_global_face}, worst, "after seam matching: " + problem);
        ++res.revalidation_splits;
        any = true;
      } else {
        kept.push_back(std::move(f));
      }
    }
    done = std::move(kept);
    if (!any) break;
    process_queue();
  }
  const std::size_t np = done.size();

  // Final patches: orientation (grain to +y), origin at the min corner.
  const Vec3 grain3 = o.grain_direction;
  const bool has_grain = squared_norm(grain3) > 0;
  for (std::size_t p = 0; p < np; ++p) {
    Flat& f = done[p];
    Patch pt;
    pt.id = static_cast<int>(p);
    pt.source_chart = f.source;
    pt.faces = f.chart.to_global_face;
    pt.vertices = f.chart.to_global_vertex;
    pt.triangles = f.chart.faces;
    Vec2 dir{0, 0};
    double weight = 0;
    if (has_grain) {
      const Vec3 g = normalized(grain3);
      for (const Triangle& t : f.chart.faces) {
        const Vec3 a = f.chart.vertices[t[0]], e1 = f.chart.vertices[t[1]] - a, e2 = f.chart.vertices[t[2]] - a;
        const Vec3 nrm = cross(e1, e2);
        const double n2 = squared_norm(nrm);
        if (n2 <= 0) continue;
        const Vec3 gp = g - nrm * (dot(g, nrm) / n2);  // grain in the triangle's plane
        // gp = α e1 + β e2
        const double d11 = dot(e1, e1), d12 = dot(e1, e2), d22 = dot(e2, e2);
        const double det = d11 * d22 - d12 * d12;
        if (det <= 0) continue;
        const double r1 = dot(gp, e1), r2 = dot(gp, e2);
        const double al = (r1 * d22 - r2 * d12) / det, be = (r2 * d11 - r1 * d12) / det;
        const double area = 0.5 * std::sqrt(n2);
        dir += (al * (f.uv[t[1]] - f.uv[t[0]]) + be * (f.uv[t[2]] - f.uv[t[0]])) * area;
        weight += area;
      }
    }
    const bool grain_ok = has_grain && weight > 0 && norm(dir) > 0.2 * weight;
    if (!grain_ok) {  // principal axis of the uv points instead
      Vec2 c{0, 0};
      for (const Vec2& q : f.uv) c += q;
      c = c / static_cast<double>(std::max<std::size_t>(1, f.uv.size()));
      double sxx = 0, sxy = 0, syy = 0;
      for (const Vec2& q : f.uv) {
        const Vec2 d = q - c;
        sxx += d.x * d.x;
        sxy += d.x * d.y;
        syy += d.y * d.y;
      }
      const double ang = 0.5 * std::atan2(2 * sxy, sxx - syy);
      dir = {std::cos(ang), std::sin(ang)};
    }
    const double phi = std::atan2(1.0, 0.0) - std::atan2(dir.y, dir.x);
    const double c = std::cos(phi), s = std::sin(phi);
    Vec2 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
    for (Vec2& q : f.uv) {
      q = {c * q.x - s * q.y, s * q.x + c * q.y};
      lo = {std::min(lo.x, q.x), std::min(lo.y, q.y)};
    }
    for (Vec2& q : f.uv) q -= lo;
    pt.grain = grain_ok ? Vec2{0, 1} : Vec2{0, 0};
    pt.uv = f.uv;
    pt.boundary = f.chart.boundary_loops.front();
    pt.boundary_neighbor = neighbor[p];
    pt.boundary_seam = seam_of[p];
    pt.triangle_distortion = std::move(f.tri);
    pt.distortion = f.dist;
    pt.self_overlap = !f.simple.simple;
    pt.boundary_loops = f.chart.boundary_loops.size();
    pt.problem = problem_of(f, final_lim);
    pt.valid = pt.problem.empty();
    if (!pt.valid) {
      ++res.invalid_patches;
      res.warnings.push_back("patch " + std::to_string(p) + " (chart " + std::to_string(f.source) +
                             ") left invalid: " + pt.problem);
    }
    if (std::abs(pt.distortion.area_ratio - 1) > o.area_tolerance)
      res.warnings.push_back("patch " + std::to_string(p) + " area ratio " + fmt(pt.distortion.area_ratio));
    res.flipped_triangles += pt.distortion.flipped;
    res.self_overlapping += pt.self_overlap ? 1 : 0;
    res.patches.push_back(std::move(pt));
  }
  if (res.max_length_mismatch > o.max_seam_mismatch)
    res.warnings.push_back("worst seam length mismatch " + fmt(100 * res.max_length_mismatch) + " % > " +
                           fmt(100 * o.max_seam_mismatch) + " %");
  report_progress(o.progress, "flatten", 1.0);
  return res;
}

}  // namespace coverit
