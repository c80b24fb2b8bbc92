// Cover-it web UI: projects, the 3D view with its editing tools, the layout, the fold
// animation, the print and the machine jobs, all through coveritd's API (docs/web.md).
import { api, get, post, token, setToken, download, fetchBytes, followEvents, ApiError } from './api.js';
import { View3D } from './view3d.js';
import { Layout2D } from './layout2d.js';

const $ = (id) => document.getElementById(id);

const state = {
  project: null,      // GET projects/ID
  charts: null,       // the last charts answer
  tool: 'orbit',
  layout: null,
  layoutRevision: -1,
  devices: [],
  jobs: new Map(),
  busy: false,
  lastSeedLatencyMs: null,
  latencies: [],
};
const view = new View3D($('canvas3d'));
// For the browser test and for curious users: the app's state and the 3D view.
state.view = view;
window.__coverit = state;
const layout = new Layout2D($('layout-svg'), {
  onMove: async (index, dx, dy, rotate) => {
    const L = await post(`projects/${state.project.id}/layout/move`, { index, dx_mm: dx, dy_mm: dy, rotate_deg: rotate });
    showLayout(L);
    return L;
  },
  onCheck: (index, dx, dy) => post(`projects/${state.project.id}/layout/move`, { index, dx_mm: dx, dy_mm: dy, check: true }),
  onMessage: (text, kind) => layoutMessage(text, kind),
});
state.layoutView = layout;
layout.onSelect = (i) => { $('rotate').disabled = i === null; };

// ---- messages ---------------------------------------------------------------------------

let toastTimer = null;
function toast(text, bad = false) {
  const t = $('toast');
  t.textContent = text;
  t.className = 'toast' + (bad ? ' bad' : '');
  t.hidden = false;
  clearTimeout(toastTimer);
  toastTimer = setTimeout(() => { t.hidden = true; }, bad ? 6000 : 2500);
}

function layoutMessage(text, kind = '') {
  const m = $('layout-msg');
  m.textContent = text;
  m.className = 'layout-msg ' + kind;
}

async function guarded(fn) {
  try {
    return await fn();
  } catch (e) {
    if (e instanceof ApiError && e.status === 401) askToken();
    else toast(e.message || String(e), true);
    throw e;
  }
}

// ---- token ------------------------------------------------------------------------------

function askToken() {
  $('token-modal').hidden = false;
  $('token-input').focus();
}
$('token-form').addEventListener('submit', (e) => {
  e.preventDefault();
  setToken($('token-input').value);
  $('token-modal').hidden = true;
  start();
});

// ---- projects ---------------------------------------------------------------------------

async function refreshProjectList(selected) {
  const { projects } = await get('projects');
  const sel = $('project-select');
  sel.innerHTML = '';
  if (!projects.length) sel.append(new Option('No project yet', ''));
  for (const p of projects) sel.append(new Option(`${p.name} (#${p.id})`, p.id));
  if (selected) sel.value = selected;
  return projects;
}

async function openProject(id) {
  view.stopFold();
  const p = await get(`projects/${id}`);
  const m = await get(`projects/${id}/mesh`);
  state.project = p;
  state.layout = null;
  state.layoutRevision = -1;
  localStorage.setItem('coverit.project', id);
  view.setMesh(m, p.project.mesh.up || '+y');
  applyCharts(m);
  syncControls(p);
  showPrint(p.print);
  $('project-select').value = id;
  if (!$('view-layout').hidden) await loadLayout();
  updateAnimPatches();
}

async function newProject(body) {
  const p = await guarded(() => post('projects', body));
  await refreshProjectList(p.id);
  await openProject(p.id);
  toast(`Project “${p.name}”: ${p.faces} faces, ${p.charts} charts`);
}

