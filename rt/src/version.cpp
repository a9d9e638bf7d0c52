#include "carenav/rt/version.hpp"

#ifndef CARENAV_VERSION
#error "CARENAV_VERSION must be defined by the build"
#endif

namespace carenav::rt {

std::string_view version() { return CARENAV_VERSION; }

}  // namespace carenav::rt
