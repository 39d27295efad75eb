#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <malloc.h>

#include <cstdio>
#include <exception>
#include <map>

#include "commands.h"

#ifndef DEFECTMAP_VERSION
#define DEFECTMAP_VERSION "unknown"
#endif

int main(int argc, char** argv) {
  // Frames come and go as buffers of tens of MB each. glibc would hand every one back to the kernel when it is
  // freed and fault it in page by page when the next frame needs it (a third of the frames stage's time on a
  // virtual machine); keep freed memory for reuse instead. Peak memory is unchanged: it is bounded by what a
  // batch of frames holds at once.
  mallopt(M_MMAP_THRESHOLD, 512 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  auto logger = spdlog::stderr_color_mt("defectmap");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");

  CLI::App app{"defectmap: quantitative inspection of concrete surfaces from multi-view RGB-D sequences"};
  app.set_version_flag("--version", std::string("defectmap ") + DEFECTMAP_VERSION);
  app.require_subcommand(1);
  bool verbose = false, quiet = false;
  app.add_flag("-v,--verbose", verbose, "log debug messages");
  app.add_flag("-q,--quiet", quiet, "log warnings and errors only");

  std::map<const CLI::App*, dm::cli::Handler> handlers;
  auto reg = [&](dm::cli::Handler h) { handlers[app.get_subcommands({}).back()] = std::move(h); };
  reg(dm::cli::addInfo(app));
  reg(dm::cli::addSelftest(app));
  reg(dm::cli::addSynth(app));
  reg(dm::cli::addRun(app));
  reg(dm::cli::addDemo(app));
  reg(dm::cli::addEval(app));
  reg(dm::cli::addTiles(app));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  spdlog::set_level(verbose ? spdlog::level::debug : quiet ? spdlog::level::warn : spdlog::level::info);
  try {
    for (const auto* sub : app.get_subcommands()) return handlers.at(sub)();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "defectmap: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
