#pragma once
// Segmentation into few, nearly developable charts with hidden, smooth seams: D-Charts
// (Julius, Kraevoy, Sheffer 2005) as used by Cover-it.
//
//   prepare_segmentation(mesh)          once per mesh: adjacency, normals, areas, AO
//   segment(context, constraints, opts) every re-run (seed moved, seam drawn): fast
//
// Charts grow from seed faces in the order of a cost (lower is better)
//   F = α·F_dev/τ + β·F_comp + χ·F_smooth + δ·F_vis
// where a face may join a chart only if F_dev = (N·n_f − cos θ)² ≤ τ against the chart's
// cone proxy (core/segment/cone.hpp). Faces no chart can take get new seeds (farthest
// from the charts, Dijkstra on the face graph); Lloyd iterations refit proxies, move seeds
// to chart centres and regrow; then adjacent charts whose union still fits merge
// (smallest first), boundaries are smoothed, small charts are absorbed, and every chart
// is made a topological disk.
#include <cstdint>
#include <string>
#include <vector>

#include "core/common/progress.hpp"
#include "core/mesh/mesh.hpp"
#include "core/segment/cone.hpp"
#include "core/segment/face_graph.hpp"

namespace coverit {

/// A user seed: the face nearest this point starts a chart that always owns it.
struct SeedPoint {
  Vec3 point_mm{};
};

/// A user seam: consecutive points are snapped to mesh vertices and joined by the
/// shortest edge path; no chart crosses the result.
struct SeamPolyline {
  std::vector<Vec3> points_mm;
};

/// Faces whose centroid is within radius_mm of centre_mm get a raised smoothness weight
/// and their boundary is cleaned (the paper's smoothing brush).
struct SmoothingRegion {
  Vec3 centre_mm{};
  double radius_mm = 0;
};

/// A plane the model stands on or against (ground, wall). `normal` points from the model
/// towards the plane: (0,0,−1) is a ground plane below a model whose up is +z. Seams
/// prefer faces turned towards a plane (hidden), F_vis = acos(n_f·normal)/π.
struct VisibilityPlane {
  Vec3 normal{0, 0, -1};
};

/// Everything the user placed: lives in project.json.
struct SegmentConstraints {
  std::vector<SeedPoint> seeds;
  std::vector<SeamPolyline> seams;
  std::vector<SmoothingRegion> smoothing;
  std::vector<VisibilityPlane> planes;
};

enum class VisibilityMode {
  Off,               ///< no F_vis term
  Planes,            ///< acos(n_f·n_ρ)/π, smallest over the planes (none: Off)
  AmbientOcclusion,  ///< fraction of open hemisphere rays (needs context AO)
};

struct SegmentOptions {
  /// Developability tolerance τ: the largest F_dev = (N·n_f − cos θ)² a face may have
  /// against its chart's cone, unitless (from the material preset).
  double dev_tolerance = 0.01;
  /// α: weight of F_dev/τ in the growth order, unitless.
  double weight_dev = 1.0;
  /// β: weight of compactness F_comp = π·d²/A (d: face to seed, A: chart area), unitless.
  double weight_compactness = 0.25;
  /// χ: weight of boundary smoothness F_smooth = (edge length not shared with the chart) /
  /// (edge length shared with it), unitless.
  double weight_smoothness = 0.5;
  /// δ: weight of seam visibility (1 − F_vis: hidden faces are taken last, so fronts
  /// meet there), unitless; only with visibility != Off.
  double weight_visibility = 1.0;
  VisibilityMode visibility = VisibilityMode::Planes;
  /// Order the growth by visibility too (δ term: hidden faces last). Off (default): only
  /// the boundary pass after merging (seam length × visibility, faces move between charts
  /// within τ) moves seams, so visibility changes where seams run but not how many charts
  /// there are; on, the growth order changes and with it the charts themselves.
  bool visibility_in_growth = false;
  /// Inside smoothing regions χ is multiplied by this, unitless.
  double smoothing_region_factor = 10.0;
  /// Edges whose dihedral angle exceeds this are hard seams, degrees; 0 = off.
  double feature_angle_deg = 0.0;
  /// Automatic seeds to start with (farthest-point on the face graph); 0 = one per
  /// component, more are added where faces are left over.
  int initial_seeds = 0;
  /// Lloyd iterations at most.
  int max_lloyd_iterations = 8;
  /// Lloyd iterations at most when a SegmentSession re-runs from the seeds and proxies its
  /// previous run last grew from (core/segment/segment_session.hpp). 0: that one growth
  /// only, so charts away from a moved seed or seam come out as before and their stretch
  /// checks are answered from the session's cache.
  int warm_lloyd_iterations = 0;
  /// Stop Lloyd when fewer than this fraction of faces change chart, unitless.
  double lloyd_min_change = 0.01;
  /// A chart refits its cone while growing each time its area grew by this factor.
  double refit_growth_factor = 1.2;
  /// Merge adjacent charts whose union still meets τ, smallest first.
  bool merge = true;
  /// A union may merge when its area-weighted mean F_dev ≤ this × τ, unitless.
  double merge_mean_factor = 1.0;
  /// ... and no face of it has F_dev > this × τ, unitless.
  double merge_max_factor = 10.0;
  /// Passes of boundary cleaning (faces mostly surrounded by another chart move there).
  int boundary_smoothing_passes = 3;
  /// Charts smaller than this are absorbed by a neighbour unless user-seeded, mm²;
  /// negative: min_chart_area_fraction of the total area.
  double min_chart_area_mm2 = -1;
  /// Left-over regions (faces no chart could take) smaller than this × the minimum chart
  /// area join the charts around them regardless of fit instead of getting a seed, unitless.
  double leftover_area_factor = 1.0;
  /// Used when min_chart_area_mm2 < 0, unitless.
  double min_chart_area_fraction = 0.003;
  /// Rounds of disk repair (split non-disk charts in two) at most.
  int max_disk_repairs = 64;
  /// Chart-level stretch check: every final chart is flattened by a plain LSCM
  /// (core/segment/chart_lscm.hpp); a chart whose Sander L2 stretch exceeds this, or that
  /// has a flipped triangle, is split in two (repeatedly), and a merge is refused when the
  /// union would exceed it. Unitless (1 = isometric); 0 = off (cone fit only). The
  /// material's stretch limit is the natural value (segment_options_for sets it).
  double max_chart_stretch = 0;
  /// With the stretch check on, a last merge pass accepts unions whose cone fit is within
  /// this × τ (area-weighted mean) when their LSCM stays within max_chart_stretch without
  /// flips: the flattening, not the proxy, decides. Unitless; 0 = no such pass.
  double stretch_merge_mean_factor = 4.0;
  /// With the stretch check on, after the last merge: a chart that no neighbour can take
  /// whole is shared out among its neighbours (each face to the nearest one) when every
  /// receiver still fits its cone within stretch_merge_mean_factor·τ, stays a disk and
  /// flattens within max_chart_stretch; one chart fewer each time.
  bool dissolve_charts = true;
  /// Only charts up to this × the mean chart area are tried (larger ones would overload
  /// their neighbours, and each try flattens every receiver), unitless.
  double dissolve_max_area_factor = 1.0;
  /// A receiver that fails is left out and the others share its part: at most this many
  /// times per chart.
  int dissolve_max_exclusions = 2;
  /// With the stretch check on, the last merge (and dissolve_charts after it) runs in two
  /// orders from the same charts: each chart (smallest first) takes its first fitting
  /// neighbour, or the neighbour whose union is least stretched; the result with fewer
  /// charts is kept (the shorter seam on a tie). Off: the first order only.
  bool stretch_merge_both_orders = true;
  /// Threads for the two merge orders (1 or 2; the charts are the same either way).
  int merge_threads = 2;
  /// Rounds of stretch splitting at most (each round splits every failing chart once).
  int max_stretch_splits = 8;

