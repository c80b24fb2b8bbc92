#pragma once
// One entry point per fuzzed parser: the bytes of one input go through the parser exactly
// as Cover-it calls it on outside input (a file, a device reply, a request). The
// libFuzzer targets (fuzz/fuzz_target.cpp) and the regression test that replays the kept
// inputs (tests/fuzz/regression_test.cpp, gcc build) call the same functions.
//
// An entry point returns normally when the parser accepted the input or refused it with
// the error it is meant to give (a coverit::UserError for files; devices return status
// values and never throw). Anything else escapes: another exception (a library's
// bad_alloc, json::type_error, out_of_range...), or a Violation when the parser accepted
// something that breaks the promise of its header (an index out of range, a NaN
// coordinate, a lossy project round trip, a codec that consumes nothing).
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace coverit::fuzz {

/// A parser accepted an input but its result breaks a documented invariant.
class Violation : public std::logic_error {
public:
  using std::logic_error::logic_error;
};

struct Target {
  const char* name;                  ///< "stl_ascii", "obj", ... (the fuzz binary is fuzz_NAME)
  void (*run)(std::string_view bytes);
};

/// Every parser target except the HTTP API (fuzz/api_harness.hpp), in a fixed order.
const std::vector<Target>& targets();
/// The target called name; nullptr when there is none.
const Target* find_target(std::string_view name);

}  // namespace coverit::fuzz
