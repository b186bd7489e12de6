// Graph view: the motion graph's nodes and edges laid out by d3-force on a canvas. Nodes are
// coloured by source clip; nodes outside the kept strongly connected component (if the build
// reports them) are grey; the edge being played is highlighted.
import { forceSimulation, forceLink, forceManyBody, forceCenter, forceCollide } from 'd3-force';

const PALETTE = ['#2563eb', '#e8590c', '#0e9f6e', '#9333ea', '#dc2626', '#0891b2', '#ca8a04', '#db2777', '#4b5563', '#65a30d'];

export class GraphView {
  constructor(canvas, note) {
    this.canvas = canvas;
    this.note = note;
    this.g = canvas.getContext('2d');
    this.nodes = [];
    this.links = [];
    this.current = -1;
    this.sim = null;
  }

  // summary: the core's graph summary (params_json.hpp): nodes [{clip, frame}] and edges
  // [{from, to, kind, ...}], node ids being their indices.
  setGraph(summary) {
    this.sim?.stop();
    this.nodes = summary.nodes.map((n, id) => ({ ...n, id }));
    this.links = summary.edges.map((e, id) => ({ ...e, id, source: e.from, target: e.to }));
    const w = this.canvas.width, h = this.canvas.height;
    this.sim = forceSimulation(this.nodes)
      .force('link', forceLink(this.links).id((n) => n.id).distance((l) => (l.kind === 'original' ? 14 : 24)).strength(0.4))
      .force('charge', forceManyBody().strength(-18).distanceMax(140))
      .force('center', forceCenter(w / 2, h / 2))
      .force('collide', forceCollide(4))
      .alphaDecay(0.03)
      .on('tick', () => { this.dirty = true; });
    this.dirty = true;
  }

  setCurrentEdge(e) {
    if (e !== this.current) { this.current = e; this.dirty = true; }
  }

  draw() {
    if (!this.dirty || !this.nodes.length) return;
    this.dirty = false;
    const { g, canvas } = this;
    g.clearRect(0, 0, canvas.width, canvas.height);
    // Fit the layout into the canvas.
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    for (const n of this.nodes) { x0 = Math.min(x0, n.x); x1 = Math.max(x1, n.x); y0 = Math.min(y0, n.y); y1 = Math.max(y1, n.y); }
    const pad = 10, s = Math.min((canvas.width - 2 * pad) / Math.max(1, x1 - x0), (canvas.height - 2 * pad) / Math.max(1, y1 - y0), 3);
    const ox = (canvas.width - s * (x1 - x0)) / 2, oy = (canvas.height - s * (y1 - y0)) / 2;
    const X = (n) => ox + (n.x - x0) * s, Y = (n) => oy + (n.y - y0) * s;
    g.lineWidth = 1;
    for (const l of this.links) {
      g.strokeStyle = l.kind === 'original' ? 'rgba(31,41,51,0.35)' : 'rgba(220,38,38,0.35)';
      g.beginPath(); g.moveTo(X(l.source), Y(l.source)); g.lineTo(X(l.target), Y(l.target)); g.stroke();
    }
    const cur = this.links[this.current];
    if (cur) {
      g.strokeStyle = '#facc15'; g.lineWidth = 4;
      g.beginPath(); g.moveTo(X(cur.source), Y(cur.source)); g.lineTo(X(cur.target), Y(cur.target)); g.stroke();
    }
    for (const n of this.nodes) {
      g.fillStyle = n.scc === false ? '#c4c9d0' : PALETTE[n.clip % PALETTE.length];
      g.beginPath(); g.arc(X(n), Y(n), 2.6, 0, 2 * Math.PI); g.fill();
    }
    if (cur) {
      g.fillStyle = '#111827';
      g.beginPath(); g.arc(X(cur.target), Y(cur.target), 4, 0, 2 * Math.PI); g.fill();
    }
  }
}