$('new-bunny').addEventListener('click', () => newProject({ model: 'bunny' }));
$('upload').addEventListener('change', async (e) => {
  const f = e.target.files[0];
  if (!f) return;
  const bytes = new Uint8Array(await f.arrayBuffer());
  let bin = '';
  for (let i = 0; i < bytes.length; i += 0x8000) bin += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  await newProject({ name: f.name.replace(/\.[^.]+$/, ''), size_mm: 100, file: { name: f.name, content_base64: btoa(bin) } });
  e.target.value = '';
});
$('project-select').addEventListener('change', (e) => { if (e.target.value) guarded(() => openProject(e.target.value)); });

// ---- charts -----------------------------------------------------------------------------

function applyCharts(c) {
  state.charts = c;
  view.setCharts(c);
  view.setConstraints(c.constraints);
  $('chart-count').textContent = `${c.charts} charts`;
  $('chart-count').dataset.charts = c.charts;
  $('chart-count').dataset.revision = c.revision;
  $('seg-time').textContent = `segmented in ${c.ms.toFixed(0)} ms${c.warm ? ' (warm)' : ''}`;
  $('undo').disabled = !c.can_undo;
  $('redo').disabled = !c.can_redo;
  const k = c.constraints;
  const hard = c.hard_edges.length / 2;
  $('constraints').innerHTML =
    `<div>${k.seeds.length} seed${k.seeds.length === 1 ? '' : 's'} · ${k.seams.length} seam${k.seams.length === 1 ? '' : 's'} (${hard} edges)</div>` +
    `<div>${k.smoothing.length} smoothing region${k.smoothing.length === 1 ? '' : 's'} · ${k.planes.length} plane${k.planes.length === 1 ? '' : 's'}</div>`;
  $('legend').textContent = `${c.charts} charts · dark lines: seams · red: your hard seams · white balls: seeds`;
  if (state.project) state.project.revision = c.revision;
}

/// One edit (or a list) → the new charts, drawn; returns the answer.
async function edit(body) {
  if (!state.project) return null;
  const t0 = performance.now();
  const c = await guarded(() => post(`projects/${state.project.id}/edits`, body));
  const t1 = performance.now();
  applyCharts(c);
  c.client_ms = { request: t1 - t0, apply: performance.now() - t1 };
  if (!$('view-layout').hidden) loadLayout();
  return c;
}

$('undo').addEventListener('click', () => history('undo'));
$('redo').addEventListener('click', () => history('redo'));
async function history(op) {
  if (!state.project) return;
  const c = await guarded(() => post(`projects/${state.project.id}/${op}`));
  applyCharts(c);
  await refreshProject();
}
window.addEventListener('keydown', (e) => {
  if (e.target.tagName === 'INPUT' || e.target.tagName === 'SELECT') return;
  if ((e.ctrlKey || e.metaKey) && e.key.toLowerCase() === 'z') { e.preventDefault(); history(e.shiftKey ? 'redo' : 'undo'); }
  if (e.key === 'r' && !$('view-layout').hidden) layout.rotateSelected(90);
});
$('clear').addEventListener('click', () => edit({ op: 'clear' }));

async function refreshProject() {
  state.project = await get(`projects/${state.project.id}`);
  syncControls(state.project);
}

// ---- controls: material, tolerance, weights ---------------------------------------------

async function loadMaterials() {
  const { materials } = await get('materials');
  state.materials = materials;
  const sel = $('material');
  sel.innerHTML = '';
  for (const m of materials) sel.append(new Option(m.name, m.name));
}

function syncControls(p) {
  $('material').value = p.project.material;
  const m = p.material;
  $('material-meta').textContent = `${m.thickness_mm} mm thick · stretch limit ${m.stretch_limit}`;
  const tol = m.dev_tolerance;
  $('tolerance').value = Math.log10(tol);
  $('tol-out').textContent = tol.toPrecision(2);
  const s = p.project.segment || {};
  const w = (id, out, v) => { $(id).value = v; $(out).textContent = Number(v).toFixed(2); };
  w('w-compactness', 'wc-out', s.weight_compactness ?? 0.25);
  w('w-smoothness', 'ws-out', s.weight_smoothness ?? 0.5);
  w('w-visibility', 'wv-out', s.weight_visibility ?? 1);
  if (!$('offset').value || state.offsetFor !== p.id) { $('offset').value = m.thickness_mm; state.offsetFor = p.id; }
}

