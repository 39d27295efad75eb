// Files written so that a crash never leaves a half-written result that looks whole: the content goes to a
// temporary name beside the target (same folder, so the rename is atomic) and is renamed when complete.
#pragma once
#include <filesystem>
#include <functional>
#include <ostream>
#include <string>

namespace dm::io {

// Writes `fill`'s output to `path` atomically; throws std::runtime_error naming the path on any failure and
// removes the temporary file.
void writeAtomic(const std::filesystem::path& path, const std::function<void(std::ostream&)>& fill);
void writeAtomic(const std::filesystem::path& path, const std::string& content);
// A temporary sibling name for tools that write files themselves (cv::imwrite): write there, then
// commitAtomic renames it.
std::filesystem::path temporarySibling(const std::filesystem::path& path);
void commitAtomic(const std::filesystem::path& temporary, const std::filesystem::path& path);

}  // namespace dm::io
