// node --test: the WASM module (web/wasm/mograph.mjs) loads motions, builds graphs, trains and
// replays, and gives the same Q-table as the native CLI for the same inputs and seed.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { loadWasm, mocap, ok, repoRoot } from './load-wasm.mjs';
import { summaryFromColumns } from '../../web/graph-columns.js';

const M = await loadWasm();

// The walker's graph parameters used by every test here and by the CLI comparison.
const PARAMS = { fps: 30, window_seconds: 1 / 3, ratio: 0.2 };

function frameStats(f) {  // bone lengths over frames: max relative change, and the root's path
  const J = f.joints;
  let worst = 0;
  const len = (fr, j) => {
    const p = f.parents[j], a = (fr * J + j) * 3, b = (fr * J + p) * 3;
    return Math.hypot(f.xyz[a] - f.xyz[b], f.xyz[a + 1] - f.xyz[b + 1], f.xyz[a + 2] - f.xyz[b + 2]);
  };
  for (let j = 1; j < J; j++) {
    const l0 = len(0, j);
    for (let fr = 1; fr < f.frames; fr++) if (l0 > 1e-3) worst = Math.max(worst, Math.abs(len(fr, j) - l0) / l0);
  }
  let path = 0;
  for (let fr = 1; fr < f.frames; fr++) {
    const a = fr * J * 3, b = (fr - 1) * J * 3;
    path += Math.hypot(f.xyz[a] - f.xyz[b], f.xyz[a + 2] - f.xyz[b + 2]);
  }
  return { worst, path };
}

test('the built-in walker loads and its forward kinematics is a rigid skeleton walking 26 m', () => {
  const s = new M.Session();
  const r = ok(s.loadWalker());
  assert.equal(r.motions.length, 1);
  const m = r.motions[0];
  // synthetic.hpp: round(20 s * 30 fps) + 1 frames, 21 joints + 5 end sites.
  assert.equal(m.frames, 601);
  assert.equal(m.joints, 26);
  assert.equal(m.fps, 30);
  const f = ok(s.motionFrames(0));
  assert.equal(f.xyz.length, 601 * 26 * 3);
  assert.equal(f.parents[0], -1);
  const { worst, path } = frameStats(f);
  assert.ok(worst < 1e-4, `bone length changes by ${worst}`);
  // 1.3 m/s for 20 s along the figure-8 (the root sways a little on top of that).
  assert.ok(path > 24 && path < 30, `root path ${path} m`);
  s.delete();
});

test('bad calls give readable errors, not crashes', () => {
  const s = new M.Session();
  assert.match(s.motionFrames(0).error, /no motion 0/);
  assert.match(s.buildGraph('{}', null).error, /no motion|load/i);
  assert.match(s.trainChunk(10).error, /no training/);
  assert.match(s.startTraining('{"schedule":"exp1"}').error, /graph/);
  s.addFile('broken.bvh', new TextEncoder().encode('HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 abc\n'));
  const e = s.loadStaged('');
  assert.match(e.error, /broken\.bvh:\d+/, 'the error names the file and the line');
  assert.match(s.startTraining('not json').error, /malformed JSON/);
  ok(s.loadWalker());  // and the session still works
  assert.match(s.rollout('10:+x', 1).error, /graph|train/);
  s.delete();
});

function buildAndTrain(s, spec) {
  const progress = [];
  const summary = ok(s.buildGraph(JSON.stringify(PARAMS), (stage, fraction) => progress.push([stage, fraction])));
  const start = ok(s.startTraining(JSON.stringify(spec)));
  let curve = [];
  for (;;) {
    const r = ok(s.trainChunk(500));
    curve = curve.concat(r.returns);
    if (r.finished) break;
  }
  return { summary, start, curve, progress, hash: s.qHash() };
}

