// Parses an IFC file with web-ifc and checks what defectmap promises: schema IFC4X3, one
// IfcBuildingElementProxy host, the expected number of IfcSurfaceFeature (PredefinedType DEFECT) adhering to
// it, and a property set on each holding the defect class; the units (mm, mm², degrees) and every measurement,
// its uncertainty and below_resolution equal to defects.json's; a mesh (web-ifc's geometry) for every defect
// and for the host. Prints a one-line summary; exits 1 on a failure.
// Usage: node check.mjs FILE.ifc DEFECTS.json (the number of defects expected is read from the JSON)
import fs from "node:fs";
import * as WebIFC from "web-ifc";

const [file, defectsJson] = process.argv.slice(2);
const doc = JSON.parse(fs.readFileSync(defectsJson, "utf8"));
const expected = doc.defects.length;
const fail = (msg) => {
  console.error(`ifc check: ${file}: ${msg}`);
  process.exit(1);
};
const api = new WebIFC.IfcAPI();
await api.Init();
const model = api.OpenModel(new Uint8Array(fs.readFileSync(file)));
if (model < 0) fail("web-ifc could not open it");
const schema = api.GetModelSchema(model);
if (!String(schema).startsWith("IFC4X3")) fail(`schema is ${schema}, expected IFC4X3`);
const ids = (type) => {
  const v = api.GetLineIDsWithType(model, type);
  const out = [];
  for (let i = 0; i < v.size(); ++i) out.push(v.get(i));
  return out;
};
const features = ids(WebIFC.IFCSURFACEFEATURE);
if (features.length !== Number(expected)) fail(`${features.length} IfcSurfaceFeature, expected ${expected}`);
for (const id of features) {
  const f = api.GetLine(model, id);
  if (f.PredefinedType?.value !== "DEFECT") fail(`feature #${id} PredefinedType ${f.PredefinedType?.value}`);
}
const hosts = ids(WebIFC.IFCBUILDINGELEMENTPROXY);
if (hosts.length !== 1) fail(`${hosts.length} IfcBuildingElementProxy, expected 1`);
const adheres = ids(WebIFC.IFCRELADHERESTOELEMENT);
let adhering = 0;
for (const id of adheres) {
  const r = api.GetLine(model, id);
  if (r.RelatingElement?.value !== hosts[0]) fail("IfcRelAdheresToElement does not relate the host");
  adhering += r.RelatedSurfaceFeatures.length;
}
if (adhering !== features.length) fail(`${adhering} features adhere to the host, expected ${features.length}`);
const featureSet = new Set(features);
let withClass = 0;
for (const id of ids(WebIFC.IFCRELDEFINESBYPROPERTIES)) {
  const r = api.GetLine(model, id);
  const pset = api.GetLine(model, r.RelatingPropertyDefinition.value);
  const props = pset.HasProperties.map((p) => api.GetLine(model, p.value));
  const cls = props.find((p) => p.Name.value === "DefectClass");
  if (cls && r.RelatedObjects.some((o) => featureSet.has(o.value))) withClass++;
}
if (withClass !== features.length) fail(`${withClass} features carry a DefectClass property, expected ${features.length}`);

// Units: lengths in mm, areas in mm² (IfcSIUnit MILLI SQUARE_METRE), angles in degrees.
const unitOf = {};
for (const id of ids(WebIFC.IFCSIUNIT)) {
  const u = api.GetLine(model, id);
  unitOf[u.UnitType.value] = `${u.Prefix?.value ?? ""} ${u.Name.value}`.trim();
}
for (const id of ids(WebIFC.IFCCONVERSIONBASEDUNIT)) {
  const u = api.GetLine(model, id);
  unitOf[u.UnitType.value] = u.Name.value;
}
if (unitOf.LENGTHUNIT !== "MILLI METRE") fail(`length unit ${unitOf.LENGTHUNIT}, expected MILLI METRE`);
if (unitOf.AREAUNIT !== "MILLI SQUARE_METRE") fail(`area unit ${unitOf.AREAUNIT}, expected MILLI SQUARE_METRE (mm²)`);
if (unitOf.PLANEANGLEUNIT !== "DEGREE") fail(`plane angle unit ${unitOf.PLANEANGLEUNIT}, expected DEGREE`);

// Every measurement of defects.json, with its uncertainty and below_resolution, in a project (not Pset_) set.
const near = (a, b) => Math.abs(a - b) <= 1e-6 + 1e-9 * Math.abs(b);
let checked = 0;
for (const id of ids(WebIFC.IFCRELDEFINESBYPROPERTIES)) {
  const r = api.GetLine(model, id);
  if (!r.RelatedObjects.some((o) => featureSet.has(o.value))) continue;
  const pset = api.GetLine(model, r.RelatingPropertyDefinition.value);
  if (String(pset.Name?.value).startsWith("Pset_")) fail(`property set ${pset.Name.value}: Pset_ is buildingSMART's prefix`);
  const props = {};
  for (const p of pset.HasProperties) {
    const line = api.GetLine(model, p.value);
    props[line.Name.value] = line.NominalValue?.value;
  }
  const defect = doc.defects.find((d) => d.id === Number(props.DefectId));
  if (!defect) fail(`a property set names defect ${props.DefectId}, not in defects.json`);
  for (const [name, m] of Object.entries(defect.measurements)) {
    if (!(name in props)) fail(`defect ${defect.id}: ${name} missing`);
    if (!near(Number(props[name]), m.value)) fail(`defect ${defect.id}: ${name} ${props[name]}, defects.json ${m.value} (${m.unit})`);
    const u = `${name}_uncertainty`;
    if (!(u in props) || !near(Number(props[u]), m.uncertainty)) fail(`defect ${defect.id}: ${u} ${props[u]}, defects.json ${m.uncertainty}`);
    checked++;
  }
  const below = props.below_resolution === true || props.below_resolution === "T" || props.below_resolution === ".T.";
  if (below !== Boolean(defect.below_resolution)) fail(`defect ${defect.id}: below_resolution ${props.below_resolution}, defects.json ${defect.below_resolution}`);
}
// Geometry: web-ifc makes a mesh with triangles for every defect and for the host.
const meshed = new Map();
api.StreamAllMeshes(model, (mesh) => {
  let triangles = 0;
  for (let i = 0; i < mesh.geometries.size(); ++i) {
    const g = api.GetGeometry(model, mesh.geometries.get(i).geometryExpressID);
    triangles += g.GetIndexDataSize() / 3;
    g.delete?.();
  }
  meshed.set(mesh.expressID, triangles);
});
for (const id of [...features, hosts[0]])
  if (!(meshed.get(id) > 0)) fail(`#${id} (${id === hosts[0] ? "the host" : "a defect"}) has no mesh in web-ifc`);
let triangles = 0;
for (const id of features) triangles += meshed.get(id);
api.CloseModel(model);
console.log(`ifc check: ${file}: ${schema}, ${features.length} defects as IfcSurfaceFeature DEFECT on one host, each with its property set; ${checked} measurements with their uncertainty equal to defects.json in mm, mm² and degrees; a mesh for every defect (${triangles} triangles) and the host (${meshed.get(hosts[0])})`);
