// Distance-grid view (the seed's Fig.1): the picture the graph build painted from its own grid
// pass (grey distances, local minima green, selected transitions red); hovering shows the frame
// pair and its distance, clicking a red point (a selected transition) previews it (onPick). Marks
// differ by shape as well as colour: minima are rings, transitions crosses. The same picture
// comes from the worker (browser mode: raw pixels) or from mograph-server's grid.png and grid.f32
// (server mode).
export const MARK_SHAPES = { 1: 'ring', 2: 'cross' };

// Opaque RGBA pixels from RGB ones.
function rgbImage(rgb, width, height) {
  const img = new ImageData(width, height);
  for (let p = 0, q = 0; p < width * height; p++, q += 3) {
    img.data[4 * p] = rgb[q];
    img.data[4 * p + 1] = rgb[q + 1];
    img.data[4 * p + 2] = rgb[q + 2];
    img.data[4 * p + 3] = 255;
  }
  return img;
}

export class GridView {
  constructor(canvas, note, onPick = null) {
    this.canvas = canvas;
    this.note = note;
    this.onPick = onPick;
    this.g = canvas.getContext('2d');
    this.grid = null;
    this.edges = [];
    this.tip = document.createElement('div');
    this.tip.className = 'tooltip';
    this.tip.hidden = true;
    document.body.append(this.tip);
    canvas.addEventListener('mousemove', (e) => this.#hover(e));
    canvas.addEventListener('mouseleave', () => { this.tip.hidden = true; });
    canvas.addEventListener('click', (e) => {
      const hit = this.#pixelOf(e);
      const entry = hit && this.pick(hit.px, hit.py);
      if (entry) this.onPick?.(entry);
    });
    // Keyboard: left / right step through the transition edges, Enter previews the current one.
    this.keyIndex = -1;
    canvas.addEventListener('keydown', (e) => {
      if (!this.grid || !this.edges.length) return;
      if (e.key === 'ArrowRight' || e.key === 'ArrowLeft') {
        const n = this.edges.length;
        this.keyIndex = (this.keyIndex + (e.key === 'ArrowRight' ? 1 : n - 1) + (this.keyIndex < 0 ? 1 : 0)) % n;
        const ed = this.edges[this.keyIndex];
        this.note.textContent = `transition ${this.keyIndex + 1} of ${n}: clip ${ed.clip_a} frame ${ed.a_first} -> clip ${ed.clip_b} frame ${ed.b_last} (Enter previews it)`;
        e.preventDefault();
      } else if (e.key === 'Enter' && this.keyIndex >= 0) {
        const ed = this.edges[this.keyIndex];
        this.onPick?.({ clip_a: ed.clip_a, frame_a: ed.a_first, clip_b: ed.clip_b, frame_b: ed.b_last, block: 1, ...this.pixelOfEdge(ed) });
        e.preventDefault();
      }
    });
  }

  // The graph's transition edges (summary.edges), to name the exact entry of a clicked pixel.
  setEdges(edges) { this.edges = edges.filter((e) => e.kind === 'transition'); }

  // Grid pixel of a transition edge (rows: a's window start, columns: b's window end).
  pixelOfEdge(e) {
    const gr = this.grid;
    return { px: Math.floor((gr.offset[e.clip_b] + e.b_last - (gr.window_frames - 1)) / gr.block),
             py: Math.floor((gr.offset[e.clip_a] + e.a_first) / gr.block) };
  }

  // The red mark nearest (px, py) within `radius` pixels, as the entry to preview: the graph's
  // transition at that pixel when there is one, else the pixel's block (its smallest entry: a
  // selected transition the SCC prune cut).
  pick(px, py, radius = 4) {
    const gr = this.grid;
    if (!gr) return null;
    let best = null, bd = Infinity;
    for (let y = Math.max(0, py - radius); y <= Math.min(gr.height - 1, py + radius); y++)
      for (let x = Math.max(0, px - radius); x <= Math.min(gr.width - 1, px + radius); x++) {
        const d = (x - px) ** 2 + (y - py) ** 2;
        if (this.marks[y * gr.width + x] === 2 && d < bd) { bd = d; best = { px: x, py: y }; }
      }
    if (!best) return null;
    const edge = this.edges.find((e) => { const p = this.pixelOfEdge(e); return p.px === best.px && p.py === best.py; });
    if (edge) return { clip_a: edge.clip_a, frame_a: edge.a_first, clip_b: edge.clip_b, frame_b: edge.b_last, block: 1, ...best };
    const row = this.#split(best.py * gr.block), col = this.#split(best.px * gr.block);
    return { clip_a: row.clip, frame_a: row.frame, clip_b: col.clip, frame_b: col.frame + gr.window_frames - 1, block: gr.block, ...best };
  }

  #pixelOf(e) {
    if (!this.grid) return null;
    const r = this.canvas.getBoundingClientRect();
    return { px: Math.floor(((e.clientX - r.left) / r.width) * this.grid.width),
             py: Math.floor(((e.clientY - r.top) / r.height) * this.grid.height) };
  }

