// The whole job (core/project/pipeline): flattening's splits fed back to segmentation as
// hard seams (CoverOptions::resegment_rounds).
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "core/common/error.hpp"
#include "core/mesh/mesh_io.hpp"
#include "core/project/pipeline.hpp"
#include "core/project/project.hpp"
#include "tests/support/test_support.hpp"

using namespace coverit;

namespace {
CoverOptions patches_only(int rounds) {
  CoverOptions o;
  o.make_print = false;
  o.make_guide = false;
  o.nest_seconds = 0;
  o.resegment_rounds = rounds;
  return o;
}

// Every face in exactly one patch, every patch valid, seams matched.
void expect_cover_invariants(const Mesh& m, const CoverResult& r) {
  std::vector<int> owner(m.num_faces(), -1);
  for (const Patch& p : r.flattening.patches)
    for (std::uint32_t f : p.faces) {
      ASSERT_LT(f, owner.size());
      EXPECT_EQ(owner[f], -1) << "face " << f << " in two patches";
      owner[f] = p.id;
    }
  EXPECT_EQ(std::count(owner.begin(), owner.end(), -1), 0);
  EXPECT_EQ(r.flattening.invalid_patches, 0u);
  EXPECT_EQ(r.flattening.flipped_triangles, 0u);
  EXPECT_EQ(r.flattening.self_overlapping, 0u);
  EXPECT_LE(r.flattening.max_length_mismatch, 0.005);
}
}  // namespace

// The cow with the paper preset: its charts need splits, so the splits' cuts go back to
// segmentation as hard seams and the mesh is segmented and flattened again.
TEST(Pipeline, SplitsGoBackToSegmentationAsHardSeams) {
  LoadOptions lo;
  lo.size_mm = 200;
  const Mesh m = load_mesh(test::mesh_path("cgal/cow.off"), lo).mesh;
  Project project;
  project.material = "paper";

  const CoverResult first = run_cover(m, project, patches_only(0));
  ASSERT_FALSE(first.flattening.splits.empty()) << "the test needs a mesh whose charts flattening splits";
  EXPECT_EQ(first.resegmentation.rounds, 0);
  EXPECT_FALSE(first.resegmentation.accepted);

  const CoverResult r = run_cover(m, project, patches_only(1));
  const Resegmentation& rs = r.resegmentation;
  EXPECT_EQ(rs.rounds, 1);
  std::size_t cut_edges = 0;
  std::set<std::pair<VertexIndex, VertexIndex>> distinct;
  for (const ChartSplit& s : first.flattening.splits)
    for (const auto& e : s.proposed_seam) distinct.insert({std::min(e[0], e[1]), std::max(e[0], e[1])});
  cut_edges = distinct.size();
  EXPECT_EQ(rs.seam_edges, cut_edges);
  EXPECT_EQ(rs.patches_before, first.flattening.patches.size());
  EXPECT_EQ(rs.splits_before, first.flattening.splits.size());
  // The result kept is never worse than the first: fewer patches, or as many from fewer splits.
  EXPECT_EQ(rs.patches_after, r.flattening.patches.size());
  EXPECT_TRUE(rs.patches_after < rs.patches_before ||
              (rs.patches_after == rs.patches_before && rs.splits_after <= rs.splits_before));
  if (!rs.accepted) {
    EXPECT_EQ(r.flattening.patches.size(), first.flattening.patches.size());
  }
  expect_cover_invariants(m, r);
  // A diagnostic says what the re-run found.
  EXPECT_TRUE(std::any_of(r.diagnostics.begin(), r.diagnostics.end(),
                          [](const std::string& d) { return d.find("re-segmented with") != std::string::npos; }));
}

TEST(Pipeline, ResegmentRoundsOutOfRangeIsAUserError) {
  const Mesh m = test::unit_cube();
  CoverOptions o = patches_only(11);
  EXPECT_THROW(run_cover(m, Project{}, o), UserError);
  o.resegment_rounds = -1;
  EXPECT_THROW(run_cover(m, Project{}, o), UserError);
}
