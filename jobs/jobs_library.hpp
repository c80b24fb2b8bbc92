#pragma once
// coverit_jobs: the job controller (the durable queue and the API land with the daemon
// issue).
#include <string>

namespace coverit::jobs {

/// "coverit_jobs VERSION".
std::string library_description();

}  // namespace coverit::jobs
