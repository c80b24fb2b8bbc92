#include "devices/device_library.hpp"

namespace coverit::devices {

std::string library_description() { return std::string("coverit_devices ") + COVERIT_VERSION; }

}  // namespace coverit::devices
