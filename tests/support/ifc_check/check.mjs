// Parses an IFC file with web-ifc and checks what defectmap promises: schema IFC4X3, one
// IfcBuildingElementProxy host, the expected number of IfcSurfaceFeature (PredefinedType DEFECT) adhering to
// it, and a property set on each holding the defect class. Prints a one-line summary; exits 1 on a failure.
// Usage: node check.mjs FILE.ifc DEFECTS.json (the number of defects expected is read from the JSON)
import fs from "node:fs";
import * as WebIFC from "web-ifc";

const [file, defectsJson] = process.argv.slice(2);
const expected = JSON.parse(fs.readFileSync(defectsJson, "utf8")).defects.length;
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
api.CloseModel(model);
console.log(`ifc check: ${file}: ${schema}, ${features.length} defects as IfcSurfaceFeature DEFECT on one host, each with its property set`);
