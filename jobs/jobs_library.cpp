#include "jobs/jobs_library.hpp"

namespace coverit::jobs {

std::string library_description() { return std::string("coverit_jobs ") + COVERIT_VERSION; }

}  // namespace coverit::jobs
