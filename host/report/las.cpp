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

#include "core/classes.h"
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
  void zeros(std::size_t n) { b.append(n, '\0'); }
};

constexpr double kScale = 1e-4;  // metres per unit: 0.1 mm
constexpr int kDefectIdNoData = -1;

// A variable length record: its 54-byte header, then the payload.
std::string vlr(const std::string& userId, std::uint16_t recordId, const std::string& description,
                const std::string& payload) {
  if (payload.size() > 65535) throw std::logic_error("LAS VLR payload over 65535 bytes");
  Bytes v;
  v.put<std::uint16_t>(0);  // reserved
  v.text(userId, 16);
  v.put<std::uint16_t>(recordId);
  v.put<std::uint16_t>(static_cast<std::uint16_t>(payload.size()));
  v.text(description, 32);
  return v.b + payload;
}

// The extra-bytes descriptor (LASF_Spec 4) of defect_id: a signed 32-bit integer with a no-data value.
std::string defectIdDescriptor() {
  Bytes d;
  d.zeros(2);                // reserved
  d.put<std::uint8_t>(6);    // data type: long (int32)
  d.put<std::uint8_t>(0x1);  // options: no_data is valid (no min, max, scale or offset)
  d.text("defect_id", 32);
  d.zeros(4);                                 // unused
  d.put<std::int64_t>(kDefectIdNoData);       // no_data (anytype: 8 bytes, signed types as int64)
  d.zeros(16 + 8 + 16 + 8 + 16 + 8 + 16 + 8 + 16);  // deprecated, min, deprecated, max, ..., scale, ..., offset, ...
  d.text("defect id in defects.json", 32);
  if (d.b.size() != 192) throw std::logic_error("LAS extra-bytes descriptor is " + std::to_string(d.b.size()) + " bytes");
  return d.b;
}

// The classification lookup (LASF_Spec 0): 256 entries of a class number and a 15-character description.
std::string classLookup() {
  Bytes l;
  for (int code = 0; code < 256; ++code) {
    std::string name;
    if (code == kLasUnclassified) name = "unclassified";
    const int cls = code - kLasDefectClassBase;
    if (cls >= 0 && cls < kClassCount)
      name = cls == 4 ? "mat separation" : std::string(kClasses[cls].label).substr(0, 14);
    l.put<std::uint8_t>(static_cast<std::uint8_t>(code));
    l.text(name, 15);
  }
  return l.b;
}

// The coordinate system (LASF_Projection 2112, OGC WKT, NUL-terminated): a local engineering frame in metres, the
// run's world frame, which is not tied to the earth.
std::string localWkt() {
  return std::string(
             "LOCAL_CS[\"defectmap run frame\",LOCAL_DATUM[\"defectmap reconstruction\",0],UNIT[\"metre\",1],"
             "AXIS[\"X\",OTHER],AXIS[\"Y\",OTHER],AXIS[\"Z\",OTHER]]") +
         '\0';
}

// The 375-byte public header block of LAS 1.4.
std::string header(std::uint64_t n, std::uint32_t vlrCount, std::uint32_t pointOffset, const std::array<double, 3>& offset,
                   const std::array<double, 3>& lo, const std::array<double, 3>& hi) {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  Bytes h;
  h.text("LASF", 4);
  h.put<std::uint16_t>(0);       // file source ID
  h.put<std::uint16_t>(1u << 4);  // global encoding: WKT (required for formats 6-10); GPS week time (none is kept)
  h.zeros(16);                   // project ID (GUID)
  h.put<std::uint8_t>(1);
  h.put<std::uint8_t>(4);
  h.text("defectmap", 32);                      // system identifier
  h.text("defectmap " + projectVersion(), 32);  // generating software
  h.put<std::uint16_t>(static_cast<std::uint16_t>(utc.tm_yday + 1));
  h.put<std::uint16_t>(static_cast<std::uint16_t>(utc.tm_year + 1900));
  h.put<std::uint16_t>(kLasHeaderSize);
  h.put<std::uint32_t>(pointOffset);
  h.put<std::uint32_t>(vlrCount);
  h.put<std::uint8_t>(7);  // point data record format
  h.put<std::uint16_t>(kLasRecordSize);
  h.zeros(4 + 5 * 4);  // legacy point counts: zero for formats 6-10
  for (int k = 0; k < 3; ++k) h.put<double>(kScale);
  for (int k = 0; k < 3; ++k) h.put<double>(offset[k]);
  for (int k = 0; k < 3; ++k) h.put<double>(hi[k]), h.put<double>(lo[k]);
  h.put<std::uint64_t>(0);  // start of waveform data packet record: none
  h.put<std::uint64_t>(0);  // start of the first EVLR: none
  h.put<std::uint32_t>(0);  // number of EVLRs
  h.put<std::uint64_t>(n);
  h.put<std::uint64_t>(n);  // points by return: all are first returns
  h.zeros(14 * 8);
  if (h.b.size() != kLasHeaderSize) throw std::logic_error("LAS header is " + std::to_string(h.b.size()) + " bytes");
  return h.b;
}

}  // namespace