$('material').addEventListener('change', async (e) => { await edit({ op: 'material', name: e.target.value }); await refreshProject(); });
$('tolerance').addEventListener('input', (e) => { $('tol-out').textContent = (10 ** Number(e.target.value)).toPrecision(2); });
$('tolerance').addEventListener('change', async (e) => { await edit({ op: 'tolerance', value: 10 ** Number(e.target.value) }); await refreshProject(); });
for (const [id, out, key] of [['w-compactness', 'wc-out', 'compactness'], ['w-smoothness', 'ws-out', 'smoothness'], ['w-visibility', 'wv-out', 'visibility']]) {
  $(id).addEventListener('input', (e) => { $(out).textContent = Number(e.target.value).toFixed(2); });
  $(id).addEventListener('change', (e) => edit({ op: 'weights', [key]: Number(e.target.value) }));
}
$('brush').addEventListener('input', (e) => { $('brush-out').textContent = `${e.target.value} mm`; });

// ---- tools on the 3D view -------------------------------------------------------------

const hints = {
  orbit: 'Drag to orbit, wheel to zoom, right-drag to pan.',
  seed: 'Click the surface to place a seed; click a seed to remove it. Right-drag orbits.',
  seam: 'Drag along the surface to draw a hard seam (it follows mesh edges). Right-drag orbits.',
  erase: 'Drag over red seams to erase them. Right-drag orbits.',
  smooth: 'Drag to paint smoothing regions (brush radius below). Right-drag orbits.',
  ground: 'Click a face the model stands on.',
  wall: 'Click a face that faces a wall.',
};
function setTool(t) {
  state.tool = t;
  for (const b of document.querySelectorAll('#tools button')) b.classList.toggle('active', b.dataset.tool === t);
  $('tool-hint').textContent = hints[t];
  const c = view.controls;
  if (t === 'orbit') c.mouseButtons = { LEFT: 0, MIDDLE: 1, RIGHT: 2 };
  else c.mouseButtons = { LEFT: null, MIDDLE: 1, RIGHT: 0 };
}
for (const b of document.querySelectorAll('#tools button')) b.addEventListener('click', () => setTool(b.dataset.tool));
$('canvas3d').addEventListener('contextmenu', (e) => e.preventDefault());

let stroke = null;
const canvas = $('canvas3d');
canvas.addEventListener('pointerdown', (e) => {
  if (e.button !== 0 || state.tool === 'orbit' || !state.project || view.anim) return;
  const hit = view.pick(e);
  if (['seam', 'erase', 'smooth'].includes(state.tool)) {
    stroke = { points: [], verts: [], lastVert: -1 };
    canvas.setPointerCapture(e.pointerId);
    if (hit && hit.face !== undefined) addStrokePoint(hit);
    return;
  }
  stroke = { click: hit };
});
canvas.addEventListener('pointermove', (e) => {
  if (!stroke || stroke.click !== undefined) return;
  const hit = view.pick(e);
  if (hit && hit.face !== undefined) addStrokePoint(hit);
});
function addStrokePoint(hit) {
  const p = [hit.point.x, hit.point.y, hit.point.z];
  if (state.tool === 'seam') {
    const [v, pos] = view.nearestVertex(hit.face, hit.point);
    if (v !== stroke.lastVert) { stroke.verts.push(pos); stroke.lastVert = v; }
    view.setStroke(stroke.verts, 0xff2d55);
  } else {
    const r = Number($('brush').value);
    const last = stroke.points[stroke.points.length - 1];
    if (!last || Math.hypot(p[0] - last[0], p[1] - last[1], p[2] - last[2]) > (state.tool === 'smooth' ? r * 0.7 : r * 0.3)) stroke.points.push(p);
    view.setStroke(stroke.points, state.tool === 'smooth' ? 0x4dabf7 : 0x868e96);
  }
}
canvas.addEventListener('pointerup', async () => {
  const s = stroke;
  stroke = null;
  if (!s) return;
  view.setStroke(null);
  // A click happens at the release: the latency counts from here.
  if (s.click !== undefined) return clickTool(s.click, performance.now());
  if (state.tool === 'seam' && s.verts.length >= 2) await edit({ op: 'seam_add', points: s.verts });
  else if (state.tool === 'smooth' && s.points.length) await edit({ edits: s.points.map((p) => ({ op: 'smooth_add', point: p, radius_mm: Number($('brush').value) })) });
  else if (state.tool === 'erase' && s.points.length) await eraseSeams(s.points);
});

