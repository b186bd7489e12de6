// The page's way of importing glTF/FBX (three.js's GLTFLoader and FBXLoader, sampled into
// mograph's Motion layout by gltf-motion.mjs) against the native import (tinygltf / assimp) on the
// Blender-made test files: same clips, frames, rate and joints, joint positions within 1e-4 m.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import * as THREE from 'three';
import { cli, manifest, animationsDir, loadGltf, loadFbx, nativeClips, maxError } from './gltf-common.mjs';
import { motionFromClip, forwardKinematics, gltfNodeNames, fbxUnitScaleFactor } from './gltf-motion.mjs';

const TOL = 1e-4;

async function threeClips(file, bytes) {
  if (file.endsWith('.fbx')) {
    const group = loadFbx(bytes);
    const unitScale = fbxUnitScaleFactor(bytes) / 100;
    return group.animations.map((clip) => motionFromClip(group, clip, { unitScale }));
  }
  const gltf = await loadGltf(bytes);
  const names = gltfNodeNames(gltf);
  return gltf.animations.map((clip) => motionFromClip(gltf.scene, clip, { names }));
}

test('three.js loaders sampled into the Motion layout match the native import', async (t) => {
  const bin = cli(t), m = bin && manifest(t);
  if (!m) return;
  for (const entry of m.files) {
    const path = join(animationsDir, entry.file);
    const bytes = readFileSync(path);
    const mine = await threeClips(entry.file, bytes);
    const native = nativeClips(bin, path, entry.clips.length);
    assert.equal(mine.length, entry.clips.length, entry.file);
    // FBXLoader's names are sanitized ("mixamorig:Hips" -> "mixamorigHips"); GLTFLoader's are mapped back.
    const rename = entry.file.endsWith('.fbx') ? THREE.PropertyBinding.sanitizeNodeName : (n) => n;
    for (const clip of mine) {
      const truth = native.get(clip.name);
      assert.ok(truth, `${entry.file}: no native clip '${clip.name}' (have ${[...native.keys()]})`);
      assert.equal(clip.frames, truth.frames, `${entry.file} ${clip.name} frames`);
      assert.equal(clip.fps, truth.fps, `${entry.file} ${clip.name} fps`);
      assert.equal(clip.joints.length, truth.joints.length, `${entry.file} ${clip.name} joints`);
      const names = clip.joints.map((j) => j.name);
      assert.equal(rename(truth.joints[0]), names[0], 'the same ground root');
      const e = maxError(clip.world, names, truth, rename);
      console.log(`${entry.file} ${clip.name}: three.js vs native max ${e.max.toExponential(2)} m, ${clip.frames} frames x ${e.matched} joints`);
      assert.equal(e.matched, truth.joints.length);
      assert.ok(e.max < TOL, `${entry.file} ${clip.name}: ${e.max} m at ${e.worst}`);
      // The layout itself (root position, rest offsets, local rotations) reproduces the native
      // positions too. (Its FK differs from the sampled positions by the float32 noise of keyed bone
      // lengths, under 1e-6 m; mograph keeps Motion::translation only for differences above 1e-6 m.)
      const fk = new Float64Array(clip.world.length);
      for (let f = 0; f < clip.frames; f++)
        forwardKinematics(clip, f).forEach((p, j) => fk.set(p.toArray(), (f * names.length + j) * 3));
      const efk = maxError(fk, names, truth, rename);
      assert.ok(efk.max < TOL, `${entry.file} ${clip.name}: layout FK ${efk.max} m at ${efk.worst}`);
    }
  }
});
