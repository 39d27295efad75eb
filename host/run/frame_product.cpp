#include "frame_product.h"

#include <lz4.h>

#include <cstring>
#include <fstream>
#include <stdexcept>

#include "io/atomic_write.h"

namespace dm::run {

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'d', 'm', 'f', 'r', 'a', 'm', 'e', '1'};

struct Header {
  std::uint32_t frame, width, height, voteWidth, voteHeight, instances;
  float depthMin, depthMax;
  std::uint32_t sections;
};

struct SectionEntry {
  std::uint32_t id, elementBytes;  // elementBytes 4: shuffled into byte planes
  std::uint64_t rawBytes, packedBytes, offset;
};

// Byte planes of 4-byte elements (all first bytes, then all second bytes, ...), and back.
std::vector<char> shuffle(const char* src, std::size_t n) {
  std::vector<char> out(n);
  const std::size_t count = n / 4;
  for (std::size_t i = 0; i < count; ++i)
    for (int b = 0; b < 4; ++b) out[b * count + i] = src[4 * i + b];
  return out;
}

void unshuffle(const std::vector<char>& planes, char* dst) {
  const std::size_t count = planes.size() / 4;
  for (std::size_t i = 0; i < count; ++i)
    for (int b = 0; b < 4; ++b) dst[4 * i + b] = planes[b * count + i];
}

std::vector<char> pack(const char* data, std::size_t n, bool floats) {
  const std::vector<char> planes = floats ? shuffle(data, n) : std::vector<char>();
  const char* src = floats ? planes.data() : data;
  if (n > static_cast<std::size_t>(LZ4_MAX_INPUT_SIZE)) throw std::runtime_error("frame product: a section exceeds LZ4's 2 GB");
  std::vector<char> out(LZ4_compressBound(static_cast<int>(n)));
  const int m = LZ4_compress_default(src, out.data(), static_cast<int>(n), static_cast<int>(out.size()));
  if (m <= 0 && n > 0) throw std::runtime_error("frame product: LZ4 compression failed");
  out.resize(static_cast<std::size_t>(std::max(m, 0)));
  return out;
}

bool unpack(const std::vector<char>& packed, char* dst, std::size_t n, bool floats) {
  std::vector<char> planes(floats ? n : 0);
  char* out = floats ? planes.data() : dst;
  const int m = LZ4_decompress_safe(packed.data(), out, static_cast<int>(packed.size()), static_cast<int>(n));
  if (m < 0 || static_cast<std::size_t>(m) != n) return false;
  if (floats) unshuffle(planes, dst);
  return true;
}

struct Source {
  std::uint32_t id;
  const char* data;
  std::size_t bytes;
  bool floats;
};

std::vector<Source> sourcesOf(const FrameProduct& p) {
  std::vector<Source> s;
  auto mat = [&](std::uint32_t id, const cv::Mat& m) {
    if (m.empty()) return;
    if (!m.isContinuous()) throw std::invalid_argument("frame product: section images must be continuous");
    s.push_back({id, reinterpret_cast<const char*>(m.data), m.total() * m.elemSize(), false});
  };
  mat(kImage, p.image);
  mat(kClasses, p.classes);
  mat(kVoteClasses, p.voteClasses);
  if (!p.depth.empty()) s.push_back({kDepth, reinterpret_cast<const char*>(p.depth.data()), p.depth.size() * 4, true});
  if (!p.area.empty()) s.push_back({kArea, reinterpret_cast<const char*>(p.area.data()), p.area.size() * 4, true});
  return s;
}

template <class T>
bool readRaw(std::istream& in, T& v) {
  return static_cast<bool>(in.read(reinterpret_cast<char*>(&v), sizeof v));
}

// The section's expected size from the header, so a damaged file cannot ask for more memory than it should.
std::size_t expectedBytes(std::uint32_t id, const Header& h) {
  const std::size_t px = std::size_t(h.width) * h.height;
  switch (id) {
    case kImage: return px * 3;
    case kClasses: return px * 2;
    case kVoteClasses: return std::size_t(h.voteWidth) * h.voteHeight * 2;
    case kDepth:
    case kArea: return px * 4;
    default: return 0;
  }
}

}  // namespace

