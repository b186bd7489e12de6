// Distance-grid view (the seed's Fig.1): the grid image from the core (grey distances, local
// minima green, selected transitions red); hovering shows the frame pair and its distance.
export class GridView {
  constructor(canvas, note) {
    this.canvas = canvas;
    this.note = note;
    this.g = canvas.getContext('2d');
    this.grid = null;
    this.tip = document.createElement('div');
    this.tip.className = 'tooltip';
    this.tip.hidden = true;
    document.body.append(this.tip);
    canvas.addEventListener('mousemove', (e) => this.#hover(e));
    canvas.addEventListener('mouseleave', () => { this.tip.hidden = true; });
  }

  // grid: {png: Uint8Array, width, height, distances: Float32Array (width*height),
  //        frames: N, cell, clips: [{name, first, frames}]}
  async setGrid(grid) {
    this.grid = grid;
    const bmp = await createImageBitmap(new Blob([grid.png], { type: 'image/png' }));
    this.canvas.width = bmp.width;
    this.canvas.height = bmp.height;
    this.g.imageSmoothingEnabled = false;
    this.g.drawImage(bmp, 0, 0);
  }

  // Pixel (px, py) -> {a, b, d}: row frame a, column frame b (global frame indices split by clip).
  lookup(px, py) {
    const gr = this.grid;
    if (!gr || px < 0 || py < 0 || px >= gr.width || py >= gr.height) return null;
    const frameOf = (p) => {
      const f = Math.floor(p * gr.cell);
      const clip = gr.clips.find((c) => f >= c.first && f < c.first + c.frames) ?? gr.clips[gr.clips.length - 1];
      return { clip: clip?.name ?? '', frame: f - (clip?.first ?? 0) };
    };
    return { row: frameOf(py), col: frameOf(px), d: gr.distances[py * gr.width + px] };
  }

  #hover(e) {
    if (!this.grid) return;
    const r = this.canvas.getBoundingClientRect();
    const px = Math.floor(((e.clientX - r.left) / r.width) * this.grid.width);
    const py = Math.floor(((e.clientY - r.top) / r.height) * this.grid.height);
    const hit = this.lookup(px, py);
    if (!hit) { this.tip.hidden = true; return; }
    const name = (c) => (this.grid.clips.length > 1 ? `${c.clip} ` : '') + `frame ${c.frame}`;
    this.tip.textContent = `${name(hit.row)} ↔ ${name(hit.col)} · D = ${Number.isFinite(hit.d) ? hit.d.toFixed(3) : '—'}`;
    this.tip.style.left = `${e.clientX + 12}px`;
    this.tip.style.top = `${e.clientY + 12}px`;
    this.tip.hidden = false;
  }
}
