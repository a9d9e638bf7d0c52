#pragma once
#include <string_view>

namespace carenav::rt {

/// Semantic version of this build, from the CMake project version.
std::string_view version();

}  // namespace carenav::rt
