#include "stage_cache.h"

#include <fstream>
#include <iterator>
#include <xxhash.h>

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

std::string hashBytes(const void* data, std::size_t bytes) {
  char b[20];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(XXH3_64bits(data, bytes)));
  return b;
}

std::string hashKey(const std::string& text) { return hashBytes(text.data(), text.size()); }

std::string hashFile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot be opened");
  XXH3_state_t* state = XXH3_createState();
  XXH3_64bits_reset(state);
  std::vector<char> buf(1 << 20);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    XXH3_64bits_update(state, buf.data(), static_cast<std::size_t>(in.gcount()));
  }
  const bool failed = in.bad();
  const auto h = XXH3_64bits_digest(state);
  XXH3_freeState(state);
  if (failed) throw std::runtime_error(file.string() + ": read error");
  char b[20];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

}  // namespace dm::run
