// Distance-grid view (the seed's Fig.1): the picture the graph build painted from its own grid
// pass (grey distances, local minima green, selected transitions red); hovering shows the frame
// pair and its distance. The same picture comes from the worker (browser mode) or from
// mograph-server's grid.png and grid.f32 (server mode).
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

  // grid: the core's grid_json fields {width, height, block, window_frames, grey_scale,
  // local_minima, selected, offset} plus png (bytes) and distances (Float32Array, per pixel the
  // minimum of its block); clipNames: the graph's clips.
  async setGrid(grid, clipNames = []) {
    this.grid = grid;
    this.clipNames = clipNames;
    const bmp = await createImageBitmap(new Blob([grid.png], { type: 'image/png' }));
    this.canvas.width = bmp.width;
    this.canvas.height = bmp.height;
    this.g.imageSmoothingEnabled = false;
    this.g.drawImage(bmp, 0, 0);
    // Marks are the only coloured pixels (grey has r = g = b; green is (0, 200, 0), red
    // (230, 0, 0)). They are single pixels of a large grid: ring them so they can be seen.
    const d = this.g.getImageData(0, 0, bmp.width, bmp.height).data;
    this.marks = new Uint8Array(bmp.width * bmp.height);
    for (let p = 0; p < this.marks.length; p++) {
      const [r, g] = [d[p * 4], d[p * 4 + 1]];
      if (Math.abs(r - g) > 100) this.marks[p] = r > g ? 2 : 1;  // red: selected, green: local minimum
    }
    this.g.lineWidth = 1;
    for (let p = 0; p < this.marks.length; p++) {
      if (!this.marks[p]) continue;
      const red = this.marks[p] === 2;
      this.g.strokeStyle = red ? 'rgba(230,0,0,0.9)' : 'rgba(0,170,0,0.8)';
      this.g.beginPath();
      this.g.arc((p % bmp.width) + 0.5, Math.floor(p / bmp.width) + 0.5, red ? 2.5 : 1.8, 0, 2 * Math.PI);
      this.g.stroke();
    }
    this.note.textContent = `${grid.local_minima} local minima (green), ${grid.selected} selected (red); ` +
      `window ${grid.window_frames} frames${grid.block > 1 ? `, ${grid.block}×${grid.block} entries per pixel` : ''}`;
  }

  // Stacked grid index -> {clip, first window frame}: offset[c] is clip c's first stacked window.
  #split(g) {
    const off = this.grid.offset;
    let c = 0;
    while (c + 2 < off.length && off[c + 1] <= g) c++;
    return { clip: c, frame: g - off[c] };
  }

  // Pixel (px, py) -> the frame pair and its distance. Rows are window starts of clip a, columns
  // window ends of clip b (the transition goes from a's row frame to b's column frame).
  lookup(px, py) {
    const gr = this.grid;
    if (!gr || px < 0 || py < 0 || px >= gr.width || py >= gr.height) return null;
    const p = py * gr.width + px;
    const row = this.#split(py * gr.block), col = this.#split(px * gr.block);
    const name = (c) => this.clipNames[c] ?? `clip ${c}`;
    return { row: { clip: name(row.clip), frame: row.frame }, col: { clip: name(col.clip), frame: col.frame + gr.window_frames - 1 },
             d: gr.distances[p], mark: this.marks[p], block: gr.block };
  }

  #hover(e) {
    if (!this.grid) return;
    const r = this.canvas.getBoundingClientRect();
    const px = Math.floor(((e.clientX - r.left) / r.width) * this.grid.width);
    const py = Math.floor(((e.clientY - r.top) / r.height) * this.grid.height);
    const hit = this.lookup(px, py);
    if (!hit) { this.tip.hidden = true; return; }
    const name = (c) => (this.clipNames.length > 1 ? `${c.clip} ` : '') + `frame ${c.frame}`;
    const what = ['', ' (local minimum)', ' (selected transition)'][hit.mark];
    this.tip.textContent = `${name(hit.row)} → ${name(hit.col)} · ${hit.block > 1 ? 'min ' : ''}D = ` +
      `${Number.isFinite(hit.d) ? hit.d.toFixed(3) : '—'}${what}`;
    this.tip.style.left = `${e.clientX + 12}px`;
    this.tip.style.top = `${e.clientY + 12}px`;
    this.tip.hidden = false;
  }
}
