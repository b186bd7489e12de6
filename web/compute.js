// Where the page computes: in the browser (the worker's WASM Session) or on mograph-server. Both
// take the same requests, in the core's one JSON dialect (core/include/mograph/params_json.hpp:
// graph params {fps, window_seconds, blend_seconds, ratio, threshold, min_clip_gap_frames} and the
// flat training spec {schedule, mode, seed, max_steps, ...}), and give the same results:
//   buildGraph(params, onProgress) -> {summary, grid, gridPasses, motions?, seconds, where, deprecated}
//     summary: graph_summary_json (counts, params, clips, nodes, edges, report, grid);
//     grid: the picture the build painted (grid_json's fields, png, distances);
//     onProgress({stage, fraction}).
//   train(spec, onProgress, {total, graphId}) -> {done, total, seconds, q_hash, cancelled, curve?, where, deprecated}
//     onProgress({done, total, returns?}): the browser streams the returns, the server sends its
//     whole learning curve (curve) at the end; q_hash is the Q-table loaded in the worker.
const now = () => performance.now();

export class BrowserCompute {
  constructor(worker) {
    this.worker = worker;
    this.where = 'browser';
  }

  async buildGraph(params, onProgress) {
    const t0 = now();
    const r = await this.worker.call('buildGraph', { params }, onProgress);
    return { ...r, seconds: (now() - t0) / 1000, where: '', deprecated: r.summary.deprecated ?? [] };
  }

  async train(spec, onProgress) {
    const r = await this.worker.call('train', { spec, chunk: 250 }, onProgress);
    return { ...r, where: 'browser' };
  }
}

// The server builds (or finds: ids are content hashes) the graph and trains the policy; the
// worker's Session loads both, so replay, export and steering run in the browser on them.
export class ServerCompute {
  constructor(api, worker, dataset) {
    this.api = api;
    this.worker = worker;
    this.dataset = dataset;  // () -> the dataset id chosen on the page
    this.where = 'server';
  }

  async buildGraph(params, onProgress) {
    const t0 = now();
    const dataset = this.dataset();
    const g = await this.api.buildGraph([dataset], params, (p) => onProgress({ ...p, stage: `server: ${p.stage}` }));
    const r = await this.worker.call('loadGraph', { bytes: g.bytes, name: `server graph ${g.id}` }, null, [g.bytes]);
    return { summary: g.summary, grid: g.grid, gridPasses: r.gridPasses, motions: r.motions, graphId: g.id,
      seconds: (now() - t0) / 1000, where: ` on the server (${dataset}, graph ${g.id.slice(0, 8)}…)`, deprecated: g.deprecated };
  }

  async train(spec, onProgress, { total, graphId }) {
    if (!graphId) throw new Error('build the graph on the server first (Compute: on the server, then Data → Build graph)');
    const t0 = now();
    const p = await this.api.trainPolicy(graphId, spec, (pr) => onProgress({ done: Math.round(pr.fraction * total), total }));
    const loaded = await this.worker.call('loadPolicy', { policy: p.policy });
    return { done: p.policy.episodes, total: p.policy.episodes, seconds: (now() - t0) / 1000, q_hash: loaded.q_hash,
      server_q_hash: p.policy.q_hash, curve: p.policy.learning_curve, policyId: p.id, cancelled: false, where: 'server',
      deprecated: p.deprecated };
  }
}
