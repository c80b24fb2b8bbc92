#pragma once
// Pasting guides: what a user needs to put each patch in its place.
//
//   patch colours     colour.hpp, on the patch adjacency of the seams
//   fold poses        per patch, a rigid placement of the flat patch near its chart
//                     (average of per-face transforms, projected to a rotation by the
//                     polar decomposition), lifted along the chart's mean normal; the
//                     animation morphs it onto the chart by interpolating vertices
//   assembly order    largest (or most central) patch first, then neighbours that meet
//                     the most seam length already placed
//
// All in mm, in the mesh's frame. Writers: core/export/gltf.hpp (guide.glb) and
// core/export/assembly_sheet.hpp (assembly.pdf); write_guide_files() writes them all.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "core/flatten/flatten.hpp"
#include "core/guide/colour.hpp"

namespace coverit {

/// Patches sharing a seam (from FlattenResult::seams).
Adjacency patch_adjacency(const FlattenResult& r);

/// A rotation (row-major 3×3) and a translation: x ↦ R·x + t, mm.
struct RigidTransform {
  std::array<double, 9> r{1, 0, 0, 0, 1, 0, 0, 0, 1};
  Vec3 t{};
  Vec3 apply(const Vec3& p) const {
    return {r[0] * p.x + r[1] * p.y + r[2] * p.z + t.x, r[3] * p.x + r[4] * p.y + r[5] * p.z + t.y,
            r[6] * p.x + r[7] * p.y + r[8] * p.z + t.z};
  }
};

struct FoldOptions {
  /// The flat patch starts this far above its chart along the chart's mean normal, as a
  /// fraction of the patch's 2D diagonal, unitless.
  double lift_fraction = 0.6;
  /// ... but at least this, mm.
  double min_lift_mm = 5;
};

struct FoldPose {
  int patch = -1;
  RigidTransform placement;   ///< (u, v, 0) ↦ near the chart (before the lift)
  Vec3 mean_normal{0, 0, 1};  ///< area-weighted unit normal of the chart
  double lift_mm = 0;         ///< distance along mean_normal at the start
  std::vector<Vec3> flat;     ///< per local vertex: placement of (u, v, 0), mm (no lift)
  std::vector<Vec3> folded;   ///< per local vertex: its mesh position, mm
  /// RMS distance between the placed flat patch and the chart, mm (how "near" it is).
  double rms_distance_mm = 0;
};

/// The fold pose of one patch on mesh m.
FoldPose fold_pose(const Mesh& m, const Patch& p, const FoldOptions& o = {});

enum class AssemblyStart {
  Largest,  ///< the patch of largest 3D area
  Central,  ///< the patch whose centroid is nearest the model's area centroid
};

struct AssemblyOptions {
  AssemblyStart start = AssemblyStart::Largest;
};

struct SeamMeeting {
  int seam = -1;
  int other_patch = -1;
  double length_mm = 0;  ///< 3D length of the seam, mm
};

struct AssemblyStep {
  int patch = -1;
  /// Seams with patches placed in earlier steps (empty for the first patch of each
  /// connected piece of the model).
  std::vector<SeamMeeting> meets_placed;
  /// Seams with patches placed later.
  std::vector<SeamMeeting> meets_later;
};

/// Every patch exactly once. Each new patch shares a seam with an earlier one whenever
/// its piece of the model has one placed; among those, the one meeting the most seam
/// length already placed goes first.
std::vector<AssemblyStep> assembly_order(const Mesh& m, const FlattenResult& r, const AssemblyOptions& o = {});

struct GuideOptions {
  ColourOptions colours;
  FoldOptions fold;
  AssemblyOptions assembly;
};

struct Guide {
  std::vector<Rgb8> colour;          ///< per patch
  double min_adjacent_delta_e = 0;   ///< smallest CIEDE2000 over patches sharing a seam
  std::vector<FoldPose> poses;       ///< per patch
  std::vector<AssemblyStep> steps;   ///< assembly order
};

Guide make_guide(const Mesh& m, const FlattenResult& r, const GuideOptions& o = {});

/// ASCII PLY: the mesh with each face in its patch's colour. Locale-independent numbers.
std::string write_coloured_ply(const Mesh& m, const std::vector<int>& face_patch, const std::vector<Rgb8>& colour);

struct GuideFiles {
  std::filesystem::path glb, pdf, ply;
};
struct GuideFileOptions {
  double seconds_per_patch = 2.0;  ///< animation length of one patch, s
  std::string page = "a4";         ///< assembly sheet paper: a4 or letter
  std::string title = "Cover-it assembly";
};
/// Writes DIR/guide.glb, DIR/assembly.pdf and DIR/guide_preview.ply (creating DIR).
GuideFiles write_guide_files(const Mesh& m, const FlattenResult& r, const Guide& g, const std::filesystem::path& dir,
                             const GuideFileOptions& o = {});

}  // namespace coverit