// Removes every user seam that passes within the brush radius of the stroke.
async function eraseSeams(points) {
  const r = Number($('brush').value);
  const seams = state.charts.constraints.seams;
  const near = (a, b, p) => {
    const ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]], ap = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    const l2 = ab[0] ** 2 + ab[1] ** 2 + ab[2] ** 2;
    const t = l2 > 0 ? Math.max(0, Math.min(1, (ab[0] * ap[0] + ab[1] * ap[1] + ab[2] * ap[2]) / l2)) : 0;
    return Math.hypot(ap[0] - t * ab[0], ap[1] - t * ab[1], ap[2] - t * ab[2]) <= r;
  };
  const hit = [];
  seams.forEach((s, i) => {
    const pts = s.points_mm;
    if (points.some((p) => pts.some((q, k) => k + 1 < pts.length && near(q, pts[k + 1], p)))) hit.push(i);
  });
  if (!hit.length) return toast('No seam of yours under the brush (only red seams can be erased)');
  await edit({ edits: hit.sort((a, b) => b - a).map((index) => ({ op: 'seam_remove', index })) });
}

async function clickTool(hit, t0) {
  if (!hit) return;
  if (state.tool === 'seed') {
    const body = hit.seed !== undefined ? { op: 'seed_remove', index: hit.seed } : { op: 'seed_add', point: [hit.point.x, hit.point.y, hit.point.z] };
    const c = await edit(body);
    if (!c) return;
    // Latency: click → the new charts drawn on screen (drawn now, shown at the next frame).
    const tr = performance.now();
    view.render();
    const render = performance.now() - tr;
    await new Promise((r) => requestAnimationFrame(r));
    const ms = performance.now() - t0;
    state.lastSeedLatencyMs = ms;
    state.latencies.push({ ms, server_ms: c.ms, request_ms: c.client_ms.request, apply_ms: c.client_ms.apply, render_ms: render, charts: c.charts });
    $('seg-time').textContent = `click → charts ${ms.toFixed(0)} ms (segment ${c.ms.toFixed(0)} ms)`;
  } else if ((state.tool === 'ground' || state.tool === 'wall') && hit.face !== undefined) {
    await edit({ op: 'plane_add', face: hit.face, ground: state.tool === 'ground' });
    await refreshProject();
  }
}

// ---- views ------------------------------------------------------------------------------

for (const b of document.querySelectorAll('.tabs button'))
  b.addEventListener('click', () => {
    for (const o of document.querySelectorAll('.tabs button')) o.classList.toggle('active', o === b);
    $('view-model').hidden = b.dataset.view !== 'model';
    $('view-layout').hidden = b.dataset.view !== 'layout';
    if (b.dataset.view === 'layout') loadLayout();
    else view.resize();
  });

