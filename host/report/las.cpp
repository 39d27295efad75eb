#include "las.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <ctime>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/version.h"
#include "io/atomic_write.h"

namespace dm::report {

namespace {

// Little-endian fields appended to a byte buffer (LAS is little-endian; so is every machine we build for, but
// the bytes are written one by one so the file does not depend on it).
struct Bytes {
  std::string b;
  template <class T>
  void put(T v) {
    unsigned char raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));
    if constexpr (std::endian::native == std::endian::big) std::reverse(raw, raw + sizeof(T));
    b.append(reinterpret_cast<const char*>(raw), sizeof(T));
  }
  void text(const std::string& s, std::size_t n) {  // fixed-width, NUL-padded
    std::string f = s.substr(0, n);
    f.resize(n, '\0');
    b += f;
  }
};

constexpr double kScale = 1e-4;  // metres per unit: 0.1 mm

}  // namespace

void writeLas(const std::filesystem::path& path, const LabelledCloud& c) {
  const std::size_t n = c.points.size();
  if (c.rgb.size() != n || c.cls.size() != n || c.instance.size() != n)
    throw std::invalid_argument(path.string() + ": the cloud's fields differ in length");
  std::array<double, 3> lo{0, 0, 0}, hi{0, 0, 0};
  if (n) {
    lo = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
    hi = {std::numeric_limits<double>::lowest(), std::numeric_limits<double>::lowest(), std::numeric_limits<double>::lowest()};
  }
  for (const auto& p : c.points)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k] / 1000.0), hi[k] = std::max(hi[k], p[k] / 1000.0);
  // Offsets at the minimum (whole metres): every coordinate then fits an int32 at 0.1 mm up to 214 km.
  std::array<double, 3> offset{};
  for (int k = 0; k < 3; ++k) {
    offset[k] = std::floor(lo[k]);
    if ((hi[k] - offset[k]) / kScale > 2.1e9) throw std::runtime_error(path.string() + ": the cloud spans more than 200 km");
  }
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);

  Bytes h;
  h.text("LASF", 4);
  h.put<std::uint16_t>(0);  // file source ID
  h.put<std::uint16_t>(0);  // global encoding
  h.text("", 16);           // project ID (GUID)
  h.put<std::uint8_t>(1);
  h.put<std::uint8_t>(2);
  h.text("defectmap", 32);                      // system identifier
  h.text("defectmap " + projectVersion(), 32);  // generating software
  h.put<std::uint16_t>(static_cast<std::uint16_t>(utc.tm_yday + 1));
  h.put<std::uint16_t>(static_cast<std::uint16_t>(utc.tm_year + 1900));
  h.put<std::uint16_t>(227);  // header size
  h.put<std::uint32_t>(227);  // offset to point data (no VLRs)
  h.put<std::uint32_t>(0);    // number of VLRs
  h.put<std::uint8_t>(2);     // point data record format
  h.put<std::uint16_t>(26);   // point data record length
  if (n > 0xffffffffull) throw std::runtime_error(path.string() + ": more than 2^32 points for LAS 1.2");
  h.put<std::uint32_t>(static_cast<std::uint32_t>(n));
  h.put<std::uint32_t>(static_cast<std::uint32_t>(n));  // points by return: all are first returns
  for (int i = 1; i < 5; ++i) h.put<std::uint32_t>(0);
  for (int k = 0; k < 3; ++k) h.put<double>(kScale);
  for (int k = 0; k < 3; ++k) h.put<double>(offset[k]);
  for (int k = 0; k < 3; ++k) h.put<double>(hi[k]), h.put<double>(lo[k]);
  if (h.b.size() != 227) throw std::logic_error("LAS header is " + std::to_string(h.b.size()) + " bytes");

  io::writeAtomic(path, [&](std::ostream& out) {
    out.write(h.b.data(), static_cast<std::streamsize>(h.b.size()));
    Bytes r;
    r.b.reserve(26 * 4096);
    for (std::size_t i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k)
        r.put<std::int32_t>(static_cast<std::int32_t>(std::lround((c.points[i][k] / 1000.0 - offset[k]) / kScale)));
      r.put<std::uint16_t>(0);    // intensity
      r.put<std::uint8_t>(0x09);  // return 1 of 1
      const bool defect = c.cls[i] >= 0 && c.instance[i] >= 0;
      r.put<std::uint8_t>(static_cast<std::uint8_t>(defect ? kLasDefectClassBase + c.cls[i] : kLasUnclassified));
      r.put<std::int8_t>(0);  // scan angle rank
      r.put<std::uint8_t>(static_cast<std::uint8_t>(defect ? c.cls[i] + 1 : 0));
      r.put<std::uint16_t>(static_cast<std::uint16_t>(defect ? std::min(c.instance[i] + 1, 65535) : 0));
      for (int k = 0; k < 3; ++k) r.put<std::uint16_t>(static_cast<std::uint16_t>(c.rgb[i][k] * 257));
      if (r.b.size() >= 26 * 4096 || i + 1 == n) {
        out.write(r.b.data(), static_cast<std::streamsize>(r.b.size()));
        r.b.clear();
      }
    }
  });
}

}  // namespace dm::report
