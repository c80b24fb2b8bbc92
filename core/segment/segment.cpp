#include "core/segment/segment.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <limits>
#include <mutex>
#include <numbers>
#include <string>
#include <thread>

#include "core/common/error.hpp"
#include "core/segment/chart_lscm.hpp"
#include "core/segment/detail/region_topology.hpp"
#include "core/segment/detail/segment_memo.hpp"
#include "core/segment/lscm_solver.hpp"

namespace coverit {

std::vector<double> compute_openness(const Mesh& mesh, const FaceGraph& g, int rays, const ProgressFn& progress);

namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
constexpr double kInf = std::numeric_limits<double>::infinity();
/// Charts with fewer faces use the plane of their mean normal as proxy: a cone fitted to
/// a handful of normals is arbitrary (any circle passes through three points).
constexpr std::size_t kMinConeFaces = 12;

struct ChartState {
  std::uint32_t seed = 0;
  bool user = false;
  int user_index = -1;  ///< index of the user seed in the constraints
  bool alive = true;
  ConeSums sums;
  Cone cone;
  double area = 0;
  double fit_area = 0;
  std::size_t count = 0;
  std::uint32_t version = 0;
  Vec3 seed_centroid{};
  /// Stretch check of the current faces: 0 unknown, 1 flattens within the limit.
  int flat = 0;
  /// Bumped whenever the chart's faces change wholesale (merge, split).
  std::uint32_t content = 0;
};

struct Candidate {
  double cost;
  std::uint32_t face;
  std::uint32_t chart;
  std::uint32_t version;
  bool operator<(const Candidate& o) const { return cost > o.cost; }  // min-heap via std::*_heap
};

class Segmenter {
public:
  Segmenter(const SegmentContext& ctx, const SegmentConstraints& cons, const SegmentOptions& o,
            const ProgressFn& progress, detail::SegmentMemo& memo, bool warm)
      : m_(*ctx.mesh), g_(ctx.graph), o_(o), progress_(progress), nf_(g_.num_faces()), memo_(memo) {
    warm_ = warm && memo.has_growth && memo.num_faces == nf_ && memo.options == o;
    label_.assign(nf_, kNone);
    forced_.assign(nf_, 0);
    heap_.reserve(4 * nf_ + 16);
    dist_.assign(nf_, kInf);
    dheap_.reserve(2 * nf_ + 16);
    hard_ = hard_edges(m_, g_, cons.seams, o.feature_angle_deg);
    for (char h : hard_) stats_.hard_edges += h ? 1 : 0;
    // Visibility cost: hidden faces cost more, so they are taken last and fronts meet there.
    if (o.visibility == VisibilityMode::Planes && !cons.planes.empty() && o.weight_visibility > 0) {
      hidden_cost_ = plane_visibility(g_, cons.planes);
      for (double& v : hidden_cost_) v = 1.0 - v;
    } else if (o.visibility == VisibilityMode::AmbientOcclusion && o.weight_visibility > 0) {
      if (ctx.openness.size() != nf_)
        throw UserError("segment options", 0, "visibility: ambient occlusion needs a context prepared with it");
      hidden_cost_.resize(nf_);
      for (std::size_t f = 0; f < nf_; ++f) hidden_cost_[f] = 1.0 - ctx.openness[f];
    }
    smooth_factor_.assign(nf_, 1.0);
    in_region_.assign(nf_, 0);
    for (const SmoothingRegion& r : cons.smoothing)
      for (std::size_t f = 0; f < nf_; ++f)
        if (squared_norm(g_.centroid[f] - r.centre_mm) <= r.radius_mm * r.radius_mm) {
          smooth_factor_[f] = o.smoothing_region_factor;
          in_region_[f] = 1;
        }
    std::vector<Vec3> pts;
    for (const SeedPoint& s : cons.seeds) pts.push_back(s.point_mm);
    user_seed_faces_ = snap_to_faces(m_, pts);
    tol_ = o.dev_tolerance;
  }

  SegmentResult run() {
    const auto t0 = std::chrono::steady_clock::now();
    SegmentResult r;
    if (nf_ == 0) return r;
    last_note_ = t0;
    stats_.warm_start = warm_;
    initial_seeds(r);
    report_progress(progress_, "segment", 0.05);
    snapshot_growth();
    grow(0);
    fill_leftovers();
    note(r, warm_ ? "after growing from the previous run's seeds and proxies" : "after the first growth");
    report_progress(progress_, "segment", 0.2);
    // Lloyd iterations.
    std::vector<std::uint32_t> previous;
    const int lloyd = warm_ ? o_.warm_lloyd_iterations : o_.max_lloyd_iterations;
    for (int it = 0; it < lloyd; ++it) {
      previous = label_;
      refit_all();
      reseed_at_centres();
      reset_to_seeds();
      snapshot_growth();
      grow(0);
      fill_leftovers();
      std::size_t changed = 0;
      for (std::size_t f = 0; f < nf_; ++f) changed += previous[f] != label_[f];
      stats_.lloyd_iterations = it + 1;
      note(r, "after a Lloyd iteration");
      report_progress(progress_, "segment", 0.2 + 0.4 * (it + 1) / std::max(1, lloyd));
      if (static_cast<double>(changed) < o_.lloyd_min_change * static_cast<double>(nf_)) break;
    }
    refit_all();
    build_face_lists();
    note(r, "after growth and Lloyd");
    if (o_.merge) merge_charts(o_.merge_mean_factor, false);
    note(r, "after merging");
    report_progress(progress_, "segment", 0.75);
    smooth_boundaries();
    relocate_visible_seams();
    absorb_small();
    note(r, "after absorbing small charts");
    make_disks();
    note(r, "after disk repair");
    if (o_.merge) merge_charts(o_.merge_mean_factor, false);
    absorb_small();
    note(r, "after merging the repaired charts");
    if (o_.max_chart_stretch > 0) {
      enforce_stretch();
      note(r, "after the stretch check");
      if (o_.merge) final_merges(r);
    }
    report_progress(progress_, "segment", 0.95);
    finish(r);
    memo_.growth = growth_;
    memo_.has_growth = true;
    memo_.num_faces = nf_;
    memo_.options = o_;
    r.stats.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    report_progress(progress_, "segment", 1.0);
    return r;
  }

private:
  /// Charts that still own faces.
  std::size_t live_charts() const {
    std::size_t n = 0;
    for (const ChartState& c : charts_) n += c.alive && c.count > 0;
    return n;
  }

  void note(SegmentResult& r, const char* stage) { note_to(r.diagnostics, stage); }
  void note_to(std::vector<std::string>& lines, const char* stage) {
    const std::size_t n = live_charts();
    const auto now = std::chrono::steady_clock::now();
    const long ms = std::lround(std::chrono::duration<double, std::milli>(now - last_note_).count());
    std::string line = std::to_string(n) + " charts " + stage + " (" + std::to_string(ms) + " ms";
    if (stats_.lscm_checks > last_checks_)
      line += ", " + std::to_string(stats_.lscm_checks - last_checks_) + " LSCM checks, " +
              std::to_string(stats_.lscm_solves - last_solves_) + " solved";
    lines.push_back(line + ")");
    last_note_ = now;
    last_checks_ = stats_.lscm_checks;
    last_solves_ = stats_.lscm_solves;
  }

  /// Records the charts the next growth starts from (what a warm start replays).
  void snapshot_growth() {
    growth_.clear();
    for (const ChartState& c : charts_) {
      if (!c.alive || c.count == 0) continue;
      growth_.push_back({c.seed, c.cone, c.fit_area, c.user ? c.user_index : -1});
    }
  }

  // --- charts ---------------------------------------------------------------------------
  std::uint32_t new_chart(std::uint32_t seed, bool user) {
    ChartState c;
    c.seed = seed;
    c.user = user;
    c.cone = plane_cone(g_.normal[seed]);
    c.seed_centroid = g_.centroid[seed];
    charts_.push_back(c);
    faces_of_.emplace_back();
    return static_cast<std::uint32_t>(charts_.size() - 1);
  }

