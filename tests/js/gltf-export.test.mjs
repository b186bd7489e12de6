// `mograph export-gltf` read back by three.js's GLTFLoader in node: the clip, its frames and
// joints, and every joint's world position on every frame equal what mograph wrote (--positions)
// within 1e-4 m; the skinned body is there and bound to the skeleton.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { cli, scratch, run, loadGltf, maxError } from './gltf-common.mjs';
import { motionFromClip, gltfNodeNames } from './gltf-motion.mjs';

test('export-gltf: GLTFLoader gives mograph\'s joint positions on every frame', async (t) => {
  const bin = cli(t);
  if (!bin) return;
  const dir = scratch();
  const glb = join(dir, 'walk.glb'), truthFile = join(dir, 'walk.json');
  run(bin, ['export-gltf', 'walker', '--random-walk', '60', '--seed', '4', '-o', glb, '--positions', truthFile]);
  const truth = JSON.parse(readFileSync(truthFile, 'utf8')).clips[0];
  const gltf = await loadGltf(readFileSync(glb));
  assert.equal(gltf.animations.length, 1);
  let skinned = null;
  gltf.scene.traverse((o) => { if (o.isSkinnedMesh) skinned = o; });
  assert.ok(skinned, 'a skinned body');
  assert.equal(skinned.skeleton.bones.length, truth.joints.length);
  const m = motionFromClip(gltf.scene, gltf.animations[0], { names: gltfNodeNames(gltf) });
  assert.equal(m.frames, truth.frames);
  assert.equal(m.fps, truth.fps);
  assert.deepEqual(m.joints.map((j) => j.name), truth.joints);
  const e = maxError(m.world, m.joints.map((j) => j.name), truth);
  console.log(`export-gltf walk: GLTFLoader vs mograph max ${e.max.toExponential(2)} m over ${m.frames} frames x ${e.matched} joints`);
  assert.equal(e.matched, truth.joints.length);
  assert.ok(e.max < 1e-4, `${e.max} m at ${e.worst}`);
});
