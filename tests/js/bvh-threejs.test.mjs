// An exported walk read by other tools: mograph writes a BVH (ROOT OFFSET 0, absolute positions,
// bvh.hpp), and three.js's BVHLoader (which adds position channels to OFFSETs) and, when it is
// installed, Blender's importer (which replaces OFFSETs by them) must read every joint of every
// frame where mograph reads it (`mograph info --positions`), within 1e-4 m.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync, spawnSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import * as THREE from 'three';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';
import { repoRoot } from './load-wasm.mjs';

const cli = resolve(repoRoot, 'build/release/mograph');
const required = process.env.MOGRAPH_REQUIRE_DATA === '1';
const missing = existsSync(cli) ? false : `${cli} is missing (cmake --build --preset release --target mograph)`;
if (missing && required) throw new Error(`MOGRAPH_REQUIRE_DATA=1 but ${missing}`);
const blender = spawnSync('blender', ['--version'], { encoding: 'utf8' }).status === 0;

const run = (...args) => execFileSync(cli, args, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });

// The walks: a random walk over the built-in walker's graph, and one over a graph of the C3D marker
// walk (markers as joints: every joint has position channels).
function exportWalks(dir) {
  const walker = join(dir, 'walker.bvh');
  run('synthesize', 'walker', '--random-walk', '40', '--seed', '3', '-o', walker);
  const graph = join(dir, 'markers.bin');
  run('graph', 'build', resolve(repoRoot, 'tests/data/other_tools/walk_markers.c3d'), '-o', graph);
  const markers = join(dir, 'markers.bvh');
  run('synthesize', graph, '--random-walk', '20', '--seed', '5', '-o', markers);
  return [walker, markers];
}

// mograph's reading: [frames][joints] of [x, y, z], joint names in file order (End Sites "<parent>_end").
function mographPositions(file, dir) {
  const out = join(dir, 'positions.json');
  run('info', '--positions', out, file);
  const [m] = JSON.parse(readFileSync(out, 'utf8'));
  const at = (f, j) => m.positions.slice(3 * (f * m.joints.length + j), 3 * (f * m.joints.length + j) + 3);
  return { ...m, at };
}

// three.js: the loader's bones are in file order too (End Sites included, named ENDSITE); pose each
// frame from the clip's tracks directly (no mixer, no interpolation) and read world positions.
function threePositions(text) {
  const { skeleton, clip } = new BVHLoader().parse(text);
  const tracks = new Map(clip.tracks.map((t) => [t.name, t]));
  const frames = clip.tracks[0].times.length;
  const root = skeleton.bones[0];
  const out = [];
  const v = new THREE.Vector3();
  for (let f = 0; f < frames; ++f) {
    for (const b of skeleton.bones) {
      const p = tracks.get(`${b.name}.position`), q = tracks.get(`${b.name}.quaternion`);
      if (p) b.position.fromArray(p.values, 3 * f);
      if (q) b.quaternion.fromArray(q.values, 4 * f);
    }
    root.updateMatrixWorld(true);
    out.push(skeleton.bones.map((b) => b.getWorldPosition(v).toArray()));
  }
  return out;
}

const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

test('three.js BVHLoader reads every joint of every frame of exported walks where mograph does', { skip: missing }, () => {
  const dir = mkdtempSync(join(tmpdir(), 'mograph-bvh-three-'));
  try {
    for (const file of exportWalks(dir)) {
      const m = mographPositions(file, dir);
      const three = threePositions(readFileSync(file, 'utf8'));
      assert.equal(three.length, m.frames);
      assert.equal(three[0].length, m.joints.length);
      let worst = 0;
      for (let f = 0; f < m.frames; ++f)
        for (let j = 0; j < m.joints.length; ++j) worst = Math.max(worst, dist(three[f][j], m.at(f, j)));
      console.log(`  three.js vs mograph, ${file.split('/').pop()}: ${m.frames} frames x ${m.joints.length} joints, largest difference ${worst.toExponential(2)} m`);
      assert.ok(worst < 1e-4, `largest difference ${worst} m`);
    }
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});

test('Blender\'s BVH importer reads every joint of every frame of exported walks where mograph does',
  { skip: missing || (!blender && 'blender is not installed') }, () => {
    const dir = mkdtempSync(join(tmpdir(), 'mograph-bvh-blender-'));
    try {
      for (const file of exportWalks(dir)) {
        const m = mographPositions(file, dir);
        const out = join(dir, 'blender.json');
        execFileSync('blender', ['-b', '--factory-startup', '--python', resolve(repoRoot, 'tests/js/bvh_blender.py'), '--',
          file, String(m.frames), out], { stdio: 'ignore', timeout: 300000 });
        const { heads, tails } = JSON.parse(readFileSync(out, 'utf8'));
        // A joint is its bone's head; an End Site is the tail of its parent's bone.
        let worst = 0, compared = 0;
        for (let j = 0; j < m.joints.length; ++j) {
          const name = m.joints[j];
          const end = name.endsWith('_end') && !(name in heads);
          const series = end ? tails[name.slice(0, -4)] : heads[name];
          assert.ok(series, `Blender has no bone for joint '${name}'`);
          for (let f = 0; f < m.frames; ++f) worst = Math.max(worst, dist(series[f], m.at(f, j)));
          ++compared;
        }
        console.log(`  Blender vs mograph, ${file.split('/').pop()}: ${m.frames} frames x ${compared} joints, largest difference ${worst.toExponential(2)} m`);
        assert.ok(worst < 1e-4, `largest difference ${worst} m`);
      }
    } finally {
      rmSync(dir, { recursive: true, force: true });
    }
  });
