// libFuzzer target: rover.yaml (sim_io/config RoverConfig: parse, then validate).
// Properties (a violation traps): no crash, UB or unbounded loop; a refused file always names a
// reason; a parsed configuration that validates passes validation again (validation is a pure
// check) and a second parse of the same text gives the same verdict.
#include <string>

#include "sim_io/config/RoverConfig.hpp"
#include "tests/fuzz/FuzzSupport.hpp"

using namespace slipnav;
using slipnav::fuzz::check;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  config::RoverConfig cfg;
  config::ConfigError err;
  const bool parsed = config::parse_rover_config(text, "fuzz.yaml", cfg, err);
  if (!parsed) {
    check(!err.reason.empty());
  } else if (config::validate_rover_config(cfg, err)) {
    config::ConfigError again;
    check(config::validate_rover_config(cfg, again));
  } else {
    check(!err.reason.empty());
  }
  config::RoverConfig cfg2;
  config::ConfigError err2;
  check(config::parse_rover_config(text, "fuzz.yaml", cfg2, err2) == parsed);
  return 0;
}
