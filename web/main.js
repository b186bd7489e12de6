// mograph in the browser: wires the panels to the WASM session that lives in a Web Worker.
// window.appStatus tells tests (and the curious) what the page is doing.
import { WorkerClient } from './client.js';
import { View3D } from './panels/view3d.js';
import { Playback } from './panels/playback.js';
import { Curve } from './panels/curve.js';
import { GraphView } from './panels/graph-view.js';
import { GridView } from './panels/grid-view.js';
import { RowsEditor, Compass, PRESETS } from './panels/schedule.js';
import { DataPanel, readParams, readLoadOptions, sortForLoading } from './panels/data.js';
import { Messages } from './panels/messages.js';
import { ServerApi } from './server-api.js';
import { BrowserCompute, ServerCompute } from './compute.js';
import { loadDroppedFiles } from './anim-import.js';
import { attachCharacter } from './panels/character.js';
import { attachGltfExport } from './panels/export.js';

const $ = (id) => document.getElementById(id);
const status = (window.appStatus = {
  ready: false, error: null, webgl: 0, framesDrawn: 0, rafCount: 0, busy: null,
  motions: [], graph: null, clip: null, training: null, curvePoints: 0, hash: null,
  replay: null, errors: 0, lastError: null, steering: false,
  // Grid passes of the worker's WASM module, and graphs built there: one pass per build.
  gridPasses: 0, browserBuilds: 0,
  // Compute on mograph-server: available once GET /api/health answers; ids and the server's hash.
  server: { available: false, mode: 'browser', graphId: null, summary: null, policyId: null, qHash: null },
});
const messages = new Messages($('messages'));
const setStatus = (text) => { $('status').textContent = text; };
function reportError(e) {
  messages.error(e);
  status.errors++;
  status.lastError = String(e?.message ?? e);
}

// ---- panels -----------------------------------------------------------------------------------
let view;
try {
  view = new View3D($('view3d'));
  status.webgl = view.webglVersion;
  view.character = attachCharacter(view, { lineToggle: $('skeleton-toggle'), note: $('contact-note'), status });
} catch (e) {
  status.error = `WebGL is not available: ${e.message}`;
  reportError(status.error);
}
const playback = new Playback({ button: $('play-button'), scrub: $('scrub'), speed: $('speed'), counter: $('frame-counter') });
const curve = new Curve($('curve'));
const graphView = new GraphView($('graph-canvas'), $('graph-note'));
const gridView = new GridView($('grid-canvas'), $('grid-note'));
const trainRows = new RowsEditor($('train-rows'), $('train-add'), { amountLabel: 'episodes', defaultAmount: 1000 });
const replayRows = new RowsEditor($('replay-rows'), $('replay-add'), { amountLabel: 'steps', defaultAmount: 20 });
trainRows.setRows(PRESETS['exp1']);
replayRows.setRows([[150, '+x']]);

const worker = new WorkerClient(new URL('./worker.js', import.meta.url));
worker.onFatal = (e) => { status.error = e.message; reportError(e); setStatus('the WASM module failed'); };

// One long job at a time from the buttons (the worker queues anyway); this keeps buttons honest.
async function job(name, fn) {
  if (status.busy) { messages.info(`busy: ${status.busy} is running`); return; }
  status.busy = name;
  document.body.classList.add('busy');
  try {
    return await fn();
  } catch (e) {
    reportError(e);
  } finally {
    status.busy = null;
    document.body.classList.remove('busy');
  }
}

// ---- what the 3D view plays -------------------------------------------------------------------
let clip = null;
function play(c, label, options = {}) {
  clip = c;
  status.clip = { label, frames: c.frames, joints: c.joints, fps: c.fps };
  view?.setClip(c);
  playback.setClip(c.frames, c.fps, options);
  $('view-label').textContent = label;
}

async function showMotion(i) {
  const f = await worker.call('motionFrames', { index: i });
  play(f, `${status.motions[i]?.name ?? 'motion'} (source clip)`);
}

// ---- data and graph ---------------------------------------------------------------------------
function resetLearning() {
  curve.reset();
  status.training = null;
  status.curvePoints = 0;
  status.hash = null;
  $('train-progress').style.width = '0';
  $('train-note').textContent = '';
}

async function afterLoad(r) {
  status.motions = r.motions;
  status.graph = null;
  data.showMotions(r.motions);
  resetLearning();
  await showMotion(0);
  await buildGraph();
}

const buildProgress = (p, where = '') => {
  $('build-progress').style.width = `${Math.round(p.fraction * 100)}%`;
  setStatus(`${where}${p.stage} ${Math.round(p.fraction * 100)}%`);
};

