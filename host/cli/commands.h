// The defectmap subcommands. Each registers itself on the CLI11 app and returns its handler; main() runs the
// chosen one and turns any exception into one line on stderr: exit code 2 for a usage error (a malformed
// command line: CLI11's parse errors and UsageError), 1 for anything that went wrong while running.
#pragma once
#include <CLI/CLI.hpp>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>

namespace dm::cli {

using Handler = std::function<int()>;

// A command line that cannot be run as written (exit code 2).
struct UsageError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// `--device SPEC` with its check (auto, gpu, lavapipe, ref or an index); empty: $DEFECTMAP_DEVICE, else auto.
CLI::Option* addDeviceOption(CLI::App* cmd, std::string& spec);

// Where a command's human-readable lines go: stdout, or stderr under --progress json (stdout then carries
// only JSON lines).
std::FILE* humanOut();

Handler addInfo(CLI::App& app);
Handler addSelftest(CLI::App& app);
Handler addSynth(CLI::App& app);
Handler addRun(CLI::App& app);
Handler addDemo(CLI::App& app);
Handler addEval(CLI::App& app);
Handler addTiles(CLI::App& app);

}  // namespace dm::cli
