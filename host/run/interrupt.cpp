#include "interrupt.h"

#include <csignal>
#include <stdexcept>
#include <string>

namespace dm::run {

namespace {

volatile std::sig_atomic_t gSignal = 0;

extern "C" void onSignal(int sig) {
  gSignal = sig;
  std::signal(sig, SIG_DFL);  // a second one ends the process
}

}  // namespace

void installInterruptHandlers() {
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
}

void throwIfInterrupted() {
  const int sig = gSignal;
  if (sig == 0) return;
  throw std::runtime_error(std::string("interrupted by ") + (sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal") +
                           " (the run stopped between two steps; run again, with --resume to reuse the finished stages)");
}

void simulateInterrupt(int signal) { gSignal = signal; }

}  // namespace dm::run