function showLayout(L) {
  state.layout = L;
  state.layoutRevision = L.revision;
  $('waste').textContent = `Waste ${(L.waste * 100).toFixed(1)} %`;
  $('waste').dataset.waste = L.waste;
  $('roll').textContent = `${L.patches} patches · ${L.sheet.width_mm.toFixed(0)} × ${L.sheet.length_mm.toFixed(0)} mm`;
}

async function loadLayout(force = false) {
  if (!state.project) return;
  if (!force && state.layout && state.layoutRevision === state.project.revision) return;
  layoutMessage('Flattening and nesting…');
  const w = Number($('sheet-width').value);
  const L = await guarded(() => get(`projects/${state.project.id}/layout?sheet_width_mm=${w}`));
  showLayout(L);
  layout.set(L);
  layoutMessage('Drag a patch to move it; select it and press R (or Rotate) to turn it.');
}
$('renest').addEventListener('click', async () => {
  if (!state.project) return;
  layoutMessage('Nesting…');
  $('renest').disabled = true;
  try {
    const L = await guarded(() => post(`projects/${state.project.id}/layout/nest`, { seconds: Number($('nest-seconds').value), sheet_width_mm: Number($('sheet-width').value) }));
    showLayout(L);
    layout.set(L);
    layoutMessage(`Re-nested: waste ${(L.waste * 100).toFixed(1)} %`, 'good');
  } finally {
    $('renest').disabled = false;
  }
});
$('sheet-width').addEventListener('change', () => loadLayout(true));
$('rotate').addEventListener('click', () => layout.rotateSelected(90));

// ---- fold animation ---------------------------------------------------------------------

async function updateAnimPatches() {
  const sel = $('anim-patch');
  sel.innerHTML = '';
  sel.append(new Option('patch…', ''));
  if (!state.project) return;
  const n = state.charts?.charts || 0;
  for (let i = 0; i < n; ++i) sel.append(new Option(`patch ${i}`, i));
}

async function playFold(one) {
  if (!state.project) return;
  document.querySelector('.tabs button[data-view=model]').click();
  toast('Preparing the fold animation…');
  const id = state.project.id;
  const guide = await guarded(() => get(`projects/${id}/guide`));
  const sel = $('anim-patch');
  const prev = sel.value;
  sel.innerHTML = '';
  sel.append(new Option('patch…', ''));
  guide.steps.forEach((s, k) => sel.append(new Option(`#${s.patch} (step ${k + 1})`, s.patch)));
  sel.value = prev;
  const glb = await guarded(() => fetchBytes(`projects/${id}/guide.glb`));
  $('anim-bar').hidden = false;
  $('anim-label').textContent = one === null ? `All ${guide.steps.length} patches` : `Patch #${one}`;
  const anim = await view.playFold(glb, guide.steps, guide.seconds_per_patch, one, (t, total) => { $('anim-time').value = total ? t / total : 0; });
  $('anim-time').oninput = (e) => anim.seek(Number(e.target.value));
}
$('play-all').addEventListener('click', () => playFold(null));
$('play-one').addEventListener('click', () => {
  const v = $('anim-patch').value;
  if (v === '') return toast('Pick a patch first');
  playFold(Number(v));
});
$('anim-stop').addEventListener('click', () => { view.stopFold(); $('anim-bar').hidden = true; });

// ---- print ------------------------------------------------------------------------------

$('make-print').addEventListener('click', async () => {
  if (!state.project) return;
  const b = $('make-print');
  b.disabled = true;
  b.textContent = 'Making the print…';
  $('print-result').textContent = 'Offsetting inward, simplifying and etching the grooves: up to a minute on a detailed model.';
  try {
    const body = { offset_mm: Number($('offset').value), groove_width_mm: Number($('groove-w').value), groove_depth_mm: Number($('groove-d').value) };
    const faces = Number($('simplify').value);
    if (faces > 0) body.simplify_faces = faces;
    const id = state.project.id;
    let r = await guarded(() => post(`projects/${id}/print`, body));
    // Made in the background: follow it.
    while (r.state === 'running') {
      b.textContent = `Making the print… ${r.stage || ''} ${Math.round((r.fraction || 0) * 100)} %`;
      await new Promise((res) => setTimeout(res, 700));
      r = await get(`projects/${id}/print`);
    }
    if (r.state === 'failed') throw new Error('print: ' + r.error);
    showPrint(r);
  } catch (e) {
    $('print-result').textContent = e.message || '';
  } finally {
    b.disabled = false;
    b.textContent = 'Make print';
  }
});

