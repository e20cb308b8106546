// slipnav-flight: the rover's program. `slipnav-flight --config /etc/slipnav/rover.yaml [--check]`
// (options: declare_run in RunCommand.cpp, the same as `slipnav run`). It links platform/,
// components/ and the run-mode setup (sim_io/run, sim_io/config, sim_io/flight_setup, the ground
// writers that log the run, the command-line layer); no simulator, replay, training or plotting
// code: the test flight.binary_symbols checks its symbols with nm.
#include "sim_io/app/Cli.hpp"
#include "sim_io/app/Commands.hpp"

int main(int argc, char** argv) {
  slipnav::app::ProgramSpec program;
  program.name = "slipnav-flight";
  program.description = "slipnav-flight: the rover's flight program (run mode; docs/deploy.md)";
  program.declare = slipnav::app::declare_run;
  return slipnav::app::run_program(program, argc, argv);
}
