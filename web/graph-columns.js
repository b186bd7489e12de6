// The graph summary's nodes and edges from the columns that Session.buildGraphColumns returns
// (wasm/bindings.cpp; params_json.hpp's GraphColumns): the same objects, keys and values as
// the summary's JSON (graph_summary_json), whose parse gives every object its keys sorted
// (nlohmann's order). Typed arrays cross from WASM at once, where 309 edges as JSON text were a
// sixth of the walker's first build.
export function summaryFromColumns(head) {
  const { columns: c, ...rest } = head;
  const nodes = Array.from(c.node_clip, (clip, i) => ({ clip, frame: c.node_frame[i] }));
  const edges = Array.from(c.from, (from, i) => ({
    a_first: c.a_first[i], a_last: c.a_last[i], b_first: c.b_first[i], b_last: c.b_last[i],
    clip_a: c.clip_a[i], clip_b: c.clip_b[i], distance: c.distance[i], duration: c.duration[i],
    dx: c.dx[i], dyaw: c.dyaw[i], dz: c.dz[i], frames: c.frames[i], from,
    kind: c.kind[i] ? 'transition' : 'original', to: c.to[i],
  }));
  const all = { ...rest, nodes, edges };
  return Object.fromEntries(Object.keys(all).sort().map((k) => [k, all[k]]));
}
