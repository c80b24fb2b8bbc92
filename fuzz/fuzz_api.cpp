// The libFuzzer target of the HTTP API (fuzz/api_harness.hpp).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string_view>
#include <typeinfo>

#include "fuzz/api_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    coverit::fuzz::run_api(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "api: %s escaped: %s\n", typeid(e).name(), e.what());
    std::abort();
  }
  return 0;
}
