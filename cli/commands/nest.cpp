// coverit nest INSTANCE.json --seconds S --threads T [--seed N] [--svg FILE]
// [--layout FILE] [--json]: nests an ESICUP instance on its strip.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands/commands.hpp"
#include "core/common/error.hpp"
#include "core/mesh/mesh_io.hpp"
#include "core/nest/esicup.hpp"
#include "core/nest/nest.hpp"

namespace coverit::cli {
namespace {

struct NestArgs {
  std::string file;
  double seconds = 60;
  unsigned threads = 2;
  std::uint64_t seed = 1;
  std::size_t attempts = 0;
  double spacing_mm = 0;
  double margin_mm = 0;
  bool grain = false;
  bool baseline = false;
  std::string svg;
  std::string layout;
  bool json = false;
};

void run_nest(const NestArgs& a, const GlobalOptions& g) {
  nest::Problem p = nest::read_esicup(read_file_bytes(a.file), a.file);
  if (!(a.spacing_mm >= 0)) throw UserError("--spacing-mm must be >= 0");
  if (!(a.margin_mm >= 0)) throw UserError("--margin-mm must be >= 0");
  p.spacing_mm = a.spacing_mm;
  p.margin_mm = a.margin_mm;
  if (a.grain) p.grain = nest::Grain::Along;
  nest::NestOptions o;
  o.seconds = a.seconds;
  o.threads = a.threads;
  o.seed = a.seed;
  o.max_attempts = a.attempts;
  o.bottom_left_only = a.baseline;
  nest::NestResult r;
  try {
    r = nest::nest(p, o);
  } catch (const UserError& e) {
    throw UserError(a.file, 0, e.what());
  }
  const nest::LayoutCheck chk = nest::check_layout(p, r.layout);
  if (!a.layout.empty()) write_file_atomically(a.layout, nest::layout_json(p, r));
  if (!a.svg.empty()) write_file_atomically(a.svg, nest::layout_svg(p, r));
  if (g.verbose) {
    for (const std::string& d : r.diagnostics) std::cerr << a.file << ": " << d << "\n";
    std::cerr << a.file << ": " << r.attempts << " attempts, " << r.improvements << " improvements in " << r.seconds
              << " s\n";
  }
  if (a.json) {
    nlohmann::json j;
    j["density"] = r.density;
    j["strip_length"] = r.strip_length_mm;
    j["overlaps"] = chk.overlaps;
    j["valid"] = chk.valid;
    j["placed"] = r.placed;
    j["demanded"] = r.demanded;
    std::cout << j.dump() << "\n";
  } else {
    char b[256];
    std::snprintf(b, sizeof b, "%s: density %.2f %%, strip length %.4f, %zu/%zu placed, %s\n",
                  p.name.empty() ? a.file.c_str() : p.name.c_str(), r.density * 100, r.strip_length_mm, r.placed,
                  r.demanded, chk.valid ? "valid" : "INVALID");
    std::cout << b;
  }
}

}  // namespace

void register_nest(CLI::App& app, GlobalOptions& g) {
  auto args = std::make_shared<NestArgs>();
  CLI::App* sub = app.add_subcommand("nest", "Nest an ESICUP instance (JSON) on its strip");
  sub->add_option("INSTANCE", args->file, "ESICUP JSON instance")->required();
  sub->add_option("--seconds", args->seconds, "Time budget, seconds")->check(CLI::PositiveNumber);
  sub->add_option("--threads", args->threads, "Search threads")->check(CLI::Range(1u, 256u));
  sub->add_option("--seed", args->seed, "Seed of the search");
  sub->add_option("--attempts", args->attempts, "Strip-shrink attempts per thread (0: until the time runs out)");
  sub->add_option("--spacing-mm", args->spacing_mm, "Spacing (kerf) between parts, mm");
  sub->add_option("--margin-mm", args->margin_mm, "Margin to the strip edges, mm");
  sub->add_flag("--grain", args->grain, "Grain: only 0 and 180 degree rotations");
  sub->add_flag("--baseline", args->baseline, "Bottom-left fill only (the baseline)");
  sub->add_option("--svg", args->svg, "Write an SVG drawing of the layout");
  sub->add_option("--layout", args->layout, "Write the placements as JSON");
  sub->add_flag("--json", args->json, "Print {density, strip_length, overlaps, valid, placed, demanded}");
  sub->callback([args, &g] { run_nest(*args, g); });
}

}  // namespace coverit::cli
