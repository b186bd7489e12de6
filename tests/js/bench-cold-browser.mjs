// A cold start in Chromium against native: a fresh browser opens the page (in its second tab, see
// pageRun), which builds the walker's graph at start (the module's first call), then trains exp 1
// for 10000 episodes (its first training run, relative mode as the page's form says). Native,
// like for like: build/release/bench_first_run, the same Session calls the worker makes (the
// build with the grid picture the page shows, training in chunks of 250) in a fresh process,
// best of 3. Also
// printed: the CLI's stage timings, which leave out the picture and the summary and train in
// paper mode (the figure this bench compared with before 2026-12-23). Prints the page's figures
// per run and the ratios, as the page sees it (messages, the grid picture, the learning curve's
// updates included) and for the core calls alone, then each module's median and range over the
// runs. Then the same worker without the page (tests/js/cold-worker.html: web/worker.js through
// the page's compute.js, no 3D view, no DOM), its first calls made 1 s after its module is ready
// (what the core's first run costs in the browser when nothing else takes the cores), then as soon
// as it is ready (beside the browser's own start-up work, as in the page). Where WebGL
// runs in software (headless here), the page's browser spends 1-1.9 of the 2 cores in its GPU
// process while the page loads and while the walker plays (bench-page-cpu.mjs), and the page's
// core calls share the cores with it. MOGRAPH_BENCH_TRACE=1 records a browser trace of each page
// run (two cheap categories) and prints how long the GPU process's and the page's main threads
// were busy while the first build and the first training ran, and how much of the former went to
// presenting frames (SwapBuffers: in headless Chromium each frame is read back to the CPU).
// Asserts nothing (timings vary).
//   node tests/js/bench-cold-browser.mjs [runs (default 3)]   (MOGRAPH_BENCH_TAB=first: see pageRun)
import { execFileSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { resolve } from 'node:path';
import { launch } from './browser.mjs';
import { repoRoot } from './load-wasm.mjs';
import { nativeBuildAndTrain } from './native-cli.mjs';
import { startStaticServer } from './static-server.mjs';

const runs = Number(process.argv[2] ?? 3);
const cli = process.env.MOGRAPH_CLI ?? resolve(repoRoot, 'build/release/mograph');
const firstRun = resolve(cli, '../bench_first_run');
for (const f of [cli, firstRun]) if (!existsSync(f)) throw new Error(`native build not found: ${f} (cmake --build --preset release)`);

// bench_first_run's first run: {build, train} in seconds and the Q-table's hash.
function nativeFirstRun() {
  const out = execFileSync(firstRun, { encoding: 'utf8' });
  const [, build, train] = out.match(/^first run: build ([0-9.]+) ms, training ([0-9.]+) ms$/m);
  const [, graph, grid] = out.match(/^first run's build: graph ([0-9.]+) ms, its grid ([0-9.]+) ms$/m);
  return { build: Number(build) / 1e3, train: Number(train) / 1e3, graph: Number(graph) / 1e3, grid: Number(grid) / 1e3,
    hash: out.match(/q hash (\w+)/)[1] };
}

// A fresh browser: nothing compiled or cached yet. The page opens in the window's second tab, 3 s
// after the first (blank) one: a new window makes Chromium 156 start its omnibox popup's WebUI
// renderer, 1.6 s of CPU on these 2 cores (a trace), which in the first tab ran beside the
// page's load and first build (page ready 2.7-3.1 s there, 2.0-2.3 s here). MOGRAPH_BENCH_TAB=first:
// the page in the first tab, as this bench did before 2026-12-23's second stop.
const firstTab = process.env.MOGRAPH_BENCH_TAB === 'first';
// $MOGRAPH_JS_FLAGS: V8 flags, to see what the tiers cost (e.g. --no-liftoff); $MOGRAPH_BROWSER_FLAGS:
// more Chromium flags, space-separated (e.g. --disable-gpu-compositing). A user's browser runs the
// defaults.
const launchFresh = () => launch([...(process.env.MOGRAPH_JS_FLAGS ? [`--js-flags=${process.env.MOGRAPH_JS_FLAGS}`] : []),
  ...(process.env.MOGRAPH_BROWSER_FLAGS?.split(' ').filter(Boolean) ?? [])]);
async function freshTab(browser) {
  const context = await browser.newContext();
  if (!firstTab) {
    await context.newPage();
    await new Promise((r) => setTimeout(r, 3000));
  }
  return context.newPage();
}
// Busy time of the GPU process's and the renderer's main threads in each window (epoch ms; trace
// times are the monotonic clock in microseconds, tied to the epoch by one reading of both here).
const tracing = process.env.MOGRAPH_BENCH_TRACE === '1';
function busyIn(traceJson, windows, monoUs, epochMs) {
  const events = JSON.parse(traceJson).traceEvents;
  const threads = {};
  for (const e of events) if (e.ph === 'M' && e.name === 'thread_name') threads[`${e.pid}/${e.tid}`] = e.args.name;
  const toUs = (epoch) => monoUs + (epoch - epochMs) * 1e3;
  const out = {};
  for (const [key, w] of Object.entries(windows)) {
    if (!w) continue;
    const [a, b] = w.map(toUs);
    const busy = { gpu: 0, swap: 0, page: 0 };
    for (const e of events) {
      if (e.ph !== 'X' || !e.dur) continue;
      const d = Math.min(b, e.ts + e.dur) - Math.max(a, e.ts);
      if (d <= 0) continue;
      const thread = threads[`${e.pid}/${e.tid}`];
      if (e.name === 'ThreadControllerImpl::RunTask' && thread === 'CrGpuMain') busy.gpu += d / 1e3;
      if (e.name === 'ThreadControllerImpl::RunTask' && thread === 'CrRendererMain') busy.page += d / 1e3;
      if (e.name === 'SkiaOutputSurfaceImplOnGpu::SwapBuffers') busy.swap += d / 1e3;
    }
    out[key] = { ms: (w[1] - w[0]), ...busy };
  }
  return out;
}
const busyText = (name, x) => !x ? '' : `; while the ${name} ran (${x.ms.toFixed(0)} ms) the GPU process's main thread was busy ` +
  `${x.gpu.toFixed(0)} ms (presenting frames ${x.swap.toFixed(0)} ms), the page's main thread ${x.page.toFixed(0)} ms`;

async function pageRun(url) {
  const browser = await launchFresh();
  try {
    const page = await freshTab(browser);
    if (tracing) await browser.startTracing(page, { categories: ['toplevel', 'viz'] });
    const monoUs = Number(process.hrtime.bigint() / 1000n), epochMs = performance.timeOrigin + performance.now();
    const t0 = Date.now();
    await page.goto(url);
    await page.waitForFunction(() => window.appStatus?.ready || window.appStatus?.error, null, { timeout: 120000 });
    const ready = (Date.now() - t0) / 1000;
    await page.click('[data-preset="exp1"]');
    await page.fill('#train-rows tr:first-child input[type=number]', '10000');
    await page.click('#train-button');
    await page.waitForFunction(() => window.appStatus.training && !window.appStatus.training.running && !window.appStatus.busy, null, { timeout: 120000 });
    const s = await page.evaluate(() => JSON.parse(JSON.stringify(window.appStatus)));
    if (s.error || s.errors) throw new Error(`page error: ${s.error ?? s.lastError}`);
    const busy = tracing ? busyIn((await browser.stopTracing()).toString(), { build: s.graph.core.window, training: s.training.coreWindow },
      monoUs, epochMs) : {};
    return { ready, build: s.graph.seconds, train: s.training.seconds, core: s.graph.core, trainCore: s.training.coreSeconds,
      module: s.wasm.module, threads: s.wasm.threads, hash: s.hash, busy };
  } finally {
    await browser.close();
  }
}

const best = (list) => list.reduce((a, b) => (a.build + a.train <= b.build + b.train ? a : b));
const native = best([0, 1, 2].map(() => nativeFirstRun()));
const cliTimes = best([0, 1, 2].map(() => nativeBuildAndTrain(cli)));
const ms = (x) => `${(x * 1e3).toFixed(0)} ms`;
// Inside the build call, by the core's own clock: the graph build, its grid stage, and the rest
// of the call (parsing the params, the summary and its columns, crossing into JS).
const ms1 = (x) => `${(x * 1e3).toFixed(1)} ms`;
const inside = (core) => `graph ${ms1(core.graphSeconds)}, its grid ${ms1(core.stageSeconds.grid)}, the rest of the call ` +
  `${ms1(core.buildSeconds - core.graphSeconds)}`;
console.log(`native, the page's calls (bench_first_run, best of 3 fresh processes): build ${ms(native.build)} (` +
  `${inside({ buildSeconds: native.build, graphSeconds: native.graph, stageSeconds: { grid: native.grid } })}) + ` +
  `training ${ms(native.train)}; the CLI's stage timings: build ${ms(cliTimes.build)} + train ${ms(cliTimes.train)}`);
const { server, url } = await startStaticServer(resolve(repoRoot, 'web'));
const median = (xs) => { const v = [...xs].sort((a, b) => a - b), m = v.length >> 1; return v.length % 2 ? v[m] : (v[m - 1] + v[m]) / 2; };
const ratios = (xs) => `median ${median(xs).toFixed(1)}x, ${Math.min(...xs).toFixed(1)}-${Math.max(...xs).toFixed(1)}x`;
const summary = [];
try {
  for (const query of ['', '?threads=1']) {
    const coreRatios = [], pageRatios = [];
    let module = '';
    for (let r = 0; r < runs; r++) {
      const p = await pageRun(url + query);
      const total = p.build + p.train, nat = native.build + native.train;
      const core = p.core.buildSeconds + p.trainCore;
      coreRatios.push(core / nat);
      pageRatios.push(total / nat);
      module = `${p.module} (${p.threads} thread(s))`;
      console.log(`Chromium ${p.module} (${p.threads} thread(s)), fresh browser ${r + 1}: page ready ${p.ready.toFixed(2)} s; ` +
        `first build ${ms(p.build)} (core call ${ms(p.core.buildSeconds)}: ${inside(p.core)}; picture ${ms(p.core.pictureSeconds)}) + ` +
        `first training ${ms(p.train)} (core calls ${ms(p.trainCore)}) = ${(total / nat).toFixed(1)}x native as the page sees it, ` +
        `${(core / nat).toFixed(1)}x in the core calls (${(core / (cliTimes.build + cliTimes.train)).toFixed(1)}x the CLI's); ` +
        `Q-table ${p.hash === native.hash ? 'the same as native' : `DIFFERENT (${p.hash} against ${native.hash})`}` +
        busyText('first build', p.busy.build) + busyText('first training', p.busy.training));
    }
    summary.push(`${module}, ${runs} fresh browsers: the core calls ${ratios(coreRatios)} native; as the page sees it ${ratios(pageRatios)}`);
  }
} finally {
  server.close();
}

// The worker alone (cold-worker.html), served from the repository's root.
async function workerRun(url) {
  const browser = await launchFresh();
  try {
    const page = await freshTab(browser);
    await page.goto(url);
    await page.waitForFunction(() => window.result || window.failure, null, { timeout: 120000 });
    const r = await page.evaluate(() => window.failure ?? window.result);
    if (typeof r === 'string') throw new Error(`cold-worker.html: ${r}`);
    return r;
  } finally {
    await browser.close();
  }
}
const root = await startStaticServer(repoRoot);
try {
  // first calls 1 s after the module is ready (the browser's start-up work over), and at once
  // (as in the page, where the walker's build follows the module's start)
  for (const [settle, when] of [[1000, '1 s after its module is ready'], [0, 'as soon as its module is ready']])
    for (const query of ['', '&threads=1']) {
      const coreRatios = [];
      let module = '';
      for (let r = 0; r < runs; r++) {
        const w = await workerRun(`${root.url}tests/js/cold-worker.html?settle=${settle}${query}`);
        const core = w.core.buildSeconds + w.trainCore, nat = native.build + native.train;
        coreRatios.push(core / nat);
        module = `${w.runtime.module} (${w.runtime.threads} thread(s))`;
        console.log(`Chromium ${module}, the worker alone, first calls ${when}, fresh browser ${r + 1}: ` +
          `first build ${ms(w.core.buildSeconds)} (${inside(w.core)}) + ` +
          `first training ${ms(w.trainCore)} (core calls) = ${(core / nat).toFixed(1)}x native; ` +
          `Q-table ${w.hash === native.hash ? 'the same as native' : `DIFFERENT (${w.hash} against ${native.hash})`}`);
      }
      summary.push(`${module}, the worker alone, first calls ${when}, ${runs} fresh browsers: the core calls ${ratios(coreRatios)} native`);
    }
} finally {
  root.server.close();
}
for (const line of summary) console.log(line);
