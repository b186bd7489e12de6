// Every step of the data path gives the same bits natively and in WASM, computed from the raw
// files in both builds (never a native graph loaded into WASM): the point clouds (loaders,
// resampling, FK), every tile's distances, the selected transitions (indices, double distances,
// alignments), the graph's bytes (graph_to_binary: blends, quaternions) and the Q-table after a
// fixed-seed training run on it, hashed (core/grid_digest.hpp). Native: every kernel variant this
// CPU runs, forced with MOGRAPH_SIMD (build/release/grid_digest). WASM: the single-threaded module,
// and the threaded one (mograph-mt) on 1 and on N threads.
import { test, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { existsSync, readFileSync, readdirSync } from 'node:fs';
import { cpus } from 'node:os';
import { join, resolve } from 'node:path';
import { loadWasm, ok, mocap, repoRoot } from './load-wasm.mjs';

const nativeTool = process.env.MOGRAPH_GRID_DIGEST ?? resolve(repoRoot, 'build/release/grid_digest');
const mtUrl = new URL('../../web/wasm/mograph-mt.mjs', import.meta.url);
const train = { schedule: 'exp1', episodes: 300, seed: 7 };
const request = JSON.stringify({ threads: 1, tiles: true, train });
const N = Math.max(2, Math.min(8, cpus().length));

// The fields that must agree (all but the kernel name, thread count and times).
const compared = (d) => ({ clouds: d.clouds, tiles: d.tiles, transitions: d.transitions, graph: d.graph, q_hash: d.q_hash,
  minima: d.minima, selected: d.selected, pairs: d.pairs, frames: d.frames });

function native(variant, files) {
  const r = spawnSync(nativeTool, [request, ...files], { encoding: 'utf8', env: { ...process.env, MOGRAPH_SIMD: variant } });
  if (r.status === 2 && /does not run that kernel|is not a grid kernel/.test(r.stderr)) return null;  // not on this CPU
  assert.equal(r.status, 0, `${nativeTool} failed: ${r.stderr}`);
  return JSON.parse(r.stdout);
}

function wasm(M, files, threads) {
  const s = new M.Session();
  try {
    if (files.length) {
      for (const f of files) s.addFile(f.split('/').pop(), readFileSync(f));
      ok(s.loadStaged(''));
    } else ok(s.loadWalker());
    return ok(s.gridDigest(JSON.stringify({ threads, tiles: true, train })));
  } finally {
    s.delete();
  }
}

const single = await loadWasm();
const threaded = existsSync(mtUrl) ? await loadWasm(mtUrl) : null;
after(() => threaded?.PThread?.terminateAllThreads());

function expectSameBits(t, files) {
  assert.ok(existsSync(nativeTool), `native grid_digest not built: ${nativeTool} (cmake --build --preset release)`);
  const runs = [];
  for (const v of ['sse2', 'avx2', 'avx512']) {
    const d = native(v, files);
    if (d) runs.push({ name: `native ${v}`, d });
  }
  assert.ok(runs.length >= 1, 'no native variant ran');
  runs.push({ name: 'wasm', d: wasm(single, files, 1) });
  assert.ok(threaded, `threaded module missing: ${mtUrl.pathname} (MOGRAPH_WASM_THREADS)`);
  runs.push({ name: 'wasm-mt 1 thread', d: wasm(threaded, files, 1) });
  runs.push({ name: `wasm-mt ${N} threads`, d: wasm(threaded, files, N) });
  for (const { name, d } of runs)
    t.diagnostic(`${name.padEnd(18)} kernel ${d.kernel}, ${d.threads} thread(s): tiles ${d.tiles}, selected ${d.transitions}, ` +
      `${d.minima} minima, ${d.selected} selected, clouds ${d.clouds}, graph ${d.graph}, Q ${d.q_hash}`);
  assert.ok(runs[0].d.minima > 0 && runs[0].d.tiles.length === 16);
  assert.ok(runs[0].d.graph.length === 16 && (runs[0].d.q_hash.length === 16 || runs[0].d.q_hash === 'empty graph'));
  for (const { name, d } of runs.slice(1)) assert.deepEqual(compared(d), compared(runs[0].d), `${name} vs ${runs[0].name}`);
  // A grid of fewer tiles than N workers runs on as many workers as it has tiles.
  assert.ok(runs.at(-1).d.threads > 1 || files.length === 1, `${runs.at(-1).d.threads} threads`);
  assert.ok(runs.at(-1).d.threads <= N);
  assert.equal(runs.at(-2).d.threads, 1);
}

test('walker: same grid and transition bits natively (every variant) and in WASM (1 and N threads)', (t) => {
  expectSameBits(t, []);
});

test('CMU subject 16 (ASF + all AMC): same bits natively and in WASM', (t) => {
  const asf = mocap(t, 'cmu/asf_amc/16.asf');
  if (!asf) return;
  const dir = join(asf, '..');
  const amcs = readdirSync(dir).filter((f) => f.startsWith('16_') && f.endsWith('.amc')).sort().map((f) => join(dir, f));
  assert.ok(amcs.length >= 10);
  expectSameBits(t, [asf, ...amcs]);
});

test('CMU BVH 07_01 + 08_02: same bits natively and in WASM', (t) => {
  const a = mocap(t, 'cmu/bvh/07_01.bvh');
  const b = a && mocap(t, 'cmu/bvh/08_02.bvh');
  if (!b) return;
  expectSameBits(t, [a, b]);
});

for (const name of ['07_01', '07_04', '08_02', '08_05', '09_01', '09_06'])
  test(`CMU BVH ${name}: same bits natively and in WASM`, (t) => {
    const f = mocap(t, `cmu/bvh/${name}.bvh`);
    if (f) expectSameBits(t, [f]);
  });

for (const name of ['01_01', '135_02', '85_02', '85_12'])
  test(`CMU C3D ${name}: same bits natively and in WASM`, (t) => {
    const f = mocap(t, `cmu/c3d/${name}.c3d`);
    if (f) expectSameBits(t, [f]);
  });

// Errors keep their type in both modules: a malformed file names its line, not "unknown error"
// (emscripten 3.1.6's -pthread build with wasm exceptions caught only catch (...)).
test('both modules name the file and line of a malformed file', () => {
  const bad = new TextEncoder().encode('HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 zero\n  CHANNELS 6 Xposition\n');
  assert.ok(threaded, `threaded module missing: ${mtUrl.pathname} (MOGRAPH_WASM_THREADS)`);
  for (const [name, M] of [['single-threaded', single], ['threaded', threaded]]) {
    const s = new M.Session();
    try {
      s.addFile('broken.bvh', bad);
      const r = s.loadStaged('');
      assert.equal(typeof r.error, 'string', `${name}: no error for a malformed file`);
      assert.match(r.error, /^broken\.bvh:4: OFFSET: expected a number, got 'zero'/, `${name}: ${r.error}`);
      const g = s.buildGraph(JSON.stringify({ window_seconds: -1 }), null);
      assert.equal(typeof g.error, 'string', `${name}: no error for a negative window`);
      assert.notEqual(g.error, 'unknown error', `${name}: the error lost its message`);
    } finally {
      s.delete();
    }
  }
});
