#include "dataset_stage.h"

#include <algorithm>
#include <sstream>

#include "stage_cache.h"

namespace dm::run {

namespace fs = std::filesystem;

namespace {

void cameraText(std::ostream& s, const geom::Camera& c) {
  s << c.width << ' ' << c.height << ' ' << c.fx << ' ' << c.fy << ' ' << c.cx << ' ' << c.cy;
  for (double d : c.dist) s << ' ' << d;
  s << '\n';
}

std::string rigKey(const io::Dataset& d) {
  std::ostringstream s;
  s.precision(17);
  s << "rig1\n";
  cameraText(s, d.rgb);
  cameraText(s, d.depth);
  s << d.depthRegistered << ' ' << d.depthScaleMm << '\n';
  for (int r = 0; r < 3; ++r) s << d.depthToRgb.R.row(r) << ' ' << d.depthToRgb.t[r] << '\n';
  for (auto v : d.depthInvalid) s << v << ' ';
  return hashKey(s.str());
}

void requireMasks(const io::Dataset& ds) {
  std::vector<std::string> missing;
  for (const auto& f : ds.frames)
    if (f.masks.empty()) missing.push_back(f.name);
  if (missing.size() == ds.frames.size())
    throw std::runtime_error(ds.file.string() + ": no frame has masks (name them per frame, or run with --detector classical)");
  if (!missing.empty())
    throw std::runtime_error(ds.file.string() + ": frame '" + missing.front() + "' has no masks (" +
                             std::to_string(missing.size()) + " frames lack them)");
}

}  // namespace

DatasetInput loadInput(const RunConfig& cfg) {
  DatasetInput in{io::loadDataset(cfg.scene), detect::ClassMap::identity(), "", ""};
  const io::Dataset& ds = in.dataset;
  std::map<std::string, std::string> aliases = ds.classAliases;
  for (const auto& [k, v] : cfg.classAliases) aliases[k] = v;
  std::ostringstream classes;
  for (const auto& n : ds.modelClassNames) classes << n << '\n';
  for (const auto& [k, v] : aliases) classes << k << '=' << v << '\n';
  in.classKey = hashKey("classes1\n" + classes.str());
  if (!ds.modelClassNames.empty() || !aliases.empty())
    in.classes = detect::ClassMap::fromModelNames(ds.modelClassNames, aliases);
  if (cfg.detector == "masks") requireMasks(ds);
  in.rigKey = rigKey(ds);
  return in;
}

}  // namespace dm::run
