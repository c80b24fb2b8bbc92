#pragma once
// coverit_simulators: virtual devices (they land with the cutter and printer issues).
#include <string>

namespace coverit::simulators {

/// "coverit_simulators VERSION".
std::string library_description();

}  // namespace coverit::simulators