function showPrint(r) {
  if (!r || r.state !== 'done') { $('print-result').textContent = ''; $('print-files').innerHTML = ''; return; }
  const n = (v) => Number(v).toLocaleString('en-US');
  const lines = [`Offset ${r.offset_mm} mm: ${n(r.offset_faces)} faces`];
  if (r.simplified_faces) lines.push(`Simplified: ${n(r.simplified_faces)} faces (error ≈ ${r.simplify_error_mm.toFixed(2)} mm)`);
  lines.push(r.grooves ? `Grooves ${r.grooves.width_mm} × ${r.grooves.depth_mm} mm along ${r.grooves.seam_length_mm.toFixed(0)} mm of seams` : 'No grooves');
  lines.push(`Print: ${n(r.faces)} faces, made in ${(r.ms / 1000).toFixed(1)} s`);
  const box = $('print-result');
  box.innerHTML = '';
  for (const l of lines) { const d = document.createElement('div'); d.textContent = l; box.append(d); }
  const files = $('print-files');
  files.innerHTML = '';
  for (const f of r.files) {
    const a = document.createElement('button');
    a.textContent = '⬇ ' + f;
    a.addEventListener('click', () => guarded(() => download(`projects/${state.project.id}/files/${f}`, f)));
    files.append(a);
  }
}

// ---- machines and jobs ------------------------------------------------------------------

async function loadDevices() {
  const { devices } = await get('devices');
  state.devices = devices;
  const list = $('devices');
  list.innerHTML = devices.length ? '' : '<div class="meta">No devices configured (coveritd --config)</div>';
  for (const d of devices) {
    const row = document.createElement('div');
    row.className = 'device';
    row.innerHTML = `<span><b></b> <span class="meta"></span></span><span class="state ${d.status}">${d.status}${d.queued ? ` · ${d.queued} queued` : ''}</span>`;
    row.querySelector('b').textContent = d.name;
    row.querySelector('.meta').textContent = `${d.profile}${d.simulated ? ' (simulated)' : ''}`;
    list.append(row);
  }
  for (const [sel, kind] of [['cut-device', 'cutter'], ['print-device', 'printer']]) {
    const s = $(sel);
    const prev = s.value;
    s.innerHTML = '';
    const ds = devices.filter((d) => d.kind === kind);
    if (!ds.length) s.append(new Option(`no ${kind}`, ''));
    for (const d of ds) s.append(new Option(d.name, d.name));
    if (prev) s.value = prev;
  }
}

$('send-cut').addEventListener('click', () => send('cut', $('cut-device').value));
$('send-print').addEventListener('click', () => send('print', $('print-device').value));
async function send(kind, device) {
  if (!state.project) return;
  if (!device) return toast(`No ${kind === 'cut' ? 'cutter' : 'printer'} configured`, true);
  const job = await guarded(() => post(`projects/${state.project.id}/send`, { kind, device }));
  state.jobs.set(job.id, job);
  renderJobs();
  toast(`Job ${job.id}: ${kind} on ${device} queued`);
}

async function loadJobs() {
  const { jobs } = await get('jobs');
  for (const j of jobs) state.jobs.set(j.id, j);
  renderJobs();
}

function jobFraction(j) {
  if (j.state === 'done') return 1;
  const p = j.progress || {};
  if (p.paths_total) return p.paths_acked / p.paths_total;
  if (p.lines_total) return p.lines_acked / p.lines_total;
  return p.fraction || 0;
}

