// A program without subcommands (the shape of slipnav-flight): `slipnav simulate` as its own
// program, so tests/cli checks run_command's path (--help, --version, refusals) before any such
// program exists.
#include "sim_io/app/Commands.hpp"

int main(int argc, char** argv) {
  return slipnav::app::run_command("cli_single_program", slipnav::app::declare_simulate, argc, argv,
                                   "simulate, as a program of its own");
}
