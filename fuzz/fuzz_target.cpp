// A libFuzzer target around one entry point of fuzz/entry_points.hpp, chosen at build
// time (COVERIT_FUZZ_TARGET, e.g. "obj"). An exception that escapes the entry point is a
// finding: it is printed and the process aborts, which libFuzzer reports as a crash.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string_view>
#include <typeinfo>

#include "fuzz/entry_points.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const coverit::fuzz::Target* target = coverit::fuzz::find_target(COVERIT_FUZZ_TARGET);
  if (!target) {
    std::fprintf(stderr, "no fuzz target called %s\n", COVERIT_FUZZ_TARGET);
    std::abort();
  }
  try {
    target->run(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s escaped: %s\n", COVERIT_FUZZ_TARGET, typeid(e).name(), e.what());
    std::abort();
  }
  return 0;
}
