// Time to build the motion graph and train 10000 episodes (exp 1, paper mode): WASM (node, the
// same modules the page runs in its worker: single-threaded and mograph-mt) against the native
// CLI, on the same data.
//   node tests/js/bench-wasm.mjs [path/to/mograph]
// Prints one line per data set and the ratio WASM / native. It asserts nothing (timings vary).
import { existsSync, readFileSync, readdirSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { loadWasm, ok, dataDir, repoRoot } from './load-wasm.mjs';
import { nativeBuildAndTrain } from './native-cli.mjs';

const cli = process.argv[2] ?? process.env.MOGRAPH_CLI ?? resolve(repoRoot, 'build/release/mograph');
if (!existsSync(cli)) throw new Error(`native CLI not found: ${cli}`);
// Each module is loaded just before its runs (and the threaded one's pool stopped after), so a
// first run never shares the cores with the other module's compilation or thread start.
const modules = [{ name: 'WASM', load: () => loadWasm() }];
const mtUrl = new URL('../../web/wasm/mograph-mt.mjs', import.meta.url);
if (existsSync(mtUrl)) modules.push({ name: 'WASM mt', load: () => loadWasm(mtUrl) });

const sets = [{ name: 'walker (601 frames)', files: [] }];
const amcDir = join(dataDir, 'cmu/asf_amc');
if (existsSync(amcDir)) {
  const amcs = readdirSync(amcDir).filter((f) => f.endsWith('.amc')).sort();
  sets.push({ name: `CMU 16: ASF + ${amcs.length} AMC`, files: [join(amcDir, '16.asf'), ...amcs.map((f) => join(amcDir, f))] });
}

// First run and best of n: V8 first runs WASM in its baseline compiler and optimizes hot code
// later, so the first run (what a page sees once) is slower than the later ones.
const runs = (n, f) => { const t = []; for (let i = 0; i < n; i++) t.push(f()); return { first: t[0], best: Math.min(...t) }; };
for (const set of sets) {
  const native = runs(3, () => { const t = nativeBuildAndTrain(cli, set.files); return t.build + t.train; });
  // WASM: load (not timed), build + train timed.
  for (const { name, load } of modules) {
    const M = await load();
    const wasm = runs(4, () => {
      const s = new M.Session();
      if (set.files.length) {
        for (const f of set.files) s.addFile(f.split('/').pop(), readFileSync(f));
        ok(s.loadStaged(''));
      } else ok(s.loadWalker());
      const t0 = performance.now();
      ok(s.buildGraph('{}', null));
      ok(s.startTraining(JSON.stringify({ schedule: 'exp1', seed: 1 })));
      while (!ok(s.trainChunk(250)).finished);
      const t = (performance.now() - t0) / 1000;
      s.delete();
      return t;
    });
    console.log(`${set.name}: native ${native.best.toFixed(3)} s (graph stages without file loading + training; best of 3); ` +
      `${name} first run ${wasm.first.toFixed(3)} s (${(wasm.first / native.best).toFixed(1)}x), ` +
      `best of 4 ${wasm.best.toFixed(3)} s (${(wasm.best / native.best).toFixed(1)}x)`);
    M.PThread?.terminateAllThreads();
  }
}
