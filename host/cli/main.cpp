#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <malloc.h>

#include <cstdio>
#include <exception>
#include <map>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "core/backend.h"
#include "core/version.h"
#include "run/progress.h"

namespace dm::cli {

CLI::Option* addDeviceOption(CLI::App* cmd, std::string& spec) {
  return cmd
      ->add_option("--device", spec,
                   "auto, gpu, lavapipe, ref (the reference kernels, no Vulkan) or a device index "
                   "(default: $DEFECTMAP_DEVICE, else auto)")
      ->check(CLI::Validator(
          [](std::string& s) {
            return Backend::validSpec(s) ? std::string() : "expected auto, gpu, lavapipe, ref or a device index";
          },
          "DEVICE"));
}

std::FILE* humanOut() { return run::progressMode() == run::ProgressMode::Json ? stderr : stdout; }

}  // namespace dm::cli

namespace {

constexpr const char* kExitCodes =
    "Exit codes: 0 success, 1 the command failed while running (bad input data, a device error, ...; one line\n"
    "on stderr says what), 2 the command line is wrong (an unknown option, a missing argument, a bad value).";

}  // namespace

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

  CLI::App app{"defectmap: quantitative inspection of concrete surfaces from multi-view RGB-D sequences", "defectmap"};
  app.set_version_flag("--version", std::string("defectmap ") + dm::fullVersion());
  app.require_subcommand(1);
  app.fallthrough();  // the global options below are taken after the subcommand too (inherited by each one)
  app.footer(kExitCodes);
  bool verbose = false, quiet = false;
  std::string progress = "bar";
  app.add_flag("-v,--verbose", verbose, "log debug messages (terminal and run.log)");
  app.add_flag("-q,--quiet", quiet, "the terminal shows warnings and errors only (run.log keeps everything)");
  app.add_option("--progress", progress,
                 "bar (a bar on a terminal, a line per quarter otherwise), json (one JSON object per line on stdout, "
                 "for wrappers: README 'Progress for wrappers') or none")
      ->check(CLI::IsMember({"bar", "json", "none"}));

  std::map<const CLI::App*, dm::cli::Handler> handlers;
  auto reg = [&](dm::cli::Handler h) { handlers[app.get_subcommands({}).back()] = std::move(h); };
  reg(dm::cli::addInfo(app));
  reg(dm::cli::addSelftest(app));
  reg(dm::cli::addSynth(app));
  reg(dm::cli::addRun(app));
  reg(dm::cli::addDemo(app));
  reg(dm::cli::addEval(app));
  reg(dm::cli::addTiles(app));
  auto* help = app.add_subcommand("help", "Print this help, or a command's (defectmap help run)");
  auto helpTopic = std::make_shared<std::string>();
  help->add_option("COMMAND", *helpTopic, "the command to explain");
  handlers[help] = [&app, helpTopic] {
    const CLI::App* topic = &app;
    if (!helpTopic->empty()) {
      try {
        topic = app.get_subcommand(*helpTopic);
      } catch (const CLI::OptionNotFound&) {
        throw dm::cli::UsageError("help: no command '" + *helpTopic + "'");
      }
    }
    std::fputs(topic->help().c_str(), stdout);
    return 0;
  };

  if (argc < 2) {  // bare `defectmap`: what it can do, and a usage error
    std::fputs(app.help().c_str(), stderr);
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints the help, the version, or the error with a pointer to --help
    return rc == 0 ? 0 : 2;
  }
  // The terminal shows what -q / -v ask for; run.log (a file sink added by `run`) keeps info, or debug with -v.
  spdlog::set_level(verbose ? spdlog::level::debug : spdlog::level::info);
  logger->sinks().front()->set_level(verbose ? spdlog::level::debug : quiet ? spdlog::level::warn : spdlog::level::info);
  using dm::run::ProgressMode;
  const ProgressMode mode =
      progress == "json" ? ProgressMode::Json : (progress == "none" || quiet) ? ProgressMode::Quiet : ProgressMode::Terminal;
  dm::run::setProgressMode(mode);
  try {
    for (const auto* sub : app.get_subcommands()) return handlers.at(sub)();
  } catch (const dm::cli::UsageError& e) {
    std::fprintf(stderr, "defectmap: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "defectmap: error: %s\n", e.what());
    dm::run::progressEvent({{"event", "result"}, {"status", "failed"}, {"error", e.what()}});
    return 1;
  }
  return 0;
}
