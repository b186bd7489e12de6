// The Web Worker that owns the WASM session: every core call runs here, so the page never blocks.
// Protocol: the page posts {id, cmd, args}; the worker answers {id, ok: result} or {id, error}.
// Long commands also post {id, progress: {...}} on the way. Commands run one at a time in order;
// 'cancel' is handled at once and stops a training run between chunks. 'stats' counts what the
// worker did (messages, timer wake-ups, milliseconds busy): an idle page makes it do nothing.
import { animCommands } from './anim-worker.js';
import { summaryFromColumns } from './graph-columns.js';

let session = null;
let cancelRequested = false;
let queue = Promise.resolve();
const stats = { messages: 0, wakeups: 0, busyMs: 0 };

// Which module: the -pthread one (mograph-mt, grid tiles spread over the cores) needs
// SharedArrayBuffer, which browsers give only to a cross-origin isolated page (COOP/COEP headers,
// as mograph-server and the test server send). Otherwise the single-threaded module, and the page
// says why. Both give the same bits.
const cores = navigator.hardwareConcurrency || 1;
const isolated = self.crossOriginIsolated === true && typeof SharedArrayBuffer === 'function';
const wanted = new URL(import.meta.url).searchParams.get('threads') !== '1';  // page URL ?threads=1: one
const threaded = wanted && isolated && cores > 1;
const runtime = {
  module: threaded ? 'mograph-mt' : 'mograph',
  threads: threaded ? Math.min(8, cores) : 1,  // the grid's worker count (core: at most 8)
  isolated,
  cores,
  note: threaded || !wanted ? null
    : isolated ? 'the browser computes on one thread: it reports one core'
      : 'the browser computes on one thread: the page is not cross-origin isolated (serve it with the COOP/COEP headers that mograph-server sends)',
};

// Streaming compilation: the module compiles while its bytes arrive (and V8 caches the code).
// A module worker has no importScripts, so emscripten cannot tell it is in a worker: we hand it
// the instance ourselves instead of letting it guess how to fetch. Its failures reject `ready`.
let failLoad;
const loadFailed = new Promise((_, fail) => { failLoad = fail; });
const wasmUrl = new URL(`./wasm/${runtime.module}.wasm`, import.meta.url);
function instantiateWasm(imports, done) {
  fetch(wasmUrl)
    .then((r) => {
      if (!r.ok) throw new Error(`wasm/${runtime.module}.wasm: HTTP ${r.status} (was the WASM module built?)`);
      return WebAssembly.instantiateStreaming(r, imports);
    })
    .then(({ instance, module }) => done(instance, module), failLoad);
  return {};  // exports arrive through done()
}
const ready = Promise.race([
  // locateFile: the thread pool's script (mograph-mt.worker.js) lies beside the module, not here.
  import(`./wasm/${runtime.module}.mjs`).then(({ default: create }) =>
    create({ instantiateWasm, locateFile: (file) => new URL(`./wasm/${file}`, import.meta.url).href })),
  loadFailed,
]).then((Module) => {
  self.Module = Module;
  session = new Module.Session();
});

// Core results come back either as values or as {error}; turn the latter into a throw.
function check(r) {
  if (r && typeof r === 'object' && typeof r.error === 'string') throw new Error(r.error);
  return r;
}

// Transferables: typed arrays inside a result are moved, not copied.
function transferables(value, out = []) {
  if (ArrayBuffer.isView(value)) out.push(value.buffer);
  else if (value && typeof value === 'object') for (const v of Object.values(value)) transferables(v, out);
  return out;
}

// gridPasses: how many grid passes this module has made (one per buildGraph; the picture comes
// from the build's own pass, and a graph loaded from the server costs none).
const gridPasses = () => self.Module.gridPasses();

const now = () => performance.now();
const epochs = (...ts) => ts.map((t) => performance.timeOrigin + t);
// Between training slices: lets a 'cancel' message in. A MessageChannel round trip, not
// setTimeout(0): browsers clamp nested timers to 4 ms, which was most of a short training run
// (40 chunks of 0.2 ms work each). The only wake-up the worker makes itself, and it is counted.
const slices = new MessageChannel();
let resumeTraining = null;
slices.port1.onmessage = () => {
  stats.wakeups++;
  const resume = resumeTraining;
  resumeTraining = null;
  resume?.();
};
const yieldToEvents = () => new Promise((r) => { resumeTraining = r; slices.port2.postMessage(0); });

// Progress of one long synchronous core call, at most every 100 ms (and its end).
function throttled(progress, ms = 100) {
  let last = -Infinity;
  return (stage, fraction) => {
    const t = now();
    if (t - last < ms && fraction < 1) return;
    last = t;
    progress({ stage, fraction });
  };
}