// Browser or server: one interface (compute.js), one request shape, one summary shape.
const computeOn = () => (status.server.mode === 'server' ? serverCompute : browserCompute);
const counts = (s) => ({ node_count: s.node_count, edge_count: s.edge_count, transition_count: s.transition_count });
const noteDeprecated = (list) => { for (const d of list ?? []) messages.info(`deprecated: ${d}`); };

async function buildGraph() {
  const compute = computeOn();
  $('build-progress').style.width = '0';
  $('graph-summary').textContent = 'building…';
  setStatus('building the motion graph…');
  try {
    // the server loads its datasets per request, so the load options travel with the graph params
    const params = compute.where === 'server' ? { ...readParams(), ...readLoadOptions() } : readParams();
    const r = await compute.buildGraph(params, buildProgress);
    noteDeprecated(r.deprecated);
    if (compute.where === 'browser') status.browserBuilds++;
    status.server.graphId = r.graphId ?? null;
    status.server.summary = r.graphId ? counts(r.summary) : null;
    if (r.motions) {  // a server graph: the worker's motions are now its clips
      status.motions = r.motions;
      data.showMotions(r.motions);
    }
    await showGraph(r, compute.where);
  } catch (e) {
    status.graph = null;
    $('graph-summary').textContent = 'no graph';
    setStatus('no graph');
    throw e;
  }
  if (compute.where === 'server') await showMotion(0);
}

async function showGraph(r, source) {
  const s = r.summary;
  status.graph = { ...counts(s), seconds: r.seconds, source };
  status.gridPasses = r.gridPasses;
  $('build-progress').style.width = '100%';
  $('graph-summary').textContent = `${s.node_count} nodes, ${s.edge_count} edges (${s.transition_count} transitions) in ${r.seconds.toFixed(2)} s${r.where}`;
  graphView.setGraph(s);
  $('graph-note').textContent = `${s.node_count} nodes and ${s.edge_count} edges in the largest strongly connected component`;
  try {  // the grid picture is a view: if it fails, the graph still stands
    await gridView.setGrid(r.grid, s.clips.map((c) => c.name));
  } catch (e) {
    reportError(`distance grid: ${e.message ?? e}`);
  }
  resetLearning();
  setStatus('graph ready');
}

const data = new DataPanel({
  dropZone: $('drop-zone'), input: $('file-input'), walkerButton: $('walker-button'), list: $('motion-list'),
  onWalker: () => job('loading', async () => {
    if (status.server.mode === 'server') $('server-dataset').value = 'walker';
    await afterLoad(await worker.call('loadWalker'));
  }),
  onFiles: (files) => job('loading', async () => {
    if (status.server.mode === 'server') {  // the server builds only its own datasets
      setComputeMode('browser');
      messages.info('uploaded files are computed in the browser (switched Compute to "in the browser")');
    }
    setStatus(`reading ${files.length} file(s)…`);
    const sorted = sortForLoading(files);
    const payload = await Promise.all(sorted.map(async (f) => ({ name: f.name, bytes: await f.arrayBuffer() })));
    let r;
    try {
      r = await loadDroppedFiles(worker, payload, readParams().fps, readLoadOptions());  // glTF/FBX: sampled by three.js
    } catch (e) {
      setStatus('ready');
      throw e;  // the old motions and graph stay as they were
    }
    messages.info(`loaded ${r.motions.map((m) => m.name).join(', ')}`);
    await afterLoad(r);
  }),
  onSelect: (i) => job('loading', () => showMotion(i)),
});
$('build-button').onclick = () => job('building', buildGraph);

// ---- compute: in the browser | on the server --------------------------------------------------
const api = new ServerApi();
const browserCompute = new BrowserCompute(worker);
const serverCompute = new ServerCompute(api, worker, () => $('server-dataset').value || 'walker');
function setComputeMode(mode) {
  status.server.mode = mode;
  $(mode === 'server' ? 'compute-server' : 'compute-browser').checked = true;
  $('server-dataset').hidden = mode !== 'server';
}
for (const id of ['compute-browser', 'compute-server']) $(id).onchange = () => setComputeMode($('compute-server').checked ? 'server' : 'browser');
// Enabled only when the page comes from mograph-server; a plain static server keeps the tooltip.
const serverCheck = api.health().then(async (h) => {
  if (!h) { $('compute-switch').classList.add('off'); return; }
  const { datasets: sets } = await api.json('/datasets');
  const select = $('server-dataset');
  for (const d of sets) {
    if (d.motions) for (const m of d.motions) select.append(new Option(`${d.name} · ${m.name}`, m.id));
    else select.append(new Option(d.kind === 'builtin' ? 'built-in walker' : `${d.name} (${d.format})`, d.id));
  }
  status.server.available = true;
  $('compute-server').disabled = false;
  $('compute-switch').title = `mograph-server answers (graph format ${h.graph_format_version}): build graphs and train policies there`;
}).catch((e) => reportError(e));