  static Cone plane_cone(const Vec3& n) {
    Cone c;
    c.axis = n;
    c.cos_angle = 1;
    return c;
  }

  Cone fit(const ChartState& c) const {
    if (c.count < kMinConeFaces) {
      Cone p;
      const double mn = norm(c.sums.s1);
      p.axis = mn > 0 ? c.sums.s1 / mn : g_.normal[c.seed];
      p.cos_angle = c.sums.s0 > 0 ? mn / c.sums.s0 : 1.0;
      return p;
    }
    return fit_cone(c.sums, g_.normal[c.seed]);
  }

  void assign(std::uint32_t f, std::uint32_t c) {
    label_[f] = c;
    ChartState& ch = charts_[c];
    ch.sums.add(g_.normal[f], g_.area[f]);
    ch.area += g_.area[f];
    ++ch.count;
  }

  /// True when f may join chart c: no hard edge of f borders a face of c.
  bool compatible(std::uint32_t f, std::uint32_t c) const {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t n = g_.neighbour[f][k];
      if (n != kNoFace && hard_[3 * f + k] && label_[n] == c) return false;
    }
    return true;
  }

  double cost(std::uint32_t f, std::uint32_t c) const {
    const ChartState& ch = charts_[c];
    const double dev = ch.cone.error(g_.normal[f]);
    if (dev > tol_ && f != ch.seed && !forced_[f]) return kInf;
    if (!compatible(f, c)) return kInf;
    const double d2 = squared_norm(g_.centroid[f] - ch.seed_centroid);
    const double comp = std::min(4.0, std::numbers::pi * d2 / std::max(ch.area, g_.area[f]));
    double in = 0, out = 0;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t n = g_.neighbour[f][k];
      if (n != kNoFace && label_[n] == c) in += g_.edge_length[f][k];
      else out += g_.edge_length[f][k];
    }
    const double smooth = std::min(4.0, out / std::max(in, 1e-12));
    double v = 0;
    if (!hidden_cost_.empty() && o_.visibility_in_growth) v = hidden_cost_[f];
    return o_.weight_dev * dev / tol_ + o_.weight_compactness * comp +
           o_.weight_smoothness * smooth_factor_[f] * smooth + o_.weight_visibility * v;
  }

  void push_neighbours(std::uint32_t f, std::uint32_t c) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t n = g_.neighbour[f][k];
      if (n == kNoFace || label_[n] != kNone || hard_[3 * f + k]) continue;
      const double x = cost(n, c);
      if (x < kInf) {
        heap_.push_back({x, n, c, charts_[c].version});
        std::push_heap(heap_.begin(), heap_.end());
      }
    }
  }

  /// Grows every chart from its assigned faces into unassigned faces (charts < first
  /// are grown too: their frontier is pushed again).
  void grow(std::uint32_t first) {
    heap_.clear();
    for (std::uint32_t f = 0; f < nf_; ++f)
      if (label_[f] != kNone && label_[f] >= first) push_neighbours(f, label_[f]);
    while (!heap_.empty()) {
      std::pop_heap(heap_.begin(), heap_.end());
      const Candidate cand = heap_.back();
      heap_.pop_back();
      if (label_[cand.face] != kNone) continue;
      const double x = cost(cand.face, cand.chart);
      if (x == kInf) continue;
      if (x > cand.cost + 1e-9) {
        heap_.push_back({x, cand.face, cand.chart, charts_[cand.chart].version});
        std::push_heap(heap_.begin(), heap_.end());
        continue;
      }
      assign(cand.face, cand.chart);
      ChartState& ch = charts_[cand.chart];
      if (ch.area > ch.fit_area * o_.refit_growth_factor) {
        ch.cone = fit(ch);
        ch.fit_area = ch.area;
        ++ch.version;
      }
      push_neighbours(cand.face, cand.chart);
    }
  }

  // --- seeds ----------------------------------------------------------------------------
  void initial_seeds(SegmentResult& r) {
    r.user_seed_faces = user_seed_faces_;
    // A warm start gives each chart the proxy it had when the previous run last grew:
    // user charts by seed index, automatic charts at their previous seeds.
    std::vector<const detail::GrowthChart*> user_growth;
    if (warm_)
      for (const detail::GrowthChart& gc : memo_.growth)
        if (gc.user_index >= 0) {
          if (user_growth.size() <= static_cast<std::size_t>(gc.user_index)) user_growth.resize(gc.user_index + 1);
          user_growth[gc.user_index] = &gc;
        }
    const auto restore = [&](std::uint32_t c, const detail::GrowthChart& gc) {
      charts_[c].cone = gc.cone;
      charts_[c].fit_area = gc.fit_area;
    };
    for (std::size_t i = 0; i < user_seed_faces_.size(); ++i) {
      const std::uint32_t f = user_seed_faces_[i];
      if (label_[f] != kNone) {
        r.diagnostics.push_back("two user seeds snap to face " + std::to_string(f) + "; the later one is ignored");
        continue;
      }
      const std::uint32_t c = new_chart(f, true);
      charts_[c].user_index = static_cast<int>(i);
      if (i < user_growth.size() && user_growth[i]) restore(c, *user_growth[i]);
      assign(f, c);
    }
    if (warm_)
      for (const detail::GrowthChart& gc : memo_.growth) {
        if (gc.user_index >= 0 || gc.seed >= nf_ || label_[gc.seed] != kNone) continue;
        const std::uint32_t c = new_chart(gc.seed, false);
        restore(c, gc);
        assign(gc.seed, c);
      }
    // One seed per component without a user seed, at the far end from an arbitrary face;
    // more on request by farthest-point sampling.
    std::vector<char> done(nf_, 0);
    for (std::uint32_t s = 0; s < nf_; ++s) {
      if (done[s]) continue;
      stack_.clear();
      stack_.push_back(s);
      done[s] = 1;
      bool has_seed = false;
      comp_.clear();
      while (!stack_.empty()) {
        const std::uint32_t f = stack_.back();
        stack_.pop_back();
        comp_.push_back(f);
        if (label_[f] != kNone) has_seed = true;
        for (std::uint32_t n : g_.neighbour[f])
          if (n != kNoFace && !done[n]) done[n] = 1, stack_.push_back(n);
      }
      if (has_seed) continue;
      sources_.assign(1, s);
      const std::uint32_t far = dijkstra_farthest(sources_, [](std::uint32_t) { return true; });
      assign(far, new_chart(far, false));
    }
    const int extra = o_.initial_seeds - static_cast<int>(charts_.size());
    for (int i = 0; i < extra; ++i) {
      sources_.clear();
      for (std::uint32_t f = 0; f < nf_; ++f)
        if (label_[f] != kNone) sources_.push_back(f);
      const std::uint32_t far = dijkstra_farthest(sources_, [](std::uint32_t) { return true; });
      if (label_[far] != kNone) break;
      assign(far, new_chart(far, false));
    }
  }

  /// Multi-source Dijkstra over faces with `allowed(f)` (centroid distances), not across
  /// hard edges; returns the farthest reached face. Leaves distances in dist_.
  template <class Allowed>
  std::uint32_t dijkstra_farthest(const std::vector<std::uint32_t>& sources, Allowed allowed) {
    dijkstra_sources(sources);
    const std::uint32_t far = run_dijkstra(
        [&](std::uint32_t f, int k, std::uint32_t n) { return allowed(n) ? g_.centroid_distance[f][k] : kInf; },
        [](std::uint32_t, std::uint32_t) {});
    return sources.empty() ? 0 : far;
  }

  /// Clears the distances and the heap of the last Dijkstra.
  void dijkstra_reset() {
    for (std::uint32_t f : touched_) dist_[f] = kInf;
    touched_.clear();
    dheap_.clear();
  }

  /// Starts a Dijkstra from `sources` at distance 0.
  void dijkstra_sources(const std::vector<std::uint32_t>& sources) {
    dijkstra_reset();
    for (std::uint32_t s : sources) {
      dist_[s] = 0;
      touched_.push_back(s);
      dheap_.push_back({0.0, s});
    }
  }

  /// Dijkstra over the face graph from what dheap_ holds (dist_ and touched_ set for it),
  /// never across hard edges: the step from f over its edge k to n costs step(f, k, n)
  /// (+inf: not taken); relaxed(f, n) runs each time n gets nearer through f. Returns
  /// the farthest face reached (the first popped at the largest distance).
  template <class Step, class Relaxed>
  std::uint32_t run_dijkstra(Step step, Relaxed relaxed) {
    std::make_heap(dheap_.begin(), dheap_.end(), std::greater<>());
    std::uint32_t far = 0;
    double fard = -1;
    while (!dheap_.empty()) {
      std::pop_heap(dheap_.begin(), dheap_.end(), std::greater<>());
      const auto [d, f] = dheap_.back();
      dheap_.pop_back();
      if (d > dist_[f]) continue;
      if (d > fard) fard = d, far = f;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t n = g_.neighbour[f][k];
        if (n == kNoFace || hard_[3 * f + k]) continue;
        const double c = step(f, k, n);
        if (!(c < kInf)) continue;
        const double nd = d + c;
        if (nd < dist_[n]) {
          if (dist_[n] == kInf) touched_.push_back(n);
          dist_[n] = nd;
          relaxed(f, n);
          dheap_.push_back({nd, n});
          std::push_heap(dheap_.begin(), dheap_.end(), std::greater<>());
        }
      }
    }
    return far;
  }

  /// Faces no chart could take: a new seed in each left-over region, at the face farthest
  /// from the charts around it; grow the new charts; repeat until none is left.
  void fill_leftovers() {
    for (;;) {
      sources_.clear();
      bool any = false;
      for (std::uint32_t f = 0; f < nf_; ++f) {
        if (label_[f] != kNone) continue;
        any = true;
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t n = g_.neighbour[f][k];
          if (n == kNoFace || hard_[3 * f + k] || label_[n] != kNone) {
            sources_.push_back(f);
            break;
          }
        }
      }
      if (!any) return;
      const auto unassigned = [this](std::uint32_t f) { return label_[f] == kNone; };
      if (sources_.empty()) {  // cannot happen with at least one seed per component
        for (std::uint32_t f = 0; f < nf_; ++f)
          if (label_[f] == kNone) {
            sources_.push_back(f);
            break;
          }
      }
      dijkstra_farthest(sources_, unassigned);
      // Per left-over region (flood fill): a small one that touches a chart is given to
      // the charts around it whatever its fit (noise, slivers between charts); in any other
      // its farthest face becomes a seed.
      const std::uint32_t first = static_cast<std::uint32_t>(charts_.size());
      if (mark_.size() != nf_) mark_.assign(nf_, 0);
      std::fill(mark_.begin(), mark_.end(), 0);
      bool forced_any = false;
      const double small = o_.leftover_area_factor * min_area();
      for (std::uint32_t s = 0; s < nf_; ++s) {
        if (label_[s] != kNone || mark_[s]) continue;
        stack_.clear();
        comp_.clear();
        stack_.push_back(s);
        mark_[s] = 1;
        std::uint32_t best = s;
        double bd = -1, area = 0;
        bool touches = false;
        while (!stack_.empty()) {
          const std::uint32_t f = stack_.back();
          stack_.pop_back();
          comp_.push_back(f);
          area += g_.area[f];
          const double d = dist_[f] == kInf ? 0 : dist_[f];
          if (d > bd) bd = d, best = f;
          for (int k = 0; k < 3; ++k) {
            const std::uint32_t n = g_.neighbour[f][k];
            if (n == kNoFace || hard_[3 * f + k]) continue;
            if (label_[n] != kNone) touches = true;
            else if (!mark_[n]) mark_[n] = 1, stack_.push_back(n);
          }
        }
        if (touches && area < small && !forced_[best]) {
          for (std::uint32_t f : comp_) forced_[f] = 1;
          forced_any = true;
          continue;
        }
        assign(best, new_chart(best, false));
        ++stats_.seeds_added;
      }
      grow(forced_any ? 0 : first);
    }
  }

  void refit_all() {
    for (ChartState& c : charts_) {
      c.sums = {};
      c.area = 0;
      c.count = 0;
    }
    for (std::uint32_t f = 0; f < nf_; ++f) {
      ChartState& c = charts_[label_[f]];
      c.sums.add(g_.normal[f], g_.area[f]);
      c.area += g_.area[f];
      ++c.count;
    }
    for (ChartState& c : charts_) {
      c.cone = fit(c);
      c.fit_area = c.area;
      ++c.version;
    }
  }

  /// Seeds move to the face of their chart farthest from its boundary (user seeds stay).
  void reseed_at_centres() {
    sources_.clear();
    for (std::uint32_t f = 0; f < nf_; ++f)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t n = g_.neighbour[f][k];
        if (n == kNoFace || hard_[3 * f + k] || label_[n] != label_[f]) {
          sources_.push_back(f);
          break;
        }
      }
    if (sources_.empty()) return;
    // Same-chart steps only: the Dijkstra's allowed() sees the label of the step's target,
    // so compare against the label of the face it came from through a chart-local graph.
    dijkstra_sources(sources_);
    run_dijkstra(
        [&](std::uint32_t f, int k, std::uint32_t n) { return label_[n] == label_[f] ? g_.centroid_distance[f][k] : kInf; },
        [](std::uint32_t, std::uint32_t) {});
    best_.assign(charts_.size(), -1.0);
    std::vector<std::uint32_t>& pick = pick_;
    pick.assign(charts_.size(), kNone);
    for (std::uint32_t f = 0; f < nf_; ++f) {
      const std::uint32_t c = label_[f];
      const ChartState& ch = charts_[c];
      const double d = dist_[f] == kInf ? 0 : dist_[f];
      // Prefer central faces that fit the chart's cone well.
      const double score = d * (1.0 - 0.5 * std::min(1.0, ch.cone.error(g_.normal[f]) / tol_));
      if (score > best_[c]) best_[c] = score, pick[c] = f;
    }
    for (std::size_t c = 0; c < charts_.size(); ++c)
      if (!charts_[c].user && pick[c] != kNone) {
        charts_[c].seed = pick[c];
        charts_[c].seed_centroid = g_.centroid[pick[c]];
      }
  }

  void reset_to_seeds() {
    std::fill(label_.begin(), label_.end(), kNone);
    std::fill(forced_.begin(), forced_.end(), 0);
    for (std::uint32_t c = 0; c < charts_.size(); ++c) {
      ChartState& ch = charts_[c];
      const Cone keep = ch.cone;
      ch.sums = {};
      ch.area = 0;
      ch.count = 0;
      assign(ch.seed, c);
      ch.cone = keep;  // the fitted proxy guides the regrowth until the chart outgrows it
    }
  }

  // --- after Lloyd: face lists, merging, cleaning, disks --------------------------------
  void build_face_lists() {
    faces_of_.assign(charts_.size(), {});
    for (std::uint32_t f = 0; f < nf_; ++f) faces_of_[label_[f]].push_back(f);
  }

  /// Neighbour charts of c with the shared edge length; charts across a hard edge are
  /// marked forbidden (length < 0).
  void neighbours_of(std::uint32_t c) {
    nbr_.clear();
    for (std::uint32_t f : faces_of_[c])
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t n = g_.neighbour[f][k];
        if (n == kNoFace || label_[n] == c) continue;
        const std::uint32_t d = label_[n];
        auto it = std::find_if(nbr_.begin(), nbr_.end(), [d](const auto& p) { return p.first == d; });
        if (it == nbr_.end()) {
          nbr_.push_back({d, 0.0});
          it = nbr_.end() - 1;
        }
        if (hard_[3 * f + k]) it->second = -kInf;
        else it->second += g_.edge_length[f][k];
      }
  }

  ChartTopology union_topology(std::uint32_t a, std::uint32_t b) {
    uni_.clear();
    uni_.insert(uni_.end(), faces_of_[a].begin(), faces_of_[a].end());
    uni_.insert(uni_.end(), faces_of_[b].begin(), faces_of_[b].end());
    return topo_.compute(m_, g_, uni_, [&](std::uint32_t f) { return label_[f] == a || label_[f] == b; });
  }

  /// Moves every face of `from` into `into`.
  void absorb(std::uint32_t from, std::uint32_t into) {
    for (std::uint32_t f : faces_of_[from]) label_[f] = into;
    faces_of_[into].insert(faces_of_[into].end(), faces_of_[from].begin(), faces_of_[from].end());
    charts_[into].sums.add(charts_[from].sums);
    charts_[into].area += charts_[from].area;
    charts_[into].count += charts_[from].count;
    charts_[into].cone = fit(charts_[into]);
    charts_[into].flat = 0;
    ++charts_[into].content;
    retire(from);
  }

  /// Chart c, whose faces all went elsewhere, is gone.
  void retire(std::uint32_t c) {
    faces_of_[c].clear();
    charts_[c].alive = false;
    charts_[c].area = 0;
    charts_[c].count = 0;
    charts_[c].sums = {};
  }

  /// Merge adjacent charts, smallest first, best-fitting union first. A union must be a
  /// disk and fit one cone: area-weighted mean F_dev <= mean_factor * tau. Without
  /// `flatten_decides` every face must also stay within merge_max_factor * tau; with it
  /// (stretch check on) the union's LSCM must stay within max_chart_stretch without flips
  /// instead. With the stretch check on, every union is flattened before it is accepted.
  void merge_charts(double mean_factor, bool flatten_decides) {
    const bool check_stretch = o_.max_chart_stretch > 0;
    refused_.clear();
    bool changed = true;
    while (changed) {
      changed = false;
      order_.clear();
      for (std::uint32_t c = 0; c < charts_.size(); ++c)
        if (charts_[c].alive) order_.push_back(c);
      std::sort(order_.begin(), order_.end(), [&](auto x, auto y) { return charts_[x].area < charts_[y].area; });
      for (std::uint32_t a : order_) {
        if (!charts_[a].alive) continue;
        neighbours_of(a);
        // Candidates by the fit of the union.
        cands_.clear();
        for (const auto& [b, len] : nbr_) {
          if (len <= 0 || (charts_[a].user && charts_[b].user)) continue;
          ConeSums s = charts_[a].sums;
          s.add(charts_[b].sums);
          cands_.push_back({fit_cone(s).mean_error, b});
        }
        std::sort(cands_.begin(), cands_.end());
        const double mean_tol = mean_factor * tol_, max_tol = o_.merge_max_factor * tol_;
        // First-fit: the first candidate that passes; least-stretch (flatten_decides only):
        // every candidate is flattened and the passing union with the least stretch wins.
        const bool least_stretch = flatten_decides && least_stretch_first_ && check_stretch;
        std::uint32_t chosen = kNone;
        double chosen_l2 = kInf;
        for (const auto& [err, b] : cands_) {
          if (err > mean_tol) break;
          if (!flatten_decides) {
            ConeSums s = charts_[a].sums;
            s.add(charts_[b].sums);
            const Cone cone = fit_cone(s);
            bool ok = true;
            for (std::uint32_t f : faces_of_[a])
              if (cone.error(g_.normal[f]) > max_tol) { ok = false; break; }
            if (ok)
              for (std::uint32_t f : faces_of_[b])
                if (cone.error(g_.normal[f]) > max_tol) { ok = false; break; }
            if (!ok) continue;
          }
          const std::array<std::uint32_t, 4> key{std::min(a, b), charts_[std::min(a, b)].content, std::max(a, b),
                                                 charts_[std::max(a, b)].content};
          if (check_stretch && std::find(refused_.begin(), refused_.end(), key) != refused_.end()) continue;
          if (!union_topology(a, b).disk()) continue;
          double l2 = 0;
          if (check_stretch) {
            const detail::Flattening fl = flattening(uni_);
            if (!accepts(fl)) {
              refused_.push_back(key);
              continue;
            }
            l2 = fl.l2;
          }
          if (l2 < chosen_l2) chosen = b, chosen_l2 = l2;
          if (!least_stretch) break;
        }
        if (chosen == kNone) continue;
        // The user-seeded chart keeps its id.
        const std::uint32_t kept = charts_[a].user ? a : chosen;
        if (charts_[a].user) absorb(chosen, a); else absorb(a, chosen);
        if (check_stretch) charts_[kept].flat = 1;
        ++stats_.merges;
        if (flatten_decides) ++stats_.stretch_merges;
        changed = true;
      }
    }
  }

  /// The stretch-checked merge, then dissolve_charts. With stretch_merge_both_orders the
  /// two run in each merge order (first fitting union; least stretched union) from the same
  /// charts, on two threads (merge_threads), and the result with the fewest charts is kept
  /// (the shorter total seam on a tie). The threads share the memo's flattenings: a face
  /// set one of them is flattening is waited for, not flattened twice. The charts do not
  /// depend on the number of threads.
  void final_merges(SegmentResult& r) {
    if (!o_.stretch_merge_both_orders) {
      merge_and_dissolve(r.diagnostics);
      return;
    }
    const SegmentStats before = stats_;
    Segmenter other(*this);  // the charts after the stretch check
    other.least_stretch_first_ = true;
    least_stretch_first_ = false;
    std::vector<std::string> other_notes;
    if (o_.merge_threads >= 2) {
      SharedFlattenings shared;
      shared_ = other.shared_ = &shared;
      std::exception_ptr failure;
      std::thread worker([&] {
        try {
          other.merge_and_dissolve(other_notes);
        } catch (...) {
          failure = std::current_exception();
        }
      });
      try {
        merge_and_dissolve(r.diagnostics);
      } catch (...) {
        worker.join();
        shared_ = nullptr;
        throw;
      }
      worker.join();
      shared_ = nullptr;
      if (failure) std::rethrow_exception(failure);
    } else {
      merge_and_dissolve(r.diagnostics);
      other.last_note_ = std::chrono::steady_clock::now();
      other.merge_and_dissolve(other_notes);
    }
    r.diagnostics.insert(r.diagnostics.end(), other_notes.begin(), other_notes.end());
    const std::size_t count = live_charts(), other_count = other.live_charts();
    const bool take_other = other_count < count || (other_count == count && other.seam_length() < seam_length() - 1e-9);
    // The LSCM counters count the work of both orders.
    SegmentStats kept = take_other ? other.stats_ : stats_;
    kept.lscm_checks = stats_.lscm_checks + other.stats_.lscm_checks - before.lscm_checks;
    kept.lscm_solves = stats_.lscm_solves + other.stats_.lscm_solves - before.lscm_solves;
    kept.lscm_cache_hits = stats_.lscm_cache_hits + other.stats_.lscm_cache_hits - before.lscm_cache_hits;
    kept.lscm_ms = stats_.lscm_ms + other.stats_.lscm_ms - before.lscm_ms;
    if (take_other) {
      label_.swap(other.label_);
      charts_.swap(other.charts_);
      faces_of_.swap(other.faces_of_);
    }
    stats_ = kept;
    r.diagnostics.push_back(std::to_string(take_other ? other_count : count) + " charts kept from the " +
                            (take_other ? "least-stretch" : "first-fit") + " merge order");
  }

  /// One merge order of final_merges, then dissolving; notes go to `lines`.
  void merge_and_dissolve(std::vector<std::string>& lines) {
    merge_charts(std::max(o_.merge_mean_factor, o_.stretch_merge_mean_factor), true);
    note_to(lines, least_stretch_first_ ? "after the stretch-checked merge (least stretch)"
                                        : "after the stretch-checked merge (first fit)");
    if (o_.dissolve_charts) {
      dissolve_charts();
      note_to(lines, least_stretch_first_ ? "after dissolving charts into their neighbours (least stretch)"
                                          : "after dissolving charts into their neighbours (first fit)");
    }
  }

  /// Total length of the edges between different charts, mm (each edge once).
  double seam_length() const {
    double sum = 0;
    for (std::uint32_t f = 0; f < nf_; ++f)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t n = g_.neighbour[f][k];
        if (n != kNoFace && n > f && label_[n] != label_[f]) sum += g_.edge_length[f][k];
      }
    return sum;
  }

  /// With the stretch check on: a chart no neighbour can take whole may still be shared
  /// out: each of its faces goes to the neighbour nearest it (multi-source Dijkstra from
  /// the shared borders over centroid distances, not across hard edges), and the change
  /// is kept only if every neighbour that received faces stays a disk, fits its cone within
  /// stretch_merge_mean_factor·τ and flattens within max_chart_stretch without flips.
  /// Smallest chart first; repeated until no chart can be dissolved. User-seeded charts
  /// are never dissolved (they may receive faces).
  void dissolve_charts() {
    const double mean_tol = std::max(o_.merge_mean_factor, o_.stretch_merge_mean_factor) * tol_;
    bool changed = true;
    while (changed) {
      changed = false;
      order_.clear();
      for (std::uint32_t c = 0; c < charts_.size(); ++c)
        if (charts_[c].alive && !charts_[c].user && !faces_of_[c].empty()) order_.push_back(c);
      if (order_.size() < 2) return;
      std::sort(order_.begin(), order_.end(), [&](auto x, auto y) { return charts_[x].area < charts_[y].area; });
      const double max_area =
          o_.dissolve_max_area_factor * g_.total_area_mm2 / static_cast<double>(std::max<std::size_t>(1, live_charts()));
      for (std::uint32_t a : order_) {
        if (!charts_[a].alive || faces_of_[a].empty()) continue;
        if (charts_[a].area > max_area) break;  // sorted: the rest are larger
        if (try_dissolve(a, mean_tol)) {
          ++stats_.dissolved;
          changed = true;
        }
      }
    }
  }

  bool try_dissolve(std::uint32_t a, double mean_tol) {
    excluded_.clear();
    for (;;) {
      const std::uint32_t failed = dissolve_into_neighbours(a, mean_tol);
      if (failed == kNone) return true;
      if (failed == a || static_cast<int>(excluded_.size()) >= o_.dissolve_max_exclusions) return false;
      // The receiver that failed takes nothing next time; the others share its part.
      excluded_.push_back(failed);
    }
  }

  /// Faces of a from the border of `c`: the Dijkstra cost of a step onto face f, which
  /// grows with how badly f fits c's cone (faces go to the neighbour that fits them).
  double dissolve_step(std::uint32_t f, std::uint32_t c, double length) const {
    return length * (1.0 + std::min(10.0, charts_[c].cone.error(g_.normal[f]) / tol_));
  }

  /// One attempt of try_dissolve: returns kNone when a was dissolved, the first receiver
  /// whose union failed, or `a` when no receiver is left.
  std::uint32_t dissolve_into_neighbours(std::uint32_t a, double mean_tol) {
    dijkstra_reset();
    if (owner_.size() != nf_) owner_.assign(nf_, kNone);
    auto excluded = [&](std::uint32_t c) { return std::find(excluded_.begin(), excluded_.end(), c) != excluded_.end(); };
    for (std::uint32_t f : faces_of_[a])
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t n = g_.neighbour[f][k];
        if (n == kNoFace || label_[n] == a || hard_[3 * f + k] || excluded(label_[n]) || !compatible(f, label_[n]))
          continue;
        const double d = dissolve_step(f, label_[n], g_.centroid_distance[f][k]);
        if (d < dist_[f]) {
          if (dist_[f] == kInf) touched_.push_back(f);
          dist_[f] = d;
          owner_[f] = label_[n];
          dheap_.push_back({d, f});
        }
      }
    if (dheap_.empty()) return a;
    run_dijkstra(
        [&](std::uint32_t f, int k, std::uint32_t n) {
          return label_[n] == a && compatible(n, owner_[f]) ? dissolve_step(n, owner_[f], g_.centroid_distance[f][k])
                                                            : kInf;
        },
        [&](std::uint32_t f, std::uint32_t n) { owner_[n] = owner_[f]; });
    for (std::uint32_t f : faces_of_[a])
      if (dist_[f] == kInf) return a;  // walled off by hard edges or excluded receivers
    // Relabel tentatively, then check every receiver: no hard edge inside it (two faces of
    // a across a hard edge may have gone to the same receiver), a disk, the cone, the LSCM.
    for (std::uint32_t f : faces_of_[a]) label_[f] = owner_[f];
    for (std::uint32_t f : faces_of_[a])
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t n = g_.neighbour[f][k];
        if (n != kNoFace && hard_[3 * f + k] && label_[n] == label_[f]) {
          for (std::uint32_t x : faces_of_[a]) label_[x] = a;
          return owner_[f];
        }
      }
    receivers_.clear();
    for (std::uint32_t f : faces_of_[a])
      if (std::find(receivers_.begin(), receivers_.end(), owner_[f]) == receivers_.end()) receivers_.push_back(owner_[f]);
    for (std::uint32_t d : receivers_) {
      uni_.assign(faces_of_[d].begin(), faces_of_[d].end());
      ConeSums s = charts_[d].sums;
      for (std::uint32_t f : faces_of_[a])
        if (owner_[f] == d) {
          uni_.push_back(f);
          s.add(g_.normal[f], g_.area[f]);
        }
      if (fit_cone(s).mean_error > mean_tol ||
          !topo_.compute(m_, g_, uni_, [&](std::uint32_t f) { return label_[f] == d; }).disk() ||
          !flattens(uni_)) {
        for (std::uint32_t f : faces_of_[a]) label_[f] = a;
        return d;
      }
    }
    for (std::uint32_t d : receivers_) {
      ChartState& ch = charts_[d];
      for (std::uint32_t f : faces_of_[a])
        if (owner_[f] == d) {
          faces_of_[d].push_back(f);
          ch.sums.add(g_.normal[f], g_.area[f]);
          ch.area += g_.area[f];
          ++ch.count;
        }
      ch.cone = fit(ch);
      ch.flat = 1;
      ++ch.content;
    }
    retire(a);
    return kNone;
  }

  /// True when the faces flatten by a plain LSCM with L2 stretch <= max_chart_stretch and
  /// no flipped triangle (the faces must form a disk).
  bool flattens(const std::vector<std::uint32_t>& faces) { return accepts(flattening(faces)); }

  /// The plain LSCM of the faces (from the memo when this face set was flattened before).
  detail::Flattening flattening(const std::vector<std::uint32_t>& faces) {
    ++stats_.lscm_checks;
    detail::FaceSetKey key;
    for (std::uint32_t f : faces) key.add(f);
    if (!shared_) {
      if (const auto it = memo_.flattenings.find(key); it != memo_.flattenings.end()) {
        ++stats_.lscm_cache_hits;
        return it->second;
      }
      if (memo_.flattenings.size() >= memo_.max_flattenings) memo_.flattenings.clear();
      const detail::Flattening fl = flatten(faces);
      memo_.flattenings.emplace(key, fl);
      return fl;
    }
    // Two merge orders at once: the memo under the lock; a face set the other thread is
    // flattening is waited for.
    std::unique_lock lock(shared_->mutex);
    for (;;) {
      if (const auto it = memo_.flattenings.find(key); it != memo_.flattenings.end()) {
        ++stats_.lscm_cache_hits;
        return it->second;
      }
      if (std::find(shared_->pending.begin(), shared_->pending.end(), key) == shared_->pending.end()) break;
      shared_->done.wait(lock);
    }
    shared_->pending.push_back(key);
    lock.unlock();
    detail::Flattening fl;
    std::exception_ptr failure;
    try {
      fl = flatten(faces);
    } catch (...) {
      failure = std::current_exception();
    }
    lock.lock();
    shared_->pending.erase(std::find(shared_->pending.begin(), shared_->pending.end(), key));
    if (!failure) {
      if (memo_.flattenings.size() >= memo_.max_flattenings) memo_.flattenings.clear();
      memo_.flattenings.emplace(key, fl);
    }
    shared_->done.notify_all();
    if (failure) std::rethrow_exception(failure);
    return fl;
  }

  bool accepts(const detail::Flattening& fl) const {
    return fl.solved && fl.flipped == 0 && fl.l2 <= o_.max_chart_stretch;
  }

  detail::Flattening flatten(const std::vector<std::uint32_t>& faces) {
    ++stats_.lscm_solves;
    if (remap_.size() != m_.vertices.size()) remap_.assign(m_.vertices.size(), kNone);
    flat_mesh_.vertices.clear();
    flat_mesh_.faces.clear();
    flat_verts_.clear();
    for (std::uint32_t f : faces) {
      Triangle t;
      for (int k = 0; k < 3; ++k) {
        const VertexIndex v = m_.faces[f][k];
        if (remap_[v] == kNone) {
          remap_[v] = static_cast<std::uint32_t>(flat_mesh_.vertices.size());
          flat_verts_.push_back(v);
          flat_mesh_.vertices.push_back(m_.vertices[v]);
        }
        t[k] = remap_[v];
      }
      flat_mesh_.faces.push_back(t);
    }
    for (VertexIndex v : flat_verts_) remap_[v] = kNone;
    const auto t0 = std::chrono::steady_clock::now();
    const bool solved = lscm_.flatten(flat_mesh_, uv_, lscm_error_);
    stats_.lscm_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!solved) return {};
    const StretchStats st = stretch(flat_mesh_, uv_);
    return {true, st.l2, st.flipped};
  }

  /// Every chart that does not flatten within max_chart_stretch (or flips) is split in two
  /// (geodesic Voronoi of its farthest pair); repeated on the pieces.
  void enforce_stretch() {
    for (ChartState& c : charts_) c.flat = 0;
    for (int round = 0; round < o_.max_stretch_splits; ++round) {
      bool any = false;
      const std::size_t n = charts_.size();
      for (std::uint32_t c = 0; c < n; ++c) {
        if (!charts_[c].alive || faces_of_[c].size() < 2 || charts_[c].flat == 1) continue;
        if (flattens(faces_of_[c])) {
          charts_[c].flat = 1;
          continue;
        }
        split(c, true);
        ++stats_.stretch_splits;
        any = true;
      }
      if (!any) return;
      make_disks();
    }
  }

  /// Faces with at most one side on their own chart and more of their edges on another
  /// chart that fits them within τ move there (inside smoothing regions: whenever the
  /// other chart holds more of their edge length).
  void smooth_boundaries() {
    for (int pass = 0; pass < o_.boundary_smoothing_passes; ++pass) {
      std::size_t moved = 0;
      for (std::uint32_t f = 0; f < nf_; ++f) {
        const std::uint32_t c = label_[f];
        if (charts_[c].seed == f && charts_[c].user) continue;
        if (charts_[c].count <= 1) continue;
        double own = 0;
        int own_n = 0;
        std::uint32_t best = kNone;
        double best_len = 0;
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t n = g_.neighbour[f][k];
          if (n == kNoFace) continue;
          if (label_[n] == c) {
            own += g_.edge_length[f][k];
            ++own_n;
            continue;
          }
          if (hard_[3 * f + k]) continue;
          const std::uint32_t d = label_[n];
          double len = 0;
          int cnt = 0;
          for (int j = 0; j < 3; ++j) {
            const std::uint32_t nn = g_.neighbour[f][j];
            if (nn != kNoFace && label_[nn] == d && !hard_[3 * f + j]) len += g_.edge_length[f][j], ++cnt;
          }
          const bool wins = in_region_[f] ? len > own : cnt >= 2;
          if (wins && len > best_len) best = d, best_len = len;
        }
        if (best == kNone || own_n > 1) continue;
        if (charts_[best].cone.error(g_.normal[f]) > tol_ || !compatible(f, best)) continue;
        if (charts_[c].seed == f) continue;
        // Move f.
        label_[f] = best;
        charts_[best].sums.add(g_.normal[f], g_.area[f]);
        charts_[best].area += g_.area[f];
        ++charts_[best].count;
        ConeSums& s = charts_[c].sums;
        const Vec3 n = g_.normal[f];
        const double a = g_.area[f];
        s.s0 -= a;
        s.s1 -= n * a;
        s.s2[0] -= a * n.x * n.x; s.s2[1] -= a * n.y * n.y; s.s2[2] -= a * n.z * n.z;
        s.s2[3] -= a * n.x * n.y; s.s2[4] -= a * n.x * n.z; s.s2[5] -= a * n.y * n.z;
        charts_[c].area -= a;
        --charts_[c].count;
        ++moved;
      }
      stats_.boundary_moves += moved;
      if (moved == 0) break;
    }
    build_face_lists();
    for (ChartState& c : charts_) c.cone = fit(c);
  }

  /// True when chart c stays connected without f: f's neighbours in c are joined through
  /// the faces of c around their shared vertex (walked over the face graph).
  bool removable(std::uint32_t f, std::uint32_t c) const {
    int same = 0, ks[3];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t n = g_.neighbour[f][k];
      if (n != kNoFace && label_[n] == c) ks[same++] = k;
    }
    if (same == 1) return true;
    if (same != 2) return false;
    // Edges ks[0] and ks[1] of f share one vertex v; walk from the first neighbour around v.
    const Triangle& t = m_.faces[f];
    const VertexIndex v = (ks[0] + 1) % 3 == ks[1] ? t[ks[1]] : t[ks[0]];
    const std::uint32_t target = g_.neighbour[f][ks[1]];
    std::uint32_t prev = f, cur = g_.neighbour[f][ks[0]];
    for (int steps = 0; steps < 64; ++steps) {
      if (cur == target) return true;
      if (cur == kNoFace || label_[cur] != c) return false;
      const Triangle& ct = m_.faces[cur];
      std::uint32_t next = kNoFace;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t n = g_.neighbour[cur][k];
        if ((ct[k] == v || ct[(k + 1) % 3] == v) && n != prev) next = n;
      }
      prev = cur;
      cur = next;
    }
    return false;
  }

  /// With visibility on: boundary faces move to a neighbouring chart (within τ, keeping
  /// both connected) when that lowers Σ seam length × (ε + seam visibility), so seams
  /// leave visible faces and straighten.
  void relocate_visible_seams() {
    if (hidden_cost_.empty()) return;
    const double eps = 0.05;
    auto w = [&](std::uint32_t a, std::uint32_t b) { return eps + 1.0 - 0.5 * (hidden_cost_[a] + hidden_cost_[b]); };
    for (int pass = 0; pass < 4 * o_.boundary_smoothing_passes + 4; ++pass) {
      std::size_t moved = 0;
      for (std::uint32_t f = 0; f < nf_; ++f) {
        const std::uint32_t c = label_[f];
        if (charts_[c].seed == f || charts_[c].count <= 1) continue;
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t n = g_.neighbour[f][k];
          if (n == kNoFace || hard_[3 * f + k] || label_[n] == c) continue;
          const std::uint32_t d = label_[n];
          double delta = 0;
          for (int j = 0; j < 3; ++j) {
            const std::uint32_t nn = g_.neighbour[f][j];
            if (nn == kNoFace) continue;
            const double cost = g_.edge_length[f][j] * w(f, nn);
            delta += (label_[nn] != d ? cost : 0.0) - (label_[nn] != c ? cost : 0.0);
          }
          if (delta >= -1e-12) continue;
          if (charts_[d].cone.error(g_.normal[f]) > tol_ || !compatible(f, d) || !removable(f, c)) continue;
          label_[f] = d;
          charts_[d].area += g_.area[f];
          ++charts_[d].count;
          charts_[c].area -= g_.area[f];
          --charts_[c].count;
          ++moved;
          break;
        }
      }
      stats_.boundary_moves += moved;
      if (moved == 0) break;
    }
    refit_all();
    build_face_lists();
    shift_seam_layers(w);
  }

  /// Seam visibility cost of the edges around the faces in layer_ (marked in mark_) under
  /// the current labels, each edge once.
  template <class Weight>
  double layer_seam_cost(Weight w) const {
    double sum = 0;
    for (std::uint32_t f : layer_)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t n = g_.neighbour[f][k];
        if (n == kNoFace || label_[n] == label_[f] || (mark_[n] && n < f)) continue;
        sum += g_.edge_length[f][k] * w(f, n);
      }
    return sum;
  }

  /// Single faces cannot move a straight seam (each step adds a zig-zag first), so whole
  /// rows move: the faces of chart c along its border with d go to d when that lowers the
  /// seam cost, they fit d's cone as merges must (each face within merge_max_factor·τ, the
  /// refitted mean within merge_mean_factor·τ), and
  /// both charts stay disks. Chart count does not change.
  template <class Weight>
  void shift_seam_layers(Weight w) {
    if (mark_.size() != nf_) mark_.assign(nf_, 0);
    for (int pass = 0; pass < 4 * o_.boundary_smoothing_passes + 4; ++pass) {
      std::size_t moved = 0;
      for (std::uint32_t c = 0; c < charts_.size(); ++c) {
        if (!charts_[c].alive || faces_of_[c].size() < 2) continue;
        neighbours_of(c);
        pair_nbr_.assign(nbr_.begin(), nbr_.end());
        for (const auto& [d, len] : pair_nbr_) {
          if (len <= 0 || faces_of_[c].size() < 2) continue;
          layer_.clear();
          for (std::uint32_t f : faces_of_[c]) {
            if (f == charts_[c].seed) continue;
            for (int k = 0; k < 3; ++k) {
              const std::uint32_t n = g_.neighbour[f][k];
              if (n != kNoFace && label_[n] == d && !hard_[3 * f + k]) {
                layer_.push_back(f);
                break;
              }
            }
          }
          if (layer_.empty() || layer_.size() >= faces_of_[c].size()) continue;
          bool ok = true;
          ConeSums sd = charts_[d].sums;
          for (std::uint32_t f : layer_) {
            if (charts_[d].cone.error(g_.normal[f]) > o_.merge_max_factor * tol_ || !compatible(f, d)) {
              ok = false;
              break;
            }
            sd.add(g_.normal[f], g_.area[f]);
          }
          if (!ok || fit_cone(sd, g_.normal[charts_[d].seed]).mean_error > o_.merge_mean_factor * tol_) continue;
          for (std::uint32_t f : layer_) mark_[f] = 1;
          const double before = layer_seam_cost(w);
          for (std::uint32_t f : layer_) label_[f] = d;
          const double after = layer_seam_cost(w);
          bool accept = after < before - 1e-9;
          if (accept) {
            rest_.clear();
            for (std::uint32_t f : faces_of_[c]) if (label_[f] == c) rest_.push_back(f);
            uni_.assign(faces_of_[d].begin(), faces_of_[d].end());
            uni_.insert(uni_.end(), layer_.begin(), layer_.end());
            accept = topo_.compute(m_, g_, rest_, [&](std::uint32_t f) { return label_[f] == c; }).disk() &&
                     topo_.compute(m_, g_, uni_, [&, d = d](std::uint32_t f) { return label_[f] == d; }).disk();
          }
          for (std::uint32_t f : layer_) mark_[f] = 0;
          if (!accept) {
            for (std::uint32_t f : layer_) label_[f] = c;
            continue;
          }
          faces_of_[c].swap(rest_);
          faces_of_[d].swap(uni_);
          for (std::uint32_t x : {c, d}) {
            ChartState& ch = charts_[x];
            ch.sums = {};
            ch.area = 0;
            ch.count = 0;
            for (std::uint32_t f : faces_of_[x]) {
              ch.sums.add(g_.normal[f], g_.area[f]);
              ch.area += g_.area[f];
              ++ch.count;
            }
            ch.cone = fit(ch);
          }
          stats_.boundary_moves += layer_.size();
          ++moved;
        }
      }
      if (moved == 0) break;
    }
  }

  double min_area() const {
    return o_.min_chart_area_mm2 >= 0 ? o_.min_chart_area_mm2 : o_.min_chart_area_fraction * g_.total_area_mm2;
  }

  /// Charts below the minimum area join the neighbour they share the longest (non-hard)
  /// border with, if the union is a disk; user-seeded charts stay.
  void absorb_small() {
    const double amin = min_area();
    bool changed = true;
    while (changed) {
      changed = false;
      order_.clear();
      for (std::uint32_t c = 0; c < charts_.size(); ++c)
        if (charts_[c].alive && !charts_[c].user && charts_[c].area < amin) order_.push_back(c);
      std::sort(order_.begin(), order_.end(), [&](auto x, auto y) { return charts_[x].area < charts_[y].area; });
      for (std::uint32_t a : order_) {
        if (!charts_[a].alive || charts_[a].area >= amin) continue;
        neighbours_of(a);
        std::sort(nbr_.begin(), nbr_.end(), [](const auto& x, const auto& y) { return x.second > y.second; });
        for (const auto& [b, len] : nbr_) {
          if (len <= 0) continue;
          if (!union_topology(a, b).disk()) continue;
          absorb(a, b);
          ++stats_.small_absorbed;
          changed = true;
          break;
        }
      }
    }
  }

  /// Splits every chart that is not a topological disk in two (geodesic Voronoi of its two
  /// farthest faces, double sweep) until all are disks or the repair budget is spent.
  void make_disks() {
    for (int round = 0; round < o_.max_disk_repairs; ++round) {
      bool any = false;
      const std::size_t n = charts_.size();
      for (std::uint32_t c = 0; c < n; ++c) {
        if (!charts_[c].alive || faces_of_[c].empty()) continue;
        const ChartTopology t =
            topo_.compute(m_, g_, faces_of_[c], [&](std::uint32_t f) { return label_[f] == c; });
        if (t.disk() || faces_of_[c].size() < 2) continue;
        any = true;
        split(c, t.connected);
        ++stats_.disk_splits;
      }
      if (!any) return;
    }
  }

  void split(std::uint32_t c, bool connected) {
    const auto inside = [&](std::uint32_t f) { return label_[f] == c; };
    const std::uint32_t start = charts_[c].seed;
    sources_.assign(1, start);
    std::uint32_t b = dijkstra_farthest(sources_, inside);
    std::uint32_t moved_from = c;
    if (!connected) {
      // Faces the seed cannot reach form the new chart (grown from one of them).
      std::uint32_t other = kNone;
      for (std::uint32_t f : faces_of_[c])
        if (dist_[f] == kInf) { other = f; break; }
      if (other != kNone) b = other;
      const std::uint32_t nc = new_chart(b, false);
      reach_.clear();
      for (std::uint32_t f : faces_of_[c]) if (dist_[f] == kInf) reach_.push_back(f);
      relabel(reach_, moved_from, nc);
      return;
    }
    sources_.assign(1, b);
    const std::uint32_t a = dijkstra_farthest(sources_, inside);
    // Two-source Voronoi: dist from a (kept in split_dist_), then from b.
    sources_.assign(1, a);
    dijkstra_farthest(sources_, inside);
    split_dist_.resize(faces_of_[c].size());
    for (std::size_t i = 0; i < faces_of_[c].size(); ++i) split_dist_[i] = dist_[faces_of_[c][i]];
    sources_.assign(1, b);
    dijkstra_farthest(sources_, inside);
    reach_.clear();
    for (std::size_t i = 0; i < faces_of_[c].size(); ++i) {
      const std::uint32_t f = faces_of_[c][i];
      if (dist_[f] < split_dist_[i]) reach_.push_back(f);  // nearer to b
    }
    // The seed stays with c.
    bool seed_moves = std::find(reach_.begin(), reach_.end(), start) != reach_.end();
    if (seed_moves) {
      std::vector<std::uint32_t> rest;
      rest.reserve(faces_of_[c].size() - reach_.size());
      for (std::size_t i = 0; i < faces_of_[c].size(); ++i)
        if (!(dist_[faces_of_[c][i]] < split_dist_[i])) rest.push_back(faces_of_[c][i]);
      reach_.swap(rest);
      b = a;
    }
    if (reach_.empty() || reach_.size() == faces_of_[c].size()) return;
    const std::uint32_t nc = new_chart(reach_.front(), false);
    if (std::find(reach_.begin(), reach_.end(), b) != reach_.end()) charts_[nc].seed = b;
    relabel(reach_, moved_from, nc);
  }

  void relabel(const std::vector<std::uint32_t>& faces, std::uint32_t from, std::uint32_t to) {
    for (std::uint32_t f : faces) label_[f] = to;
    auto& src = faces_of_[from];
    src.erase(std::remove_if(src.begin(), src.end(), [&](std::uint32_t f) { return label_[f] != from; }), src.end());
    faces_of_[to] = faces;
    for (std::uint32_t c : {from, to}) {
      ChartState& ch = charts_[c];
      ch.sums = {};
      ch.area = 0;
      ch.count = 0;
      for (std::uint32_t f : faces_of_[c]) {
        ch.sums.add(g_.normal[f], g_.area[f]);
        ch.area += g_.area[f];
        ++ch.count;
      }
      ch.cone = fit(ch);
      ch.alive = true;
      ch.flat = 0;
      ++ch.content;
    }
  }

  void finish(SegmentResult& r) {
    // Ids: user-seeded charts first in seed order, then by decreasing area.
    std::vector<std::uint32_t> order;
    for (std::uint32_t c = 0; c < charts_.size(); ++c)
      if (charts_[c].alive && !faces_of_[c].empty()) order.push_back(c);
    std::stable_sort(order.begin(), order.end(), [&](auto x, auto y) {
      if (charts_[x].user != charts_[y].user) return charts_[x].user;
      if (charts_[x].user) return x < y;
      return charts_[x].area > charts_[y].area;
    });
    std::vector<std::uint32_t> newid(charts_.size(), kNone);
    for (std::uint32_t i = 0; i < order.size(); ++i) newid[order[i]] = i;
    r.chart_of_face.resize(nf_);
    for (std::uint32_t f = 0; f < nf_; ++f) r.chart_of_face[f] = newid[label_[f]];
    double e = 0, a = 0;
    for (std::uint32_t i = 0; i < order.size(); ++i) {
      const std::uint32_t c = order[i];
      const ChartState& ch = charts_[c];
      ChartInfo info;
      info.id = i;
      info.faces = faces_of_[c].size();
      info.area_mm2 = ch.area;
      info.user_seeded = ch.user;
      info.seed_face = ch.seed;
      info.cone = fit_cone(ch.sums, g_.normal[ch.seed]);
      double sum = 0;
      for (std::uint32_t f : faces_of_[c]) {
        const double err = info.cone.error(g_.normal[f]);
        sum += err * g_.area[f];
        info.dev_max = std::max(info.dev_max, err);
        if (err > tol_) ++stats_.faces_over_tolerance;
      }
      info.dev_error = ch.area > 0 ? sum / ch.area : 0;
      const ChartTopology t = topo_.compute(m_, g_, faces_of_[c], [&](std::uint32_t f) { return label_[f] == c; });
      info.boundary_loops = t.boundary_loops;
      info.euler_characteristic = t.euler_characteristic;
      info.disk = t.disk();
      if (!info.disk)
        r.diagnostics.push_back("chart " + std::to_string(i) + " is not a disk (" + std::to_string(t.boundary_loops) +
                                " boundary loops, Euler characteristic " + std::to_string(t.euler_characteristic) + ")");
      e += sum;
      a += ch.area;
      r.charts.push_back(info);
    }
    r.area_weighted_dev_error = a > 0 ? e / a : 0;
    r.stats = stats_;
    if (stats_.faces_over_tolerance > 0)
      r.diagnostics.push_back(std::to_string(stats_.faces_over_tolerance) +
                              " faces exceed the developability tolerance against their chart's final cone");
  }

  const Mesh& m_;
  const FaceGraph& g_;
  const SegmentOptions& o_;
  const ProgressFn& progress_;
  const std::size_t nf_;
  double tol_ = 0.01;
  std::vector<std::uint32_t> label_;
  std::vector<ChartState> charts_;
  std::vector<std::vector<std::uint32_t>> faces_of_;
  std::vector<Candidate> heap_;
  std::vector<char> hard_, in_region_, mark_, forced_;
  std::vector<double> hidden_cost_, smooth_factor_, dist_, best_, split_dist_;
  std::vector<std::pair<double, std::uint32_t>> dheap_, cands_;
  std::vector<std::pair<std::uint32_t, double>> nbr_;
  std::vector<std::uint32_t> touched_, sources_, stack_, comp_, pick_, order_, uni_, reach_;
  std::vector<std::uint32_t> user_seed_faces_;
  std::vector<std::array<std::uint32_t, 4>> refused_;
  std::vector<std::pair<std::uint32_t, double>> pair_nbr_;
  std::vector<std::uint32_t> owner_;  ///< dissolve: receiving chart per face (valid where dist_ is finite)
  std::vector<std::uint32_t> receivers_, excluded_;
  bool least_stretch_first_ = false;  ///< merge_charts: the union with the least stretch wins
  /// final_merges on two threads: the face sets being flattened right now.
  struct SharedFlattenings {
    std::mutex mutex;
    std::condition_variable done;
    std::vector<detail::FaceSetKey> pending;
  };
  SharedFlattenings* shared_ = nullptr;
  std::vector<std::uint32_t> layer_, rest_;  ///< unions that failed the stretch check
  std::vector<std::uint32_t> remap_, flat_verts_;
  Mesh flat_mesh_;
  std::vector<Uv> uv_;
  std::string lscm_error_;
  detail::RegionTopology topo_;
  /// A solver's workspace: a copy of the Segmenter (final_merges) starts with its own.
  struct Solver {
    LscmSolver lscm;
    Solver() = default;
    Solver(const Solver&) {}
    Solver& operator=(const Solver&) = delete;
    bool flatten(const Mesh& chart, std::vector<Uv>& uv, std::string& error) { return lscm.flatten(chart, uv, error); }
  };
  Solver lscm_;
  detail::SegmentMemo& memo_;
  bool warm_ = false;
  std::vector<detail::GrowthChart> growth_;
  std::chrono::steady_clock::time_point last_note_;
  std::size_t last_checks_ = 0, last_solves_ = 0;
  SegmentStats stats_;
};

}  // namespace

SegmentContext prepare_segmentation(const Mesh& mesh, const PrepareOptions& o) {
  SegmentContext ctx;
  ctx.mesh = &mesh;
  ctx.graph = build_face_graph(mesh);
  if (o.ambient_occlusion) ctx.openness = compute_openness(mesh, ctx.graph, o.ao_rays, o.progress);
  return ctx;
}

SegmentResult segment(const SegmentContext& ctx, const SegmentConstraints& constraints, const SegmentOptions& options,
                      const ProgressFn& progress) {
  detail::SegmentMemo memo;
  return detail::segment_with_memo(ctx, constraints, options, progress, memo, false);
}

namespace detail {

SegmentResult segment_with_memo(const SegmentContext& ctx, const SegmentConstraints& constraints,
                                const SegmentOptions& options, const ProgressFn& progress, SegmentMemo& memo,
                                bool warm) {
  validate_options(options);
  if (!ctx.mesh) throw InternalError("segment: context without a mesh");
  if (ctx.graph.num_faces() != ctx.mesh->num_faces()) throw InternalError("segment: context does not match its mesh");
  Segmenter s(ctx, constraints, options, progress, memo, warm);
  return s.run();
}

}  // namespace detail

}  // namespace coverit
