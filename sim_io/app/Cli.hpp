#pragma once
// One command-line parser for every slipnav program: CLI11 (Debian libcli11-dev, header-only).
//
// Adding a subcommand: write a function that declares its options on the CLI::App it is handed and
// returns the job to run once the WHOLE command line has parsed. Options bind to an options object
// the job owns (a shared_ptr captured by the returned lambda); the job never sees argv.
//
//   Job declare_simulate(CLI::App& cmd) {
//     auto c = std::make_shared<sim::SimConfig>();
//     cmd.add_option("--out", c->out_dir, "stream directory to write")->required();
//     cmd.add_option("--scenario", c->scenario, "terrain")->check(one_of(sim::scenario_list()));
//     cmd.add_option("--width", c->rig.width, "image width, px")->check(CLI::Range(16, 4096));
//     cmd.add_flag("--no-images", c->no_images, "kinematics, CAN and truth only");
//     return [c] { return simulate_job(*c); };
//   }
//
// then list it once in kCommands (sim_io/app/main.cpp) with its one-line help. A program with no
// subcommands (slipnav-flight) is one such declaration:
//   int main(int argc, char** argv) { return app::run_command("slipnav-flight", app::declare_run, argc, argv); } The default of every
// option is the value of the bound variable when declared: --help prints it. Checks that involve
// several options go in the job, which refuses with kExitUsage BEFORE it writes anything.
//
// Common to every program (run_program): --help on every level (every option with its default),
// --version (build_version()), exit status kExitUsage with the option named and the subcommand's
// usage for an unknown option, a missing value, a wrong type or an out-of-range value; the hidden
// `--list-commands` (tests/cli) and `--completion bash` (the bash completion the .deb installs).
// An exception escaping a job is caught here: kExitFailed with its message.
#include <CLI/CLI.hpp>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace slipnav::app {

// Exit status of every slipnav program (README "Exit status").
constexpr int kExitOk = 0;      // the job was done
constexpr int kExitFailed = 1;  // the job failed; stderr says why
constexpr int kExitUsage = 2;   // bad usage or refused configuration; nothing was written

using Job = std::function<int()>;
using DeclareFn = Job (*)(CLI::App& cmd);

struct CommandSpec {
  const char* name;
  DeclareFn declare;
  const char* help;  // one line, shown by `PROGRAM --help`
};

struct ProgramSpec {
  const char* name;         // argv[0] as users type it
  const char* description;  // first line of --help
  const CommandSpec* commands = nullptr;  // subcommands (slipnav) ...
  std::size_t command_count = 0;
  DeclareFn declare = nullptr;  // ... or options on the program itself (slipnav-flight)
};

// Parses argv against the declarations and runs the chosen job. Returns the exit status.
int run_program(const ProgramSpec& program, int argc, char** argv);

// A choice validator whose choices also reach --help and the bash completion.
CLI::Validator one_of(const std::vector<std::string>& choices);
// A number strictly between lo and hi (CLI::Range includes its bounds).
CLI::Validator open_interval(double lo, double hi);

// For a check a job makes across options: prints `cmd`'s usage and "PROGRAM COMMAND: error: why"
// on stderr and returns kExitUsage. Call it before anything is written.
int refuse_usage(const CLI::App& cmd, const std::string& why);

// One subcommand on its own, as a program of its own (slipnav-flight) or a test: argv[0] is its name.
int run_command(const char* name, DeclareFn declare, int argc, char** argv, const char* description = nullptr);

}  // namespace slipnav::app
