#include "ifc.h"

#include <array>
#include <cstdio>
#include <sstream>

#include "io/atomic_write.h"
#include "core/classes.h"

namespace dm::report {

namespace {

// IFC's compressed GUID: 22 characters of a 64-letter alphabet, here derived deterministically from a name so
// two runs on the same input write the same file.
std::string guid(const std::string& seed) {
  static const char* alphabet = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz_$";
  std::uint64_t h1 = 1469598103934665603ull, h2 = 0x9E3779B97F4A7C15ull;
  for (unsigned char c : seed) {
    h1 = (h1 ^ c) * 1099511628211ull;
    h2 = (h2 ^ c) * 0x100000001B3ull + (h2 >> 29);
  }
  std::string g(22, '0');
  g[0] = alphabet[h1 & 3];  // the first character carries 2 bits
  h1 >>= 2;
  for (int i = 1; i < 22; ++i) {
    std::uint64_t& h = i < 11 ? h1 : h2;
    g[i] = alphabet[h & 63];
    h >>= 6;
    if (i == 10) h2 ^= h1;
  }
  return g;
}

std::string str(const std::string& s) {  // STEP string: quote doubled, non-ASCII escaped
  std::string o = "'";
  for (unsigned char c : s) {
    if (c == '\'') o += "''";
    else if (c == '\\') o += "\\\\";
    else if (c >= 32 && c < 127) o += static_cast<char>(c);
    else {
      char b[16];
      std::snprintf(b, sizeof b, "\\X\\%02X", c);
      o += b;
    }
  }
  return o + "'";
}

std::string real(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.6f", v);
  std::string s = b;
  while (s.size() > 1 && s.back() == '0' && s[s.size() - 2] != '.') s.pop_back();
  return s;
}

}  // namespace

std::string ifcText(const std::vector<quantify::DefectRecord>& defects, const std::string& name, const std::string& ts) {
  std::ostringstream o;
  int next = 1;
  auto add = [&](const std::string& entity) {
    const int id = next++;
    o << '#' << id << '=' << entity << ";\n";
    return id;
  };
  auto ref = [](int id) { return "#" + std::to_string(id); };
  o << "ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION(('ViewDefinition [ReferenceView]'),'2;1');\n"
    << "FILE_NAME(" << str(name + ".ifc") << ',' << str(ts) << ",('defectmap'),('defectmap'),'defectmap','defectmap','');\n"
    << "FILE_SCHEMA(('IFC4X3_ADD2'));\nENDSEC;\nDATA;\n";
  const int person = add("IFCPERSON($,'defectmap',$,$,$,$,$,$)");
  const int org = add("IFCORGANIZATION($,'defectmap',$,$,$)");
  const int po = add("IFCPERSONANDORGANIZATION(" + ref(person) + "," + ref(org) + ",$)");
  const int app = add("IFCAPPLICATION(" + ref(org) + ",'1','defectmap','defectmap')");
  const int owner = add("IFCOWNERHISTORY(" + ref(po) + "," + ref(app) + ",$,.ADDED.,$,$,$,0)");
  const int mm = add("IFCSIUNIT(*,.LENGTHUNIT.,.MILLI.,.METRE.)");
  const int mm2 = add("IFCSIUNIT(*,.AREAUNIT.,$,.SQUARE_METRE.)");
  const int rad = add("IFCSIUNIT(*,.PLANEANGLEUNIT.,$,.RADIAN.)");
  const int units = add("IFCUNITASSIGNMENT((" + ref(mm) + "," + ref(mm2) + "," + ref(rad) + "))");
  const int origin = add("IFCCARTESIANPOINT((0.,0.,0.))");
  const int world = add("IFCAXIS2PLACEMENT3D(" + ref(origin) + ",$,$)");
  const int context = add("IFCGEOMETRICREPRESENTATIONCONTEXT($,'Model',3,1.E-05," + ref(world) + ",$)");
  const int project = add("IFCPROJECT('" + guid(name + "/project") + "'," + ref(owner) + "," + str(name) +
                          ",'defect inspection',$,$,$,(" + ref(context) + ")," + ref(units) + ")");
  const int sitePlacement = add("IFCLOCALPLACEMENT($," + ref(world) + ")");
  const int site = add("IFCSITE('" + guid(name + "/site") + "'," + ref(owner) + ",'Site',$,$," + ref(sitePlacement) +
                       ",$,$,.ELEMENT.,$,$,$,$,$)");
  add("IFCRELAGGREGATES('" + guid(name + "/aggregates") + "'," + ref(owner) + ",$,$," + ref(project) + ",(" + ref(site) + "))");
  const int hostPlacement = add("IFCLOCALPLACEMENT(" + ref(sitePlacement) + "," + ref(world) + ")");
  const int host = add("IFCBUILDINGELEMENTPROXY('" + guid(name + "/structure") + "'," + ref(owner) + "," + str(name) +
                       ",'inspected structure (from the point cloud)',$," + ref(hostPlacement) + ",$,$,.NOTDEFINED.)");
  add("IFCRELCONTAINEDINSPATIALSTRUCTURE('" + guid(name + "/contained") + "'," + ref(owner) + ",$,$,(" + ref(host) + ")," +
      ref(site) + ")");
  std::vector<int> features;
  for (const auto& d : defects) {
    const std::string key = name + "/defect/" + std::to_string(d.id);
    const int pt = add("IFCCARTESIANPOINT((" + real(d.centroid.x()) + "," + real(d.centroid.y()) + "," + real(d.centroid.z()) + "))");
    const int ax = add("IFCAXIS2PLACEMENT3D(" + ref(pt) + ",$,$)");
    const int pl = add("IFCLOCALPLACEMENT(" + ref(hostPlacement) + "," + ref(ax) + ")");
    const std::string cls(kClassNames[d.cls]);
    const int f = add("IFCSURFACEFEATURE('" + guid(key) + "'," + ref(owner) + "," + str(cls + " " + std::to_string(d.id)) +
                      "," + str("defectmap defect " + std::to_string(d.id)) + ",$," + ref(pl) + ",$,$,.DEFECT.)");
    features.push_back(f);
    std::vector<int> props;
    props.push_back(add("IFCPROPERTYSINGLEVALUE('DefectClass',$,IFCLABEL(" + str(cls) + "),$)"));
    props.push_back(add("IFCPROPERTYSINGLEVALUE('DefectId',$,IFCINTEGER(" + std::to_string(d.id) + "),$)"));
    props.push_back(add("IFCPROPERTYSINGLEVALUE('PointCount',$,IFCCOUNTMEASURE(" + std::to_string(d.points) + "),$)"));
    for (const auto& v : d.values) {
      if (v.unit == "mm")
        props.push_back(add("IFCPROPERTYSINGLEVALUE(" + str(v.key) + ",$,IFCLENGTHMEASURE(" + real(v.value) + "),$)"));
      else if (v.unit == "mm2")  // area unit is m²
        props.push_back(add("IFCPROPERTYSINGLEVALUE(" + str(v.key) + ",$,IFCAREAMEASURE(" + real(v.value * 1e-6) + "),$)"));
      else
        props.push_back(add("IFCPROPERTYSINGLEVALUE(" + str(v.key) + ",$,IFCREAL(" + real(v.value) + "),$)"));
      if (v.uncertainty > 0 && v.unit == "mm")
        props.push_back(add("IFCPROPERTYSINGLEVALUE(" + str(v.key + "_uncertainty") + ",$,IFCLENGTHMEASURE(" + real(v.uncertainty) + "),$)"));
      if (v.uncertainty > 0 && v.unit == "mm2")
        props.push_back(add("IFCPROPERTYSINGLEVALUE(" + str(v.key + "_uncertainty") + ",$,IFCAREAMEASURE(" + real(v.uncertainty * 1e-6) + "),$)"));
    }
    for (const auto& g : d.grades)
      props.push_back(add("IFCPROPERTYSINGLEVALUE(" + str("Grade " + g.standard) + ",$,IFCLABEL(" +
                          str(g.grade + (g.borderline ? " (borderline: " + g.otherGrade + ")" : "")) + "),$)"));
    std::string list;
    for (int p : props) list += (list.empty() ? "" : ",") + ref(p);
    const int pset = add("IFCPROPERTYSET('" + guid(key + "/pset") + "'," + ref(owner) + ",'Pset_defectmap_Defect',$,(" + list + "))");
    add("IFCRELDEFINESBYPROPERTIES('" + guid(key + "/rel") + "'," + ref(owner) + ",$,$,(" + ref(f) + ")," + ref(pset) + ")");
  }
  if (!features.empty()) {
    std::string list;
    for (int f : features) list += (list.empty() ? "" : ",") + ref(f);
    add("IFCRELADHERESTOELEMENT('" + guid(name + "/adheres") + "'," + ref(owner) + ",$,$," + ref(host) + ",(" + list + "))");
  }
  o << "ENDSEC;\nEND-ISO-10303-21;\n";
  return o.str();
}

void writeIfc(const std::filesystem::path& path, const std::vector<quantify::DefectRecord>& defects, const std::string& name,
              const std::string& ts) {
  io::writeAtomic(path, ifcText(defects, name, ts));
}

}  // namespace dm::report
