// The report page of an exozero output directory (scenarios/reports/report_html.cpp writes the
// data into <script id="exozero-data">). Bundled with three.js and uPlot by esbuild at build time
// and inlined into report.html: the page loads nothing. With "#selftest" in the address it checks
// itself and writes the result into <pre id="selftest"> (tests/scenarios/test_report_page.py).
import * as THREE from 'three';
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import './report.css';

const data = JSON.parse(document.getElementById('exozero-data').textContent);
const app = document.getElementById('app');
const PALETTE = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b', '#e377c2', '#17becf',
  '#bcbd22', '#7f7f7f'];
const ARROW_COLOR = 0xff00ff;  // the cuff-force arrows: unlit magenta, found again by the self-test

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v;
    else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  return e;
}

function fmt(v) {
  if (v === null || v === undefined) return '\u2013';
  if (typeof v !== 'number') return String(v);
  if (v === 0) return '0';
  const a = Math.abs(v);
  return a >= 1e5 || a < 1e-3 ? v.toExponential(3) : Number(v.toPrecision(4)).toString();
}

const controllerColor = {};
(data.controllers || []).forEach((c, i) => { controllerColor[c] = PALETTE[i % PALETTE.length]; });
const colorOf = (name, i) => controllerColor[name] || (name === 'intended' ? '#444444' : PALETTE[i % PALETTE.length]);

// ---- header and tables ----------------------------------------------------------------------
app.append(el('h1', {}, data.title));
if (data.subtitle) app.append(el('p', { class: 'subtitle' }, data.subtitle));
for (const n of data.notes || []) app.append(el('p', { class: 'note' }, n));

const hidden = new Set();  // controllers switched off everywhere
const toggles = el('div', { class: 'toggles' }, 'Controllers: ');
for (const c of data.controllers || []) {
  const box = el('input', { type: 'checkbox', checked: '', 'data-controller': c });
  box.addEventListener('change', () => {
    if (box.checked) hidden.delete(c); else hidden.add(c);
    for (const p of plots) p.applyVisibility();
    if (viewer) viewer.refresh();
  });
  toggles.append(el('label', { style: `color:${controllerColor[c]}` }, box, c));
}
app.append(toggles);

for (const t of data.tables || []) {
  const table = el('table', { class: 'metrics' });
  const head = el('tr', {}, el('th', {}, ''));
  for (const c of t.columns) head.append(el('th', {}, c.name, c.unit ? el('span', { class: 'unit' }, ` [${c.unit}]`) : ''));
  table.append(el('thead', {}, head));
  const body = el('tbody');
  for (const r of t.rows) {
    const tr = el('tr', { class: r.status && r.status !== 'ok' ? 'not-ok' : '' },
      el('th', { style: controllerColor[r.label] ? `color:${controllerColor[r.label]}` : '' }, r.label));
    for (const v of r.cells) tr.append(el('td', {}, fmt(v)));
    body.append(tr);
  }
  table.append(body);
  app.append(el('h2', {}, t.title), el('div', { class: 'scroll' }, table));
  if (t.note) app.append(el('p', { class: 'note' }, t.note));
}

// ---- the 3D viewer ----------------------------------------------------------------------------
let viewer = null;
let currentTime = 0;
const timeListeners = [];
function setTime(t) {
  currentTime = t;
  for (const f of timeListeners) f(t);
}

function lowerBound(arr, x) {
  let lo = 0, hi = arr.length - 1;
  while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (arr[mid] <= x) lo = mid; else hi = mid - 1; }
  return lo;
}

