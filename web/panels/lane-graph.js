// Clip-lane layout of the motion graph (the picture of Kovar et al. 2002): each clip is a row of
// its frames in time order, original edges run along the row, transitions are arcs (between rows,
// or above / below their own row: forward in time above, backward below). Frames the SCC prune
// cut (outside the summary's clips[].kept_frames) are grey and dashed. Shapes carry the meaning
// as well as colours: straight = original, arc = transition.
// The index of the node position nearest (x, y) within `radius` pixels, or -1 (both layouts).
export function nearestNode(pos, x, y, radius) {
  let best = -1, bd = radius * radius;
  pos.forEach((p, i) => {
    const d = (p.x - x) ** 2 + (p.y - y) ** 2;
    if (d < bd) { bd = d; best = i; }
  });
  return best;
}

export const CLIP_COLOURS = ['#2563eb', '#0e9f6e', '#9333ea', '#0891b2', '#a16207', '#db2777', '#4b5563', '#65a30d', '#e8590c', '#1d4ed8'];
const TRANSITION = 'rgba(190,24,24,0.42)';

export class LaneGraph {
  constructor() {
    this.summary = null;
    this.pos = [];
  }

  setGraph(summary) {
    this.summary = summary;
    this.maxFrames = Math.max(1, ...summary.clips.map((c) => c.frames - 1));
  }

  // Node positions for a canvas of w x h CSS pixels.
  layout(w, h) {
    const s = this.summary;
    const rows = s.clips.length;
    this.pad = { l: Math.min(70, w * 0.16), r: 10, t: 16, b: 16 };
    this.rowH = (h - this.pad.t - this.pad.b) / rows;
    this.X = (frame) => this.pad.l + (frame / this.maxFrames) * (w - this.pad.l - this.pad.r);
    this.Y = (clip) => this.pad.t + this.rowH * (clip + 0.5);
    this.pos = s.nodes.map((n) => ({ x: this.X(n.frame), y: this.Y(n.clip) }));
    this.size = [w, h];
  }

  nodeAt(x, y, radius = 7) { return nearestNode(this.pos, x, y, radius); }

  // The curve of edge e: [x0, y0, cx, cy, x1, y1] (a quadratic Bezier) or a straight line (cx = null).
  curve(e) {
    const a = this.pos[e.from], b = this.pos[e.to];
    if (e.kind === 'original') return [a.x, a.y, null, null, b.x, b.y];
    if (e.clip_a === e.clip_b || this.summary.nodes[e.from].clip === this.summary.nodes[e.to].clip) {
      const up = b.x > a.x ? -1 : 1;  // forward in time: above the row
      const lift = Math.min(this.rowH * 0.48, 8 + Math.abs(b.x - a.x) * 0.35);
      return [a.x, a.y, (a.x + b.x) / 2, a.y + up * lift * 2, b.x, b.y];
    }
    return [a.x, a.y, (a.x + b.x) / 2 + (b.y - a.y) * 0.15, (a.y + b.y) / 2, b.x, b.y];
  }

  #stroke(g, c) {
    g.beginPath();
    g.moveTo(c[0], c[1]);
    if (c[2] === null) g.lineTo(c[4], c[5]);
    else g.quadraticCurveTo(c[2], c[3], c[4], c[5]);
    g.stroke();
  }

  draw(g, { current = -1, hover = -1, focus = -1 } = {}) {
    const s = this.summary;
    const [w] = this.size;
    g.font = '11px sans-serif';
    g.textBaseline = 'middle';
    s.clips.forEach((clip, c) => {  // the whole clip, grey and dashed: what the prune cut
      const y = this.Y(c);
      g.strokeStyle = '#b8bfc8'; g.lineWidth = 3; g.setLineDash([3, 3]);
      g.beginPath(); g.moveTo(this.X(0), y); g.lineTo(this.X(clip.frames - 1), y); g.stroke();
      g.setLineDash([]);
      g.fillStyle = '#3b4754';
      g.textAlign = 'right';
      const name = clip.name.length > 12 ? `${clip.name.slice(0, 11)}…` : clip.name;
      g.fillText(name, this.pad.l - 6, y);
    });
    g.lineWidth = 1;
    g.strokeStyle = TRANSITION;
    s.edges.forEach((e) => { if (e.kind !== 'original') this.#stroke(g, this.curve(e)); });
    g.lineWidth = 3;
    s.edges.forEach((e) => {
      if (e.kind !== 'original') return;
      g.strokeStyle = CLIP_COLOURS[e.clip_a % CLIP_COLOURS.length];
      this.#stroke(g, this.curve(e));
    });
    this.pos.forEach((p, i) => {
      g.fillStyle = '#1f2933';
      g.fillRect(p.x - 1, p.y - 4, 2, 8);  // a node: a tick across the row
      if (i === hover || i === focus) {
        g.strokeStyle = '#111827'; g.lineWidth = 2;
        g.beginPath(); g.arc(p.x, p.y, 6, 0, 2 * Math.PI); g.stroke();
      }
    });
    const cur = s.edges[current];
    if (cur) {  // the playing edge: thick, yellow on a dark outline, its end node ringed
      const c = this.curve(cur);
      g.strokeStyle = '#1f2933'; g.lineWidth = 7; this.#stroke(g, c);
      g.strokeStyle = '#facc15'; g.lineWidth = 4; this.#stroke(g, c);
      g.fillStyle = '#facc15'; g.strokeStyle = '#1f2933'; g.lineWidth = 2;
      g.beginPath(); g.arc(c[4], c[5], 5, 0, 2 * Math.PI); g.fill(); g.stroke();
    }
    g.textAlign = 'left';
    g.fillStyle = '#67727e';
    g.fillText('— original (along a clip)   ⌒ transition (arc)   - - grey: cut by the SCC prune', 4, this.size[1] - 6);
    void w;
  }
}
