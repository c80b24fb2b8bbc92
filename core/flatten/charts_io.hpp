#pragma once
// The charts file of `coverit flatten --charts FILE`: one chart id per mesh face, in face
// order. Either text (integers separated by whitespace or newlines, `#` starts a comment
// running to the line end) or JSON (an array of integers, or an object whose
// "face_chart" member is one). The format is recognised by the first non-blank byte.
#include <string>
#include <string_view>
#include <vector>

namespace coverit {

/// Parses a charts file's bytes; `name` is used in UserError messages (with the line for
/// text files). Does not check the count against a mesh: check_charts() does.
std::vector<int> read_chart_ids(std::string_view bytes, const std::string& name);
/// The text form: one id per line.
std::string write_chart_ids(const std::vector<int>& ids);

}  // namespace coverit
