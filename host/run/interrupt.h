// SIGINT and SIGTERM during a run. The first asks the run to stop: it stops at the next stage boundary or
// between two output files, never inside a write, and fails with "interrupted by SIGINT" (run.json says
// failed, no final output is left without it). A second signal ends the process at once (the default
// action); the next run in the folder removes what that leaves (startRun).
#pragma once

namespace dm::run {

// Installs the handlers (idempotent); the run command calls it.
void installInterruptHandlers();
// Throws std::runtime_error naming the signal when one has arrived.
void throwIfInterrupted();
// For tests: as if `signal` had arrived (0 clears it).
void simulateInterrupt(int signal);

}  // namespace dm::run
