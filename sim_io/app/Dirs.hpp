#pragma once
// Directory helpers of the ground tools.
#include <string>

namespace slipnav::app {

// mkdir -p. Returns false on failure (errno set).
bool make_dirs(const std::string& path);

}  // namespace slipnav::app
