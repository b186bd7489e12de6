// Compare runs: every training run since the page opened (data, graph parameters, schedule,
// mode, start and seed, with its metrics and the plan view of its replay); pick any two to see
// side by side. Rows that differ between the two are marked.
import { planSvg } from './plan-view.js';

const f3 = (v) => (Number.isFinite(v) ? v.toFixed(3) : '–');

// The rows shown for a run: [label, text].
function rows(run) {
  const m = run.metrics ?? {};
  const segs = (m.segments ?? []).map((s) => `${s.target} ${f3(s.mean_reward)}`).join(' · ');
  const p = run.params;
  return [
    ['data', run.data],
    ['graph', `ratio ${p.ratio}, window ${p.window_seconds} s, blend ${p.blend_seconds} s, threshold ${p.threshold}, ${p.fps} fps` +
      (run.nodes ? ` → ${run.nodes} nodes / ${run.edges} edges` : '')],
    ['training', `${run.spec.schedule} (${run.episodes} episodes × ${run.spec.max_steps} steps)`],
    ['mode · start · seed', `${run.spec.mode} · ${run.spec.start} · ${run.spec.seed}`],
    ['computed', run.where],
    ['Q-table', run.q_hash],
    ['replay', run.replay],
    ['replay mean reward', f3(m.mean_reward)],
    ['per segment', segs || '–'],
    ['end / path', f3(m.end_distance_over_path)],
    ['last 100 episodes, per step', f3(run.last100)],
  ];
}

export class ComparePanel {
  constructor(root, status) {
    this.root = root;
    this.status = status;  // appStatus.compare
    this.runs = [];
    this.a = root.querySelector('#cmp-a');
    this.b = root.querySelector('#cmp-b');
    this.a.onchange = this.b.onchange = () => this.render();
  }

  // run: {data, params, spec, episodes, where, q_hash, replay, metrics, last100, plan, nodes, edges}
  add(run) {
    const r = { ...run, n: this.runs.length + 1 };
    this.runs.push(r);
    const label = `#${r.n} ${r.spec.mode}, ${r.spec.schedule.length > 28 ? `${r.spec.schedule.slice(0, 27)}…` : r.spec.schedule}, ${r.spec.start}, seed ${r.spec.seed}`;
    this.a.append(new Option(label, String(r.n - 1)));
    this.b.append(new Option(label, String(r.n - 1)));
    // The newest beside the one before it.
    this.b.value = String(r.n - 1);
    this.a.value = String(Math.max(0, r.n - 2));
    this.render();
    return r;
  }

  render() {
    const host = this.root.querySelector('#cmp-view');
    const A = this.runs[Number(this.a.value)], B = this.runs[Number(this.b.value)];
    this.status.runs = this.runs.map((r) => ({ n: r.n, mode: r.spec.mode, schedule: r.spec.schedule, start: r.spec.start,
      seed: r.spec.seed, q_hash: r.q_hash, mean_reward: r.metrics?.mean_reward ?? null }));
    if (!A || !B) { host.textContent = 'Train twice (e.g. paper mode, then relative mode) to compare two runs.'; return; }
    const ra = rows(A), rb = rows(B);
    const side = (run, mine, other) => {
      const col = document.createElement('div');
      col.className = 'cmp-col';
      col.innerHTML = planSvg(run.plan, { width: 320, height: 300, title: `run #${run.n}: ${run.spec.mode}, ${run.spec.start} start` }).svg;
      const dl = document.createElement('dl');
      mine.forEach(([k, v], i) => {
        const dt = document.createElement('dt'), dd = document.createElement('dd');
        dt.textContent = k;
        dd.textContent = v;
        if (v !== other[i][1]) { dd.className = 'differs'; dd.title = 'differs from the other run'; dt.textContent = `${k} ≠`; }
        dl.append(dt, dd);
      });
      col.append(dl);
      return col;
    };
    host.replaceChildren(side(A, ra, rb), side(B, rb, ra));
    this.status.shown = [A.n, B.n];
    this.status.differing = ra.filter(([, v], i) => v !== rb[i][1]).map(([k]) => k);
  }
}
