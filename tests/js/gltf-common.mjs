// Shared by the gltf-*.test.mjs files: the native CLI, the Blender-made test animations, three.js
// loaders run in node on bytes (no DOM needed for files without textures), and comparisons.
import { existsSync, mkdtempSync, readFileSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { FBXLoader } from 'three/addons/loaders/FBXLoader.js';
import { repoRoot } from './load-wasm.mjs';

const required = process.env.MOGRAPH_REQUIRE_DATA === '1';

// The native CLI, or null after skipping (failing under MOGRAPH_REQUIRE_DATA=1).
export function cli(t) {
  const p = [process.env.MOGRAPH_CLI, resolve(repoRoot, 'build/release/mograph')].filter(Boolean).find((x) => existsSync(x));
  if (p) return p;
  if (required) throw new Error('native CLI missing (build/release/mograph)');
  t.skip('native CLI not built (build/release/mograph); scripts/test builds it first');
  return null;
}

export const animationsDir = process.env.MOGRAPH_TEST_ANIMATIONS || resolve(repoRoot, 'build/test-animations');

// The manifest of scripts/make-test-animations, or null after skipping.
export function manifest(t) {
  const p = join(animationsDir, 'manifest.json');
  if (existsSync(p)) return JSON.parse(readFileSync(p, 'utf8'));
  if (required) throw new Error(`required test animations missing: ${p} (scripts/make-test-animations)`);
  t.skip(`no test animations at ${animationsDir} (scripts/make-test-animations makes them with Blender)`);
  return null;
}

export const scratch = () => mkdtempSync(join(tmpdir(), 'mograph-gltf-'));

export const run = (bin, args) => execFileSync(bin, args, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });

// GLTFLoader reads a .gltf's data: URIs through FileLoader (fetch), whose progress events are
// ProgressEvents, which node 20 lacks. GLB and FBX need no shim.
globalThis.ProgressEvent ??= class ProgressEvent extends Event {
  constructor(type, init = {}) {
    super(type);
    Object.assign(this, { lengthComputable: false, loaded: 0, total: 0 }, init);
  }
};

const arrayBuffer = (buf) => buf.buffer.slice(buf.byteOffset, buf.byteOffset + buf.byteLength);

export const loadGltf = (bytes) => new Promise((ok, fail) => new GLTFLoader().parse(arrayBuffer(bytes), '', ok, fail));
export const loadFbx = (bytes) => new FBXLoader().parse(arrayBuffer(bytes), '');

// Native world positions of every clip of a file: `mograph export-gltf --motion FILE --clip k
// --positions` writes the imported motion's forward kinematics. Map: clip name -> clip JSON.
export function nativeClips(bin, file, count) {
  const dir = scratch(), out = new Map();
  for (let k = 0; k < count; k++) {
    run(bin, ['export-gltf', '--motion', file, '--clip', String(k), '--no-body', '-o', join(dir, 'c.glb'), '--positions', join(dir, 'c.json')]);
    const clip = JSON.parse(readFileSync(join(dir, 'c.json'), 'utf8')).clips[0];
    out.set(clip.name.slice(clip.name.indexOf('#') + 1), clip);
  }
  return out;
}

// Largest distance between world positions (frames x joints x 3) of `mine` and a positions JSON
// clip, joints matched by name (through rename), over the frames both have.
export function maxError(mine, names, clip, rename = (n) => n) {
  const J = names.length, index = new Map(clip.joints.map((n, j) => [rename(n), j]));
  let max = 0, matched = 0, worst = '';
  for (let j = 0; j < J; j++) {
    const k = index.get(names[j]);
    if (k === undefined) continue;
    matched++;
    for (let f = 0; f < Math.min(clip.frames, mine.length / J / 3); f++) {
      const a = mine.subarray((f * J + j) * 3, (f * J + j) * 3 + 3), b = clip.positions[f].slice(3 * k, 3 * k + 3);
      const e = Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
      if (e > max) { max = e; worst = `${names[j]} @ ${f}`; }
    }
  }
  return { max, matched, worst };
}