function makeViewer(motion) {
  const section = el('section', { class: 'viewer' });
  app.append(el('h2', {}, '3D viewer'), section);
  const canvas = el('canvas', { id: 'viewer-canvas', width: '900', height: '520' });
  const controllerSelect = el('select', { id: 'viewer-controller' });
  const names = Object.keys(motion.controllers);
  const shown = data.controllers.filter(c => names.includes(c));
  for (const c of shown) controllerSelect.append(el('option', { value: c }, c));
  // Start on a controller that acts (the first that is not `none`), as a reader would pick.
  controllerSelect.value = shown.find(c => c !== 'none') || shown[0];
  const play = el('button', { id: 'viewer-play', type: 'button' }, 'Play');
  const T0 = motion.t[0], T1 = motion.t[motion.t.length - 1];
  const slider = el('input', { id: 'viewer-time', type: 'range', min: String(T0), max: String(T1), step: 'any', value: String(T0) });
  const speed = el('select', { id: 'viewer-speed' });
  for (const s of [0.1, 0.25, 0.5, 1, 2]) speed.append(el('option', s === 0.5 ? { value: s, selected: '' } : { value: s }, `${s}x`));
  const readout = el('span', { class: 'readout' });
  const showForces = el('input', { id: 'viewer-forces', type: 'checkbox', checked: '' });
  const scaleInput = el('input', { id: 'viewer-scale', type: 'number', min: '0.1', step: 'any' });
  section.append(canvas, el('div', { class: 'controls' }, play, slider, readout, el('label', {}, 'speed ', speed),
    el('label', {}, 'controller ', controllerSelect),
    el('label', {}, showForces, 'cuff forces, '), el('label', {}, 'arrow 1 cm = ', scaleInput, ' N')),
  el('p', { class: 'note' }, `Exo blue-grey, human skin-coloured, cuff shells orange; grid 10 cm. ${motion.force_note}. Drag to turn the view, wheel to zoom; click a plot to move the time cursor.`));

  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setSize(canvas.width, canvas.height, false);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f6f8);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x888888, 2.0));
  const sun = new THREE.DirectionalLight(0xffffff, 1.5);
  sun.position.set(1, 2, 1.5);
  scene.add(sun);
  const grid = new THREE.GridHelper(1.2, 12, 0xbbbbbb, 0xdddddd);  // 10 cm squares
  grid.position.y = -0.8;
  scene.add(grid);
  const camera = new THREE.PerspectiveCamera(40, canvas.width / canvas.height, 0.01, 20);
  // Ground frame G: x forward, y up, z lateral (docs/conventions.md); three.js is y-up too.
  // Look at the middle of the bodies' first pose, from the front and the wearer's right side.
  const target = new THREE.Vector3();
  const p0 = motion.controllers[names[0]].poses[0];
  for (let n = 0; n < motion.nodes.length; n++) target.add(new THREE.Vector3(p0[7 * n], p0[7 * n + 1], p0[7 * n + 2]));
  target.multiplyScalar(1 / Math.max(1, motion.nodes.length));
  let az = 0.6, el_ = 0.3, dist = 1.25;
  const placeCamera = () => {
    camera.position.set(target.x + dist * Math.cos(el_) * Math.cos(az), target.y + dist * Math.sin(el_),
      target.z + dist * Math.cos(el_) * Math.sin(az));
    camera.lookAt(target);
  };
  placeCamera();

  const meshes = motion.nodes.map(n => {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.Float32BufferAttribute(n.vertices, 3));
    g.setIndex(n.triangles);
    g.computeVertexNormals();
    const m = new THREE.Mesh(g, new THREE.MeshStandardMaterial({
      color: new THREE.Color(n.color[0], n.color[1], n.color[2]), roughness: 0.6, metalness: 0.1,
      side: THREE.DoubleSide,
    }));
    m.name = n.name;
    scene.add(m);
    return m;
  });
  const arrows = motion.cuffs.map(() => {
    const a = new THREE.ArrowHelper(new THREE.Vector3(0, 1, 0), new THREE.Vector3(), 0.1, ARROW_COLOR, 0.03, 0.018);
    // Drawn over the bodies: a cuff's force acts where the limb hides the arrow's root.
    a.cone.material = new THREE.MeshBasicMaterial({ color: ARROW_COLOR, depthTest: false });
    a.line.material = new THREE.LineBasicMaterial({ color: ARROW_COLOR, depthTest: false });
    a.renderOrder = 10;
    scene.add(a);
    return a;
  });

  // Arrow scale: the largest cuff force of any controller drawn about 15 cm long, rounded.
  let fmax = 0;
  for (const c of names) for (const f of motion.controllers[c].cuff_forces)
    for (let i = 0; i + 2 < f.length; i += 3) fmax = Math.max(fmax, Math.hypot(f[i], f[i + 1], f[i + 2]));
  const nice = x => { const p = Math.pow(10, Math.floor(Math.log10(x))); return [1, 2, 5, 10].map(k => k * p).find(v => v >= x); };
  let newtonsPerCm = fmax > 0 ? nice(fmax / 15) : 1;
  scaleInput.value = String(newtonsPerCm);
  scaleInput.addEventListener('change', () => { const v = Number(scaleInput.value); if (v > 0) { newtonsPerCm = v; draw(); } });

  const qa = new THREE.Quaternion(), qb = new THREE.Quaternion();
  const state = { arrowLengths: [] };
  function draw() {
    const c = controllerSelect.value;
    const m = motion.controllers[c];
    const k = lowerBound(motion.t, currentTime);
    const k1 = Math.min(k + 1, motion.t.length - 1);
    const span = motion.t[k1] - motion.t[k];
    const w = span > 0 ? Math.min(1, Math.max(0, (currentTime - motion.t[k]) / span)) : 0;
    const pa = m.poses[k], pb = m.poses[k1];
    meshes.forEach((mesh, n) => {
      const o = 7 * n;
      mesh.position.set(pa[o] + w * (pb[o] - pa[o]), pa[o + 1] + w * (pb[o + 1] - pa[o + 1]), pa[o + 2] + w * (pb[o + 2] - pa[o + 2]));
      qa.set(pa[o + 3], pa[o + 4], pa[o + 5], pa[o + 6]);
      qb.set(pb[o + 3], pb[o + 4], pb[o + 5], pb[o + 6]);
      mesh.quaternion.slerpQuaternions(qa, qb, w);
      mesh.visible = !hidden.has(c);
    });
    state.arrowLengths = [];
    arrows.forEach((a, i) => {
      const oa = m.cuff_origins[k], ob = m.cuff_origins[k1], fa = m.cuff_forces[k], fb = m.cuff_forces[k1];
      const f = [0, 1, 2].map(d => fa[3 * i + d] + w * (fb[3 * i + d] - fa[3 * i + d]));
      const mag = Math.hypot(f[0], f[1], f[2]);
      const length = 0.01 * mag / newtonsPerCm;  // [m]: 1 cm per newtonsPerCm N
      a.position.set(...[0, 1, 2].map(d => oa[3 * i + d] + w * (ob[3 * i + d] - oa[3 * i + d])));
      a.visible = showForces.checked && !hidden.has(c) && length > 1e-4;
      if (mag > 0) a.setDirection(new THREE.Vector3(f[0] / mag, f[1] / mag, f[2] / mag));
      a.setLength(Math.max(length, 1e-4), Math.min(0.03, 0.4 * length + 1e-4), Math.min(0.018, 0.25 * length + 1e-4));
      state.arrowLengths.push({ cuff: motion.cuffs[i], force: mag, length, visible: a.visible });
    });
    slider.value = String(currentTime);
    readout.textContent = `t = ${currentTime.toFixed(3)} s`;
    renderer.render(scene, camera);
  }

  let playing = false, last = 0;
  const tick = now => {
    if (!playing) return;
    const dt = last ? (now - last) / 1000 : 0;
    last = now;
    let t = currentTime + dt * Number(speed.value);
    if (t > T1) t = T0;
    setTime(t);
    requestAnimationFrame(tick);
  };
  play.addEventListener('click', () => {
    playing = !playing;
    play.textContent = playing ? 'Pause' : 'Play';
    last = 0;
    if (playing) requestAnimationFrame(tick);
  });
  slider.addEventListener('input', () => setTime(Number(slider.value)));
  controllerSelect.addEventListener('change', draw);
  showForces.addEventListener('change', draw);
  let drag = null;
  canvas.addEventListener('pointerdown', e => { drag = { x: e.clientX, y: e.clientY }; canvas.setPointerCapture(e.pointerId); });
  canvas.addEventListener('pointerup', () => { drag = null; });
  canvas.addEventListener('pointermove', e => {
    if (!drag) return;
    az += (e.clientX - drag.x) * 0.01;
    el_ = Math.max(-1.4, Math.min(1.4, el_ + (e.clientY - drag.y) * 0.01));
    drag = { x: e.clientX, y: e.clientY };
    placeCamera();
    draw();
  });
  canvas.addEventListener('wheel', e => { e.preventDefault(); dist = Math.max(0.3, Math.min(6, dist * Math.exp(e.deltaY * 0.001))); placeCamera(); draw(); }, { passive: false });
  timeListeners.push(draw);
  return { draw, refresh: draw, renderer, canvas, state, controllerSelect, showForces, motion, T0, T1,
    get newtonsPerCm() { return newtonsPerCm; } };
}

