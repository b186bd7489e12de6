// The WASM core reads glTF/GLB too (tinygltf builds under emscripten; FBX does not, assimp has no
// WASM build): the Session loads the Blender-made files into the same clips as the native CLI, with
// the same joint positions, and refuses FBX with a message that says what to do.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { loadWasm, ok } from './load-wasm.mjs';
import { cli, manifest, animationsDir, nativeClips } from './gltf-common.mjs';

const M = await loadWasm();

test('WASM Session: glTF clips equal the native import, FBX is refused clearly', (t) => {
  const bin = cli(t), m = bin && manifest(t);
  if (!m) return;
  for (const entry of m.files) {
    const path = join(animationsDir, entry.file);
    const s = new M.Session();
    s.addFile(entry.file, readFileSync(path));
    const r = s.loadStaged('');
    if (entry.file.endsWith('.fbx')) {
      assert.match(r.error, /reads no FBX.*FBXLoader/);
      assert.match(r.error, new RegExp(entry.file.replace('.', '\\.')));
      s.delete();
      continue;
    }
    ok(r);
    assert.equal(r.motions.length, entry.clips.length, entry.file);
    const native = nativeClips(bin, path, entry.clips.length);
    r.motions.forEach((mo, i) => {
      const truth = native.get(mo.name.slice(mo.name.indexOf('#') + 1));
      assert.ok(truth, mo.name);
      assert.equal(mo.frames, truth.frames);
      assert.equal(mo.joints, truth.joints.length);
      const f = ok(s.motionFrames(i));
      assert.deepEqual(f.names, truth.joints);
      let max = 0, same = 0;
      for (let fr = 0; fr < f.frames; fr++)
        for (let k = 0; k < f.joints * 3; k++) {
          const a = f.xyz[fr * f.joints * 3 + k], b = truth.positions[fr][k];
          max = Math.max(max, Math.abs(a - b));
          same += a === Math.fround(b);
        }
      console.log(`${mo.name}: WASM vs native max ${max.toExponential(2)} m; ${same} of ${f.frames * f.joints * 3} float32 coordinates identical`);
      assert.ok(max < 1e-6, `${mo.name}: ${max}`);
      assert.equal(same, f.frames * f.joints * 3, 'the same float32 positions natively and in WASM');
    });
    s.delete();
  }
});
