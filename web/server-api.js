// The page's side of mograph-server's REST API (documented in the README): graphs and policies computed on
// the server, then loaded into the worker's Session. Every error the server sends as JSON
// {"error"} becomes a thrown Error with its sentence.
const POLL_MS = 150;

// The write token (mograph-server --write-token): asked for on the first 401, kept in
// sessionStorage, sent as a Bearer header on POSTs only.
const TOKEN_KEY = 'mograph-write-token';
const withToken = (init) => {
  const token = sessionStorage.getItem(TOKEN_KEY);
  return init.method === 'POST' && token ? { ...init, headers: { ...init.headers, Authorization: `Bearer ${token}` } } : init;
};
const askToken = () => {
  const token = globalThis.prompt?.('This server needs its write token to build and train:')?.trim();
  if (token) sessionStorage.setItem(TOKEN_KEY, token);
  return Boolean(token);
};

export class ServerApi {
  constructor(base = '/api') { this.base = base; }

  async #fetch(path, init = {}) {
    let res;
    try {
      res = await fetch(`${this.base}${path}`, withToken(init));
      // A server started with --write-token answers 401: ask once, keep it for this tab, retry.
      if (res.status === 401 && askToken()) res = await fetch(`${this.base}${path}`, withToken(init));
      if (res.status === 403 && init.method === 'POST') sessionStorage.removeItem(TOKEN_KEY);  // wrong: ask again next time
    } catch (e) {
      throw new Error(`the server did not answer ${path}: ${e.message}`);
    }
    if (res.ok) return res;
    let text = '';
    try { text = (await res.json()).error ?? ''; } catch { /* not JSON */ }
    throw new Error(`server: ${text || `HTTP ${res.status} for ${path}`}`);
  }

  async json(path) { return (await this.#fetch(path)).json(); }
  async bytes(path) { return (await this.#fetch(path)).arrayBuffer(); }
  async post(path, body) {
    const res = await this.#fetch(path, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
    return res.json();
  }

  // null when there is no mograph-server behind the page (a plain static server).
  async health() {
    try {
      const res = await fetch(`${this.base}/health`, { cache: 'no-store' });
      if (!res.ok) return null;
      const h = await res.json();
      return h?.status === 'ok' ? h : null;
    } catch {
      return null;
    }
  }

  // A POST that may answer 202 with a job: poll it until done, reporting {stage, fraction}.
  async #finish(answer, onProgress) {
    if (answer.state === 'done') return answer.id;
    const statusPath = `/jobs/${answer.id}`;  // = answer.status_url without the /api prefix
    for (;;) {
      const st = await this.json(statusPath);
      if (st.state === 'failed') throw new Error(`server: ${st.error ?? 'the job failed'}`);
      if (st.state === 'done') return answer.id;
      onProgress?.({ stage: st.stage ?? st.state, fraction: Number(st.progress ?? 0) });
      await new Promise((r) => setTimeout(r, POLL_MS));
    }
  }

  // The graph, its summary and the grid picture its build painted (grid.png, grid.f32 and the
  // summary's grid fields: the shape the worker's gridImage gives in browser mode).
  async buildGraph(datasets, params, onProgress) {
    const answer = await this.post('/graphs', { datasets, params });
    const id = await this.#finish(answer, onProgress);
    const [summary, bytes, png, distances] = await Promise.all([this.json(`/graphs/${id}`), this.bytes(`/graphs/${id}/graph`),
      this.bytes(`/graphs/${id}/grid.png`), this.bytes(`/graphs/${id}/grid.f32`)]);
    const grid = { ...summary.grid, png: new Uint8Array(png), distances: new Float32Array(distances) };
    return { id, summary, bytes, grid, deprecated: answer.deprecated ?? [] };
  }

  async trainPolicy(graphId, spec, onProgress) {
    const answer = await this.post(`/graphs/${graphId}/policies`, spec);
    const id = await this.#finish(answer, onProgress);
    return { id, policy: await this.json(`/policies/${id}`), deprecated: answer.deprecated ?? [] };
  }
}
