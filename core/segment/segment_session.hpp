#pragma once
// Interactive re-segmentation: a session on one mesh keeps what does not change between
// runs (adjacency, normals, areas, AO: the SegmentContext) and what the last run learnt,
// so that moving a seed or drawing a seam re-segments fast:
//   - a warm start: the growth starts from the seeds and proxies (cones) the previous
//     run's last growth started from (the user's seeds from the new constraints), with
//     SegmentOptions::warm_lloyd_iterations Lloyd iterations instead of
//     max_lloyd_iterations. Charts away from the change grow as before;
//   - the chart-level LSCM check's verdicts by face set (order-independent 128-bit hash),
//     so charts and unions that did not change are not flattened again.
// The warm start applies when the options equal the previous run's; otherwise (and on
// the first run) the run is cold, exactly segment(). The results of a warm run are a
// valid segmentation (same invariants: partition, disks, seeds, seams, stretch check) but
// not necessarily the cold run's charts.
#include <cstddef>
#include <memory>

#include "core/segment/segment.hpp"

namespace coverit {

namespace detail {
struct SegmentMemo;
}

struct SegmentSessionOptions {
  /// Start each run from the previous run's seeds and proxies (same options only).
  bool warm_start = true;
  /// LSCM verdicts kept at most (face sets); the cache is emptied when full, count.
  std::size_t max_cached_flattenings = 1 << 14;
};

class SegmentSession {
public:
  /// Builds the context of `mesh` (which must outlive the session).
  explicit SegmentSession(const Mesh& mesh, const PrepareOptions& prepare = {},
                          const SegmentSessionOptions& options = {});
  ~SegmentSession();
  SegmentSession(SegmentSession&&) noexcept;
  SegmentSession& operator=(SegmentSession&&) noexcept;

  const SegmentContext& context() const { return ctx_; }

  /// Segments with the constraints; warm when a previous run allows it (stats.warm_start).
  /// Throws as segment() does.
  SegmentResult segment(const SegmentConstraints& constraints = {}, const SegmentOptions& options = {},
                        const ProgressFn& progress = {});

  /// Drops the warm-start state and the LSCM cache: the next run is cold.
  void forget();

private:
  SegmentContext ctx_;
  SegmentSessionOptions options_;
  std::unique_ptr<detail::SegmentMemo> memo_;
};

}  // namespace coverit