// What the page's worker calls: the summary without nodes and edges plus those as typed arrays,
// which summaryFromColumns turns back into the summary the JSON gives (same keys, order, values).
test('buildGraphColumns + summaryFromColumns give the summary graphSummary gives, text for text', () => {
  const s = new M.Session();
  ok(s.loadWalker());
  const head = ok(s.buildGraphColumns(JSON.stringify(PARAMS), null));
  assert.equal(head.edges, undefined, 'no edges as JSON');
  assert.ok(head.columns.dx instanceof Float64Array && head.columns.from instanceof Int32Array);
  const summary = summaryFromColumns(head);
  const json = ok(s.graphSummary());
  assert.ok(json.edges.length > 100 && json.edges.some((e) => e.kind === 'transition'));
  assert.equal(JSON.stringify(summary), JSON.stringify(json));
  s.delete();
});

test('walker: build a graph, train exp 1, replay walks toward +x; same seed same Q-table', () => {
  const a = new M.Session();
  ok(a.loadWalker());
  const spec = { schedule: 'exp1', episodes: 2000, mode: 'paper', seed: 7 };
  const A = buildAndTrain(a, spec);
  assert.ok(A.summary.node_count > 10 && A.summary.edge_count > A.summary.node_count, JSON.stringify(A.summary.report));
  assert.equal(A.summary.nodes.length, A.summary.node_count, 'the summary holds the graph view\'s nodes');
  assert.ok(A.progress.length > 0, 'the graph build reports progress');
  assert.equal(A.start.episodes, 2000);
  assert.equal(A.curve.length, 2000);
  assert.match(A.hash, /^[0-9a-f]{16}$/);
  // A return sums at most 50 per-step cosines (Eq.4).
  assert.ok(A.curve.every((r) => Number.isFinite(r) && Math.abs(r) <= 50), 'returns within [-50, 50]');
  // The greedy replay of a fully trained exp 1 (10000 episodes) walks toward +x.
  ok(a.startTraining(JSON.stringify({ ...spec, episodes: 0 })));
  while (!ok(a.trainChunk(2500)).finished);
  const r = ok(a.rollout('150:+x', 1));
  const J = r.frames.joints, last = (r.frames.frames - 1) * J * 3;
  const dx = r.frames.xyz[last] - r.frames.xyz[0], dz = r.frames.xyz[last + 2] - r.frames.xyz[2];
  assert.ok(dx > 8 && Math.abs(dz) < dx / 2, `moved (${dx}, ${dz})`);
  assert.ok(r.meanReward > 0.7, `mean reward ${r.meanReward}`);
  assert.equal(r.edge.length, r.frames.frames);
  assert.match(ok(a.exportBvh()), /^HIERARCHY/);

  const b = new M.Session();
  ok(b.loadWalker());
  assert.equal(buildAndTrain(b, spec).hash, A.hash, 'same inputs and seed: same Q-table');
  const c = new M.Session();
  ok(c.loadWalker());
  assert.notEqual(buildAndTrain(c, { ...spec, seed: 8 }).hash, A.hash, 'another seed: another Q-table');
  for (const s of [a, b, c]) s.delete();
});

