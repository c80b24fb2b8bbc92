// The inputs the fuzzers found, kept as regression tests (docs/fuzzing.md): each goes
// through the entry point of its target, which returns on success or on the parser's
// typed error and throws on anything else (fuzz/entry_points.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz/api_harness.hpp"
#include "fuzz/entry_points.hpp"

namespace fs = std::filesystem;

namespace {

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (fs::is_directory(dir, ec))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file()) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

void replay(const fs::path& dir, const std::string& target) {
  for (const fs::path& f : files_in(dir)) {
    SCOPED_TRACE(f.string());
    const std::string bytes = read_all(f);
    if (target == "api") {
      EXPECT_NO_THROW(coverit::fuzz::run_api(bytes));
    } else {
      const auto* t = coverit::fuzz::find_target(target);
      ASSERT_NE(t, nullptr) << target << " is not a fuzz target";
      EXPECT_NO_THROW(t->run(bytes));
    }
  }
}

}  // namespace

TEST(FuzzRegression, EveryFolderNamesATarget) {
  for (const fs::path& root : {fs::path(COVERIT_FUZZ_REGRESSION_DIR), fs::path(COVERIT_FUZZ_SEEDS_DIR)})
    for (const auto& e : fs::directory_iterator(root))
      if (e.is_directory()) {
        const std::string name = e.path().filename().string();
        EXPECT_TRUE(name == "api" || coverit::fuzz::find_target(name)) << e.path() << ": no fuzz target of that name";
      }
}

TEST(FuzzRegression, KeptFindingsEndCleanly) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(COVERIT_FUZZ_REGRESSION_DIR))
    if (e.is_directory()) {
      replay(e.path(), e.path().filename().string());
      n += files_in(e.path()).size();
    }
  EXPECT_GT(n, 0u) << "no kept findings in " << COVERIT_FUZZ_REGRESSION_DIR;
}

TEST(FuzzRegression, HandMadeSeedsEndCleanly) {
  for (const auto& e : fs::directory_iterator(COVERIT_FUZZ_SEEDS_DIR))
    if (e.is_directory()) replay(e.path(), e.path().filename().string());
}

// A valid input and a refused one (the parser's UserError) both end cleanly.
TEST(FuzzRegression, EntryPointsTakeValidAndRefusedInput) {
  const auto* project = coverit::fuzz::find_target("project");
  ASSERT_NE(project, nullptr);
  EXPECT_NO_THROW(project->run("{\"mesh\": {\"file\": \"a.stl\"}}"));
  EXPECT_NO_THROW(project->run("not json"));  // a UserError: the typed refusal
  const auto* obj = coverit::fuzz::find_target("obj");
  ASSERT_NE(obj, nullptr);
  EXPECT_NO_THROW(obj->run("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
  EXPECT_NO_THROW(obj->run("f 1 2 3\n"));  // index out of range: refused with a UserError
}

TEST(FuzzRegression, ApiAnswersEveryRoute) {
  const std::string token(coverit::fuzz::kApiToken);
  coverit::fuzz::ApiHarness api;
  const std::string health = api.exchange("GET /api/v1/health HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_NE(health.find("HTTP/1.1 200"), std::string::npos) << health;
  EXPECT_NE(api.exchange("GET /api/v1/jobs HTTP/1.1\r\nHost: x\r\n\r\n").find("HTTP/1.1 401"), std::string::npos);
  EXPECT_NE(api.exchange("GET /api/v1/jobs HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + token + "\r\n\r\n").find("HTTP/1.1 200"),
            std::string::npos);
  const std::string body = R"({"kind":"cut","device":"cutter","file":{"name":"a.svg","content":"<svg/>"}})";
  const std::string answer = api.exchange("POST /api/v1/jobs HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + token +
                                          "\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
                                          "\r\n\r\n" + body);
  EXPECT_NE(answer.find("HTTP/1.1 201"), std::string::npos) << answer;
}