  // grid: the core's grid_json fields {width, height, block, window_frames, grey_scale,
  // local_minima, selected, offset} plus png (bytes) and distances (Float32Array, per pixel the
  // minimum of its block); clipNames: the graph's clips.
  // The colours come as png (the server's grid.png) or as rgb (the worker's raw pixels,
  // height x width x 3: no PNG to encode and decode).
  async setGrid(grid, clipNames = []) {
    this.grid = grid;
    this.clipNames = clipNames;
    const bmp = grid.rgb ? rgbImage(grid.rgb, grid.width, grid.height)
      : await createImageBitmap(new Blob([grid.png], { type: 'image/png' }));
    this.canvas.width = bmp.width;
    this.canvas.height = bmp.height;
    this.g.imageSmoothingEnabled = false;
    if (bmp instanceof ImageData) this.g.putImageData(bmp, 0, 0);
    else this.g.drawImage(bmp, 0, 0);
    // Marks are the only coloured pixels (grey has r = g = b; green is (0, 200, 0), red
    // (230, 0, 0)). They are single pixels of a large grid: draw a shape around each so they can
    // be seen, and told apart without colour: a ring for a local minimum, a cross for a transition.
    // The pixels we put are at hand; reading them back from the canvas is a GPU readback that
    // took 0.2-0.7 s on first load here (software GL). Only a decoded PNG needs the read.
    const d = bmp instanceof ImageData ? bmp.data : this.g.getImageData(0, 0, bmp.width, bmp.height).data;
    this.marks = new Uint8Array(bmp.width * bmp.height);
    for (let p = 0; p < this.marks.length; p++) {
      const r = d[p * 4], g = d[p * 4 + 1];
      if (Math.abs(r - g) > 100) this.marks[p] = r > g ? 2 : 1;  // red: selected, green: local minimum
    }
    this.g.lineWidth = 1;
    for (let pass = 1; pass <= 2; pass++)  // crosses on top
      for (let p = 0; p < this.marks.length; p++) {
        if (this.marks[p] !== pass) continue;
        const x = (p % bmp.width) + 0.5, y = Math.floor(p / bmp.width) + 0.5;
        this.g.beginPath();
        if (pass === 2) {
          this.g.strokeStyle = 'rgba(210,0,0,0.95)';
          this.g.moveTo(x - 3, y - 3); this.g.lineTo(x + 3, y + 3);
          this.g.moveTo(x + 3, y - 3); this.g.lineTo(x - 3, y + 3);
        } else {
          this.g.strokeStyle = 'rgba(0,150,0,0.85)';
          this.g.arc(x, y, 2, 0, 2 * Math.PI);
        }
        this.g.stroke();
      }
    this.note.textContent = `${grid.local_minima} local minima (green rings), ${grid.selected} selected transitions (red crosses: click one to preview it); ` +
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
    const { px, py } = this.#pixelOf(e);
    const hit = this.lookup(px, py);
    if (!hit) { this.tip.hidden = true; return; }
    const name = (c) => (this.clipNames.length > 1 ? `${c.clip} ` : '') + `frame ${c.frame}`;
    const what = ['', ' (local minimum)', ' (selected transition: click to preview)'][hit.mark];
    this.tip.textContent = `${name(hit.row)} → ${name(hit.col)} · ${hit.block > 1 ? 'min ' : ''}D = ` +
      `${Number.isFinite(hit.d) ? hit.d.toFixed(3) : '—'}${what}`;
    this.tip.style.left = `${e.clientX + 12}px`;
    this.tip.style.top = `${e.clientY + 12}px`;
    this.tip.hidden = false;
  }
}
