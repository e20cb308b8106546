#pragma once
// Test-only helper: the InitContext pieces (arena, events, telemetry, clock) to initialise a
// component outside a Topology. Not part of any flight library.
#include <cstddef>

#include "components/framework/Component.hpp"
#include "platform/os/Clock.hpp"

namespace slipnav::testing_support {

struct InitHarness {
  explicit InitHarness(std::size_t arena_bytes) { ok = arena.reserve(arena_bytes); }
  Status init(Component& c) {
    InitContext ctx;
    ctx.arena = &arena;
    ctx.events = &events;
    ctx.telemetry = &telemetry;
    ctx.clock = &clock;
    ctx.component_id = next_id++;
    return c.init(ctx);
  }
  void seal() { arena.seal(); }
  InitArena arena;
  EventLog events;
  TelemetryTable telemetry;
  SimClock clock{0};
  std::uint16_t next_id = 1;
  bool ok = false;
};

}  // namespace slipnav::testing_support
