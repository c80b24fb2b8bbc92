#pragma once
// Helpers shared by the tests: where the fetched meshes are, temporary folders, small
// meshes built in code, running the CLI.
#include <filesystem>
#include <string>

#include "core/mesh/mesh.hpp"

namespace coverit::test {

/// The fetched data folder (scripts/setup.sh); tests that need it fail loudly when a
/// file is missing instead of skipping.
std::filesystem::path data_dir();
/// data_dir()/meshes/REL, checked to exist (the test fails with a clear message if not).
std::filesystem::path mesh_path(const std::string& rel);
/// build/bin
std::filesystem::path bin_dir();
/// A fresh empty folder under the system temp dir, unique to this test.
std::filesystem::path temp_dir();

/// Unit cube [0,1]³, 8 vertices, 12 outward triangles.
Mesh unit_cube();
/// Regular tetrahedron-like simplex (0,0,0),(1,0,0),(0,1,0),(0,0,1), outward.
Mesh tetrahedron();

struct RunResult {
  int exit_code = -1;
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};
/// Runs a program of build/bin with arguments (shell-quoted here), captures output.
RunResult run_bin(const std::string& program, const std::string& args);

/// The output folder of one slow CLI run shared by the test processes of one suite
/// (gtest_discover_tests runs each test in a process of its own): the first process to
/// ask runs `args` of build/bin/`program` with OUT replaced by a fresh folder, under a
/// file lock; the others wait for it and reuse the folder and its result. The folder is
/// keyed by `key` and the program's size and mtime, so a rebuilt binary runs again.
struct SharedRun {
  std::filesystem::path dir;  ///< the run's output folder
  RunResult result;           ///< the run's exit code and output
};
SharedRun shared_run(const std::string& key, const std::string& program, const std::string& args_with_OUT);

}  // namespace coverit::test