void writeProduct(const fs::path& file, const FrameProduct& p) {
  const auto sources = sourcesOf(p);
  std::vector<std::vector<char>> packed;
  for (const auto& s : sources) packed.push_back(pack(s.data, s.bytes, s.floats));
  Header h{static_cast<std::uint32_t>(p.frame),      static_cast<std::uint32_t>(p.width),
           static_cast<std::uint32_t>(p.height),     static_cast<std::uint32_t>(p.voteWidth),
           static_cast<std::uint32_t>(p.voteHeight), p.instances,
           p.depthMin,                               p.depthMax,
           static_cast<std::uint32_t>(sources.size())};
  std::uint64_t offset = 8 + 8 + p.key.size() + sizeof h + sources.size() * sizeof(SectionEntry);
  std::vector<SectionEntry> entries;
  for (std::size_t k = 0; k < sources.size(); ++k) {
    entries.push_back({sources[k].id, sources[k].floats ? 4u : 1u, sources[k].bytes, packed[k].size(), offset});
    offset += packed[k].size();
  }
  io::writeAtomic(file, [&](std::ostream& out) {
    const std::uint64_t keyLen = p.key.size();
    out.write(kMagic, 8);
    out.write(reinterpret_cast<const char*>(&keyLen), 8);
    out.write(p.key.data(), static_cast<std::streamsize>(keyLen));
    out.write(reinterpret_cast<const char*>(&h), sizeof h);
    out.write(reinterpret_cast<const char*>(entries.data()), static_cast<std::streamsize>(entries.size() * sizeof(SectionEntry)));
    for (const auto& b : packed) out.write(b.data(), static_cast<std::streamsize>(b.size()));
  });
}

std::optional<FrameProduct> readProduct(const fs::path& file, const std::string& key, unsigned sections) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  char magic[8];
  std::uint64_t keyLen = 0;
  if (!in.read(magic, 8) || std::memcmp(magic, kMagic, 8) != 0 || !readRaw(in, keyLen) || keyLen != key.size())
    return std::nullopt;
  std::string k(keyLen, '\0');
  Header h{};
  if (!in.read(k.data(), static_cast<std::streamsize>(keyLen)) || k != key || !readRaw(in, h) || h.sections > 8)
    return std::nullopt;
  constexpr std::uint64_t kMaxPixels = 1ull << 28;  // a damaged header must not ask for gigabytes
  if (std::uint64_t(h.width) * h.height > kMaxPixels || std::uint64_t(h.voteWidth) * h.voteHeight > kMaxPixels)
    return std::nullopt;
  std::vector<SectionEntry> entries(h.sections);
  if (!in.read(reinterpret_cast<char*>(entries.data()), static_cast<std::streamsize>(entries.size() * sizeof(SectionEntry))))
    return std::nullopt;
  FrameProduct p;
  p.key = key;
  p.frame = static_cast<int>(h.frame);
  p.width = static_cast<int>(h.width);
  p.height = static_cast<int>(h.height);
  p.voteWidth = static_cast<int>(h.voteWidth);
  p.voteHeight = static_cast<int>(h.voteHeight);
  p.instances = h.instances;
  p.depthMin = h.depthMin;
  p.depthMax = h.depthMax;
  unsigned found = 0;
  for (const auto& e : entries) {
    if (!(sections & e.id)) continue;
    if (e.rawBytes != expectedBytes(e.id, h) || e.packedBytes > static_cast<std::uint64_t>(LZ4_compressBound(static_cast<int>(e.rawBytes))))
      return std::nullopt;
    std::vector<char> packed(e.packedBytes);
    in.seekg(static_cast<std::streamoff>(e.offset));
    if (!in.read(packed.data(), static_cast<std::streamsize>(packed.size()))) return std::nullopt;
    char* dst = nullptr;
    switch (e.id) {
      case kImage: p.image.create(p.height, p.width, CV_8UC3), dst = reinterpret_cast<char*>(p.image.data); break;
      case kClasses: p.classes.create(p.height, p.width, CV_16U), dst = reinterpret_cast<char*>(p.classes.data); break;
      case kVoteClasses:
        p.voteClasses.create(p.voteHeight, p.voteWidth, CV_16U), dst = reinterpret_cast<char*>(p.voteClasses.data);
        break;
      case kDepth: p.depth.resize(e.rawBytes / 4), dst = reinterpret_cast<char*>(p.depth.data()); break;
      case kArea: p.area.resize(e.rawBytes / 4), dst = reinterpret_cast<char*>(p.area.data()); break;
      default: return std::nullopt;
    }
    if (!unpack(packed, dst, e.rawBytes, e.elementBytes == 4)) return std::nullopt;
    found |= e.id;
  }
  // Every section asked for must be there, except the vote raster, which is absent when its scale is 1.
  if ((sections & ~found & ~unsigned(kVoteClasses)) != 0) return std::nullopt;
  return p;
}

}  // namespace dm::run
