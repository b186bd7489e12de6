// mograph in the browser: wires the panels to the WASM session that lives in a Web Worker.
// window.appStatus tells tests (and the curious) what the page is doing.
import { WorkerClient } from './client.js';
import { View3D } from './panels/view3d.js';
import { Playback } from './panels/playback.js';
import { Curve } from './panels/curve.js';
import { GraphPanel } from './panels/graph-panel.js';
import { GridView } from './panels/grid-view.js';
import { RowsEditor, Compass, PRESETS } from './panels/schedule.js';
import { DataPanel, readParams, readLoadOptions, sortForLoading } from './panels/data.js';
import { Messages } from './panels/messages.js';
import { PlanView, planFromReplay } from './panels/plan-view.js';
import { TransitionPreviewPanel } from './panels/transition-preview.js';
import { ComparePanel } from './panels/compare.js';
import { ExperimentsPanel } from './panels/experiments.js';
import { ServerApi } from './server-api.js';
import { BrowserCompute, ServerCompute } from './compute.js';
import { loadDroppedFiles } from './anim-import.js';
import { attachCharacter } from './panels/character.js';
import { attachGltfExport } from './panels/export.js';
import { decodeState, encodeState, scheduleRows } from './url-state.js';

const $ = (id) => document.getElementById(id);
const status = (window.appStatus = {
  ready: false, error: null, webgl: 0, framesDrawn: 0, rafCount: 0, busy: null,
  motions: [], graph: null, clip: null, training: null, curvePoints: 0, hash: null,
  replay: null, errors: 0, lastError: null, steering: false,
  // Grid passes of the worker's WASM module, and graphs built there: one pass per build.
  gridPasses: 0, browserBuilds: 0,
  // Compute on mograph-server: available once GET /api/health answers; ids and the server's hash.
  server: { available: false, mode: 'browser', graphId: null, summary: null, policyId: null, qHash: null },
  // The classroom panels: what the plan view shows, the graph panel's state, the last transition
  // preview, the runs kept for comparison, the experiments, the link, messages from the worker.
  plan: null, graphView: null, preview: null, compare: {}, experiments: {}, link: null, workerMessages: 0,
});
const messages = new Messages($('messages'));
const setStatus = (text) => { $('status').textContent = text; };
function reportError(e) {
  messages.error(e);
  status.errors++;
  status.lastError = String(e?.message ?? e);
}

// The worker picks the threaded WASM module when the page is cross-origin isolated (worker.js);
// ?threads=1 asks for the single-threaded one (to compare, or on a machine short of memory).
// Started before the panels, which then wait one task: Chromium starts a worker's thread only
// once the page's main thread is free, and the 3D view's WebGL setup holds it (0.4-0.7 s where
// WebGL runs in software). One trace (commit 1923a9f) had the module compiled 1.87 s after the
// page's start instead of 2.77 s; three later ones had the worker's thread start only after
// that setup's task (its first event 0.15-0.16 s after it ended), so what the wait buys varies.
const workerUrl = new URL('./worker.js', import.meta.url);
if (new URLSearchParams(location.search).get('threads') === '1') workerUrl.searchParams.set('threads', '1');
const worker = new WorkerClient(workerUrl);
worker.onFatal = (e) => { status.error = e.message; reportError(e); setStatus('the WASM module failed'); };
await new Promise((r) => setTimeout(r, 0));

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
const plan = new PlanView($('plan-host'), $('plan-note'));
const gridView = new GridView($('grid-canvas'), $('grid-note'), (entry) => job('preview', () => showPreview(entry)));
const trainRows = new RowsEditor($('train-rows'), $('train-add'), { amountLabel: 'episodes', defaultAmount: 1000 });
const replayRows = new RowsEditor($('replay-rows'), $('replay-add'), { amountLabel: 'steps', defaultAmount: 20 });
trainRows.setRows(PRESETS['exp1']);
replayRows.setRows([[150, '+x']]);
const compare = new ComparePanel($('compare-panel'), status.compare);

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

