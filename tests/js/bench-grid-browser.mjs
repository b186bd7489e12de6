// The warm grid (find_transitions) in Chromium against the native build, on the same data:
//   node tests/js/bench-grid-browser.mjs [walker frames (default 20000)] [repeat (default 3; CMU 16: at least 40)]
// Native: build/release/grid_digest forced to the 128-bit SSE2 kernel on one thread (the same
// vector width as WASM SIMD), and its best kernel for reference. Browser: the single-threaded
// module, and the threaded module (mograph-mt) on 1 and on navigator.hardwareConcurrency threads,
// each in a module Worker as the page runs it, on a page served with COOP/COEP. Every figure is
// the best of `repeat` runs after a first one (the first run, with V8's baseline compiler, is
// printed too). Prints ratios; asserts nothing except that the bits agree (timings vary).
import { spawnSync } from 'node:child_process';
import { existsSync, readFileSync, readdirSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { launch } from './browser.mjs';
import { dataDir, repoRoot } from './load-wasm.mjs';
import { startStaticServer } from './static-server.mjs';

const walkerFrames = Number(process.argv[2] ?? 20000);
const repeat = Number(process.argv[3] ?? 3);
const tool = process.env.MOGRAPH_GRID_DIGEST ?? resolve(repoRoot, 'build/release/grid_digest');
if (!existsSync(tool)) throw new Error(`native grid_digest not found: ${tool}`);

const amcDir = join(dataDir, 'cmu/asf_amc');
const cmu = existsSync(amcDir)
  ? [join(amcDir, '16.asf'), ...readdirSync(amcDir).filter((f) => f.endsWith('.amc')).sort().map((f) => join(amcDir, f))]
  : null;
const sets = [
  // a small grid is timed over more runs (each one a few milliseconds)
  ...(cmu ? [{ name: `CMU 16 (ASF + ${cmu.length - 1} AMC)`, files: cmu, request: {}, repeat: Math.max(repeat, 40) }] : []),
  { name: `walker, ${walkerFrames} frames`, files: [], request: { walker_frames: walkerFrames }, repeat },
];

function native(set, simd, threads) {
  const req = JSON.stringify({ ...set.request, threads, tiles: false, repeat: set.repeat + 1 });
  const env = { ...process.env, ...(simd ? { MOGRAPH_SIMD: simd } : {}) };
  const r = spawnSync(tool, [req, ...set.files], { encoding: 'utf8', env });
  if (r.status !== 0) throw new Error(`grid_digest: ${r.stderr}`);
  return JSON.parse(r.stdout);
}

// The worker: loads a module, the data, and runs the digest; posts the result.
const WORKER = `
self.onmessage = async ({ data: { module, files, request } }) => {
  try {
    const { default: create } = await import(module);
    const M = await create();
    const s = new M.Session();
    if (files.length) {
      for (const f of files) s.addFile(f.name, new Uint8Array(await (await fetch(f.url)).arrayBuffer()));
      const r = s.loadStaged('');
      if (r.error) throw new Error(r.error);
    } else s.loadWalker();
    const d = s.gridDigest(JSON.stringify(request));
    if (d.error) throw new Error(d.error);
    self.postMessage({ d, cores: navigator.hardwareConcurrency, isolated: self.crossOriginIsolated });
  } catch (e) { self.postMessage({ error: String(e && e.stack || e) }); }
};`;

async function browserRun(page, module, set, threads) {
  const files = set.files.map((f, i) => ({ name: f.split('/').pop(), url: `/bench-data/${i}/${f.split('/').pop()}` }));
  const request = { ...set.request, threads, tiles: false, repeat: set.repeat + 1 };
  return page.evaluate(([module, files, request]) => new Promise((ok, fail) => {
    const w = new Worker('/bench-worker.mjs', { type: 'module' });
    w.onmessage = ({ data }) => { w.terminate(); data.error ? fail(new Error(data.error)) : ok(data); };
    w.onerror = (e) => { w.terminate(); fail(new Error(e.message)); };
    w.postMessage({ module, files, request });
  }), [module, files, request]);
}

async function main() {
  const { server, url } = await startStaticServer(repoRoot);
  const browser = await launch();
  try {
    const page = await browser.newPage();
    const headers = { 'Cross-Origin-Opener-Policy': 'same-origin', 'Cross-Origin-Embedder-Policy': 'require-corp' };
    await page.route('**/bench.html', (r) => r.fulfill({ contentType: 'text/html', headers, body: '<!doctype html><title>grid bench</title>' }));
    await page.route('**/bench-worker.mjs', (r) => r.fulfill({ contentType: 'application/javascript', headers, body: WORKER }));
    await page.route('**/bench-data/**', (r) => {
      const [, i] = new URL(r.request().url()).pathname.match(/^\/bench-data\/(\d+)\//);
      const set = sets.find((s) => s.files.length);
      return r.fulfill({ contentType: 'application/octet-stream', headers, body: readFileSync(set.files[Number(i)]) });
    });
    await page.goto(`${url}bench.html`);
    for (const set of sets) {
      const sse2 = native(set, 'sse2', 1), best = native(set, '', 1);
      const single = await browserRun(page, '/web/wasm/mograph.mjs', set, 1);
      const mt1 = await browserRun(page, '/web/wasm/mograph-mt.mjs', set, 1);
      const mtN = await browserRun(page, '/web/wasm/mograph-mt.mjs', set, 0);
      const same = [best, single.d, mt1.d, mtN.d].every((d) => d.transitions === sse2.transitions && d.minima === sse2.minima);
      const f = (s) => `${(s * 1000).toFixed(0)} ms`;
      console.log(`${set.name}: ${sse2.frames} frames, ${sse2.pairs} pairs, ${sse2.selected} selected; bits ${same ? 'identical' : 'DIFFER'}`);
      console.log(`  native sse2, 1 thread ${f(sse2.seconds)}; native ${best.kernel}, 1 thread ${f(best.seconds)}`);
      console.log(`  Chromium, single-threaded module: ${f(single.d.seconds)} (first ${f(single.d.first_seconds)}) = ` +
        `${(single.d.seconds / sse2.seconds).toFixed(2)}x native sse2`);
      console.log(`  Chromium, threaded module, 1 thread: ${f(mt1.d.seconds)} = ${(mt1.d.seconds / sse2.seconds).toFixed(2)}x native sse2`);
      console.log(`  Chromium, threaded module, ${mtN.d.threads} threads (hardwareConcurrency ${mtN.cores}, ` +
        `isolated ${mtN.isolated}): ${f(mtN.d.seconds)} = ${(mt1.d.seconds / mtN.d.seconds).toFixed(2)}x faster than its 1 thread`);
    }
  } finally {
    await browser.close();
    server.close();
  }
}

await main();
