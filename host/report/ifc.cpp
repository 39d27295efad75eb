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

std::string ifcText(const std::vector<quantify::DefectRecord>& defects, const IfcBodies& bodies, const std::string& name,
                    const std::string& ts) {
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
  // Every value in the unit its name says: lengths in mm, areas in mm² (the prefix squares with the metre),
  // angles in degrees (a conversion-based unit on the radian).
  const int mm2 = add("IFCSIUNIT(*,.AREAUNIT.,.MILLI.,.SQUARE_METRE.)");
  const int rad = add("IFCSIUNIT(*,.PLANEANGLEUNIT.,$,.RADIAN.)");
  const int degDims = add("IFCDIMENSIONALEXPONENTS(0,0,0,0,0,0,0)");
  const int degFactor = add("IFCMEASUREWITHUNIT(IFCPLANEANGLEMEASURE(0.0174532925199433)," + ref(rad) + ")");
  const int deg = add("IFCCONVERSIONBASEDUNIT(" + ref(degDims) + ",.PLANEANGLEUNIT.,'DEGREE'," + ref(degFactor) + ")");
  const int units = add("IFCUNITASSIGNMENT((" + ref(mm) + "," + ref(mm2) + "," + ref(deg) + "))");
  const int origin = add("IFCCARTESIANPOINT((0.,0.,0.))");
  const int world = add("IFCAXIS2PLACEMENT3D(" + ref(origin) + ",$,$)");
  const int context = add("IFCGEOMETRICREPRESENTATIONCONTEXT($,'Model',3,1.E-05," + ref(world) + ",$)");
  const int bodyContext =
      add("IFCGEOMETRICREPRESENTATIONSUBCONTEXT('Body','Model',*,*,*,*," + ref(context) + ",$,.MODEL_VIEW.,$)");
  // A face set as a product's shape, its vertices relative to the product's placement at `origin`; 0: none.
  auto body = [&](const FaceSet& fs, const Eigen::Vector3d& origin) {
    if (fs.triangles.empty()) return 0;
    std::string coords, faces;
    for (const auto& v : fs.vertices) {
      const Eigen::Vector3d q = v - origin;
      coords += (coords.empty() ? "(" : ",(") + real(q.x()) + "," + real(q.y()) + "," + real(q.z()) + ")";
    }
    for (const auto& t : fs.triangles)
      faces += (faces.empty() ? "(" : ",(") + std::to_string(t[0] + 1) + "," + std::to_string(t[1] + 1) + "," +
               std::to_string(t[2] + 1) + ")";
    const int pts = add("IFCCARTESIANPOINTLIST3D((" + coords + "),$)");
    const int set = add("IFCTRIANGULATEDFACESET(" + ref(pts) + ",$,.F.,(" + faces + "),$)");
    const int rep = add("IFCSHAPEREPRESENTATION(" + ref(bodyContext) + ",'Body','Tessellation',(" + ref(set) + "))");
    return add("IFCPRODUCTDEFINITIONSHAPE($,$,(" + ref(rep) + "))");
  };
  const int project = add("IFCPROJECT('" + guid(name + "/project") + "'," + ref(owner) + "," + str(name) +
                          ",'defect inspection',$,$,$,(" + ref(context) + ")," + ref(units) + ")");
  const int sitePlacement = add("IFCLOCALPLACEMENT($," + ref(world) + ")");
  const int site = add("IFCSITE('" + guid(name + "/site") + "'," + ref(owner) + ",'Site',$,$," + ref(sitePlacement) +
                       ",$,$,.ELEMENT.,$,$,$,$,$)");
  add("IFCRELAGGREGATES('" + guid(name + "/aggregates") + "'," + ref(owner) + ",$,$," + ref(project) + ",(" + ref(site) + "))");
  const int hostPlacement = add("IFCLOCALPLACEMENT(" + ref(sitePlacement) + "," + ref(world) + ")");
  const int hostShape = body(bodies.host, Eigen::Vector3d::Zero());
  const int host = add("IFCBUILDINGELEMENTPROXY('" + guid(name + "/structure") + "'," + ref(owner) + "," + str(name) +
                       ",'inspected structure (its surfaces, from the point cloud)',$," + ref(hostPlacement) + "," +
                       (hostShape ? ref(hostShape) : "$") + ",$,.NOTDEFINED.)");
  add("IFCRELCONTAINEDINSPATIALSTRUCTURE('" + guid(name + "/contained") + "'," + ref(owner) + ",$,$,(" + ref(host) + ")," +
      ref(site) + ")");
  std::vector<int> features;
  for (std::size_t di = 0; di < defects.size(); ++di) {
    const auto& d = defects[di];
    const std::string key = name + "/defect/" + std::to_string(d.id);
    const int pt = add("IFCCARTESIANPOINT((" + real(d.centroid.x()) + "," + real(d.centroid.y()) + "," + real(d.centroid.z()) + "))");
    const int ax = add("IFCAXIS2PLACEMENT3D(" + ref(pt) + ",$,$)");
    const int pl = add("IFCLOCALPLACEMENT(" + ref(hostPlacement) + "," + ref(ax) + ")");
    const std::string cls(kClassNames[d.cls]);
    const int shape = di < bodies.defects.size() ? body(bodies.defects[di], d.centroid) : 0;
    const int f = add("IFCSURFACEFEATURE('" + guid(key) + "'," + ref(owner) + "," + str(cls + " " + std::to_string(d.id)) +
                      "," + str("defectmap defect " + std::to_string(d.id)) + ",$," + ref(pl) + "," +
                      (shape ? ref(shape) : "$") + ",$,.DEFECT.)");
    features.push_back(f);
    std::vector<int> props;
    props.push_back(add("IFCPROPERTYSINGLEVALUE('DefectClass',$,IFCLABEL(" + str(cls) + "),$)"));
    props.push_back(add("IFCPROPERTYSINGLEVALUE('DefectId',$,IFCINTEGER(" + std::to_string(d.id) + "),$)"));
    props.push_back(add("IFCPROPERTYSINGLEVALUE('PointCount',$,IFCCOUNTMEASURE(" + std::to_string(d.points) + "),$)"));
    // Each measurement and its 95 % uncertainty (half-width, same unit), as the measure type of its unit.
    auto measure = [](const std::string& unit) {
      return unit == "mm" ? "IFCLENGTHMEASURE" : unit == "mm2" ? "IFCAREAMEASURE" : unit == "deg" ? "IFCPLANEANGLEMEASURE" : "IFCREAL";
    };
    for (const auto& v : d.values) {
      const std::string type = measure(v.unit);
      props.push_back(add("IFCPROPERTYSINGLEVALUE(" + str(v.key) + ",$," + type + "(" + real(v.value) + "),$)"));
      props.push_back(add("IFCPROPERTYSINGLEVALUE(" + str(v.key + "_uncertainty") + ",$," + type + "(" + real(v.uncertainty) + "),$)"));
    }
    props.push_back(add(std::string("IFCPROPERTYSINGLEVALUE('below_resolution',$,IFCBOOLEAN(") +
                        (d.belowResolution ? ".T." : ".F.") + "),$)"));
    if (isLineClass(d.cls)) {
      props.push_back(add("IFCPROPERTYSINGLEVALUE('resolution_limit_mm',$,IFCLENGTHMEASURE(" + real(d.resolutionLimitMm) + "),$)"));
    }
    for (const auto& g : d.grades)
      props.push_back(add("IFCPROPERTYSINGLEVALUE(" + str("Grade " + g.standard) + ",$,IFCLABEL(" +
                          str(g.grade + (g.borderline ? " (borderline: " + g.otherGrade + ")" : "")) + "),$)"));
    std::string list;
    for (int p : props) list += (list.empty() ? "" : ",") + ref(p);
    const int pset = add("IFCPROPERTYSET('" + guid(key + "/pset") + "'," + ref(owner) + ",'DefectMap_Defect',$,(" + list + "))");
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

void writeIfc(const std::filesystem::path& path, const std::vector<quantify::DefectRecord>& defects,
              const IfcBodies& bodies, const std::string& name, const std::string& ts) {
  io::writeAtomic(path, ifcText(defects, bodies, name, ts));
}

}  // namespace dm::report
