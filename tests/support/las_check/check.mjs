// Reads points.las with loaders.gl's LAS reader (an independent reader; its laz-rs path reads LAS 1.4 point
// formats 6-10) and holds it to defects.json: the point count; per defect class the number of points with its
// classification code (64 + class id) and their mean position (the defects' centroids weighted by their point
// counts, mm -> m); colours present. The extra-bytes dimension is read here from the spec (loaders.gl does not
// expose it): the descriptor VLR must name "defect_id", and per defect id the points carrying it must be the
// defect's count, of its class, around its centroid. One line; exit 1 on a failure.
// Usage: node check.mjs points.las defects.json
import fs from "node:fs";
import { load } from "@loaders.gl/core";
import { LAZRsLoader } from "@loaders.gl/las";
// The loader fetches its WebAssembly by URL, which Node cannot do for a file: hand it the bytes first (the same
// module instance the loader imports, so its own init then finds it ready).
import initLazRs from "./node_modules/@loaders.gl/las/dist/libs/laz-rs-wasm/laz_rs_wasm.js";
await initLazRs({ module_or_path: fs.readFileSync(new URL("./node_modules/@loaders.gl/las/dist/libs/laz-rs-wasm/laz_rs_wasm_bg.wasm", import.meta.url)) });

const [file, defectsJson] = process.argv.slice(2);
const fail = (msg) => {
  console.error(`las check: ${file}: ${msg}`);
  process.exit(1);
};
const doc = JSON.parse(fs.readFileSync(defectsJson, "utf8"));
const bytes = fs.readFileSync(file);
const las = await load(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength), LAZRsLoader,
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
  const code = 64 + d.class;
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

// The extra bytes, by the header and VLRs as LAS 1.4 lays them out.
const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
const text = (at, len) => bytes.subarray(at, at + len).toString("latin1").replace(/\0.*$/s, "");
const headerSize = dv.getUint16(94, true), pointOffset = dv.getUint32(96, true), vlrCount = dv.getUint32(100, true);
const format = dv.getUint8(104), recordSize = dv.getUint16(105, true);
const coreSize = { 6: 30, 7: 36, 8: 38 }[format];
if (coreSize === undefined) fail(`point format ${format}, expected 6, 7 or 8`);
let at = headerSize, extraOffset = -1, noData = null;
for (let v = 0; v < vlrCount; ++v) {
  const user = text(at + 2, 16), id = dv.getUint16(at + 18, true), len = dv.getUint16(at + 20, true);
  if (user === "LASF_Spec" && id === 4) {
    let off = 0;  // descriptors of 192 bytes, each dimension's bytes after the previous ones
    for (let d = at + 54; d < at + 54 + len; d += 192) {
      const type = dv.getUint8(d + 2), name = text(d + 4, 32);
      const size = [0, 1, 1, 2, 2, 4, 4, 8, 8, 4, 8][type];
      if (name === "defect_id") {
        if (type !== 6) fail(`defect_id has data type ${type}, expected 6 (int32)`);
        extraOffset = off;
        if (dv.getUint8(d + 3) & 1) noData = Number(dv.getBigInt64(d + 40, true));
      }
      off += size;
    }
    if (coreSize + off !== recordSize) fail(`records of ${recordSize} bytes, format ${format} + extra bytes make ${coreSize + off}`);
  }
  at += 54 + len;
}
if (extraOffset < 0) fail("no extra-bytes descriptor named defect_id");
const byId = new Map();
for (let i = 0; i < n; ++i) {
  const id = dv.getInt32(pointOffset + i * recordSize + coreSize + extraOffset, true);
  if (id === noData) continue;
  const e = byId.get(id) ?? { points: 0, sum: [0, 0, 0], classes: new Set() };
  e.points += 1;
  e.classes.add(cls[i]);
  for (let k = 0; k < 3; ++k) e.sum[k] += pos[3 * i + k];
  byId.set(id, e);
}
for (const d of doc.defects) {
  const e = byId.get(d.id);
  if (!e || e.points !== d.points) fail(`defect ${d.id}: ${e?.points ?? 0} points with its defect_id, defects.json ${d.points}`);
  if (e.classes.size !== 1 || !e.classes.has(64 + d.class)) fail(`defect ${d.id}: classifications ${[...e.classes]}, expected ${64 + d.class}`);
  for (let k = 0; k < 3; ++k)
    if (Math.abs(e.sum[k] / e.points - d.centroid_mm[k] / 1000) > 1e-4) fail(`defect ${d.id}: centroid off on axis ${k}`);
  byId.delete(d.id);
}
if (byId.size) fail(`defect_id ${[...byId.keys()][0]} on points, no such defect in defects.json`);
console.log(`las check: ${file}: LAS ${bytes[24]}.${bytes[25]} format ${format}, ${n} points, ${defectPoints} in ` +
  `${expected.size} defect classes and ${doc.defects.length} defect ids, counts and positions as defects.json`);
