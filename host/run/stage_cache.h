// Stage results in the run folder's stages/ (DESIGN.md: resume): binary blobs of plain arrays behind a header
// that holds the key of the inputs and options they were computed from. A blob whose key differs, or that is
// truncated, is not used.
#pragma once
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace dm::run {

class BlobWriter {
 public:
  template <class T>
  void put(const std::vector<T>& v) {
    const std::uint64_t n = v.size();
    append(&n, sizeof n);
    append(v.data(), n * sizeof(T));
  }
  void write(const std::filesystem::path& path, const std::string& key) const;

 private:
  void append(const void* p, std::size_t n) {
    const auto* c = static_cast<const char*>(p);
    data_.insert(data_.end(), c, c + n);
  }
  std::vector<char> data_;
};

class BlobReader {
 public:
  // nullopt when missing, of another key, or damaged.
  static std::optional<BlobReader> open(const std::filesystem::path& path, const std::string& key);
  template <class T>
  bool get(std::vector<T>& v) {
    std::uint64_t n = 0;
    if (data_.size() - pos_ < sizeof n) return false;
    std::memcpy(&n, data_.data() + pos_, sizeof n);
    pos_ += sizeof n;
    if (n > (data_.size() - pos_) / sizeof(T)) return false;
    v.resize(n);
    std::memcpy(static_cast<void*>(v.data()), data_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return true;
  }

 private:
  std::vector<char> data_;
  std::size_t pos_ = 0;
};

// XXH3-64 of a text, as 16 hex digits: the key of a stage result is the hash of a text that names everything
// it was computed from (the content hashes of the files read, the options used, the earlier stages' keys).
std::string hashKey(const std::string& text);
// XXH3-64 of a file's bytes, as 16 hex digits; throws std::runtime_error naming the file when it cannot be read.
std::string hashFile(const std::filesystem::path& file);
std::string hashBytes(const void* data, std::size_t bytes);

}  // namespace dm::run
