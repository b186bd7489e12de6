// `mograph export-gltf` read back by three.js's GLTFLoader in node: the clip, its frames and
// joints, and every joint's world position on every frame equal what mograph wrote (--positions)
// within 1e-4 m; the skinned body follows the skeleton (capsule tips on their joints).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import * as THREE from 'three';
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

  // The body follows the skeleton: each capsule (14 vertices, tips first and last, bound to the
  // bone's parent joint) has, skinned by three.js at the frame shown, its first tip on that joint
  // and its last tip on one of the joint's children.
  const f = m.frames >> 1;
  const mixer = new THREE.AnimationMixer(gltf.scene);
  const action = mixer.clipAction(gltf.animations[0]);
  action.setLoop(THREE.LoopOnce, 1);
  action.play();
  mixer.setTime(f / m.fps);  // this clip's keys start at 0
  gltf.scene.updateMatrixWorld(true);
  const world = (j) => new THREE.Vector3(...truth.positions[f].slice(3 * j, 3 * j + 3));
  const bones = skinned.skeleton.bones.map((b) => truth.joints.indexOf(gltfNodeNames(gltf).get(b)));
  const parents = m.joints.map((j) => j.parent);
  const joint = skinned.geometry.attributes.skinIndex, v = new THREE.Vector3();
  let capsules = 0, worst = 0;
  for (let base = 0; base < joint.count; base += 14, capsules++) {
    const p = bones[joint.getX(base)];
    worst = Math.max(worst, skinned.getVertexPosition(base, v).distanceTo(world(p)));
    const tip = skinned.getVertexPosition(base + 13, v.clone());
    const child = parents.map((q, c) => (q === p ? tip.distanceTo(world(c)) : Infinity));
    worst = Math.max(worst, Math.min(...child));
  }
  console.log(`export-gltf body: ${capsules} capsules, skinned tips within ${worst.toExponential(2)} m of their joints (frame ${f})`);
  assert.ok(capsules >= truth.joints.length - 6);
  assert.ok(worst < 1e-4, `capsule tip ${worst} m off its joint`);
});
