// The page with glTF/GLB and FBX (issue 15), in headless Chromium: the Blender-made Mixamo-style
// FBX dropped and the Blender GLB picked, clips listed with their frame counts (the manifest's,
// from Blender), graph built, trained and replayed, joint positions equal to the native import
// within 1e-4 m, Export glTF read back by three.js, malformed files answered with a message, and
// screenshots of the character view in build/screenshots/.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import * as THREE from 'three';
import { launch, foregroundPixels } from './browser.mjs';
import { startStaticServer } from './static-server.mjs';
import { repoRoot } from './load-wasm.mjs';
import { cli, manifest, animationsDir, nativeClips, loadGltf, scratch } from './gltf-common.mjs';
import { motionFromClip, gltfNodeNames } from '../../web/anim-motion.js';

const TOL = 1e-4;
const shots = resolve(repoRoot, 'build/screenshots');
const malformedDir = resolve(repoRoot, 'tests/data/malformed/gltf');
mkdirSync(shots, { recursive: true });
let server, browser, page;
const pageErrors = [];

before(async () => {
  let base;
  ({ server, url: base } = await startStaticServer(resolve(repoRoot, 'web')));
  browser = await launch();
  page = await browser.newPage({ viewport: { width: 1440, height: 980 }, acceptDownloads: true });
  page.on('pageerror', (e) => pageErrors.push(e.message));
  await page.goto(base);
  await page.waitForFunction(() => window.appStatus?.ready || window.appStatus?.error, null, { timeout: 60000 });
});

after(async () => {
  await browser?.close();
  server?.close();
});

const status = () => page.evaluate(() => JSON.parse(JSON.stringify(window.appStatus)));
const idle = () => page.waitForFunction(() => !window.appStatus.busy, null, { timeout: 240000 });

// A real drop: a DataTransfer with the file, dispatched on the drop zone.
async function drop(name, bytes) {
  const dt = await page.evaluateHandle(([n, b64]) => {
    const d = new DataTransfer();
    d.items.add(new File([Uint8Array.from(atob(b64), (c) => c.charCodeAt(0))], n));
    return d;
  }, [name, Buffer.from(bytes).toString('base64')]);
  await page.dispatchEvent('#drop-zone', 'drop', { dataTransfer: dt });
  await page.waitForFunction(() => window.appStatus.busy, null, { timeout: 5000 }).catch(() => {});
  await idle();
}
async function pick(path) {
  await page.setInputFiles('#file-input', path);
  await page.waitForFunction(() => window.appStatus.busy, null, { timeout: 5000 }).catch(() => {});
  await idle();
}

// Page frames at the graph rate against the native import at the file's key rate: page frame f
// is native frame f * keyRate / fps (both are sampled at the same instants). Names matched
// through rename (FBXLoader sanitizes "mixamorig:Hips" to "mixamorigHips").
function maxDifference(frames, truth, rename) {
  const step = Math.round(truth.fps / frames.fps), J = frames.joints;
  assert.equal(truth.fps, step * frames.fps, 'the key rate is a multiple of the graph rate');
  const index = new Map(truth.joints.map((n, k) => [rename(n), k]));
  let max = 0, matched = 0;
  for (let j = 0; j < J; j++) {
    const k = index.get(frames.names[j]);
    if (k === undefined) continue;
    matched++;
    for (let f = 0; f < frames.frames && f * step < truth.frames; f++) {
      const a = frames.xyz.slice((f * J + j) * 3, (f * J + j) * 3 + 3), b = truth.positions[f * step].slice(3 * k, 3 * k + 3);
      max = Math.max(max, Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]));
    }
  }
  return { max, matched };
}

const pageFrames = (i) => page.evaluate(async (index) => {
  const f = await window.app.worker.call('motionFrames', { index });
  return { joints: f.joints, frames: f.frames, fps: f.fps, names: f.names, xyz: [...f.xyz] };
}, i);

