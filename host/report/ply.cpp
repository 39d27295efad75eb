#include "ply.h"

#include <charconv>
#include <cstring>
#include <fstream>
#include <sstream>

#include "io/atomic_write.h"
#include "io/format_error.h"

namespace dm::report {

namespace {
const char* kHeaderProps =
    "property float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
    "property uchar blue\nproperty int class\nproperty int instance\nend_header\n";
constexpr std::size_t kRecord = 3 * 4 + 3 + 4 + 4;
}  // namespace

void writePly(const std::filesystem::path& path, const LabelledCloud& c) {
  io::writeAtomic(path, [&](std::ostream& out) {
    out << "ply\nformat binary_little_endian 1.0\ncomment defectmap points (mm); class -1 = no defect\nelement vertex "
        << c.points.size() << "\n"
        << kHeaderProps;
    std::vector<char> buf(kRecord * c.points.size());
    char* p = buf.data();
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      std::memcpy(p, c.points[i].data(), 12);
      std::memcpy(p + 12, c.rgb[i].data(), 3);
      std::memcpy(p + 15, &c.cls[i], 4);
      std::memcpy(p + 19, &c.instance[i], 4);
      p += kRecord;
    }
    out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  });
}

LabelledCloud readPly(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw io::FormatError(path.string() + ": cannot be opened");
  std::string line, header;
  std::size_t count = 0;
  bool sawCount = false;
  while (std::getline(in, line)) {
    if (line.rfind("element vertex ", 0) == 0) {
      const std::string n = line.substr(15);
      const auto [end, ec] = std::from_chars(n.data(), n.data() + n.size(), count);
      if (ec != std::errc() || end != n.data() + n.size())
        throw io::FormatError(path.string() + ": the vertex count '" + n.substr(0, 32) + "' is not a number");
      sawCount = true;
    } else if (line != "end_header" && line.rfind("property", 0) == 0) {
      header += line + "\n";
    }
    if (line == "end_header") break;
  }
  if (!sawCount || header + "end_header\n" != kHeaderProps)
    throw io::FormatError(path.string() + ": not a defectmap points.ply (expected x y z red green blue class instance)");
  // The points announced must be in the file before anything is allocated for them.
  const auto here = in.tellg();
  in.seekg(0, std::ios::end);
  const auto left = static_cast<std::size_t>(in.tellg() - here);
  in.seekg(here);
  if (count > left / kRecord)
    throw io::FormatError(path.string() + ": truncated (" + std::to_string(count) + " points announced)");
  LabelledCloud c;
  std::vector<char> buf(kRecord * count);
  in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
  if (static_cast<std::size_t>(in.gcount()) != buf.size())
    throw io::FormatError(path.string() + ": truncated (" + std::to_string(count) + " points announced)");
  c.points.resize(count);
  c.rgb.resize(count);
  c.cls.resize(count);
  c.instance.resize(count);
  const char* p = buf.data();
  for (std::size_t i = 0; i < count; ++i, p += kRecord) {
    std::memcpy(c.points[i].data(), p, 12);
    std::memcpy(c.rgb[i].data(), p + 12, 3);
    std::memcpy(&c.cls[i], p + 15, 4);
    std::memcpy(&c.instance[i], p + 19, 4);
  }
  return c;
}

}  // namespace dm::report
