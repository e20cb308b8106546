// Names of the camera link states, in every build: run mode reports them even where the Aravis
// source is not built (cross builds without Aravis in the sysroot).
#include "platform/camera/StereoCameraStatus.hpp"

namespace slipnav::camera {

const char* to_string(LinkState s) {
  switch (s) {
    case LinkState::Searching:
      return "searching";
    case LinkState::Streaming:
      return "streaming";
    case LinkState::Lost:
      return "lost";
  }
  return "?";
}

}  // namespace slipnav::camera