// ---- plots ---------------------------------------------------------------------------------
const plots = [];
function makePlots() {
  const x = data.t;
  const width = Math.min(560, Math.max(320, (window.innerWidth - 60) / 2));
  for (const fig of data.figures || []) {
    const box = el('div', { class: 'figure' });
    app.append(el('h2', {}, fig.title + (fig.unit ? ` [${fig.unit}]` : '')), box);
    for (const panel of fig.panels) {
      const holder = el('div', { class: 'panel' });
      box.append(holder);
      const series = [{ label: fig.x }];
      panel.series.forEach((s, i) => {
        const color = fig.series_are_joints ? PALETTE[i % PALETTE.length] : colorOf(s.name, i);
        series.push(fig.points
          ? { label: s.name, stroke: color, fill: color, paths: () => null, points: { show: true, size: 7, fill: color } }
          : { label: s.name, stroke: color, width: 1.5, dash: s.dash ? [6, 4] : undefined, spanGaps: false });
      });
      const opts = {
        title: panel.title, width, height: 200,
        scales: { x: { time: false } },
        series,
        axes: [{ label: fig.x }, { label: fig.unit || '' }],
        cursor: { sync: { key: 'exozero-' + (fig.x || 'x') } },
        hooks: {
          draw: [u => {  // the viewer's time cursor
            if (fig.x !== 't [s]') return;
            const px = u.valToPos(currentTime, 'x', true);
            const { ctx } = u;
            ctx.save();
            ctx.strokeStyle = '#c00';
            ctx.lineWidth = 1;
            ctx.beginPath();
            ctx.moveTo(px, u.bbox.top);
            ctx.lineTo(px, u.bbox.top + u.bbox.height);
            ctx.stroke();
            ctx.restore();
          }],
        },
      };
      const u = new uPlot(opts, [fig.t || x, ...panel.series.map(s => s.values)], holder);
      if (fig.x === 't [s]') {
        u.over.addEventListener('click', () => {
          if (u.cursor.left == null || u.cursor.left < 0) return;
          setTime(u.posToVal(u.cursor.left, 'x'));
        });
      }
      const entry = {
        u, fig, panel,
        applyVisibility() {
          panel.series.forEach((s, i) => {
            if (!fig.series_are_joints && s.name in controllerColor) u.setSeries(i + 1, { show: !hidden.has(s.name) });
          });
        },
      };
      plots.push(entry);
    }
  }
  timeListeners.push(() => { for (const p of plots) if (p.fig.x === 't [s]') p.u.redraw(false, false); });
}