// Loaded file -> clips listed with frame counts, then a graph, training and a replay.
async function checkLoaded(t, file, entry, bin) {
  const s = await status();
  assert.equal(s.lastError, null, `no error expected: ${s.lastError}`);
  assert.equal(s.motions.length, entry.clips.length, `${file}: one motion per clip`);
  const fps = 30;
  const list = await page.locator('#motion-list li').allTextContents();
  for (const c of entry.clips) {
    const m = s.motions.find((x) => x.name.endsWith(`|${c.action}`) || x.name === `${file}#${c.action}`);
    assert.ok(m, `${file}: clip for action ${c.action} in ${s.motions.map((x) => x.name)}`);
    assert.equal(m.keyFrames, c.frames, `${m.name}: the file's frames (Blender's count)`);
    assert.equal(m.keyRate, 120);
    assert.equal(m.fps, fps);
    assert.equal(m.frames, Math.floor(((c.frames - 1) * fps) / 120 + 0.01) + 1, `${m.name}: frames at ${fps} fps`);
    assert.ok(list.some((l) => l.startsWith(m.name) && l.includes(`${m.frames} frames @ 30 fps`) && l.includes(`file: ${c.frames} frames @ 120 fps`)), `list shows ${m.name}: ${list}`);
  }
  console.log(`# ${file}: ${s.motions.length} clip(s): ${s.motions.map((m) => `${m.name.split('#')[1]} ${m.keyFrames}->${m.frames}`).join(', ')}`);
  assert.ok(s.graph && s.graph.node_count > 0, `${file}: graph ${JSON.stringify(s.graph)}`);

  // The same joint positions as the native import.
  if (bin) {
    const native = nativeClips(bin, join(animationsDir, file), entry.clips.length);
    const rename = file.endsWith('.fbx') ? THREE.PropertyBinding.sanitizeNodeName : (n) => n;
    let worst = 0;
    for (let i = 0; i < s.motions.length; i++) {
      const frames = await pageFrames(i);
      const truth = native.get(s.motions[i].name.slice(s.motions[i].name.indexOf('#') + 1));
      assert.ok(truth, `native clip for ${s.motions[i].name}`);
      assert.equal(frames.joints, truth.joints.length, 'joints');
      const e = maxDifference(frames, truth, rename);
      assert.equal(e.matched, truth.joints.length, 'every joint matched by name');
      worst = Math.max(worst, e.max);
      assert.ok(e.max < TOL, `${s.motions[i].name}: page vs native ${e.max} m`);
    }
    console.log(`# ${file}: page vs native joint positions: max ${worst.toExponential(2)} m over ${s.motions.length} clip(s)`);
  }

  await page.evaluate(() => window.app.trainRows.setRows([[300, '+x']]));
  await page.click('#train-button');
  await page.waitForFunction(() => window.appStatus.busy, null, { timeout: 5000 }).catch(() => {});
  await idle();
  const r = await status();
  assert.equal(r.lastError, null, `train/replay: ${r.lastError}`);
  assert.equal(r.training.done, 300);
  assert.match(r.hash, /^[0-9a-f]{16}$/);
  assert.ok(r.replay && r.replay.frames > 30, `replay ${JSON.stringify(r.replay)}`);
  assert.ok(Math.hypot(r.replay.endX - r.replay.startX, r.replay.endZ - r.replay.startZ) > 0.5, 'the replay walks');
  return r;
}

async function shoot(name, frame) {
  // Info messages (they go after 6 s) would lie over the view in some shots and not in others.
  await page.evaluate(() => document.querySelectorAll('#messages .message.info').forEach((m) => m.remove()));
  await page.evaluate((f) => { const p = window.app.playback; p.pause(); p.time = f / p.fps; }, frame);
  await page.waitForTimeout(300);
  const png = await page.locator('#view-panel').screenshot({ path: `${shots}/${name}.png` });
  return png;
}

test('a Mixamo-style FBX dropped on the page: 5 clips, graph, training, replay, native positions, character', async (t) => {
  const m = manifest(t);
  if (!m) return;
  const bin = cli(t);
  const file = 'mixamo_pack.fbx', entry = m.files.find((e) => e.file === file);
  await drop(file, readFileSync(join(animationsDir, file)));
  const s = await checkLoaded(t, file, entry, bin);
  assert.ok(s.footContacts && s.footContacts.plants > 0, `foot contacts ${JSON.stringify(s.footContacts)}`);
  console.log(`# replay foot contacts: ${s.footContacts.plants} plants, mean slide ${(100 * s.footContacts.meanSlide).toFixed(2)} cm, worst ${(100 * s.footContacts.worstSlide).toFixed(2)} cm (feet ${s.footContacts.feet})`);
  const character = await shoot('character-fbx', 40);
  await page.check('#skeleton-toggle');
  const lines = await shoot('character-fbx-lines', 40);
  await page.uncheck('#skeleton-toggle');
  // The capsules cover far more of the view than the stick figure (checked against each other).
  const [a, b] = [await foregroundPixels(page, character), await foregroundPixels(page, lines)];
  console.log(`# view pixels unlike the corner: character ${a}, line skeleton ${b}`);
  assert.ok(a > b * 1.3, `the character draws more than the line skeleton (${a} vs ${b})`);

  // Export glTF: the replay as GLB, read back by three.js with the replay's joint positions.
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#export-gltf-button')]);
  const path = join(scratch(), 'page.glb');
  await download.saveAs(path);
  const replay = await page.evaluate(() => { const c = window.app.view.clip; return { joints: c.joints, frames: c.frames, names: c.names, xyz: [...c.xyz] }; });
  const gltf = await loadGltf(readFileSync(path));
  assert.equal(gltf.animations.length, 1);
  assert.ok(gltf.scene.getObjectByProperty('type', 'SkinnedMesh'), 'a skinned body');
  const back = motionFromClip(gltf.scene, gltf.animations[0], { names: gltfNodeNames(gltf) });
  assert.equal(back.frames, replay.frames);
  const index = new Map(back.joints.map((j, k) => [j.name, k]));
  let max = 0;
  for (let f = 0; f < replay.frames; f++)
    for (let j = 0; j < replay.joints; j++) {
      const k = index.get(replay.names[j]);
      assert.ok(k !== undefined, `joint ${replay.names[j]} in the GLB`);
      const a = replay.xyz.slice((f * replay.joints + j) * 3, (f * replay.joints + j) * 3 + 3);
      const b = back.world.subarray((f * back.joints.length + k) * 3, (f * back.joints.length + k) * 3 + 3);
      max = Math.max(max, Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]));
    }
  console.log(`# Export glTF: ${readFileSync(path).length} bytes, ${back.frames} frames, three.js vs the page's replay max ${max.toExponential(2)} m`);
  assert.ok(max < TOL, `exported GLB vs replay: ${max} m`);
  assert.deepEqual(pageErrors, []);
});