void writeLas(const std::filesystem::path& path, const LabelledCloud& c) {
  const std::size_t n = c.points.size();
  if (c.rgb.size() != n || c.cls.size() != n || c.instance.size() != n)
    throw std::invalid_argument(path.string() + ": the cloud's fields differ in length");
  std::array<double, 3> lo{0, 0, 0}, hi{0, 0, 0};
  if (n) {
    lo.fill(std::numeric_limits<double>::max());
    hi.fill(std::numeric_limits<double>::lowest());
  }
  for (const auto& p : c.points)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k] / 1000.0), hi[k] = std::max(hi[k], p[k] / 1000.0);
  // Offsets at the minimum (whole metres): every coordinate then fits an int32 at 0.1 mm up to 214 km.
  std::array<double, 3> offset{};
  for (int k = 0; k < 3; ++k) {
    offset[k] = std::floor(lo[k]);
    if ((hi[k] - offset[k]) / kScale > 2.1e9) throw std::runtime_error(path.string() + ": the cloud spans more than 200 km");
  }
  const std::string vlrs = vlr("LASF_Projection", 2112, "OGC WKT: local frame, metres", localWkt()) +
                           vlr("LASF_Spec", 0, "defectmap classes", classLookup()) +
                           vlr("LASF_Spec", 4, "defect id per point", defectIdDescriptor());
  const std::string head = header(n, 3, static_cast<std::uint32_t>(kLasHeaderSize + vlrs.size()), offset, lo, hi);

  io::writeAtomic(path, [&](std::ostream& out) {
    out.write(head.data(), static_cast<std::streamsize>(head.size()));
    out.write(vlrs.data(), static_cast<std::streamsize>(vlrs.size()));
    Bytes r;
    r.b.reserve(kLasRecordSize * 4096);
    for (std::size_t i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k)
        r.put<std::int32_t>(static_cast<std::int32_t>(std::lround((c.points[i][k] / 1000.0 - offset[k]) / kScale)));
      r.put<std::uint16_t>(0);    // intensity
      r.put<std::uint8_t>(0x11);  // return 1 of 1
      r.put<std::uint8_t>(0);     // classification flags, scanner channel, scan direction, edge of flight line
      const bool defect = c.cls[i] >= 0 && c.instance[i] >= 0;
      r.put<std::uint8_t>(static_cast<std::uint8_t>(defect ? kLasDefectClassBase + c.cls[i] : kLasUnclassified));
      r.put<std::uint8_t>(static_cast<std::uint8_t>(defect ? c.cls[i] + 1 : 0));  // user data
      r.put<std::int16_t>(0);                                                        // scan angle
      r.put<std::uint16_t>(0);                                                       // point source ID
      r.put<double>(0.0);                                                            // GPS time
      for (int k = 0; k < 3; ++k) r.put<std::uint16_t>(static_cast<std::uint16_t>(c.rgb[i][k] * 257));
      r.put<std::int32_t>(defect ? c.instance[i] : kDefectIdNoData);
      if (r.b.size() >= kLasRecordSize * 4096 || i + 1 == n) {
        out.write(r.b.data(), static_cast<std::streamsize>(r.b.size()));
        r.b.clear();
      }
    }
  });
}

}  // namespace dm::report