  bool operator==(const SegmentOptions&) const = default;
};

/// Built once per mesh; every segment() call reads it only.
struct SegmentContext {
  const Mesh* mesh = nullptr;  ///< must outlive the context
  FaceGraph graph;
  /// Per face: fraction of unoccluded hemisphere rays (1 = fully open); empty unless
  /// asked for in PrepareOptions.
  std::vector<double> openness;
};

struct PrepareOptions {
  bool ambient_occlusion = false;  ///< cast rays (CGAL AABB tree), slow
  int ao_rays = 32;                ///< rays per face
  ProgressFn progress;
};

SegmentContext prepare_segmentation(const Mesh& mesh, const PrepareOptions& = {});

struct ChartInfo {
  std::uint32_t id = 0;
  std::size_t faces = 0;
  double area_mm2 = 0;
  std::size_t boundary_loops = 0;
  int euler_characteristic = 0;  ///< V − E + F; 1 with one loop = a disk
  bool disk = false;
  bool user_seeded = false;
  std::uint32_t seed_face = 0;
  Cone cone;                     ///< fitted to the chart's faces
  double dev_error = 0;          ///< area-weighted mean F_dev against `cone`
  double dev_max = 0;            ///< largest F_dev of a face
};

struct SegmentStats {
  int lloyd_iterations = 0;
  std::size_t seeds_added = 0;      ///< automatic seeds placed on left-over faces
  std::size_t merges = 0;
  std::size_t small_absorbed = 0;
  std::size_t disk_splits = 0;
  std::size_t boundary_moves = 0;
  std::size_t stretch_splits = 0;   ///< charts split by the stretch check
  std::size_t stretch_merges = 0;   ///< merges accepted by the stretch-checked pass
  std::size_t dissolved = 0;        ///< charts shared out among their neighbours (dissolve_charts)
  std::size_t lscm_checks = 0;      ///< charts or unions flattened by the stretch check
  std::size_t lscm_solves = 0;      ///< of those, flattened here (the others: known face sets)
  std::size_t lscm_cache_hits = 0;  ///< of those, answered from the cache of face sets
  double lscm_ms = 0;               ///< time spent in the flattenings
  bool warm_start = false;          ///< grown from a previous run's seeds (SegmentSession)
  std::size_t hard_edges = 0;       ///< face-graph edges no chart crosses (both sides once)
  std::size_t faces_over_tolerance = 0;  ///< final faces with F_dev > τ (after merges/splits)
  double time_ms = 0;
};

struct SegmentResult {
  std::vector<std::uint32_t> chart_of_face;  ///< chart id per face, ids 0..charts-1
  std::vector<ChartInfo> charts;
  std::vector<std::uint32_t> user_seed_faces;  ///< face of each user seed, in order
  SegmentStats stats;
  std::vector<std::string> diagnostics;
  double area_weighted_dev_error = 0;  ///< Σ A_c·dev_error_c / Σ A_c
};

/// Throws UserError for bad options (naming the field) and Cancelled via `progress`.
SegmentResult segment(const SegmentContext& ctx, const SegmentConstraints& constraints = {},
                      const SegmentOptions& options = {}, const ProgressFn& progress = {});

/// Checks the options, throwing UserError("segment options", field ...) on a bad value.
void validate_options(const SegmentOptions& o);

// --- Pieces, exposed for tests, the CLI and the benchmark ------------------------------

/// Topology of every chart of a labelling: boundary loops and V − E + F.
struct ChartTopology {
  std::size_t faces = 0;
  std::size_t boundary_loops = 0;
  int euler_characteristic = 0;
  bool connected = true;
  bool disk() const { return connected && boundary_loops == 1 && euler_characteristic == 1; }
};
std::vector<ChartTopology> chart_topology(const Mesh& m, const FaceGraph& g,
                                          const std::vector<std::uint32_t>& chart_of_face,
                                          std::size_t num_charts);

/// Per face-graph edge (3f + k): 1 when it is a hard seam (user seams + feature edges).
std::vector<char> hard_edges(const Mesh& m, const FaceGraph& g, const std::vector<SeamPolyline>& seams,
                             double feature_angle_deg);

/// The faces nearest each point (by centroid distance to the face's triangle), in order.
std::vector<std::uint32_t> snap_to_faces(const Mesh& m, const std::vector<Vec3>& points_mm);

/// Seam visibility per face in [0,1] (0 = hidden): smallest acos(n_f·n_ρ)/π over planes.
std::vector<double> plane_visibility(const FaceGraph& g, const std::vector<VisibilityPlane>& planes);

/// Area-weighted developability error of a labelling (cone fitted per chart).
double area_weighted_dev_error(const FaceGraph& g, const std::vector<std::uint32_t>& chart_of_face,
                               std::size_t num_charts);

/// Total length of chart boundary edges, mm, counting only edges whose two faces both
/// have normal·up > min_dot (e.g. seams on faces facing up: up=(0,0,1), min_dot=0.5).
double seam_length_facing(const FaceGraph& g, const std::vector<std::uint32_t>& chart_of_face, const Vec3& up,
                          double min_dot);

}  // namespace coverit
