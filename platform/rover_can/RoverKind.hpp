#pragma once
// The rover's drive layout, as the CAN interface knows it: which wheel-encoder nodes exist and how
// their frames are laid out (docs/can/interface.md). RoverModel (components/interfaces) uses it as
// its Kind, so configuration and codecs name the same enumeration.
#include <cstdint>

namespace slipnav {

enum class RoverKind : std::uint8_t { DifferentialDrive = 0, RockerBogie6 = 1 };

}  // namespace slipnav