// ---- training ---------------------------------------------------------------------------------
// A preset also sets a replay that visits its directions in order (exp 2-2 draws a square).
for (const b of document.querySelectorAll('[data-preset]')) b.onclick = () => {
  const rows = PRESETS[b.dataset.preset];
  trainRows.setRows(rows);
  replayRows.setRows(rows.length === 1 ? [[150, rows[0][1]]] : rows.map(([, d]) => [60, d]));
};

// The training spec in the core's dialect (params_json.hpp), the same for the worker and the server.
const readSpec = () => ({ schedule: trainRows.text(), mode: $('t-mode').value, seed: Number($('t-seed').value),
  max_steps: Number($('t-steps').value) });

async function train() {
  const compute = computeOn();
  if (!status.graph) throw new Error('build a motion graph first (Data → Build graph)');
  if (compute.where === 'server' && status.graph.source !== 'server')
    throw new Error('build the graph on the server first (Compute: on the server, then Data → Build graph)');
  const spec = readSpec();
  resetLearning();
  const total = trainRows.total();
  $('cancel-button').disabled = compute.where !== 'browser';  // a server job runs to its end
  status.training = { done: 0, total, running: true, episodesPerSecond: 0, ...(compute.where === 'server' ? { where: 'server' } : {}) };
  setStatus(compute.where === 'server' ? 'training on the server…' : 'training…');
  let r;
  try {
    r = await compute.train(spec, (p) => {
      if (p.returns) curve.add(p.returns);
      status.curvePoints = curve.points;
      Object.assign(status.training, { done: p.done, total: p.total, episodesPerSecond: p.episodesPerSecond ?? 0 });
      $('train-progress').style.width = `${(100 * p.done) / p.total}%`;
      $('train-note').textContent = `${compute.where === 'server' ? 'server: ' : ''}${p.done} / ${p.total} episodes` +
        (p.episodesPerSecond ? ` · ${Math.round(p.episodesPerSecond)} episodes/s` : '');
    }, { total, graphId: status.server.graphId });
  } catch (e) {
    setStatus(compute.where === 'server' ? 'training on the server failed' : 'training failed');
    throw e;
  } finally {
    $('cancel-button').disabled = true;
    if (status.training) status.training.running = false;
  }
  showTrained(r);
  await replay();
}

// The finished run: the curve (the server's arrives whole), the hash, the note.
function showTrained(r) {
  noteDeprecated(r.deprecated);
  if (r.curve) curve.add(r.curve);
  status.curvePoints = curve.points;
  status.hash = r.q_hash;
  Object.assign(status.training, { done: r.done, running: false, seconds: r.seconds, cancelled: r.cancelled });
  $('train-progress').style.width = '100%';
  if (r.where === 'server') {
    // The Q-table hash is recomputed here from the loaded values: equal only if every bit came.
    Object.assign(status.server, { policyId: r.policyId, qHash: r.server_q_hash });
    const same = r.q_hash === r.server_q_hash;
    $('train-note').textContent = `${r.done} episodes on the server (${r.seconds.toFixed(2)} s with the download) · ` +
      `Q-table here ${r.q_hash}, server ${r.server_q_hash}${same ? ' (same bits)' : ' (DIFFERENT)'}`;
    if (!same) reportError(`the loaded Q-table hash ${r.q_hash} differs from the server's ${r.server_q_hash}`);
    setStatus('trained on the server');
  } else {
    $('train-note').textContent = `${r.done} episodes in ${r.seconds.toFixed(2)} s (${Math.round(r.done / r.seconds)}/s) · Q-table ${r.q_hash}${r.cancelled ? ' · stopped' : ''}`;
    setStatus('trained');
  }
}
$('train-button').onclick = () => job('training', train);
$('cancel-button').onclick = () => worker.call('cancel');
$('vi-button').onclick = () => job('value iteration', async () => {
  if (!status.graph) throw new Error('build a motion graph first (Data → Build graph)');
  const r = await worker.call('valueIteration');
  status.hash = r.q_hash;
  $('train-note').textContent = `value iteration (relative mode): ${r.iterations} sweeps, model mean reward ${r.mean_reward.toFixed(3)} · Q-table ${r.q_hash}`;
  await replay();
});

