#include "sim_io/flight_setup/FlightSetup.hpp"

#include <cstring>

namespace slipnav::setup {

bool load_terrain_classifier(const std::string& path, InitArena& arena, terrain::TerrainClassifier& classifier,
                             std::string& why) {
  const terrain::TerrainCapacities caps;
  if (!arena.reserve(terrain::TerrainClassifier::arena_bytes_max(caps, true))) {
    why = "cannot reserve the terrain classifier arena";
    return false;
  }
  char reason[256] = {};
  if (classifier.init_from_file(arena, caps, path.c_str(), reason, sizeof(reason)) != Status::Ok) {
    why = path + ": " + reason;
    return false;
  }
  arena.seal();
  return true;
}

void configure_flight(FlightConfig& fc, const RoverModel& rover, const stream::StereoCalibration& cal,
                      std::int32_t channels, const terrain::TerrainClassifier& classifier,
                      StereoCalibration& rectify_storage) {
  fc.rover = rover;
  fc.estimator.rover = rover;
  fc.image_width = cal.width;
  fc.image_height = cal.height;
  fc.image_channels = channels;
  fc.camera.fx = cal.K1[0];
  fc.camera.fy = cal.K1[4];
  fc.camera.cx = cal.K1[2];
  fc.camera.cy = cal.K1[5];
  fc.camera.width = cal.width;
  fc.camera.height = cal.height;
  fc.baseline_m = cal.baseline_m();
  fc.rover_from_left = cal.rover_from_left;
  bool rectified = true;
  for (double d : cal.D1) rectified = rectified && d == 0.0;
  for (double d : cal.D2) rectified = rectified && d == 0.0;
  for (int i = 0; i < 9; ++i) rectified = rectified && cal.R[i] == (i % 4 == 0 ? 1.0 : 0.0);
  fc.calibration = nullptr;
  if (!rectified) {
    std::memcpy(rectify_storage.k1, cal.K1, sizeof(cal.K1));
    std::memcpy(rectify_storage.k2, cal.K2, sizeof(cal.K2));
    for (int i = 0; i < 5; ++i) {
      rectify_storage.d1[i] = cal.D1[i];
      rectify_storage.d2[i] = cal.D2[i];
    }
    std::memcpy(rectify_storage.r, cal.R, sizeof(cal.R));
    std::memcpy(rectify_storage.t, cal.T, sizeof(cal.T));
    rectify_storage.image_width = cal.width;
    rectify_storage.image_height = cal.height;
    fc.calibration = &rectify_storage;
  }
  fc.ring.max_width = fc.image_width;
  fc.ring.max_height = fc.image_height;
  fc.ring.max_channels = fc.image_channels;
  fc.index.patch_channels = static_cast<std::int32_t>(classifier.meta().features.channels);
  fc.regressor.class_count = classifier.class_count();
}

}  // namespace slipnav::setup
