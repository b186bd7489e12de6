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

  // grid (Session::GridPicture): {png, width, height, block, window, distances, exact,
  //   rowClip, rowFrame, colClip, colFrame, clipNames, localMinima, selected}
  async setGrid(grid) {
    this.grid = grid;
    const bmp = await createImageBitmap(new Blob([grid.png], { type: 'image/png' }));
    this.canvas.width = bmp.width;
    this.canvas.height = bmp.height;
    this.g.imageSmoothingEnabled = false;
    this.g.drawImage(bmp, 0, 0);
    // The minima are single pixels of a large grid: ring them so they can be seen.
    const d = this.g.getImageData(0, 0, bmp.width, bmp.height).data;
    this.g.lineWidth = 1;
    for (let p = 0; p < grid.exact.length; p++) {
      if (!grid.exact[p]) continue;
      const red = d[p * 4] > 150 && d[p * 4 + 1] < 100;
      this.g.strokeStyle = red ? 'rgba(230,0,0,0.9)' : 'rgba(0,170,0,0.8)';
      this.g.beginPath();
      this.g.arc((p % bmp.width) + 0.5, Math.floor(p / bmp.width) + 0.5, red ? 2.5 : 1.8, 0, 2 * Math.PI);
      this.g.stroke();
    }
    this.note.textContent = `${grid.localMinima} local minima (green), ${grid.selected} selected (red); ` +
      `window ${grid.window} frames${grid.block > 1 ? `, ${grid.block}×${grid.block} entries per pixel` : ''}`;
  }

  // Pixel (px, py) -> the frame pair and its distance. Rows are window starts of clip a, columns
  // window ends of clip b (the transition goes from a's row frame to b's column frame).
  lookup(px, py) {
    const gr = this.grid;
    if (!gr || px < 0 || py < 0 || px >= gr.width || py >= gr.height) return null;
    const p = py * gr.width + px;
    return { row: { clip: gr.clipNames[gr.rowClip[py]], frame: gr.rowFrame[py] },
             col: { clip: gr.clipNames[gr.colClip[px]], frame: gr.colFrame[px] },
             d: gr.distances[p], exact: gr.exact[p] === 1 };
  }

  #hover(e) {
    if (!this.grid) return;
    const r = this.canvas.getBoundingClientRect();
    const px = Math.floor(((e.clientX - r.left) / r.width) * this.grid.width);
    const py = Math.floor(((e.clientY - r.top) / r.height) * this.grid.height);
    const hit = this.lookup(px, py);
    if (!hit) { this.tip.hidden = true; return; }
    const name = (c) => (this.grid.clipNames.length > 1 ? `${c.clip} ` : '') + `frame ${c.frame}`;
    this.tip.textContent = `${name(hit.row)} → ${name(hit.col)} · D ${hit.exact ? '=' : '≈'} ${Number.isFinite(hit.d) ? hit.d.toFixed(3) : '—'}` +
      (hit.exact ? ' (local minimum)' : '');
    this.tip.style.left = `${e.clientX + 12}px`;
    this.tip.style.top = `${e.clientY + 12}px`;
    this.tip.hidden = false;
  }
}
