// The page's side of the worker protocol (worker.js): call(cmd, args, onProgress) -> Promise.
export class WorkerClient {
  constructor(url) {
    this.worker = new Worker(url, { type: 'module' });
    this.nextId = 1;
    this.pending = new Map();
    this.received = 0;  // every message from the worker (results and progress): idle = none
    this.onFatal = () => {};
    this.worker.onmessage = (e) => this.#receive(e.data);
    this.worker.onerror = (e) => this.onFatal(new Error(`worker: ${e.message ?? 'failed to start'}`));
  }

  call(cmd, args = {}, onProgress = null, transfer = []) {
    const id = this.nextId++;
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject, onProgress });
      this.worker.postMessage({ id, cmd, args }, transfer);
    });
  }

  #receive(msg) {
    this.received++;
    if (msg.id === 0 && msg.error) return this.onFatal(new Error(msg.error));
    const p = this.pending.get(msg.id);
    if (!p) return;
    if ('progress' in msg) return p.onProgress?.(msg.progress);
    this.pending.delete(msg.id);
    if ('error' in msg) p.reject(new Error(msg.error));
    else p.resolve(msg.ok);
  }
}
