#pragma once
// Flattening: each chart of a mesh becomes a true-scale 2D patch (mm) whose seams meet.
//
// Per chart: LSCM (CGAL) as a start, our own ARAP (arap.hpp) towards isometry, then a
// uniform scale so the 2D area equals the 3D area. A chart that is not a disk, has a
// flipped triangle, a self-overlapping boundary, or more stretch than the material
// allows is split in two through its worst region and both halves are flattened again,
// until every patch is valid; each split is reported with the hard seam it proposes, so
// segmentation can re-run with it. Then the two sides of every seam are brought to the
// same 2D length: a seam phase with its own factorization per patch and a strong weight on
// seam edges pulls every seam edge on both sides to the mean of its two 2D lengths. The
// patches are then validated again against the material; one that went over a limit is
// split and re-flattened and the seams are matched again.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/progress.hpp"
#include "core/common/vec2.hpp"
#include "core/flatten/charts.hpp"
#include "core/flatten/distortion.hpp"
#include "core/material/material.hpp"

namespace coverit {

struct FlattenOptions {
  /// The cover material (core/material, e.g. find_material("felt")): a patch whose L2
  /// stretch exceeds material.stretch_limit or whose L∞ stretch exceeds
  /// material.max_linf_stretch is split. Material{} is a mild generic limit (1.05 / 1.25).
  Material material{};
  int arap_iterations = 100;         ///< local/global ARAP iterations per chart (first pass)
  double arap_tolerance = 1e-9;      ///< relative energy decrease that stops ARAP early
  double boundary_weight = 4.0;      ///< weight of boundary edge-length terms in ARAP, unitless
  /// First-pass stretch limits are 1 + (1 − headroom)·(limit − 1), unitless in [0, 1):
  /// leaves room for the seam phase, which moves boundaries by up to half a seam's mismatch.
  double stretch_headroom = 0.25;
  double max_seam_mismatch = 0.005;  ///< relative length difference of a seam's two sides allowed
  /// The seam phase aims below max_seam_mismatch by this factor, unitless (0, 1].
  double seam_goal_factor = 0.5;
  /// Seam phase: weight of seam edge-length terms (own factorization per patch),
  /// unitless; mesh-border edges keep boundary_weight.
  double seam_weight = 300.0;
  int seam_rounds = 12;              ///< rounds of seam-length matching at most (per validation pass)
  int seam_iterations = 20;          ///< ARAP iterations per seam round
  /// Validation passes after the seam phase: a patch that went over the limits (or
  /// flipped/overlapped) is split, re-flattened, and the seams are matched again.
  int revalidation_passes = 6;
  double area_tolerance = 0.005;     ///< |2D area / 3D area − 1| allowed (after scaling it is ~0)
  /// Seam phase: a patch keeps its scale (so matched seam lengths stay matched) while its
  /// |2D/3D area − 1| stays within this, unitless; beyond it the patch is rescaled to true
  /// area. Small values keep L2 stretch near its area-true value (L2 grows with √area ratio).
  double seam_scale_slack = 0.0005;
  /// After seam matching, move a patch whose L2 went above plain LSCM's back toward its
  /// LSCM start as far as its seams stay within max_seam_mismatch.
  bool lscm_floor = true;
  std::size_t max_splits = 5000;     ///< safety cap on chart splits
  /// After splitting, patches smaller than this share of the mesh area are merged into a
  /// neighbour where the union still flattens within the limits (0: never), unitless.
  double merge_below_area = 0.05;
  std::size_t max_merge_trials = 2000;  ///< cap on merge attempts (each one flattens a union)
  int merge_trial_iterations = 30;      ///< ARAP iterations of a merge attempt (an accepted one gets the rest)
  /// 3D direction of the material's grain (nap of fur, run of felt): each patch is
  /// rotated so it points +y in 2D. Zero: no grain, patches keep their principal axis on y.
  Vec3 grain_direction{0, 0, 1};
  ProgressFn progress;               ///< stage "flatten"
};

/// Why a chart was split, and the hard seam proposed to segmentation.
struct ChartSplit {
  int source_chart = -1;        ///< the input chart id the split face set came from
  std::size_t faces = 0;        ///< faces of the split set
  std::string reason;           ///< e.g. "L∞ stretch 1.31 > 1.25", "not a disk: 2 boundary loops (annulus)"
  std::uint32_t worst_face = 0; ///< mesh face the cut was drawn through
  /// Mesh edges (vertex pairs) of the cut between the two halves.
  std::vector<std::array<VertexIndex, 2>> proposed_seam;
};

struct Patch {
  int id = 0;                              ///< index in FlattenResult::patches
  int source_chart = -1;                   ///< input chart id
  std::vector<std::uint32_t> faces;        ///< mesh faces
  std::vector<VertexIndex> vertices;       ///< mesh vertex of each local vertex
  std::vector<Triangle> triangles;         ///< local vertex indices (mesh orientation)
  std::vector<Vec2> uv;                    ///< mm, per local vertex; min corner at (0,0)
  /// The outline: local vertices, counter-clockwise in 2D. Edge i runs boundary[i] →
  /// boundary[i+1 mod n].
  std::vector<VertexIndex> boundary;
  std::vector<int> boundary_neighbor;      ///< per edge: patch on the other side, −1 = mesh border
  std::vector<int> boundary_seam;          ///< per edge: seam id, −1 = none
  std::vector<TriangleDistortion> triangle_distortion;  ///< per triangle
  ChartDistortion distortion;
  bool self_overlap = false;               ///< boundary polygon not simple (exact test)
  std::size_t boundary_loops = 1;
  Vec2 grain{0, 1};                        ///< unit 2D direction of the grain ({0,0}: none)
  bool valid = true;                       ///< no flip, no overlap, within the material limits
  std::string problem;                     ///< why not valid ("" when valid)
};

/// The two sides of a seam between patches a < b.
struct Seam {
  int id = 0;
  int patch_a = -1, patch_b = -1;
  /// Mesh edges along the seam, in patch a's boundary order.
  std::vector<std::array<VertexIndex, 2>> edges;
  /// The seam's boundary edges in each patch (indices into Patch::boundary edges), both
  /// listed in the seam's direction: edges_a[k] and edges_b[k] are the same mesh edge.
  /// Walking the seam means walking a forwards and b backwards.
  std::vector<std::size_t> edges_a, edges_b;
  double length_3d = 0, length_a = 0, length_b = 0;  ///< mm
  double mismatch = 0;  ///< |length_a − length_b| / mean
};

struct FlattenResult {
  std::vector<Patch> patches;
  std::vector<Seam> seams;
  std::vector<ChartSplit> splits;
  std::vector<int> face_patch;             ///< patch of each mesh face
  double max_length_mismatch = 0;          ///< over all seams, relative
  std::size_t flipped_triangles = 0;       ///< over all patches
  std::size_t self_overlapping = 0;        ///< patches whose outline is not simple
  std::size_t invalid_patches = 0;         ///< patches left invalid (could not split further)
  int seam_rounds = 0;                     ///< seam-matching rounds done (all passes)
  int revalidation_splits = 0;             ///< patches split after a seam phase went over the limits
  int merged_pieces = 0;  ///< split pieces merged back into a neighbour
  int lscm_kept = 0;      ///< patches whose ARAP refinement ended above its LSCM start (the start was kept)
  int lscm_floored = 0;   ///< patches moved back toward LSCM after seam matching had raised their L2 above it
  /// patches held at their LSCM start (their neighbours matched the seams to them) where the
  /// floor alone could not bring them down to it
  int lscm_frozen = 0;
  std::vector<std::string> warnings;
};

/// Flattens every chart. Throws UserError on bad charts (size mismatch, negative id).
FlattenResult flatten(const Charts& charts, const FlattenOptions& options = {});

}  // namespace coverit
