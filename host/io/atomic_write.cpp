#include "atomic_write.h"

#include <unistd.h>

#include <atomic>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace dm::io {

namespace fs = std::filesystem;

fs::path temporarySibling(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  std::string name(1, '.');
  name.append(path.filename().string()).append(".tmp").append(std::to_string(::getpid()));
  name.append(1, '-').append(std::to_string(counter++));
  return path.parent_path() / name;
}

void commitAtomic(const fs::path& temporary, const fs::path& path) {
  std::error_code ec;
  fs::rename(temporary, path, ec);
  if (ec) {
    fs::remove(temporary, ec);
    throw std::runtime_error("cannot write " + path.string() + ": rename failed");
  }
}

void writeAtomic(const fs::path& path, const std::function<void(std::ostream&)>& fill) {
  const fs::path tmp = temporarySibling(path);
  try {
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) throw std::runtime_error("cannot write " + path.string() + ": cannot create a file in its folder");
      fill(out);
      out.flush();
      if (!out) throw std::runtime_error("cannot write " + path.string() + ": write failed (disk full?)");
    }
    commitAtomic(tmp, path);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

void writeAtomic(const fs::path& path, const std::string& content) {
  writeAtomic(path, [&](std::ostream& out) { out.write(content.data(), static_cast<std::streamsize>(content.size())); });
}

}  // namespace dm::io
