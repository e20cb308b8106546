#pragma once
// FlightSetup: what `slipnav replay` and `slipnav run` both do before the flight topology starts —
// load the terrain classifier model into its own arena, and fill a FlightConfig from a stereo
// calibration, a rover model and the image channel count. Init-time only (may allocate).
#include <cstdint>
#include <string>

#include "components/flight/FlightSystem.hpp"
#include "components/framework/InitArena.hpp"
#include "components/terrain/TerrainClassifier.hpp"
#include "sim_io/stream/StreamFormat.hpp"

namespace slipnav::setup {

// Reserves `arena` for the worst model the default capacities allow, loads `path` into `classifier`
// (version and CRC checked by the classifier) and seals the arena. On failure `why` says what.
bool load_terrain_classifier(const std::string& path, InitArena& arena, terrain::TerrainClassifier& classifier,
                             std::string& why);

// The FlightConfig for a rover of `rover` geometry seeing through `calibration` (image size from it)
// with `channels`-channel images, classified by `classifier`. When the calibration is not already
// rectified (distortion or rotation), `rectify_storage` receives the calibration the stereo
// pipeline rectifies with and fc.calibration points at it: keep it alive as long as the system.
void configure_flight(FlightConfig& fc, const RoverModel& rover, const stream::StereoCalibration& calibration,
                      std::int32_t channels, const terrain::TerrainClassifier& classifier,
                      StereoCalibration& rectify_storage);

}  // namespace slipnav::setup
