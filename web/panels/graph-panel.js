// The motion-graph panel: a clip-lane layout (default) or the force layout on one canvas, the
// playing edge highlighted, and a node's clip, frame and out-edges with their Q-values for the
// current target on hover, or from the keyboard (focus the canvas, then arrow keys).
import { LaneGraph } from './lane-graph.js';
import { ForceGraph } from './graph-view.js';

export class GraphPanel {
  // describe(node) -> Promise of text lines about the node's out-edges (Q-values), or null.
  constructor({ canvas, note, layoutSelect, tip, describe }) {
    Object.assign(this, { canvas, note, layoutSelect, tip, describe });
    this.g = canvas.getContext('2d');
    this.layouts = { lanes: new LaneGraph(), force: new ForceGraph() };
    this.layouts.force.onTick = () => { if (this.mode === 'force') this.dirty = true; };
    this.mode = layoutSelect.value || 'lanes';
    this.summary = null;
    this.current = -1;
    this.hover = -1;
    this.focusNode = -1;
    this.tipText = '';
    this.asked = 0;
    layoutSelect.onchange = () => this.setLayout(layoutSelect.value);
    canvas.addEventListener('mousemove', (e) => {
      const r = canvas.getBoundingClientRect();
      this.#point(this.layout.nodeAt(e.clientX - r.left, e.clientY - r.top));
    });
    canvas.addEventListener('mouseleave', () => this.#point(-1));
    canvas.addEventListener('keydown', (e) => this.#key(e));
    canvas.addEventListener('blur', () => { this.focusNode = -1; this.#point(-1); });
    new ResizeObserver(() => { this.dirty = true; }).observe(canvas);
  }

  get layout() { return this.layouts[this.mode]; }

  setLayout(mode) {
    this.mode = mode === 'force' ? 'force' : 'lanes';
    this.layoutSelect.value = this.mode;
    if (this.mode === 'force') this.layouts.force.start(); else this.layouts.force.stop();
    this.dirty = true;
  }

  setGraph(summary) {
    this.summary = summary;
    this.layouts.lanes.setGraph(summary);
    this.layouts.force.setGraph(summary);
    if (this.mode !== 'force') this.layouts.force.stop();
    this.current = -1;
    this.#point(-1);
    const r = summary.report;
    const cut = r ? ` · the SCC prune cut ${r.nodes_before - r.nodes_after} nodes and ${r.edges_before - r.edges_after} edges (grey)` : '';
    this.note.textContent = `${summary.node_count} nodes, ${summary.edge_count} edges (${summary.transition_count} transitions) in the largest strongly connected component${cut}`;
    this.dirty = true;
  }

  setCurrentEdge(e) {
    if (e !== this.current) { this.current = e; this.dirty = true; }
  }

  // Called every animation frame; draws only when something changed.
  draw() {
    if (!this.dirty || !this.summary) return;
    this.dirty = false;
    const dpr = Math.min(window.devicePixelRatio || 1, 2);
    const w = this.canvas.clientWidth || 360, h = this.canvas.clientHeight || 300;
    if (this.canvas.width !== Math.round(w * dpr) || this.canvas.height !== Math.round(h * dpr)) {
      this.canvas.width = Math.round(w * dpr);
      this.canvas.height = Math.round(h * dpr);
    }
    const g = this.g;
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.clearRect(0, 0, w, h);
    this.layout.layout(w, h);
    this.layout.draw(g, { current: this.current, hover: this.hover, focus: this.focusNode });
  }

  // Keyboard: left / right walk the nodes in order, up / down jump 10; Escape hides the tip.
  #key(e) {
    if (!this.summary) return;
    const n = this.summary.node_count, steps = { ArrowRight: 1, ArrowLeft: -1, ArrowDown: 10, ArrowUp: -10 };
    if (e.key in steps) {
      this.focusNode = ((this.focusNode < 0 ? 0 : this.focusNode + steps[e.key]) % n + n) % n;
      this.#point(this.focusNode);
      e.preventDefault();
    } else if (e.key === 'Escape') {
      this.focusNode = -1;
      this.#point(-1);
    }
  }

  async #point(node) {
    if (node === this.hover) return;
    this.hover = node;
    this.dirty = true;
    if (node < 0 || !this.summary) { this.tip.hidden = true; this.tipText = ''; return; }
    const nd = this.summary.nodes[node], clip = this.summary.clips[nd.clip]?.name ?? `clip ${nd.clip}`;
    const head = `node ${node}: ${clip}, frame ${nd.frame}`;
    this.#showTip([head, '…']);
    const ask = ++this.asked;
    let lines;
    try {
      lines = await this.describe(node);
    } catch (err) {
      lines = [String(err.message ?? err)];
    }
    if (ask === this.asked && this.hover === node) this.#showTip([head, ...lines]);
  }

  #showTip(lines) {
    this.tipText = lines.join('\n');
    this.tip.textContent = this.tipText;
    this.tip.hidden = false;
    this.layout.layout(this.canvas.clientWidth || 360, this.canvas.clientHeight || 300);
    const p = this.layout.pos[this.hover];
    if (!p) return;
    const left = Math.min(p.x + 12, Math.max(0, (this.canvas.clientWidth || 360) - 240));
    this.tip.style.left = `${this.canvas.offsetLeft + left}px`;
    this.tip.style.top = `${this.canvas.offsetTop + p.y + 12}px`;
  }

  state() {
    return { layout: this.mode, current: this.current, hover: this.hover, tip: this.tipText };
  }
}
