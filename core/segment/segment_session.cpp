// SegmentSession: the context once, warm starts and the LSCM cache between runs.
#include "core/segment/segment_session.hpp"

#include "core/segment/detail/segment_memo.hpp"

namespace coverit {

SegmentSession::SegmentSession(const Mesh& mesh, const PrepareOptions& prepare, const SegmentSessionOptions& options)
    : ctx_(prepare_segmentation(mesh, prepare)), options_(options), memo_(std::make_unique<detail::SegmentMemo>()) {
  memo_->max_flattenings = options.max_cached_flattenings;
}

SegmentSession::~SegmentSession() = default;
SegmentSession::SegmentSession(SegmentSession&&) noexcept = default;
SegmentSession& SegmentSession::operator=(SegmentSession&&) noexcept = default;

SegmentResult SegmentSession::segment(const SegmentConstraints& constraints, const SegmentOptions& options,
                                      const ProgressFn& progress) {
  return detail::segment_with_memo(ctx_, constraints, options, progress, *memo_, options_.warm_start);
}

void SegmentSession::forget() {
  const std::size_t max = memo_->max_flattenings;
  *memo_ = detail::SegmentMemo{};
  memo_->max_flattenings = max;
}

}  // namespace coverit
