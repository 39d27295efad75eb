// The defectmap subcommands. Each registers itself on the CLI11 app and returns its handler; main() runs the
// chosen one and turns any exception into one line on stderr and exit code 1.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>

namespace dm::cli {

using Handler = std::function<int()>;

Handler addInfo(CLI::App& app);
Handler addSelftest(CLI::App& app);
Handler addSynth(CLI::App& app);
Handler addRun(CLI::App& app);
Handler addDemo(CLI::App& app);
Handler addEval(CLI::App& app);
Handler addTiles(CLI::App& app);

}  // namespace dm::cli