// ---- what the 3D view (and the plan view, in step) plays ----------------------------------------
let clip = null;
function play(c, label, options = {}) {
  clip = c;
  status.clip = { label, frames: c.frames, joints: c.joints, fps: c.fps, overlay: options.overlay ? options.overlay.frames : 0 };
  view?.setOverlay(options.overlay ?? null);
  view?.setClip(c);
  playback.setClip(c.frames, c.fps, options);
  $('view-label').textContent = label;
  const p = options.plan ?? planFromReplay({ frames: c, trajectory: c.trajectory ?? rootPath(c), segment: c.segment,
    labels: c.labels ?? [], angles: c.angles ?? [] });
  planOffset = options.planOffset ?? 0;
  plan.show(p, options.planTitle ?? label);
  status.plan = { source: options.source ?? 'motion', points: p.x.length, segments: p.labels.length, title: options.planTitle ?? label };
}
let planOffset = 0;  // steering: the plan holds the whole trail, the clip one edge of it

function rootPath(c) {
  const t = new Float32Array(c.frames * 3);
  for (let f = 0; f < c.frames; f++) { t[f * 3] = c.xyz[f * c.joints * 3]; t[f * 3 + 2] = c.xyz[f * c.joints * 3 + 2]; }
  return t;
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

async function afterLoad(r, dataset) {
  status.motions = r.motions;
  status.graph = null;
  status.dataset = dataset;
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
let summary = null;  // the graph summary (params_json.hpp) of the graph in the worker

async function buildGraph() {
  const compute = computeOn();
  $('build-progress').style.width = '0';
  $('graph-summary').textContent = 'building…';
  setStatus('building the motion graph…');
  // the server loads its datasets per request, so the load options travel with the graph params
  const params = compute.where === 'server' ? { ...readParams(), ...readLoadOptions() } : readParams();
  try {
    const r = await compute.buildGraph(params, buildProgress);
    noteDeprecated(r.deprecated);
    if (compute.where === 'browser') status.browserBuilds++;
    status.server.graphId = r.graphId ?? null;
    status.server.summary = r.graphId ? counts(r.summary) : null;
    if (r.motions) {  // a server graph: the worker's motions are now its clips
      status.motions = r.motions;
      data.showMotions(r.motions);
      status.dataset = `server:${$('server-dataset').value || 'walker'}`;
    }
    status.graphParams = params;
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
  summary = s;
  status.graph = { ...counts(s), seconds: r.seconds, core: r.core ?? null, source };
  status.gridPasses = r.gridPasses;
  $('build-progress').style.width = '100%';
  $('graph-summary').textContent = `${s.node_count} nodes, ${s.edge_count} edges (${s.transition_count} transitions) in ${r.seconds.toFixed(2)} s${r.where}`;
  graphPanel.setGraph(s);
  preview.setGraph(s);
  gridView.setEdges(s.edges);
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
    await afterLoad(await worker.call('loadWalker'), 'walker');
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
    await afterLoad(r, `upload:${sorted.map((f) => f.name).join(',')}`);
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
$('t-start').onchange = () => { $('t-start-node-label').hidden = $('t-start').value !== 'node'; };

function readStart() {
  const v = $('t-start').value;
  return v === 'node' ? `fixed:${Math.max(0, Math.floor(Number($('t-start-node').value)))}` : v;
}
function setStart(text) {
  const m = /^fixed:(\d+)$/.exec(text ?? '');
  $('t-start').value = m ? 'node' : text === 'fixed' ? 'fixed' : 'random';
  if (m) $('t-start-node').value = m[1];
  $('t-start-node-label').hidden = !m;
}

// The training spec in the core's dialect (params_json.hpp), the same for the worker and the server.
const readSpec = () => ({ schedule: trainRows.text(), mode: $('t-mode').value, seed: Number($('t-seed').value),
  max_steps: Number($('t-steps').value), start: readStart() });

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
  setPlanSource('replay');
  const rep = await replay();
  writeLink(spec);
  keepRun(spec, r, rep);
}

// The finished run: the curve (the server's arrives whole), the hash, the note.
function showTrained(r) {
  noteDeprecated(r.deprecated);
  if (r.curve) curve.add(r.curve);
  status.curvePoints = curve.points;
  status.hash = r.q_hash;
  Object.assign(status.training, { done: r.done, running: false, seconds: r.seconds, coreSeconds: r.coreSeconds ?? null,
    coreWindow: r.coreWindow ?? null, cancelled: r.cancelled });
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
  setPlanSource('replay');
  await replay();
});

// Every run since the page opened, for the compare panel.
function keepRun(spec, r, rep) {
  const steps = spec.max_steps, ys = curve.y.slice(-100);
  compare.add({ data: status.dataset ?? 'walker', params: status.graphParams ?? readParams(), spec, episodes: r.done,
    where: r.where === 'server' ? 'on the server' : 'in the browser', q_hash: r.q_hash, replay: rep.schedule,
    metrics: rep.metrics, last100: ys.length ? ys.reduce((a, b) => a + b, 0) / ys.length / steps : NaN,
    plan: rep.plan, nodes: status.graph?.node_count, edges: status.graph?.edge_count });
}

// ---- the link: the whole setup in the URL hash ------------------------------------------------
function linkState(spec) {
  return encodeState({ data: status.dataset ?? 'walker', params: status.graphParams ?? readParams(), spec, replay: replayRows.text() });
}
function writeLink(spec) {
  const hash = linkState(spec);
  history.replaceState(null, '', `#${hash}`);
  status.link = { hash };
  $('share-link').value = location.href;
}
$('share-button').onclick = async () => {
  try {
    writeLink(readSpec());
    $('share-link').select();
    await navigator.clipboard?.writeText(location.href).catch(() => {});
    messages.info('the link is in the box (and on the clipboard when the browser allows it)');
  } catch (e) {
    reportError(e);
  }
};

// Form fields from a link's state (before anything is built).
function applyLink(state) {
  const ids = { fps: 'p-fps', window_seconds: 'p-window', blend_seconds: 'p-blend', ratio: 'p-ratio', threshold: 'p-threshold' };
  for (const [k, id] of Object.entries(ids)) if (state.params[k] !== undefined) $(id).value = String(state.params[k]);
  if (state.spec) {
    trainRows.setRows(scheduleRows(state.spec.schedule));
    $('t-mode').value = state.spec.mode;
    $('t-seed').value = String(state.spec.seed);
    $('t-steps').value = String(state.spec.max_steps);
    setStart(state.spec.start);
  }
  if (state.replay) replayRows.setRows(scheduleRows(state.replay));
}

// ---- replay, training episodes and export -----------------------------------------------------
let lastReplay = null;
function playReplayLike(r, label, source) {
  const c = { ...r.frames, trajectory: r.trajectory, target: r.target, edge: r.edge, segment: r.segment, labels: r.labels, angles: r.angles };
  const J = c.joints, last = (c.frames - 1) * J * 3;
  const p = planFromReplay(r);
  play(c, label, { plan: p, source });
  return { frames: c.frames, steps: r.steps, meanReward: r.meanReward, metrics: r.metrics, plan: p,
    startX: c.xyz[0], startZ: c.xyz[2], endX: c.xyz[last], endZ: c.xyz[last + 2] };
}
async function replay() {
  const schedule = replayRows.text();
  const r = await worker.call('rollout', { schedule, seed: Number($('t-seed').value) });
  lastReplay = r;
  const m = r.metrics;
  const rep = playReplayLike(r, `replay ${schedule} · mean reward ${r.meanReward.toFixed(3)} · end/path ${m.end_distance_over_path.toFixed(2)}`, 'replay');
  status.replay = { ...rep, plan: undefined, schedule };
  $('plan-note').textContent = `the replay: ${m.steps} steps, ${m.path_length.toFixed(1)} m, end/path ${m.end_distance_over_path.toFixed(2)}`;
  return { ...rep, schedule };
}
$('replay-button').onclick = () => job('replay', async () => { setPlanSource('replay'); await replay(); });

function setPlanSource(v) {
  planSource = v;
  for (const r of document.querySelectorAll('input[name="plan-source"]')) r.checked = r.value === v;
}
let planSource = 'replay';
for (const radio of document.querySelectorAll('input[name="plan-source"]')) radio.onchange = () => job('plan view', async () => {
  const which = radio.value;
  try {
    await showPlanSource(which);
    planSource = which;
  } catch (e) {
    setPlanSource(planSource);  // what is still shown
    throw e;
  }
});
async function showPlanSource(which) {
  if (which === 'replay') {
    if (lastReplay) playReplayLike(lastReplay, 'the replay', 'replay');
    else await replay();
    return;
  }
  const r = await worker.call('trainingEpisode', { which });
  const n = r.metrics.episode + 1;
  playReplayLike(r, `training episode ${n} toward ${r.labels[0]} · mean reward ${r.meanReward.toFixed(3)}`, which);
  $('plan-note').textContent = `training episode ${n} (the seed's figure ${which === 'first' ? 'left' : 'right'} of each pair), from node ${r.metrics.start_node}`;
}
$('plan-svg').onclick = () => plan.downloadSvg();
$('plan-png').onclick = () => plan.downloadPng().catch(reportError);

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

// ---- looking inside: the graph's Q-values, transition previews --------------------------------
// The target the Q-values are read for: the playing frame's, else the training schedule's first.
function currentTarget() {
  const f = playback.frame;
  if (clip?.target && clip.target.length > 2 * f + 1) return Math.atan2(clip.target[2 * f + 1], clip.target[2 * f]);
  const d = trainRows.rows()[0]?.[1] ?? '+x';
  const axes = { '+x': 0, x: 0, '+z': Math.PI / 2, z: Math.PI / 2, '-x': Math.PI, '-z': (3 * Math.PI) / 2 };
  if (d in axes) return axes[d];
  const m = /^(-?[\d.]+)(deg|rad)$/.exec(d);
  return m ? (m[2] === 'deg' ? (Number(m[1]) * Math.PI) / 180 : Number(m[1])) : 0;
}
const graphPanel = new GraphPanel({
  canvas: $('graph-canvas'), note: $('graph-note'), layoutSelect: $('graph-layout'), tip: $('graph-tip'),
  describe: async (node) => {
    const out = summary.edges.map((e, i) => ({ ...e, i })).filter((e) => e.from === node);
    if (!status.hash) return [`${out.length} out-edge(s); train a policy to see their Q-values`,
      ...out.map((e) => `→ node ${e.to} (${e.kind}${e.kind === 'transition' ? `, D ${e.distance.toFixed(4)}` : `, ${e.frames} frames`})`)];
    const target = currentTarget();
    const q = await worker.call('nodeQ', { node, target_angle: target });
    const deg = Math.round(((target * 180) / Math.PI + 360) % 360);
    return [`Q for the target ${deg}° (${q.mode} mode: ${q.context_label}):`,
      ...q.edges.map((e) => `→ node ${e.to} (${e.kind}${e.kind === 'transition' ? `, D ${e.distance.toFixed(4)}` : `, ${e.frames} frames`}): ` +
        `Q ${e.q.toFixed(3)}${e.edge === q.greedy ? '  ★ greedy' : ''}${q.mode === 'relative' && e.edge === q.steer ? '  ◆ steers' : ''}`)];
  },
});
const preview = new TransitionPreviewPanel({
  select: $('preview-select'), info: $('preview-info'), worker,
  play: (main, overlay, label) => play(main, label, { overlay, source: 'preview', planTitle: 'the transition (clip a coordinates)' }),
});
preview.onError = reportError;
async function showPreview(entry) {
  status.preview = await preview.show(entry);
}
$('preview-select').onchange = () => {
  const o = $('preview-select').selectedOptions[0];
  if (o?.value) job('preview', () => showPreview(JSON.parse(o.value)));
};

// ---- the paper's experiments ------------------------------------------------------------------
const experiments = new ExperimentsPanel($('experiments-panel'), {
  run: (options, onProgress) => worker.call('runExperiments', { options }, onProgress),
  status: status.experiments, graphParams: readParams, onError: reportError,
});
$('x-run').onclick = () => job('experiments', () => experiments.start());

// ---- interactive steering (relative-mode policy, one edge at a time) -------------------------
const compass = new Compass($('compass'), (a) => { steerAngle = a; });
let steerAngle = 0, steerNext = null, steerTrail = [];
async function steerStep() {
  return worker.call('steer', { angle: steerAngle });
}
function playSteer(seg) {
  const before = steerTrail.length / 3;
  for (let f = 0; f < seg.frames.frames; f++) steerTrail.push(seg.trajectory[f * 3], 0, seg.trajectory[f * 3 + 2]);
  let cut = 0;
  if (steerTrail.length > 3 * 3000) { cut = steerTrail.length / 3 - 3000; steerTrail = steerTrail.slice(-3 * 3000); }
  const c = { ...seg.frames, trajectory: new Float32Array(steerTrail), target: seg.target, edge: seg.edge };
  const asked = (Math.atan2(seg.target[1], seg.target[0]) * 180) / Math.PI;  // what this edge was chosen for
  const n = steerTrail.length / 3, x = [], z = [];
  for (let i = 0; i < n; i++) { x.push(steerTrail[3 * i]); z.push(steerTrail[3 * i + 2]); }
  play(c, `steering toward ${Math.round((asked + 360) % 360)}° (+x = 0°, +z = 90°)`, { loop: false, source: 'steering',
    plan: { x, z, segment: new Array(n).fill(0), labels: seg.labels ?? [], angles: seg.angles ?? [] }, planOffset: before - cut });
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
// Space plays / pauses and the arrow keys steer, unless a control has the focus (it gets its keys).
window.addEventListener('keydown', (e) => {
  const t = e.target;
  if (t instanceof HTMLElement && t !== document.body && t.closest('input, select, textarea, button, a, summary, [tabindex]')) return;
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
  requestAnimationFrame(frame);
  const dt = Math.min(0.1, (t - lastT) / 1000);
  lastT = t;
  const f = playback.tick(dt);
  if (view) {
    // only a frame the view does not show yet (f is playback's clamped index; the view draws
    // only after a change)
    if (clip && (view.clip !== clip || view.frame !== f)) view.showFrame(f);
    if (status.steering) {  // the arrow follows the compass at once, before the next edge starts
      view.arrow.visible = true;
      view.arrow.setDirection(new (view.arrow.position.constructor)(Math.cos(steerAngle), 0, Math.sin(steerAngle)));
      view.invalidate();
    }
    view.render();
    status.framesDrawn = view.framesDrawn;
  }
  plan.setFrame(planOffset + f);
  if (status.plan) status.plan.dot = plan.dotAt;
  if (clip?.edge) graphPanel.setCurrentEdge(clip.edge[f]);
  else graphPanel.setCurrentEdge(-1);
  graphPanel.draw();
  status.graphView = graphPanel.state();
  status.workerMessages = worker.received;
  curve.draw();
}
requestAnimationFrame(frame);

// ---- start: the built-in walker, or what the link says ----------------------------------------
setStatus('loading the WASM core…');
let linked = null;
try {
  linked = decodeState(location.hash);
} catch (e) {
  reportError(e);
}
try {
  const { runtime } = await worker.call('init');
  status.wasm = runtime;  // {module, threads, isolated, cores, note}
  $('threads').textContent = runtime.threads > 1 ? `WASM: ${runtime.threads} threads` : 'WASM: 1 thread';
  if (runtime.note) {
    $('threads').title = runtime.note;
    messages.info(runtime.note);
  }
  if (linked) applyLink(linked);
  if (linked?.data.startsWith('server:')) {  // the server's dataset: build and train there
    await serverCheck;
    if (!status.server.available) throw new Error('this link builds on mograph-server, which does not answer here');
    setComputeMode('server');
    const id = linked.data.slice('server:'.length);
    if (![...$('server-dataset').options].some((o) => o.value === id)) throw new Error(`the server has no dataset ${id}`);
    $('server-dataset').value = id;
  } else if (linked?.data.startsWith('upload:')) {
    messages.info(`this link was made with uploaded files (${linked.data.slice(7)}): drop them here, then Train`);
  }
  await job('loading', async () => afterLoad(await worker.call('loadWalker'), 'walker'));
  await serverCheck;
  if (linked?.spec && status.graph && !linked.data.startsWith('upload:')) {
    status.link = { opened: location.hash.slice(1) };
    await job('training', train);
  }
  status.ready = status.webgl > 0;
  setStatus('ready');
} catch (e) {
  status.error = String(e?.message ?? e);
  reportError(e);
}
window.app = { worker, api, browserCompute, serverCompute, view, playback, curve, graphPanel, gridView, plan, preview, compare,
  experiments, trainRows, replayRows, messages };
