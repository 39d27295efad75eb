// The report's 3D view run headless in Node (no GPU, no browser): the page's own scripts with three.js as the
// report inlines it and a stand-in WebGL renderer that only counts its renders. Checks that the view decodes
// its points, draws once, turns on a drag, and that a click on a defect point names that defect and goes to
// its card. Usage: node viewer_check.mjs report.html
import fs from 'fs';
import vm from 'vm';

const html = fs.readFileSync(process.argv[2], 'utf8');
const fail = (m) => { console.error('viewer_check: ' + m); process.exit(1); };
const data = html.match(/<script type="application\/json" id=cloud3d>([\s\S]*?)<\/script>/);
if (!data) fail('no 3D view data in the report');
const scripts = [...html.matchAll(/<script>([\s\S]*?)<\/script>/g)].map((m) => m[1]);
const three = scripts.find((s) => s.includes('Copyright 2010-2023 Three.js Authors'));
const viewer = scripts.find((s) => s.includes("getElementById('view3d')"));
if (!three || !viewer) fail('three.js or the viewer script missing');

const handlers = {}, winHandlers = {};
const canvas = {
  clientWidth: 800, clientHeight: 600,
  addEventListener: (t, f) => { handlers[t] = f; },
  getBoundingClientRect: () => ({ left: 0, top: 0, width: 800, height: 600 }),
};
const info = { textContent: '' };
let scrolledTo = null;
const document = {
  getElementById: (id) => {
    if (id === 'view3d') return canvas;
    if (id === 'cloud3d') return { textContent: data[1] };
    if (id === 'view3dinfo') return info;
    if (/^d\d+$/.test(id)) return { querySelector: () => ({ textContent: '#' + id.slice(1) }), scrollIntoView: () => { scrolledTo = id; } };
    return null;
  },
};
const ctx = vm.createContext({ console: { warn() {}, log: console.log, error: console.error }, document,
  atob: (s) => Buffer.from(s, 'base64').toString('binary'), devicePixelRatio: 1 });
vm.runInContext('var window = this, self = this;', ctx);
ctx.addEventListener = (t, f) => { winHandlers[t] = f; };
vm.runInContext(three, ctx);
if (!ctx.THREE || !ctx.THREE.Points) fail('three.js did not define THREE');
let renders = 0, camera = null;
ctx.THREE.WebGLRenderer = class { setPixelRatio() {} setSize() {} render(scene, cam) { renders++; camera = cam; } };
vm.runInContext(viewer, ctx);
if (renders !== 1) fail('expected one render at load, got ' + renders);
const d = JSON.parse(data[1]);
const xyz = new Float32Array(Buffer.from(d.xyz, 'base64').buffer.slice(0)), inst = new Int16Array(new Uint8Array(Buffer.from(d.instance, 'base64')).buffer);
if (xyz.length !== 3 * d.count || inst.length !== d.count) fail('point arrays do not match the count');
// A drag turns the view and draws again.
const before = camera.position.clone();
handlers.pointerdown({ clientX: 400, clientY: 300 });
winHandlers.pointermove({ clientX: 460, clientY: 320 });
winHandlers.pointerup({ clientX: 460, clientY: 320 });
if (renders < 2 || camera.position.distanceTo(before) < 1e-6) fail('a drag did not turn the view');
// A click on a defect point names it and scrolls to its card: the defect point nearest the view's centre.
camera.updateMatrixWorld();
let best = -1, bestD = 1e9;
for (let i = 0; i < d.count; i++) {
  if (inst[i] < 0) continue;
  const p = new ctx.THREE.Vector3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]).project(camera);
  if (Math.abs(p.x) < 0.9 && Math.abs(p.y) < 0.9 && p.z < 1) { const r = p.x * p.x + p.y * p.y; if (r < bestD) bestD = r, best = i; }
}
if (best < 0) fail('no defect point in view');
const p = new ctx.THREE.Vector3(xyz[3 * best], xyz[3 * best + 1], xyz[3 * best + 2]).project(camera);
const x = (p.x + 1) / 2 * 800, y = (1 - p.y) / 2 * 600;
handlers.pointerdown({ clientX: x, clientY: y });
winHandlers.pointerup({ clientX: x, clientY: y });
if (!info.textContent.startsWith('defect #')) fail('a click on a defect point said: ' + info.textContent);
if (!scrolledTo) fail('a click on a defect did not go to its card');
console.log(`viewer ok: ${d.count} points, ${renders} renders, click -> ${info.textContent}`);
