#include "simulators/simulator_library.hpp"

namespace coverit::simulators {

std::string library_description() { return std::string("coverit_simulators ") + COVERIT_VERSION; }

}  // namespace coverit::simulators
