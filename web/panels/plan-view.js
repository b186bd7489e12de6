// Plan view: the path seen from above, as the seed's Fig. 4-9 and the CLI's figures draw it:
// metres on both axes, x to the right and z up (directions from +x toward +z turn
// counter-clockwise), the trajectory coloured and dashed by target segment (colour is never the
// only cue), an arrow per target, a filled circle at the start, a square at the end, and a dot
// that follows playback. planSvg() also draws the experiments' small multiples.
const COLOURS = ['#2563eb', '#e8590c', '#0e9f6e', '#9333ea', '#b42318', '#0891b2', '#a16207', '#db2777'];
const DASHES = ['', '7 3', '2 3', '9 3 2 3', '4 4', '1 2', '12 3', '5 2 1 2'];
const NS = 'http://www.w3.org/2000/svg';

// Plan data (core's plan_line_json): {x, z, segment (per point), labels, angles (per segment)}.
// A replay or a training episode from the worker has one point per frame.
export function planFromReplay(r) {
  const n = r.frames.frames, x = new Array(n), z = new Array(n);
  for (let f = 0; f < n; f++) { x[f] = r.trajectory[f * 3]; z[f] = r.trajectory[f * 3 + 2]; }
  return { x, z, segment: Array.from(r.segment ?? new Int32Array(n)), labels: [...(r.labels ?? [])], angles: Array.from(r.angles ?? []) };
}

// A tick step of 1, 2 or 5 times a power of ten giving about `n` ticks over `range`.
function niceStep(range, n) {
  const raw = range / Math.max(1, n), p = 10 ** Math.floor(Math.log10(raw));
  return [1, 2, 5, 10].map((k) => k * p).find((s) => s >= raw) ?? 10 * p;
}

