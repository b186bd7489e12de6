// Shareable state in the URL hash: the dataset (the walker, a mograph-server dataset id, or the
// names of uploaded files, which a link cannot carry), the graph parameters, the training and
// replay schedules, the mode, the start, the seed and the steps per episode. Opening such a link
// rebuilds the graph and retrains, so the Q-table hash is the same.
//   #data=walker&fps=30&window=0.333&blend=0&ratio=0.2&threshold=0&train=2500:+x,...&replay=60:+x,...
//    &mode=relative&start=fixed&seed=1&steps=50
const GRAPH = { fps: 'fps', window: 'window_seconds', blend: 'blend_seconds', ratio: 'ratio', threshold: 'threshold' };

// state: {data, params: graph params (params_json names), spec: {schedule, mode, start, seed,
// max_steps}, replay}.
export function encodeState({ data, params, spec, replay }) {
  const q = new URLSearchParams();
  q.set('data', data);
  for (const [short, name] of Object.entries(GRAPH)) if (params[name] !== undefined) q.set(short, String(params[name]));
  if (spec) {
    q.set('train', spec.schedule);
    q.set('mode', spec.mode);
    q.set('start', spec.start ?? 'random');
    q.set('seed', String(spec.seed));
    q.set('steps', String(spec.max_steps));
  }
  if (replay) q.set('replay', replay);
  // ':' and ',' stay readable in a hash.
  return q.toString().replace(/%3A/g, ':').replace(/%2C/g, ',');
}

// The state a hash holds, or null when it holds none; errors name the field.
export function decodeState(hash) {
  const text = hash.replace(/^#/, '');
  if (!text) return null;
  const q = new URLSearchParams(text);
  if (!q.has('data')) return null;
  const num = (k) => {
    const v = Number(q.get(k));
    if (!Number.isFinite(v)) throw new Error(`the link's ${k}=${q.get(k)} is not a number`);
    return v;
  };
  const params = {};
  for (const [short, name] of Object.entries(GRAPH)) if (q.has(short)) params[name] = num(short);
  const data = q.get('data');
  if (!/^(walker|server:.+|upload:.*)$/.test(data)) throw new Error(`the link's data=${data} is not walker, server:ID or upload:NAMES`);
  const state = { data, params, replay: q.get('replay') ?? null, spec: null };
  if (q.has('train')) {
    const mode = q.get('mode') ?? 'relative';
    if (mode !== 'paper' && mode !== 'relative') throw new Error(`the link's mode=${mode} is not paper or relative`);
    const start = q.get('start') ?? 'random';
    if (!/^(random|fixed|fixed:\d+)$/.test(start)) throw new Error(`the link's start=${start} is not random, fixed or fixed:NODE`);
    state.spec = { schedule: q.get('train'), mode, start, seed: q.has('seed') ? num('seed') : 1, max_steps: q.has('steps') ? num('steps') : 50 };
  }
  return state;
}

// "N:DIR,N:DIR" -> [[N, DIR], ...] for the schedule editors.
export function scheduleRows(text) {
  return text.split(',').filter(Boolean).map((part) => {
    const i = part.indexOf(':');
    return [Number(part.slice(0, i)), part.slice(i + 1)];
  });
}
