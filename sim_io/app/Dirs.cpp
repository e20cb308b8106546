#include "sim_io/app/Dirs.hpp"

#include <sys/stat.h>

#include <cerrno>

namespace slipnav::app {

bool make_dirs(const std::string& path) {
  if (path.empty()) return false;
  std::string partial;
  for (std::size_t i = 0; i <= path.size(); ++i) {
    if (i == path.size() || path[i] == '/') {
      if (!partial.empty() && mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST) return false;
    }
    if (i < path.size()) partial += path[i];
  }
  return true;
}

}  // namespace slipnav::app
