// validate_options (segment.hpp): its own file, so what reads options (the project file,
// its fuzz target) does not link the segmentation.
#include <cmath>
#include <string>

#include "core/common/error.hpp"
#include "core/segment/segment.hpp"

namespace coverit {

void validate_options(const SegmentOptions& o) {
  auto bad = [](const std::string& field, const std::string& what) {
    throw UserError("segment options", 0, field + ": " + what);
  };
  auto nonneg = [&](double v, const char* field) {
    if (!(v >= 0) || !std::isfinite(v)) bad(field, "must be a finite number >= 0");
  };
  if (!(o.dev_tolerance > 0) || !std::isfinite(o.dev_tolerance)) bad("dev_tolerance", "must be > 0");
  nonneg(o.weight_dev, "weight_dev");
  nonneg(o.weight_compactness, "weight_compactness");
  nonneg(o.weight_smoothness, "weight_smoothness");
  nonneg(o.weight_visibility, "weight_visibility");
  nonneg(o.smoothing_region_factor, "smoothing_region_factor");
  if (!(o.feature_angle_deg >= 0 && o.feature_angle_deg <= 180)) bad("feature_angle_deg", "must be in [0, 180]");
  if (o.initial_seeds < 0) bad("initial_seeds", "must be >= 0");
  if (o.max_lloyd_iterations < 0) bad("max_lloyd_iterations", "must be >= 0");
  if (o.warm_lloyd_iterations < 0) bad("warm_lloyd_iterations", "must be >= 0");
  nonneg(o.lloyd_min_change, "lloyd_min_change");
  if (!(o.refit_growth_factor > 1)) bad("refit_growth_factor", "must be > 1");
  if (o.boundary_smoothing_passes < 0) bad("boundary_smoothing_passes", "must be >= 0");
  if (!std::isfinite(o.min_chart_area_mm2)) bad("min_chart_area_mm2", "must be finite");
  nonneg(o.min_chart_area_fraction, "min_chart_area_fraction");
  if (o.max_disk_repairs < 0) bad("max_disk_repairs", "must be >= 0");
  if (!(o.max_chart_stretch == 0 || o.max_chart_stretch >= 1)) bad("max_chart_stretch", "must be 0 (off) or >= 1");
  nonneg(o.stretch_merge_mean_factor, "stretch_merge_mean_factor");
  if (o.max_stretch_splits < 0) bad("max_stretch_splits", "must be >= 0");
  nonneg(o.dissolve_max_area_factor, "dissolve_max_area_factor");
  if (o.dissolve_max_exclusions < 0) bad("dissolve_max_exclusions", "must be >= 0");
  if (o.merge_threads != 1 && o.merge_threads != 2) bad("merge_threads", "must be 1 or 2");
}

}  // namespace coverit
