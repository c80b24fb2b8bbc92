#pragma once
// coverit_devices: what the library is built from (drivers, transports and codecs land
// with the cutter and printer issues).
#include <string>

namespace coverit::devices {

/// "coverit_devices VERSION".
std::string library_description();

}  // namespace coverit::devices
