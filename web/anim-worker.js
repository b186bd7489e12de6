// The worker's commands for glTF/GLB/FBX (issue 15), kept apart from worker.js: motions the page
// sampled with three.js (anim-import.js), the core's own check of a glTF file, and GLB export.
// animCommands(session, check): session() -> the WASM Session, check(r) throws r.error.
export function animCommands(session, check) {
  return {
    // motions: [{layout, rootPosition: Float64Array, rotation: Float64Array}] -> {motions}
    async loadMotions({ motions }) {
      for (const m of motions) session().addMotion(JSON.stringify(m.layout), m.rootPosition, m.rotation);
      return check(session().loadStagedMotions());
    },
    async checkFile({ name, bytes }) {
      return check(session().checkFile(name, new Uint8Array(bytes)));
    },
    // The last replay as a GLB (Uint8Array), written as `mograph export-gltf` writes it.
    async exportGlb({ body }) {
      return check(session().exportGlb(body ?? true));
    },
  };
}
