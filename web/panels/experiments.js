// "Run the paper's experiments" in the page: the same call as `mograph experiment paper`
// (Session::run_experiments -> run_paper_experiments), in the worker with a progress bar. Shows
// the numbers per configuration (mean ± half-width of the 95 % interval over the seeds), small
// multiples of plan views (the first seed's horizon replay or training episodes), and, given the
// CLI's summary.json, the CLI's numbers beside the page's with = where they agree to the bit.
import { planSvg } from './plan-view.js';

// Columns: the CLI's printed table (cli/cmd_experiment.cpp print_report), plus the square.
const COLUMNS = [
  ['horizon_reward', 'at the horizon'], ['replay_reward', 'beyond it'], ['horizon_closure', 'end/path'],
  ['square_closure', 'square end/path'], ['last_episode_reward', 'last episode'], ['heading_abs_error_deg', 'heading error °'],
];

const $ = (root, sel) => root.querySelector(sel);

export function statText(s) {
  if (!s) return '–';
  const half = s.hi === null || s.hi === undefined ? null : s.hi - s.mean;
  return half === null ? s.mean.toFixed(3) : `${s.mean.toFixed(3)} ± ${half.toFixed(3)}`;
}
const sameStat = (a, b) => !!a && !!b && a.mean === b.mean && a.lo === b.lo && a.hi === b.hi && a.sd === b.sd && a.n === b.n;

function download(name, text, type) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([text], { type }));
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

export class ExperimentsPanel {
  // run(options, onProgress) -> the worker's runExperiments result; status: appStatus.experiments.
  constructor(root, { run, status, graphParams, onError }) {
    Object.assign(this, { root, run, status, graphParams, onError });
    this.result = null;
    this.cli = null;
    $(root, '#x-run').onclick = () => this.start();
    $(root, '#x-cli').onchange = async (e) => {
      const f = e.target.files[0];
      e.target.value = '';
      if (!f) return;
      try {
        this.setCli(JSON.parse(await f.text()), f.name);
      } catch (err) {
        this.onError(new Error(`${f.name}: not a summary.json of mograph experiment paper (${err.message})`));
      }
    };
    for (const r of root.querySelectorAll('input[name="x-figure"]')) r.onchange = () => this.#multiples();
    $(root, '#x-save-json').onclick = () => this.result && download('summary.json', `${JSON.stringify(this.result.summary, null, 2)}\n`, 'application/json');
    $(root, '#x-save-md').onclick = () => this.result && download('table.md', this.result.table, 'text/markdown');
  }

  // The form in the dialect of params_json.hpp's experiment options.
  options() {
    const checked = (name) => [...this.root.querySelectorAll(`input[name="${name}"]:checked`)].map((i) => i.value);
    const ratios = $(this.root, '#x-ratios').value.split(/[\s,]+/).filter(Boolean).map(Number);
    const o = { ratios, experiments: checked('x-exp'), modes: checked('x-mode'), starts: checked('x-start'),
      seeds: Number($(this.root, '#x-seeds').value), seed: Number($(this.root, '#x-seed').value),
      episodes: Number($(this.root, '#x-episodes').value), max_steps: Number($(this.root, '#x-steps').value) };
    if ($(this.root, '#x-use-params').checked) {
      const { ratio, ...rest } = this.graphParams();
      void ratio;
      o.params = rest;
    }
    return o;
  }

  async start() {
    const options = this.options();
    const bar = $(this.root, '#x-progress'), note = $(this.root, '#x-note');
    const runs = options.ratios.length * options.experiments.length * options.modes.length * options.starts.length * options.seeds;
    Object.assign(this.status, { running: true, fraction: 0, stage: 'starting', summary: null, table: null, error: null });
    bar.style.width = '0';
    note.textContent = `running ${runs} training runs in the worker…`;
    try {
      const r = await this.run(options, (p) => {
        Object.assign(this.status, { fraction: p.fraction, stage: p.stage });
        bar.style.width = `${Math.round(p.fraction * 100)}%`;
        note.textContent = `${p.stage} · ${Math.round(p.fraction * 100)} % of ${runs} runs`;
      });
      this.result = r;
      Object.assign(this.status, { running: false, fraction: 1, summary: r.summary, table: r.table, options: r.options, seconds: r.seconds });
      bar.style.width = '100%';
      note.textContent = `${r.summary.configs.length} configurations × ${r.options.seeds} seeds in ${r.seconds.toFixed(1)} s ` +
        `(${r.summary.label}, ${r.options.episodes} episodes × ${r.options.max_steps} steps)`;
      this.#table();
      this.#multiples();
    } catch (e) {
      Object.assign(this.status, { running: false, error: String(e.message ?? e) });
      note.textContent = 'failed';
      throw e;
    }
  }

