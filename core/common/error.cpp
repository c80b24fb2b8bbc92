#include "core/common/error.hpp"

namespace coverit {

std::string UserError::format(const std::string& file, std::size_t line, const std::string& message) {
  std::string s;
  s.reserve(file.size() + message.size() + 24);
  s.append(file);
  if (line > 0) {
    s.push_back(':');
    s.append(std::to_string(line));
  }
  s.append(": ");
  s.append(message);
  return s;
}

}  // namespace coverit