test('one grid pass per graph build: the picture comes from the build itself', () => {
  const s = new M.Session();
  ok(s.loadWalker());
  const before = M.gridPasses();
  const summary = ok(s.buildGraph(JSON.stringify(PARAMS), null));
  assert.equal(M.gridPasses(), before + 1, 'buildGraph makes one grid pass');
  const grid = ok(s.gridImage());
  assert.equal(M.gridPasses(), before + 1, 'the picture costs no second pass');
  // The walker's 601 frames at a 10-frame window: 592 windows, 2 per pixel at 512 px at most.
  assert.equal(grid.block, 2);
  assert.equal(grid.width, 296);
  assert.deepEqual(grid.offset, [0, 592]);
  assert.equal(grid.distances.length, grid.width * grid.height);
  assert.ok(grid.distances.every((d) => Number.isFinite(d) && d >= 0));
  assert.deepEqual([...grid.png.slice(1, 4)].map((c) => String.fromCharCode(c)).join(''), 'PNG');
  // The raw pixels the page draws: marks in their two colours, every other pixel the grey of
  // its distance (sqrt of the distance over the grey scale, dark = similar).
  const px = ok(s.gridPixels());
  assert.equal(px.rgb.length, grid.width * grid.height * 3);
  let red = 0, green = 0;
  for (let p = 0; p < grid.width * grid.height; p++) {
    const [r, g, b] = px.rgb.slice(3 * p, 3 * p + 3);
    if (r === 230 && g === 0 && b === 0) red++;
    else if (r === 0 && g === 200 && b === 0) green++;
    else assert.deepEqual([r, g, b], Array(3).fill(Math.round(255 * Math.sqrt(Math.min(1, px.distances[p] / px.grey_scale)))), `pixel ${p}`);
  }
  assert.ok(red > 0 && red <= grid.selected && green > 0, `${red} red, ${green} green`);
  assert.equal(M.gridPasses(), before + 1, 'the pixels cost no second pass either');
  assert.ok(grid.local_minima > grid.selected && grid.selected > 0, JSON.stringify(summary.grid));
  // A graph loaded from bytes (the server's, the CLI's) has no picture here and costs no pass.
  const t = new M.Session();
  ok(t.loadGraph(new TextEncoder().encode(ok(s.graphJson())), 'walker.graph.json'));
  assert.equal(M.gridPasses(), before + 1, 'loading a graph makes no grid pass');
  assert.match(t.gridImage().error, /no grid picture/);
  console.log(`# grid passes: ${before} before, ${M.gridPasses()} after one build, a picture and a load`);
  s.delete();
  t.delete();
});

test('old parameter names still work, with a deprecation line; the new ones give none', () => {
  const s = new M.Session();
  ok(s.loadWalker());
  const now = ok(s.buildGraph(JSON.stringify({ window_seconds: 0.4, blend_seconds: 0.3 }), null));
  const old = ok(s.buildGraph(JSON.stringify({ window: 0.4, blend: 0.3 }), null));
  assert.equal(now.deprecated, undefined);
  assert.deepEqual(old.deprecated, ["'window' is now 'window_seconds'", "'blend' is now 'blend_seconds'"]);
  assert.deepEqual(old.params, now.params);
  assert.equal(old.report.window_frames, 12);  // 0.4 s at 30 fps
  assert.equal(old.edge_count, now.edge_count);
  assert.match(s.buildGraph(JSON.stringify({ speed: 2 }), null).error, /unknown field params\.speed/);
  const t = ok(s.startTraining(JSON.stringify({ schedule: '100:+x', learning_rate: 0.3 })));
  assert.deepEqual(t.deprecated, ["'learning_rate' is now 'mu'"]);
  assert.equal(ok(s.startTraining(JSON.stringify({ schedule: '100:+x', mu: 0.3 }))).deprecated, undefined);
  s.delete();
});

test('walker: steering with the relative-mode policy walks where it is told', () => {
  const s = new M.Session();
  ok(s.loadWalker());
  ok(s.buildGraph(JSON.stringify(PARAMS), null));
  ok(s.steerReset());
  // Ask for -z (270 deg) for 80 edges; after the first 10 (the turn) it must walk that way.
  let x0 = 0, z0 = 0, seg = null;
  for (let i = 0; i < 80; i++) {
    seg = ok(s.steerStep((3 * Math.PI) / 2));
    assert.ok(seg.frames.frames >= 1 && seg.edge.every((e) => e === seg.edge[0]), 'one edge per step');
    const t = seg.trajectory;
    if (i === 9) { x0 = t[t.length - 3]; z0 = t[t.length - 1]; }
  }
  const t = seg.trajectory;
  const dx = t[t.length - 3] - x0, dz = t[t.length - 1] - z0;
  assert.ok(dz < -4 && Math.abs(dx) < -dz / 2, `steps 10..80 moved (${dx}, ${dz})`);
  s.delete();
});