function renderJobs() {
  const box = $('jobs');
  box.innerHTML = '';
  const jobs = [...state.jobs.values()].sort((a, b) => b.id - a.id).slice(0, 12);
  if (!jobs.length) box.innerHTML = '<div class="meta">No jobs yet: send a cut or a print.</div>';
  for (const j of jobs) {
    const d = document.createElement('div');
    d.className = `job ${j.state}`;
    d.dataset.testid = `job-${j.id}`;
    d.setAttribute('data-testid', `job-${j.id}`);
    d.dataset.state = j.state;
    const p = j.progress || {};
    const detail = p.paths_total ? `${p.paths_acked}/${p.paths_total} paths` : p.lines_total ? `${p.lines_acked}/${p.lines_total} lines` : p.stage || '';
    d.innerHTML = `<div class="head"><b>#${j.id} ${j.kind}</b><span class="state ${j.state}">${j.state}</span></div>
      <div class="meta dev"></div><div class="bar"><div style="width:${(jobFraction(j) * 100).toFixed(1)}%"></div></div>
      <div class="meta">${detail}</div><div class="actions"></div>`;
    d.querySelector('.dev').textContent = `${j.device || 'prepare'}${j.error ? ' · ' + j.error : ''}`;
    const acts = d.querySelector('.actions');
    const act = (label, op) => {
      const b = document.createElement('button');
      b.textContent = label;
      b.addEventListener('click', async () => { const r = await guarded(() => post(`jobs/${j.id}/${op}`)); state.jobs.set(r.id, r); renderJobs(); });
      acts.append(b);
    };
    if (j.state === 'running') act('Pause', 'pause');
    if (j.state === 'paused' || j.state === 'interrupted') act('Resume', 'resume');
    if (['queued', 'running', 'paused', 'interrupted', 'preparing'].includes(j.state)) act('Cancel', 'cancel');
    if (['failed', 'cancelled', 'done'].includes(j.state)) act('Restart', 'restart');
    const names = new Set((j.artifacts || []).map((a) => a.name));
    if (j.input?.name) names.add(j.input.name);
    for (const n of names) {
      const b = document.createElement('button');
      b.textContent = '⬇ ' + n;
      const path = (j.artifacts || []).some((a) => a.name === n) ? `jobs/${j.id}/artifacts/${n}` : null;
      if (!path) continue;
      b.addEventListener('click', () => guarded(() => download(path, n)));
      acts.append(b);
    }
    box.append(d);
  }
}

const jobRefresh = new Map();
function onEvent(type, data) {
  const id = data.job;
  if (!id) return;
  // Events carry the change; the job itself is fetched (at most a few times a second).
  clearTimeout(jobRefresh.get(id));
  jobRefresh.set(id, setTimeout(async () => {
    try {
      const j = await get(`jobs/${id}`);
      state.jobs.set(j.id, j);
      renderJobs();
      loadDevices();
    } catch { /* gone */ }
  }, type === 'progress' ? 150 : 0));
}

// ---- start ------------------------------------------------------------------------------

let stopEvents = null;
async function start() {
  if (!token()) return askToken();
  try {
    await get('devices');
  } catch (e) {
    if (e.status === 401) return askToken();
    toast('coveritd is not answering: ' + e.message, true);
    return;
  }
  await loadMaterials();
  await loadDevices();
  await loadJobs();
  stopEvents?.();
  stopEvents = followEvents(onEvent);
  const projects = await refreshProjectList();
  const want = new URLSearchParams(location.search).get('project') || localStorage.getItem('coverit.project');
  const pick = projects.find((p) => p.id === want) || projects[projects.length - 1];
  if (pick) await openProject(pick.id);
  else $('legend').textContent = 'Start with “New: bunny” or upload a mesh.';
  document.body.dataset.ready = '1';
}
setTool('orbit');
start();
