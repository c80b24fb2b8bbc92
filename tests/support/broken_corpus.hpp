#pragma once
// The corpus of broken mesh files, made in code: each case is a file name, its bytes,
// and a word the error message must contain. Used by the CLI test and by
// bench/broken_corpus (which times `coverit info` on each, also under ASan).
#include <string>
#include <vector>

namespace coverit::test {

struct BrokenCase {
  std::string file;   ///< file name (its extension picks the reader)
  std::string bytes;  ///< contents
  std::string fault;  ///< lower-case word the message must contain
};

std::vector<BrokenCase> broken_corpus();

}  // namespace coverit::test