test('real data: ASF + AMC of CMU subject 16 loads, builds a graph and trains', (t) => {
  const asf = mocap(t, 'cmu/asf_amc/16.asf');
  if (!asf) return;
  const amc = mocap(t, 'cmu/asf_amc/16_15.amc');
  const s = new M.Session();
  s.addFile('16.asf', readFileSync(asf));
  s.addFile('16_15.amc', readFileSync(amc));
  const r = ok(s.loadStaged(''));
  assert.equal(r.motions.length, 1);
  assert.equal(r.motions[0].frames, 471);  // SOURCES.md: 16_15.amc has 471 frames at 120 Hz
  assert.equal(r.motions[0].fps, 120);
  const { summary, curve } = buildAndTrain(s, { schedule: 'exp1', episodes: 500, seed: 1 });
  assert.ok(summary.node_count > 2, JSON.stringify(summary.report));
  assert.equal(curve.length, 500);
  s.delete();
});

test('real data: a CMU C3D loads as markers (drawn as points) and builds a graph', (t) => {
  const c3d = mocap(t, 'cmu/c3d/85_02.c3d');
  if (!c3d) return;
  const s = new M.Session();
  s.addFile('85_02.c3d', readFileSync(c3d));
  const r = ok(s.loadStaged(''));
  assert.equal(r.motions[0].frames, 810);  // SOURCES.md: 810 frames, 41 markers, 120 Hz
  assert.equal(r.motions[0].fps, 120);
  assert.equal(r.motions[0].joints, 42);  // a root (pelvis centroid) + the 41 markers
  const f = ok(s.motionFrames(0));
  assert.equal(f.markers, true);
  // Markers are in metres, Y up: the head markers are 1.4-2.2 m above the lowest marker.
  let top = -Infinity, low = Infinity;
  for (let j = 1; j < f.joints; j++) { top = Math.max(top, f.xyz[j * 3 + 1]); low = Math.min(low, f.xyz[j * 3 + 1]); }
  assert.ok(top - low > 1.4 && top - low < 2.2, `height ${top - low}`);
  const g = ok(s.buildGraph('{}', null));
  assert.ok(g.node_count > 2, JSON.stringify(g.report));
  s.delete();
});

// ---- native CLI against WASM ------------------------------------------------------------------
function findCli() {
  const candidates = [process.env.MOGRAPH_CLI, resolve(repoRoot, 'build/release/mograph')].filter(Boolean);
  return candidates.find((p) => existsSync(p));
}

test('the Q-table hash equals the native CLI for the same inputs and seed', (t) => {
  const cli = findCli();
  if (!cli) {
    if (process.env.MOGRAPH_REQUIRE_DATA === '1') throw new Error('native CLI missing (build/release/mograph)');
    return t.skip('native CLI not built (build/release/mograph); scripts/test builds it first');
  }
  const dir = mkdtempSync(join(tmpdir(), 'mograph-hash-'));
  try {
    const graph = join(dir, 'walker.graph.json');
    execFileSync(cli, ['graph', 'build', '--walker', '--fps', '30', '--window', String(1 / 3), '--ratio', '0.2', '-o', graph], { stdio: 'pipe' });
    const hashOf = (extra) => {
      const out = execFileSync(cli, ['train', graph, '--preset', 'exp1', '--episodes', '2000', '--seed', '7', '-q',
        '-o', join(dir, 'policy.json'), ...extra], { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
      const m = out.match(/Q-table hash ([0-9a-f]{16})/);
      assert.ok(m, `no hash in: ${out}`);
      return m[1];
    };
    for (const mode of ['paper', 'relative']) {
      const native = hashOf(['--mode', mode]);
      const spec = { schedule: 'exp1', episodes: 2000, mode, seed: 7 };
      // The CLI's graph file trained in WASM: the learner alone, native against WASM.
      const s = new M.Session();
      ok(s.loadGraph(readFileSync(graph), 'walker.graph.json'));
      ok(s.startTraining(JSON.stringify(spec)));
      while (!ok(s.trainChunk(300)).finished);
      assert.equal(s.qHash(), native, `${mode}: native graph, WASM learner`);
      // The whole pipeline in WASM: graph built in WASM from the walker, then trained.
      const w = new M.Session();
      ok(w.loadWalker());
      assert.equal(buildAndTrain(w, spec).hash, native, `${mode}: WASM graph and learner`);
      s.delete();
      w.delete();
    }
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});
