// Transition preview: a grid entry (a red cross of the distance grid, or a transition chosen in
// the list) played in the 3D view: first the two windows it compares, clip b's moved onto clip
// a's by Eq.1 (orange over blue), then the transition clip blended from them (Eq.2-3). Its Eq.1
// distance and alignment (theta, x0, z0) are printed beside it. Played at a third of real speed.
const SLOW = 3;

const deg = (r) => (r * 180) / Math.PI;

// The preview as one clip for the 3D view: window a then the blended clip, with window b as the
// overlay over the first part (View3D.setOverlay).
export function previewClip(p) {
  const a = p.windowA, b = p.blended, J = a.joints;
  const frames = a.frames + b.frames;
  const xyz = new Float32Array(frames * J * 3);
  xyz.set(a.xyz, 0);
  xyz.set(b.xyz, a.frames * J * 3);
  return { main: { ...a, frames, xyz, fps: a.fps / SLOW }, overlay: p.windowB, windowFrames: a.frames };
}

export class TransitionPreviewPanel {
  // play(clip, overlay, label): shows the preview in the 3D view.
  constructor({ select, info, worker, play }) {
    Object.assign(this, { select, info, worker, play });
    this.names = [];
    this.last = null;
    select.onchange = () => {
      const o = select.selectedOptions[0];
      if (o?.value) this.show(JSON.parse(o.value)).catch((e) => this.onError?.(e));
    };
  }

  // The graph's transitions, best first, for keyboard users (and to name the exact entries).
  setGraph(summary) {
    this.names = summary.clips.map((c) => c.name);
    const t = summary.edges.map((e, i) => ({ ...e, i })).filter((e) => e.kind === 'transition').sort((a, b) => a.distance - b.distance);
    this.select.replaceChildren(new Option(`${t.length} transitions of the graph (best first)…`, ''));
    for (const e of t) {
      const name = (c) => (summary.clips.length > 1 ? `${this.names[c]} ` : '');
      this.select.append(new Option(`${name(e.clip_a)}${e.a_first} → ${name(e.clip_b)}${e.b_last} · D ${e.distance.toFixed(4)}`,
        JSON.stringify({ clip_a: e.clip_a, frame_a: e.a_first, clip_b: e.clip_b, frame_b: e.b_last, block: 1 })));
    }
    this.info.textContent = 'Click a red cross of the distance grid (or pick a transition above) to watch it.';
  }

  async show(entry) {
    const p = await this.worker.call('transitionPreview', entry);
    const c = previewClip(p);
    const i = p.info, name = (k) => this.names[k] ?? `clip ${k}`;
    this.last = { ...i, windowFrames: c.windowFrames, frames: c.main.frames };
    this.play(c.main, c.overlay, `transition preview: ${name(i.clip_a)} ${i.frame_a} → ${name(i.clip_b)} ${i.frame_b} (1/${SLOW} speed)`);
    const k = i.window_frames;
    this.info.replaceChildren();
    const rows = [
      ['entry', `${name(i.clip_a)} frames ${i.frame_a}–${i.frame_a + k - 1} against ${name(i.clip_b)} frames ${i.frame_b - k + 1}–${i.frame_b}`],
      ['Eq. 1 distance D', i.distance.toPrecision(5)],
      ['alignment θ', `${deg(i.theta).toFixed(2)}° (${i.theta.toFixed(4)} rad)`],
      ['x₀, z₀', `${i.x0.toFixed(3)} m, ${i.z0.toFixed(3)} m`],
      ['in the graph', i.edge >= 0 ? `edge ${i.edge}` : 'no (not selected, or cut by the SCC prune)'],
      ['plays', `frames 1–${k}: both windows (blue = ${name(i.clip_a)}, orange = ${name(i.clip_b)} moved by θ, x₀, z₀); ` +
        (i.blended_frames ? `${k + 1}–${k + i.blended_frames}: the blended transition (Eq. 2–3, ${i.blend_frames} frames)` : 'no blend: it does not fit in the clips')],
    ];
    const dl = document.createElement('dl');
    for (const [t, d] of rows) {
      const dt = document.createElement('dt'), dd = document.createElement('dd');
      dt.textContent = t;
      dd.textContent = d;
      dl.append(dt, dd);
    }
    this.info.append(dl);
    return this.last;
  }
}