const commands = {
  async init() {
    return { motions: check(session.motions()), runtime };
  },
  async loadWalker() {
    return check(session.loadWalker());
  },
  async loadFiles({ files, options }) {
    for (const f of files) session.addFile(f.name, new Uint8Array(f.bytes));
    return check(session.loadStaged(JSON.stringify(options ?? {})));
  },
  async motionFrames({ index }) {
    return check(session.motionFrames(index));
  },
  // The summary (nodes and edges for the graph view) and the grid picture the build painted (raw
  // RGB: the page draws it as it is).
  async buildGraph({ params }, progress) {
    const t0 = now();
    const head = check(session.buildGraphColumns(JSON.stringify(params ?? {}), (stage, fraction) => progress({ stage, fraction })));
    const summary = summaryFromColumns(head);
    const t1 = now();
    const grid = check(session.gridPixels());
    // core: the build call and its summary (bench_first_run times the same natively), then the
    // picture's pixels; graphSeconds and stageSeconds: the core's own clock inside the call (the
    // graph build alone and its stages, from the summary's report)
    // window: when the call ran, in ms since the epoch (a bench lines it up with a browser trace)
    const report = summary.report ?? {};
    return { summary, grid, gridPasses: gridPasses(), core: { buildSeconds: (t1 - t0) / 1000, pictureSeconds: (now() - t1) / 1000,
      graphSeconds: report.seconds ?? null, stageSeconds: report.stage_seconds ?? null, window: epochs(t0, t1) } };
  },
  // A graph built by mograph-server (graph_io binary from GET /api/graphs/{id}/graph): no picture
  // here, the page shows the server's.
  async loadGraph({ bytes, name }) {
    const summary = check(session.loadGraph(new Uint8Array(bytes), name ?? 'server graph'));
    return { summary, motions: check(session.motions()), gridPasses: gridPasses() };
  },
  // A policy trained by mograph-server (GET /api/policies/{id}); replays then run here on it.
  async loadPolicy({ policy }) {
    return check(session.loadPolicy(JSON.stringify(policy)));
  },
  // Trains in slices of about 40 ms (chunks of `chunk` episodes until the slice is full), posting
  // the learning curve as it grows and yielding between slices so a cancel gets in.
  async train({ spec, chunk }, progress) {
    cancelRequested = false;
    const t0 = now();
    const start = check(session.startTraining(JSON.stringify(spec)));
    const total = start.episodes;
    let done = 0, coreMs = 0, first = null, last = null;
    const size = Math.max(1, chunk ?? 200);
    while (done < total) {
      const sliceEnd = now() + 40;
      const returns = [];
      do {
        const c0 = now();
        const r = check(session.trainChunk(size));
        last = now();
        first ??= c0;
        coreMs += last - c0;
        done = r.done;
        for (const x of r.returns) returns.push(x);
      } while (done < total && now() < sliceEnd);
      const seconds = (now() - t0) / 1000;
      progress({ done, total, seconds, episodesPerSecond: done / Math.max(seconds, 1e-9), returns });
      if (cancelRequested || done >= total) break;
      await yieldToEvents();
      if (cancelRequested) break;
    }
    // coreWindow: from the first chunk's start to the last one's end, in ms since the epoch
    return { done, total, seconds: (now() - t0) / 1000, coreSeconds: coreMs / 1000, q_hash: session.qHash(),
      coreWindow: first === null ? null : epochs(first, last), cancelled: done < total, deprecated: start.deprecated ?? [] };
  },
  async valueIteration() {
    return check(session.valueIteration());
  },
  async rollout({ schedule, seed }) {
    return check(session.rollout(schedule, seed ?? 1));
  },
  // "first" | "last": a training episode as motion (the replay's shape), for the plan view.
  async trainingEpisode({ which }) {
    return check(session.trainingEpisode(which));
  },
  // Q-values of a node's out-edges for a target (the graph view's hover).
  async nodeQ({ node, target_angle, yaw }) {
    return check(session.nodeQ(node, JSON.stringify({ target_angle, ...(yaw === undefined ? {} : { yaw }) })));
  },
  // A grid entry looked at: both windows (aligned), the blended clip, and the numbers.
  async transitionPreview({ clip_a, frame_a, clip_b, frame_b, block }) {
    return check(session.transitionPreview(clip_a, frame_a, clip_b, frame_b, block ?? 1));
  },
  // The paper's experiments (the CLI's run_paper_experiments), progress throttled to 10 a second.
  async runExperiments({ options }, progress) {
    const t0 = now();
    const r = check(session.runExperiments(JSON.stringify(options ?? {}), throttled(progress)));
    return { ...r, seconds: (now() - t0) / 1000 };
  },
  async stats() {
    return { ...stats };
  },
  async steerReset() {
    return check(session.steerReset());
  },
  async steer({ angle }) {
    return check(session.steerStep(angle));
  },
  async exportBvh() {
    return check(session.exportBvh());
  },
  async graphJson() {
    return check(session.graphJson());
  },
  async qHash() {
    return session.qHash();
  },
};

Object.assign(commands, animCommands(() => session, check));

self.onmessage = (event) => {
  stats.messages++;
  const { id, cmd, args } = event.data;
  if (cmd === 'cancel') {
    cancelRequested = true;
    self.postMessage({ id, ok: true });
    return;
  }
  queue = queue.then(async () => {
    try {
      await ready;
      const fn = commands[cmd];
      if (!fn) throw new Error(`unknown command ${cmd}`);
      const t0 = now();
      const result = await fn(args ?? {}, (p) => self.postMessage({ id, progress: p }));
      stats.busyMs += now() - t0;
      self.postMessage({ id, ok: result }, transferables(result));
    } catch (e) {
      self.postMessage({ id, error: String(e?.message ?? e) });
    }
  });
};

ready.catch((e) => self.postMessage({ id: 0, error: `the WASM module failed to load: ${e?.message ?? e}` }));
