#include "stage_cache.h"

#include <fstream>
#include <iterator>

#include "io/atomic_write.h"

namespace dm::run {

namespace {
const char kMagic[8] = {'d', 'm', 's', 't', 'a', 'g', 'e', '1'};
}

void BlobWriter::write(const std::filesystem::path& path, const std::string& key) const {
  io::writeAtomic(path, [&](std::ostream& out) {
    out.write(kMagic, 8);
    const std::uint64_t k = key.size(), n = data_.size();
    out.write(reinterpret_cast<const char*>(&k), 8);
    out.write(key.data(), static_cast<std::streamsize>(k));
    out.write(reinterpret_cast<const char*>(&n), 8);
    out.write(data_.data(), static_cast<std::streamsize>(n));
  });
}

std::optional<BlobReader> BlobReader::open(const std::filesystem::path& path, const std::string& key) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::vector<char> all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (all.size() < 24 || std::memcmp(all.data(), kMagic, 8) != 0) return std::nullopt;
  std::uint64_t k = 0, n = 0;
  std::memcpy(&k, all.data() + 8, 8);
  if (all.size() < 24 + k || std::string(all.data() + 16, k) != key) return std::nullopt;
  std::memcpy(&n, all.data() + 16 + k, 8);
  if (all.size() != 24 + k + n) return std::nullopt;
  BlobReader r;
  r.data_.assign(all.begin() + static_cast<long>(24 + k), all.end());
  return r;
}

std::string hashKey(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  char b[20];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

}  // namespace dm::run
