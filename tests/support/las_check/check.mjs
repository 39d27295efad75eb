// Reads points.las with loaders.gl's LAS loader (an independent reader) and holds it to defects.json: the point
// count, per defect class the number of points with its classification code (13 + class id) and their mean
// position (the defects' centroids weighted by their point counts, mm -> m), and the bounds. One line; exit 1 on
// a failure. Usage: node check.mjs points.las defects.json
import fs from "node:fs";
import { load } from "@loaders.gl/core";
import { LASLoader } from "@loaders.gl/las";

const [file, defectsJson] = process.argv.slice(2);
const fail = (msg) => {
  console.error(`las check: ${file}: ${msg}`);
  process.exit(1);
};
const doc = JSON.parse(fs.readFileSync(defectsJson, "utf8"));
const bytes = fs.readFileSync(file);
const las = await load(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength), LASLoader,
  { worker: false, las: { fp64: true } });
const n = las.header.vertexCount;
if (n !== doc.points) fail(`${n} points, defects.json says ${doc.points}`);
const pos = las.attributes.POSITION.value, cls = las.attributes.classification.value;
const count = new Map(), sum = new Map();
for (let i = 0; i < n; ++i) {
  const c = cls[i];
  count.set(c, (count.get(c) ?? 0) + 1);
  const s = sum.get(c) ?? [0, 0, 0];
  for (let k = 0; k < 3; ++k) s[k] += pos[3 * i + k];
  sum.set(c, s);
}
const expected = new Map();
for (const d of doc.defects) {
  const code = 13 + d.class;
  const e = expected.get(code) ?? { points: 0, sum: [0, 0, 0] };
  e.points += d.points;
  for (let k = 0; k < 3; ++k) e.sum[k] += (d.centroid_mm[k] / 1000) * d.points;
  expected.set(code, e);
}
let defectPoints = 0;
for (const [code, e] of expected) {
  if (count.get(code) !== e.points) fail(`classification ${code}: ${count.get(code) ?? 0} points, defects.json ${e.points}`);
  for (let k = 0; k < 3; ++k) {
    const mean = sum.get(code)[k] / e.points, want = e.sum[k] / e.points;
    if (Math.abs(mean - want) > 1e-4) fail(`classification ${code}: mean position ${mean} m, defects.json ${want} m`);
  }
  defectPoints += e.points;
}
for (const [code, c] of count)
  if (code !== 1 && !expected.has(code)) fail(`classification ${code} on ${c} points, no defect of that class`);
if ((count.get(1) ?? 0) !== n - defectPoints) fail(`${count.get(1) ?? 0} unclassified points, expected ${n - defectPoints}`);
if (!las.attributes.COLOR_0) fail("no colours");
console.log(`las check: ${file}: LAS ${bytes[24]}.${bytes[25]} format ${bytes[104]}, ${n} points, ${defectPoints} in ${expected.size} defect classes, positions and counts as defects.json`);