if (data.motion) viewer = makeViewer(data.motion);
makePlots();
// An address ending in #t=4.5&controller=none opens the viewer there (links, screenshots).
const wanted = new URLSearchParams(location.hash.slice(1));
if (viewer) {
  if (wanted.has('controller') && viewer.motion.controllers[wanted.get('controller')]) viewer.controllerSelect.value = wanted.get('controller');
  const t = Number(wanted.get('t'));
  setTime(wanted.has('t') && Number.isFinite(t) ? Math.min(viewer.T1, Math.max(viewer.T0, t)) : viewer.T0);
}
app.append(el('p', { class: 'footer' }, `exozero ${data.versions && data.versions.exozero ? data.versions.exozero : ''}; `
  + 'three.js and uPlot inlined; this page loads nothing from the network.'));

// ---- self-test (#selftest): what tests/scenarios/test_report_page.py checks ---------------------
function canvasPixels(canvas) {
  const gl = canvas.getContext('webgl2') || canvas.getContext('webgl');
  const w = canvas.width, h = canvas.height, px = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
  return px;
}
function countColor(px, rgb, tol) {
  let n = 0;
  for (let i = 0; i < px.length; i += 4)
    if (Math.abs(px[i] - rgb[0]) <= tol && Math.abs(px[i + 1] - rgb[1]) <= tol && Math.abs(px[i + 2] - rgb[2]) <= tol) n++;
  return n;
}
function selfTest() {
  const r = { kind: data.kind, plots: plots.length, plots_drawn: 0, series_pixels: [] };
  for (const p of plots) {
    const c = p.u.ctx.canvas;
    const img = p.u.ctx.getImageData(0, 0, c.width, c.height).data;
    const stroke = p.u.series[1].stroke;
    const hex = typeof stroke === 'function' ? stroke(p.u, 1) : stroke;
    const rgb = [1, 3, 5].map(i => parseInt(hex.slice(i, i + 2), 16));
    const n = countColor(img, rgb, 40);
    r.series_pixels.push(n);
    if (n > 20) r.plots_drawn++;
  }
  if (viewer) {
    const v = viewer, m = v.motion;
    // The controller with the largest cuff force: its arrows are the longest.
    let c = v.controllerSelect.value, cF = -1;
    for (const [name, run] of Object.entries(m.controllers)) {
      for (const f of run.cuff_forces) for (let i = 0; i + 2 < f.length; i += 3) {
        const s = Math.hypot(f[i], f[i + 1], f[i + 2]);
        if (s > cF) { cF = s; c = name; }
      }
    }
    v.controllerSelect.value = c;
    const T = m.t;
    setTime(T[Math.floor(0.25 * (T.length - 1))]);
    const a = canvasPixels(v.canvas);
    setTime(T[Math.floor(0.75 * (T.length - 1))]);
    const b = canvasPixels(v.canvas);
    let differ = 0, nonBackground = 0;
    for (let i = 0; i < a.length; i += 4) {
      if (a[i] !== b[i] || a[i + 1] !== b[i + 1] || a[i + 2] !== b[i + 2]) differ++;
      if (Math.abs(a[i] - 0xf4) > 8 || Math.abs(a[i + 1] - 0xf6) > 8 || Math.abs(a[i + 2] - 0xf8) > 8) nonBackground++;
    }
    // The frame with the largest cuff force of the shown controller: every arrow there is drawn
    // with length |f| / (N per cm), and its magenta pixels vanish when the forces are switched off.
    let best = 0, bestF = 0;
    m.controllers[c].cuff_forces.forEach((f, k) => {
      let s = 0;
      for (let i = 0; i + 2 < f.length; i += 3) s = Math.max(s, Math.hypot(f[i], f[i + 1], f[i + 2]));
      if (s > bestF) { bestF = s; best = k; }
    });
    setTime(T[best]);
    const arrows = v.state.arrowLengths.map(x => ({ ...x }));
    const withArrows = countColor(canvasPixels(v.canvas), [255, 0, 255], 30);
    v.showForces.checked = false;
    v.draw();
    const withoutArrows = countColor(canvasPixels(v.canvas), [255, 0, 255], 30);
    v.showForces.checked = true;
    v.draw();
    r.viewer = {
      controller: c, canvas: [v.canvas.width, v.canvas.height], non_background_pixels: nonBackground,
      pixels_differing_between_times: differ, times: [T[Math.floor(0.25 * (T.length - 1))], T[Math.floor(0.75 * (T.length - 1))]],
      max_force_time: T[best], max_force: bestF, newtons_per_cm: v.newtonsPerCm, arrows,
      arrow_pixels: withArrows, arrow_pixels_forces_off: withoutArrows,
    };
  }
  r.errors = window.exozeroErrors.slice();
  const pre = el('pre', { id: 'selftest' }, JSON.stringify(r));
  document.body.append(pre);
  document.title = 'selftest done';
}
if (location.hash === '#selftest') setTimeout(selfTest, 300);
