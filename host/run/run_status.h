// A run folder's state, kept in its run.json from the first step: "running" while a run works in it,
// "complete" with the full record when it ends, "failed" with the error. A folder is a run folder only by its
// own run.json; a new run removes the earlier run's final outputs before it starts, so a failed re-run never
// leaves them looking current.
#pragma once
#include <filesystem>
#include <string>

namespace dm::run {

// The final outputs a run writes into its folder (stages/ and run.log are kept: --resume and the log).
extern const char* const kRunOutputs[];

// Whether `out` may be written: absent, empty, or holding a defectmap run.json. Throws naming the folder.
void checkRunFolder(const std::filesystem::path& out);

// Creates `out` if needed, removes an earlier run's outputs and writes run.json {"status": "running"}.
void startRun(const std::filesystem::path& out);

// Marks the run in `out` failed with `error` when it was left running, and removes the final outputs it had
// written (best effort: never throws).
void failRun(const std::filesystem::path& out, const std::string& error) noexcept;

std::string isoNowUtc();

}  // namespace dm::run