test('a Blender GLB picked in the page: clip, graph, training, replay, native positions, character', async (t) => {
  const m = manifest(t);
  if (!m) return;
  const bin = cli(t);
  const file = '07_01.glb', entry = m.files.find((e) => e.file === file);
  await pick(join(animationsDir, file));
  await checkLoaded(t, file, entry, bin);
  await shoot('character-glb', 25);
  await page.click('#motion-list li >> nth=0');  // the source clip, as Blender exported it
  await page.waitForFunction(() => window.appStatus.clip?.label.includes('source clip'), null, { timeout: 10000 });
  await shoot('character-glb-source', 30);
  assert.deepEqual(pageErrors, []);
});

// Malformed files: a message naming the file and the defect, and the loaded motions stay.
test('malformed glTF/GLB/FBX files get a clear message in the page', async (t) => {
  const m = manifest(t);
  const before = (await status()).motions.map((x) => x.name);
  const cases = [
    ['truncated.glb', readFileSync(join(malformedDir, 'truncated.glb')), /truncated\.glb: .*(length|size|bytes|truncat)/i],
    ['wrong_json_chunk.glb', readFileSync(join(malformedDir, 'wrong_json_chunk.glb')), /wrong_json_chunk\.glb: .*JSON/i],
    ['missing_buffer.glb', readFileSync(join(malformedDir, 'missing_buffer.glb')), /missing_buffer\.glb: .*buffer/i],
    ['no_animation.glb', readFileSync(join(malformedDir, 'no_animation.glb')), /no_animation\.glb: .*no animation/i],
    ['fbx_truncated.fbx', readFileSync(join(malformedDir, 'fbx_truncated.fbx')), /fbx_truncated\.fbx: truncated/],
    ['fbx_no_animation.fbx', readFileSync(join(malformedDir, 'fbx_no_animation.fbx')), /fbx_no_animation\.fbx: .*no animation/],
    ['fbx_not_fbx.fbx', readFileSync(join(malformedDir, 'fbx_not_fbx.fbx')), /fbx_not_fbx\.fbx: not an FBX file/],
  ];
  if (m) {  // real files cut in half
    const glb = readFileSync(join(animationsDir, '07_01.glb')), fbx = readFileSync(join(animationsDir, 'mixamo_pack.fbx'));
    cases.push(['half.glb', glb.subarray(0, glb.length >> 1), /half\.glb: .*(length|size|bytes|truncat)/i]);
    cases.push(['half.fbx', fbx.subarray(0, fbx.length >> 1), /half\.fbx: truncated/]);
  }
  for (const [name, bytes, want] of cases) {
    const errors = (await status()).errors;
    await drop(name, bytes);
    const s = await status();
    assert.equal(s.errors, errors + 1, `${name}: one error`);
    console.log(`# ${name}: ${s.lastError}`);
    assert.match(s.lastError, want);
    const shown = await page.locator('#messages .message.error span').last().textContent();
    assert.equal(shown, s.lastError, 'the message is on the page');
    assert.deepEqual(s.motions.map((x) => x.name), before, 'the loaded motions stay');
  }
  await page.locator('#messages').screenshot({ path: `${shots}/gltf-malformed-messages.png` });
  assert.deepEqual(pageErrors, []);
});
