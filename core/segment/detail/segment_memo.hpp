#pragma once
// What one segmentation run leaves for the next on the same mesh (SegmentSession): the
// charts the last growth started from, and the verdicts of the chart-level LSCM check by
// face set. Internal to core/segment.
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "core/segment/cone.hpp"
#include "core/segment/segment.hpp"

namespace coverit::detail {

/// A chart as the last growth of a run started it.
struct GrowthChart {
  std::uint32_t seed = 0;
  Cone cone;
  double fit_area = 0;   ///< area at the last cone fit (refits happen past factor × this)
  int user_index = -1;   ///< index in SegmentConstraints::seeds, −1 for an automatic seed
};

/// Order-independent 128-bit hash of a set of faces (sums of per-face mixes) and its size.
struct FaceSetKey {
  std::uint64_t h1 = 0, h2 = 0;
  std::size_t size = 0;
  bool operator==(const FaceSetKey&) const = default;
  void add(std::uint32_t f) {
    h1 += mix(f * 2 + 1);
    h2 += mix(f ^ 0x9e3779b97f4a7c15ull);
    ++size;
  }
  static std::uint64_t mix(std::uint64_t x) {  // splitmix64 finaliser
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
  }
};
struct FaceSetKeyHash {
  std::size_t operator()(const FaceSetKey& k) const { return static_cast<std::size_t>(k.h1 ^ (k.h2 << 1) ^ k.size); }
};

/// Plain LSCM of a face set: solved or not, and its stretch.
struct Flattening {
  bool solved = false;
  double l2 = 0;
  std::size_t flipped = 0;
};

struct SegmentMemo {
  bool has_growth = false;
  std::size_t num_faces = 0;
  SegmentOptions options;               ///< of the run that left `growth`
  std::vector<GrowthChart> growth;      ///< charts at the start of that run's last growth
  std::unordered_map<FaceSetKey, Flattening, FaceSetKeyHash> flattenings;
  std::size_t max_flattenings = 1 << 14;  ///< the cache is cleared when it would grow past this
};

/// segment() with a memo: reads `memo` for a warm start when `warm` (and the memo fits
/// the options and mesh), reuses and fills its LSCM verdicts, and leaves this run's growth.
SegmentResult segment_with_memo(const SegmentContext& ctx, const SegmentConstraints& constraints,
                                const SegmentOptions& options, const ProgressFn& progress, SegmentMemo& memo,
                                bool warm);

}  // namespace coverit::detail
