#pragma once
// Progress and cancellation for long stages: the stage calls report(stage, fraction);
// a callback that returns false asks the stage to stop (it then throws Cancelled).
#include <functional>
#include <string_view>

#include "core/common/error.hpp"

namespace coverit {

/// fraction in [0,1]; return false to cancel.
using ProgressFn = std::function<bool(std::string_view stage, double fraction)>;

/// Calls fn (if any) and throws Cancelled when it returns false.
inline void report_progress(const ProgressFn& fn, std::string_view stage, double fraction) {
  if (fn && !fn(stage, fraction)) throw Cancelled();
}

}  // namespace coverit