// ---- replay and export ------------------------------------------------------------------------
async function replay() {
  const r = await worker.call('rollout', { schedule: replayRows.text(), seed: Number($('t-seed').value) });
  const c = { ...r.frames, trajectory: r.trajectory, target: r.target, edge: r.edge };
  const J = c.joints, last = (c.frames - 1) * J * 3;
  status.replay = { frames: c.frames, steps: r.steps, meanReward: r.meanReward,
    startX: c.xyz[0], startZ: c.xyz[2], endX: c.xyz[last], endZ: c.xyz[last + 2] };
  play(c, `replay ${replayRows.text()} · mean reward ${r.meanReward.toFixed(3)}`);
}
$('replay-button').onclick = () => job('replay', replay);
attachGltfExport({ button: $('export-gltf-button'), worker, job, messages, status });
$('export-button').onclick = () => job('export', async () => {
  const text = await worker.call('exportBvh');
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([text], { type: 'text/plain' }));
  a.download = 'mograph-rollout.bvh';
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
  messages.info(`exported ${text.split('\n').length} lines of BVH`);
});

// ---- interactive steering (relative-mode policy, one edge at a time) -------------------------
const compass = new Compass($('compass'), (a) => { steerAngle = a; });
let steerAngle = 0, steerNext = null, steerTrail = [];
async function steerStep() {
  return worker.call('steer', { angle: steerAngle });
}
function playSteer(seg) {
  for (let f = 0; f < seg.frames.frames; f++) steerTrail.push(seg.trajectory[f * 3], 0, seg.trajectory[f * 3 + 2]);
  if (steerTrail.length > 3 * 3000) steerTrail = steerTrail.slice(-3 * 3000);
  const c = { ...seg.frames, trajectory: new Float32Array(steerTrail), target: seg.target, edge: seg.edge };
  const asked = (Math.atan2(seg.target[1], seg.target[0]) * 180) / Math.PI;  // what this edge was chosen for
  play(c, `steering toward ${Math.round((asked + 360) % 360)}° (+x = 0°, +z = 90°)`, { loop: false });
  steerNext = steerStep();  // fetch the next edge while this one plays
}
playback.onEnd = async () => {
  if (!status.steering || !steerNext) return;
  const next = steerNext;
  steerNext = null;
  try { playSteer(await next); } catch (e) { reportError(e); stopSteering(); }
};
function stopSteering() { status.steering = false; $('steer-toggle').checked = false; steerNext = null; }
$('steer-toggle').onchange = () => job('steering', async () => {
  if (!$('steer-toggle').checked) return stopSteering();
  if (!status.graph) { stopSteering(); throw new Error('build a motion graph first'); }
  setStatus('steering: computing the relative-mode policy…');
  await worker.call('steerReset');
  status.steering = true;
  steerTrail = [];
  playSteer(await steerStep());
  setStatus('steering');
});
window.addEventListener('keydown', (e) => {
  if (e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement) return;
  if (e.key === ' ') { playback.toggle(); e.preventDefault(); return; }
  const keys = { ArrowUp: 0, w: 0, W: 0, ArrowLeft: 1, a: 1, A: 1, ArrowDown: 2, s: 2, S: 2, ArrowRight: 3, d: 3, D: 3 };
  if (!(e.key in keys) || !view) return;
  // Directions relative to the camera: up = away from the camera on the ground.
  const dir = view.camera.getWorldDirection(new (view.camera.position.constructor)());
  const forward = Math.atan2(dir.z, dir.x);
  compass.set(forward - (keys[e.key] * Math.PI) / 2);
  e.preventDefault();
});

// ---- view options and the animation loop ------------------------------------------------------
$('follow-toggle').onchange = () => view?.setFollow($('follow-toggle').checked);
$('trail-toggle').onchange = () => view?.setTrail($('trail-toggle').checked);

let lastT = performance.now();
function frame(t) {
  status.rafCount++;
  const dt = Math.min(0.1, (t - lastT) / 1000);
  lastT = t;
  const f = playback.tick(dt);
  if (view) {
    if (clip) view.showFrame(f);
    if (status.steering) {  // the arrow follows the compass at once, before the next edge starts
      view.arrow.visible = true;
      view.arrow.setDirection(new (view.arrow.position.constructor)(Math.cos(steerAngle), 0, Math.sin(steerAngle)));
    }
    view.render();
    status.framesDrawn = view.framesDrawn;
  }
  if (clip?.edge) graphView.setCurrentEdge(clip.edge[f]);
  graphView.draw();
  curve.draw();
  requestAnimationFrame(frame);
}
requestAnimationFrame(frame);

// ---- start: the built-in walker ---------------------------------------------------------------
setStatus('loading the WASM core…');
try {
  await worker.call('init');
  await job('loading', async () => afterLoad(await worker.call('loadWalker')));
  await serverCheck;
  status.ready = status.webgl > 0;
  setStatus('ready');
} catch (e) {
  status.error = String(e?.message ?? e);
  reportError(e);
}
window.app = { worker, api, browserCompute, serverCompute, view, playback, curve, graphView, gridView, trainRows, replayRows, messages };
