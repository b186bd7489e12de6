// Force layout of the motion graph (d3-force), the other option of the graph panel: nodes
// coloured by source clip, original edges solid, transitions red and dashed (shape as well as
// colour), the playing edge highlighted. Same interface as LaneGraph: setGraph, layout, nodeAt,
// draw; onTick is called while the simulation moves.
import { forceSimulation, forceLink, forceManyBody, forceCenter, forceCollide } from 'd3-force';
import { CLIP_COLOURS, nearestNode } from './lane-graph.js';

export class ForceGraph {
  constructor() {
    this.nodes = [];
    this.links = [];
    this.sim = null;
    this.pos = [];
    this.onTick = null;
  }

  // summary: the core's graph summary (params_json.hpp), node ids being their indices.
  setGraph(summary) {
    this.sim?.stop();
    this.nodes = summary.nodes.map((n, id) => ({ ...n, id }));
    this.links = summary.edges.map((e, id) => ({ ...e, id, source: e.from, target: e.to }));
    this.sim = forceSimulation(this.nodes)
      .force('link', forceLink(this.links).id((n) => n.id).distance((l) => (l.kind === 'original' ? 14 : 24)).strength(0.4))
      .force('charge', forceManyBody().strength(-18).distanceMax(140))
      .force('center', forceCenter(0, 0))
      .force('collide', forceCollide(4))
      .alphaDecay(0.03)
      .on('tick', () => this.onTick?.());
  }

  stop() { this.sim?.stop(); }
  start() { this.sim?.alpha(0.3).restart(); }

  // Fit the simulated positions into w x h.
  layout(w, h) {
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    for (const n of this.nodes) { x0 = Math.min(x0, n.x); x1 = Math.max(x1, n.x); y0 = Math.min(y0, n.y); y1 = Math.max(y1, n.y); }
    const pad = 10, s = Math.min((w - 2 * pad) / Math.max(1, x1 - x0), (h - 2 * pad) / Math.max(1, y1 - y0), 3);
    const ox = (w - s * (x1 - x0)) / 2, oy = (h - s * (y1 - y0)) / 2;
    this.pos = this.nodes.map((n) => ({ x: ox + (n.x - x0) * s, y: oy + (n.y - y0) * s }));
  }

  nodeAt(x, y, radius = 7) { return nearestNode(this.pos, x, y, radius); }

  draw(g, { current = -1, hover = -1, focus = -1 } = {}) {
    const P = this.pos;
    g.lineWidth = 1;
    for (const l of this.links) {
      const a = P[l.source.id], b = P[l.target.id];
      g.strokeStyle = l.kind === 'original' ? 'rgba(31,41,51,0.45)' : 'rgba(190,24,24,0.45)';
      g.setLineDash(l.kind === 'original' ? [] : [3, 2]);
      g.beginPath(); g.moveTo(a.x, a.y); g.lineTo(b.x, b.y); g.stroke();
    }
    g.setLineDash([]);
    const cur = this.links[current];
    if (cur) {
      const a = P[cur.source.id], b = P[cur.target.id];
      g.strokeStyle = '#1f2933'; g.lineWidth = 7;
      g.beginPath(); g.moveTo(a.x, a.y); g.lineTo(b.x, b.y); g.stroke();
      g.strokeStyle = '#facc15'; g.lineWidth = 4;
      g.beginPath(); g.moveTo(a.x, a.y); g.lineTo(b.x, b.y); g.stroke();
    }
    this.nodes.forEach((n, i) => {
      g.fillStyle = CLIP_COLOURS[n.clip % CLIP_COLOURS.length];
      g.beginPath(); g.arc(P[i].x, P[i].y, 2.6, 0, 2 * Math.PI); g.fill();
      if (i === hover || i === focus) {
        g.strokeStyle = '#111827'; g.lineWidth = 2;
        g.beginPath(); g.arc(P[i].x, P[i].y, 6, 0, 2 * Math.PI); g.stroke();
      }
    });
    if (cur) {
      g.fillStyle = '#facc15'; g.strokeStyle = '#1f2933'; g.lineWidth = 2;
      const b = P[cur.target.id];
      g.beginPath(); g.arc(b.x, b.y, 5, 0, 2 * Math.PI); g.fill(); g.stroke();
    }
  }
}