  setCli(summary, name = 'summary.json') {
    if (!summary || !Array.isArray(summary.configs)) throw new Error('no "configs" list');
    this.cli = { summary, name };
    this.#table();
  }

  #table() {
    const host = $(this.root, '#x-table');
    if (!this.result) { host.textContent = this.cli ? `loaded ${this.cli.name}: run the experiments to compare` : ''; return; }
    const cliById = new Map((this.cli?.summary.configs ?? []).map((c) => [c.id, c]));
    const graphs = new Map(this.result.summary.graphs.map((g) => [g.ratio, g]));
    const table = document.createElement('table');
    table.className = 'x-table';
    const head = table.createTHead().insertRow();
    for (const h of ['configuration', 'nodes / edges', ...COLUMNS.map((c) => c[1]), 'Q hash (seed 1)']) {
      const th = document.createElement('th');
      th.textContent = h;
      th.scope = 'col';
      head.append(th);
    }
    let cells = 0, equal = 0;
    const body = table.createTBody();
    for (const c of this.result.summary.configs) {
      const tr = body.insertRow();
      const th = document.createElement('th');
      th.scope = 'row';
      th.textContent = c.id;
      tr.append(th);
      const g = graphs.get(c.ratio);
      tr.insertCell().textContent = g ? `${g.nodes} / ${g.edges}` : '–';
      const cli = cliById.get(c.id);
      for (const [key] of COLUMNS) {
        const td = tr.insertCell();
        td.textContent = statText(c.stats[key]);
        if (cli && c.stats[key]) {
          cells++;
          const same = sameStat(c.stats[key], cli.stats[key]);
          if (same) equal++;
          const span = document.createElement('span');
          span.className = same ? 'cli same' : 'cli differs';
          span.textContent = `CLI ${statText(cli.stats[key])} ${same ? '=' : '≠'}`;
          td.append(document.createElement('br'), span);
        }
      }
      const qh = tr.insertCell();
      qh.textContent = c.q_hashes[0];
      qh.className = 'mono';
      if (cli) {
        cells++;
        const same = JSON.stringify(cli.q_hashes) === JSON.stringify(c.q_hashes);
        if (same) equal++;
        qh.append(document.createElement('br'), Object.assign(document.createElement('span'), {
          className: same ? 'cli same' : 'cli differs', textContent: `CLI ${cli.q_hashes[0]} ${same ? '=' : '≠'}` }));
      }
    }
    host.replaceChildren(table);
    if (this.cli) {
      const p = document.createElement('p');
      p.className = 'note';
      p.textContent = `beside each number: the CLI's (${this.cli.name}), = where they agree to the bit: ${equal} of ${cells}`;
      host.append(p);
      this.status.cli = { name: this.cli.name, cells, equal };
    }
  }

  #multiples() {
    const host = $(this.root, '#x-multiples');
    if (!this.result) { host.replaceChildren(); return; }
    const which = this.root.querySelector('input[name="x-figure"]:checked')?.value ?? 'horizon';
    const titles = { horizon: 'at the horizon', first: 'episode 1', last: 'last episode' };
    host.innerHTML = this.result.configs.map((c) => `<figure class="multiple">${planSvg(c.plan[which], { width: 170, height: 170, small: true }).svg}` +
      `<figcaption>${c.id} · ${titles[which]}</figcaption></figure>`).join('');
    this.status.multiples = { which, count: this.result.configs.length };
  }
}