const fmt = (v) => (Math.abs(v) < 1e-9 ? '0' : String(Number(v.toFixed(2))));
const esc = (s) => String(s).replace(/&/g, '&amp;').replace(/</g, '&lt;').replace(/>/g, '&gt;').replace(/"/g, '&quot;');

// Screen mapping with one metre as long across as up.
function frame(plan, width, height, pad) {
  let x0 = Infinity, x1 = -Infinity, z0 = Infinity, z1 = -Infinity;
  for (let i = 0; i < plan.x.length; i++) {
    x0 = Math.min(x0, plan.x[i]); x1 = Math.max(x1, plan.x[i]);
    z0 = Math.min(z0, plan.z[i]); z1 = Math.max(z1, plan.z[i]);
  }
  if (!Number.isFinite(x0)) { x0 = z0 = -1; x1 = z1 = 1; }
  const span = Math.max(x1 - x0, z1 - z0, 1) * 1.12;  // room for the arrows
  const cx = (x0 + x1) / 2, cz = (z0 + z1) / 2;
  const s = Math.min(width - pad.l - pad.r, height - pad.t - pad.b) / span;
  const ox = pad.l + (width - pad.l - pad.r) / 2, oy = pad.t + (height - pad.t - pad.b) / 2;
  return { s, X: (x) => ox + (x - cx) * s, Y: (z) => oy - (z - cz) * s,
    xr: [cx - (width - pad.l - pad.r) / 2 / s, cx + (width - pad.l - pad.r) / 2 / s],
    zr: [cz - (height - pad.t - pad.b) / 2 / s, cz + (height - pad.t - pad.b) / 2 / s] };
}

function axes(m, width, height, pad, small) {
  const out = [];
  const step = niceStep(m.xr[1] - m.xr[0], small ? 3 : 6);
  for (let v = Math.ceil(m.xr[0] / step) * step; v <= m.xr[1]; v += step) {
    const X = m.X(v).toFixed(1);
    out.push(`<line x1="${X}" y1="${pad.t}" x2="${X}" y2="${height - pad.b}" class="grid"/>`);
    if (!small) out.push(`<text x="${X}" y="${height - pad.b + 13}" text-anchor="middle" class="tick">${fmt(v)}</text>`);
  }
  for (let v = Math.ceil(m.zr[0] / step) * step; v <= m.zr[1]; v += step) {
    const Y = m.Y(v).toFixed(1);
    out.push(`<line x1="${pad.l}" y1="${Y}" x2="${width - pad.r}" y2="${Y}" class="grid"/>`);
    if (!small) out.push(`<text x="${pad.l - 4}" y="${(+Y + 3).toFixed(1)}" text-anchor="end" class="tick">${fmt(v)}</text>`);
  }
  out.push(`<rect x="${pad.l}" y="${pad.t}" width="${width - pad.l - pad.r}" height="${height - pad.t - pad.b}" class="frame"/>`);
  if (!small) {
    out.push(`<text x="${(pad.l + width - pad.r) / 2}" y="${height - 4}" text-anchor="middle" class="axis">x (m)</text>`);
    out.push(`<text x="12" y="${(pad.t + height - pad.b) / 2}" text-anchor="middle" class="axis" transform="rotate(-90 12 ${(pad.t + height - pad.b) / 2})">z (m)</text>`);
  }
  return out.join('');
}

// Runs of equal segment: [{seg, from, to}] over point indices (each run starts at the last point
// of the previous one, so the line is unbroken).
function runs(plan) {
  const r = [];
  for (let i = 1; i < plan.x.length; i++) {
    const seg = plan.segment[i] ?? 0;
    if (r.length && r[r.length - 1].seg === seg) r[r.length - 1].to = i;
    else r.push({ seg, from: i - 1, to: i });
  }
  return r;
}

function arrow(x, y, angle, len, colour, label) {
  const dx = Math.cos(angle), dy = -Math.sin(angle);  // z up on the page
  const ex = x + dx * len, ey = y + dy * len, h = Math.max(4, len * 0.28);
  const px = -dy, py = dx;
  const head = [[ex, ey], [ex - dx * h + px * h * 0.5, ey - dy * h + py * h * 0.5], [ex - dx * h - px * h * 0.5, ey - dy * h - py * h * 0.5]]
    .map(([a, b]) => `${a.toFixed(1)},${b.toFixed(1)}`).join(' ');
  return `<g class="target"><line x1="${x.toFixed(1)}" y1="${y.toFixed(1)}" x2="${ex.toFixed(1)}" y2="${ey.toFixed(1)}" stroke="${colour}" stroke-width="2.5"/>` +
    `<polygon points="${head}" fill="${colour}"/>` +
    (label ? `<text x="${(ex + dx * 10).toFixed(1)}" y="${(ey + dy * 10 + 4).toFixed(1)}" text-anchor="middle" class="label" fill="${colour}">${esc(label)}</text>` : '') + '</g>';
}

// The plan as SVG text. options: {width, height, title, small (thumbnail: no ticks or legend)}.
export function planSvg(plan, { width = 420, height = 380, title = '', small = false } = {}) {
  const pad = small ? { l: 4, r: 4, t: title ? 16 : 4, b: 4 } : { l: 40, r: 10, t: title ? 24 : 10, b: 30 };
  const m = frame(plan, width, height, pad);
  const parts = [`<svg xmlns="${NS}" viewBox="0 0 ${width} ${height}" width="${width}" height="${height}" class="plan-svg" role="img" aria-label="${esc(title || 'trajectory seen from above')}">`,
    '<style>.grid{stroke:#e5e8ec;stroke-width:1}.frame{fill:none;stroke:#aab3bf}.tick{font:10px sans-serif;fill:#67727e}' +
    '.axis{font:11px sans-serif;fill:#3b4754}.label{font:bold 11px sans-serif}.title{font:12px sans-serif;fill:#1f2933}</style>',
    `<rect width="${width}" height="${height}" fill="#ffffff"/>`, axes(m, width, height, pad, small)];
  if (title) parts.push(`<text x="${width / 2}" y="${small ? 12 : 16}" text-anchor="middle" class="title">${esc(title)}</text>`);
  const pieces = runs(plan);
  for (const p of pieces) {
    const pts = [];
    for (let i = p.from; i <= p.to; i++) pts.push(`${m.X(plan.x[i]).toFixed(1)},${m.Y(plan.z[i]).toFixed(1)}`);
    parts.push(`<polyline class="path seg${p.seg}" points="${pts.join(' ')}" fill="none" stroke="${COLOURS[p.seg % COLOURS.length]}" ` +
      `stroke-width="${small ? 1.6 : 2.4}" stroke-dasharray="${DASHES[p.seg % DASHES.length]}" stroke-linejoin="round"/>`);
  }
  // A target arrow where each segment begins (the first run of each).
  const seen = new Set(), len = small ? 14 : 30;
  for (const p of pieces.length ? pieces : [{ seg: 0, from: 0 }]) {
    if (seen.has(p.seg) || plan.angles[p.seg] === undefined || !plan.x.length) continue;
    seen.add(p.seg);
    parts.push(arrow(m.X(plan.x[p.from]), m.Y(plan.z[p.from]), plan.angles[p.seg], len, COLOURS[p.seg % COLOURS.length], small ? '' : plan.labels[p.seg]));
  }
  const n = plan.x.length;
  if (n) {
    const r = small ? 3 : 5;
    parts.push(`<circle class="start" cx="${m.X(plan.x[0]).toFixed(1)}" cy="${m.Y(plan.z[0]).toFixed(1)}" r="${r}" fill="#1f2933"><title>start</title></circle>`);
    parts.push(`<rect class="end" x="${(m.X(plan.x[n - 1]) - r).toFixed(1)}" y="${(m.Y(plan.z[n - 1]) - r).toFixed(1)}" width="${2 * r}" height="${2 * r}" fill="#ffffff" stroke="#1f2933" stroke-width="2"><title>end</title></rect>`);
  }
  if (!small) {
    const items = plan.labels.map((l, k) => [`segment ${k + 1}: ${l}`, COLOURS[k % COLOURS.length], DASHES[k % DASHES.length]]);
    let y = pad.t + 12;
    for (const [text, c, d] of items.slice(0, 8)) {
      parts.push(`<line x1="${width - pad.r - 104}" y1="${y - 4}" x2="${width - pad.r - 84}" y2="${y - 4}" stroke="${c}" stroke-width="2.4" stroke-dasharray="${d}"/>` +
        `<text x="${width - pad.r - 80}" y="${y}" class="tick">${esc(text)}</text>`);
      y += 13;
    }
    parts.push(`<text x="${width - pad.r - 4}" y="${height - pad.b - 6}" text-anchor="end" class="tick">● start  ■ end</text>`);
  }
  if (n) parts.push(`<circle class="dot" cx="${m.X(plan.x[0]).toFixed(1)}" cy="${m.Y(plan.z[0]).toFixed(1)}" r="${small ? 0 : 6}" fill="#facc15" stroke="#1f2933" stroke-width="2"/>`);
  parts.push('</svg>');
  return { svg: parts.join(''), map: m };
}

function download(name, blob) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

// The live panel: shows one plan, moves its dot with playback, downloads SVG or PNG.
export class PlanView {
  constructor(host, note) {
    this.host = host;
    this.note = note;
    this.plan = null;
    this.frameShown = -1;
  }

  show(plan, title) {
    this.plan = plan;
    this.title = title;
    const { svg, map } = planSvg(plan, { title });
    this.map = map;
    this.host.innerHTML = svg;
    // The moving dot lives in its own SVG over the plan (same viewBox), a layer of its own: moving
    // it inside the plan's SVG repainted the whole plan each frame the walker played. With
    // software WebGL (headless Chromium, 1280 x 720) the 3D view drew 13 frames/s, now 21.
    this.dot = this.host.querySelector('.dot');
    if (this.dot) {
      const main = this.host.querySelector('svg'), layer = document.createElementNS(main.namespaceURI, 'svg');
      for (const a of ['viewBox', 'width', 'height']) layer.setAttribute(a, main.getAttribute(a));
      layer.setAttribute('class', 'plan-dot');
      layer.setAttribute('aria-hidden', 'true');
      layer.append(this.dot);
      this.host.append(layer);
    }
    this.frameShown = -1;
    this.setFrame(0);
  }

  clear(text = '') {
    this.plan = null;
    this.host.replaceChildren();
    this.note.textContent = text;
  }

  // Point f of the plan (one per frame for a replay or an episode), in step with the 3D view.
  setFrame(f) {
    if (!this.plan || !this.dot || f === this.frameShown) return;
    const i = Math.max(0, Math.min(this.plan.x.length - 1, f));
    this.frameShown = f;
    this.dotAt = { frame: i, x: this.plan.x[i], z: this.plan.z[i] };
    this.dot.setAttribute('cx', this.map.X(this.plan.x[i]).toFixed(1));
    this.dot.setAttribute('cy', this.map.Y(this.plan.z[i]).toFixed(1));
  }

  // The plan as one SVG file, its dot where playback is.
  svgText() {
    const main = this.host.querySelector('svg');
    if (!main || !this.dot) return main?.outerHTML ?? '';
    const copy = main.cloneNode(true);
    copy.append(this.dot.cloneNode(true));
    return copy.outerHTML;
  }

  downloadSvg(name = 'mograph-plan.svg') {
    download(name, new Blob([this.svgText()], { type: 'image/svg+xml' }));
  }

  async downloadPng(name = 'mograph-plan.png', scale = 2) {
    const svg = this.host.querySelector('svg');
    if (!svg) return;
    const w = Number(svg.getAttribute('width')), h = Number(svg.getAttribute('height'));
    const img = new Image();
    img.src = URL.createObjectURL(new Blob([this.svgText()], { type: 'image/svg+xml' }));
    await img.decode();
    const c = document.createElement('canvas');
    c.width = w * scale;
    c.height = h * scale;
    c.getContext('2d').drawImage(img, 0, 0, c.width, c.height);
    URL.revokeObjectURL(img.src);
    const blob = await new Promise((r) => c.toBlob(r, 'image/png'));
    download(name, blob);
  }
}
