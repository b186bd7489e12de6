// Playwright in headless Chromium: the page as a person uses it. Screenshots of every panel go to
// build/screenshots/.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdirSync, readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { launch } from './browser.mjs';
import { startStaticServer } from './static-server.mjs';
import { mocap, repoRoot } from './load-wasm.mjs';

const shots = resolve(repoRoot, 'build/screenshots');
mkdirSync(shots, { recursive: true });
let server, browser, page, base;
const pageErrors = [];

before(async () => {
  ({ server, url: base } = await startStaticServer(resolve(repoRoot, 'web')));
  browser = await launch();
  page = await browser.newPage({ viewport: { width: 1440, height: 980 } });
  page.on('pageerror', (e) => pageErrors.push(e.message));
  await page.goto(base);
  await page.waitForFunction(() => window.appStatus?.ready || window.appStatus?.error, null, { timeout: 60000 });
});

after(async () => {
  await browser?.close();
  server?.close();
});

const status = () => page.evaluate(() => JSON.parse(JSON.stringify(window.appStatus)));
const idle = () => page.waitForFunction(() => !window.appStatus.busy, null, { timeout: 120000 });

// Pixels that differ between two screenshots of the same region.
async function differingPixels(pngA, pngB, tol = 24) {
  return page.evaluate(async ([a, b, tol]) => {
    const decode = async (b64) => {
      const img = new Image();
      img.src = 'data:image/png;base64,' + b64;
      await img.decode();
      const g = new OffscreenCanvas(img.width, img.height).getContext('2d');
      g.drawImage(img, 0, 0);
      return g.getImageData(0, 0, img.width, img.height).data;
    };
    const [da, db] = [await decode(a), await decode(b)];
    let n = 0;
    for (let i = 0; i < da.length; i += 4) if ([0, 1, 2].some((k) => Math.abs(da[i + k] - db[i + k]) > tol)) n++;
    return n;
  }, [pngA.toString('base64'), pngB.toString('base64'), tol]);
}

// Pixels of a canvas that are not its background (read back inside the page).
const inkedPixels = (selector) => page.evaluate((sel) => {
  const c = document.querySelector(sel);
  const g = new OffscreenCanvas(c.width, c.height).getContext('2d');
  g.drawImage(c, 0, 0);
  const d = g.getImageData(0, 0, c.width, c.height).data;
  let n = 0;
  for (let i = 0; i < d.length; i += 4) if (d[i + 3] > 0 && (d[i] < 200 || d[i + 1] < 200 || d[i + 2] < 200)) n++;
  return n;
}, selector);

test('the page loads with a WebGL context and the walker, graph and grid', async () => {
  const s = await status();
  assert.equal(s.error, null, `fatal error: ${s.error}`);
  assert.ok(s.ready, 'appStatus.ready');
  assert.ok(s.webgl >= 1, `webgl ${s.webgl}`);
  assert.equal(s.motions[0].name, 'walker');
  assert.ok(s.graph && s.graph.node_count > 0, `graph ${JSON.stringify(s.graph)}`);
  // One grid pass for the one build at start: the grid panel shows the build's own picture.
  assert.equal(s.browserBuilds, 1);
  assert.equal(s.gridPasses, 1, `grid passes ${s.gridPasses} for ${s.browserBuilds} build(s)`);
  console.log(`# appStatus.gridPasses ${s.gridPasses} after ${s.browserBuilds} build(s)`);
  assert.deepEqual(pageErrors, []);
  assert.ok((await inkedPixels('#grid-canvas')) > 1000, 'the distance grid is drawn');
  // Its marks, found in the pixels the page put (no read back from the canvas): red crosses
  // for selected transitions and green rings for local minima, as many as the picture has.
  const marks = await page.evaluate(() => {
    const c = document.querySelector('#grid-canvas');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let red = 0, green = 0;
    for (let i = 0; i < d.length; i += 4) {
      if (d[i] > 150 && d[i + 1] < 60 && d[i + 2] < 60) red++;
      else if (d[i + 1] > 100 && d[i] < 60 && d[i + 2] < 60) green++;
    }
    return { red, green };
  });
  console.log(`# grid marks: ${marks.red} red and ${marks.green} green pixels`);
  assert.ok(marks.red > 500 && marks.green > 2000, `grid marks ${JSON.stringify(marks)}`);  // without marks: 146, 584
  await page.waitForTimeout(500);  // let d3-force settle a little
  assert.ok((await inkedPixels('#graph-canvas')) > 300, 'the graph is drawn');
  await page.locator('#graph-panel').screenshot({ path: `${shots}/graph.png` });
  await page.locator('#grid-panel').screenshot({ path: `${shots}/grid.png` });
  await page.locator('#data-panel').screenshot({ path: `${shots}/data.png` });
});

test('the skeleton is drawn (screenshot pixels with and without it)', async () => {
  await page.evaluate(() => { window.app.playback.pause(); });
  await page.waitForTimeout(100);
  const view = page.locator('#view3d');
  const withSkeleton = await view.screenshot();
  // The character (panels/character.js, the default look) and the stick figure both go.
  const look = () => page.evaluate(() => { const v = window.app.view; return [v.bones, v.joints, v.boneMeshes, v.character.group].map((o) => o.visible); });
  const shown = await look();
  // (the view draws after a change it is told of: invalidate(), as the page's own toggles do)
  await page.evaluate(() => { const v = window.app.view; v.bones.visible = v.joints.visible = v.boneMeshes.visible = v.character.group.visible = false; v.invalidate(); });
  await page.waitForTimeout(100);
  const without = await view.screenshot();
  await page.evaluate((on) => { const v = window.app.view; [v.bones.visible, v.joints.visible, v.boneMeshes.visible, v.character.group.visible] = on; window.app.playback.play(); }, shown);
  const n = await differingPixels(withSkeleton, without);
  assert.ok(n > 1500, `only ${n} skeleton pixels`);
  await page.locator('#view-panel').screenshot({ path: `${shots}/view3d.png` });
});

test('the 3D view draws only after a change: a paused page stops drawing, a toggle or a drag redraws', async () => {
  await idle();
  await page.evaluate(() => window.app.playback.pause());
  await page.waitForTimeout(700);  // the camera's damping settles
  const count = () => page.evaluate(() => ({ raf: window.appStatus.rafCount, drawn: window.app.view.framesDrawn }));
  // DOM writes repaint the page too (software rendering: the GPU process at 1.7 of 2 cores
  // while a paused page rewrote its frame counter every animation frame): none while paused.
  await page.evaluate(() => {
    window.__mutations = [];
    new MutationObserver((m) => window.__mutations.push(...m.map((r) => `${r.type} ${r.target.id || r.target.parentElement?.id || r.target.nodeName}`)))
      .observe(document.body, { subtree: true, childList: true, attributes: true, characterData: true });
  });
  const a = await count();
  await page.waitForTimeout(2000);
  const b = await count();
  const frames = b.raf - a.raf, draws = b.drawn - a.drawn;
  const mutations = await page.evaluate(() => window.__mutations);
  console.log(`# paused for 2 s: ${frames} animation frames, ${draws} draws, ${mutations.length} DOM changes`);
  assert.ok(frames >= 20, `only ${frames} animation frames in 2 s`);
  assert.ok(draws <= 1, `${draws} draws in 2 s of a paused page`);
  assert.deepEqual(mutations.slice(0, 5), [], `${mutations.length} DOM changes in 2 s of a paused page`);
  // The trail toggle (a change the view is told of) is drawn at the next animation frame.
  const view = page.locator('#view3d');
  const before = await view.screenshot();
  await page.click('#trail-toggle');
  await page.waitForTimeout(150);
  const toggled = await view.screenshot();
  await page.click('#trail-toggle');
  assert.ok((await differingPixels(before, toggled)) > 50, 'the trail toggle was not drawn');
  // Dragging orbits the camera: drawn while it moves.
  const c = await count();
  const box = await view.boundingBox();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2 + 120, box.y + box.height / 2, { steps: 8 });
  await page.mouse.up();
  await page.waitForTimeout(300);
  const d = await count();
  assert.ok(d.drawn - c.drawn >= 3, `${d.drawn - c.drawn} draws while the camera was dragged`);
  await page.evaluate(() => window.app.playback.play());
});

test('training exp 1 with 2000 episodes fills the learning curve', async () => {
  await page.click('[data-preset="exp1"]');
  await page.fill('#train-rows tr:first-child input[type=number]', '2000');
  const raf0 = (await status()).rafCount;
  const t0 = Date.now();
  await page.click('#train-button');
  await page.waitForFunction(() => window.appStatus.training && !window.appStatus.training.running && !window.appStatus.busy, null, { timeout: 120000 });
  const ms = Date.now() - t0;
  const s = await status();
  assert.equal(s.errors, 0, `error: ${s.lastError}`);
  assert.equal(s.training.done, 2000);
  assert.equal(s.curvePoints, 2000);
  assert.match(s.hash, /^[0-9a-f]{16}$/);
  assert.ok(s.rafCount > raf0, `no animation frame in ${ms} ms of training`);  // rates: see the long run below
  assert.ok((await inkedPixels('#curve canvas')) > 500, 'the curve is drawn');
  await page.locator('#curve-panel').screenshot({ path: `${shots}/curve.png` });
  await page.locator('#schedule-panel').screenshot({ path: `${shots}/schedule.png` });
});

test('after exp 1 (10000 episodes) the replay moves the root toward +x', async () => {
  // Relative mode: its state holds the target's angle to the heading, so the greedy policy
  // turns toward +x from wherever the replay starts (paper mode depends on the seed here).
  await page.click('[data-preset="exp1"]');  // 10000 episodes; replay 150 steps toward +x
  await page.selectOption('#t-mode', 'relative');
  await page.fill('#t-seed', '1');
  await page.click('#train-button');
  await page.waitForFunction(() => window.appStatus.training?.done === 10000 && !window.appStatus.busy, null, { timeout: 120000 });
  const s = await status();
  assert.equal(s.errors, 0, `error: ${s.lastError}`);
  const r = s.replay;
  assert.ok(r, 'a replay ran');
  const dx = r.endX - r.startX, dz = r.endZ - r.startZ;
  assert.ok(dx > 5 && Math.abs(dz) < dx / 2, `root moved (${dx.toFixed(2)}, ${dz.toFixed(2)})`);
  await page.waitForTimeout(1500);
  await page.locator('#view-panel').screenshot({ path: `${shots}/replay.png` });
  await page.locator('#replay-panel').screenshot({ path: `${shots}/replay-panel.png` });
  await page.locator('#playback-panel').screenshot({ path: `${shots}/playback.png` });
  await page.locator('#graph-panel').screenshot({ path: `${shots}/graph-playing.png` });
  await page.screenshot({ path: `${shots}/page-after-training.png`, fullPage: true });
  console.log(`# in the browser: graph ${s.graph.seconds.toFixed(3)} s, 10000 episodes ${s.training.seconds.toFixed(3)} s`);
});

test('a long training run keeps requestAnimationFrame going', async () => {
  // Software WebGL on a busy 2-core machine draws only a few frames a second, so compare the
  // animation rate while training with the rate just before.
  const rate = async (ms) => {
    const a = await status();
    await page.waitForTimeout(ms);
    const b = await status();
    return { frames: b.rafCount - a.rafCount, done: [a.training?.done, b.training?.done] };
  };
  const idle = await rate(1500);
  // long enough to outlast the measurement at any speed (0.3 M episodes took under a second)
  await page.fill('#train-rows tr:first-child input[type=number]', '30000000');
  await page.click('#train-button');
  await page.waitForFunction(() => window.appStatus.training?.running && window.appStatus.training.done > 0, null, { timeout: 30000 });
  const busy = await rate(1500);
  const stillRunning = (await status()).training.running;
  await page.click('#cancel-button');
  await page.waitForFunction(() => !window.appStatus.busy, null, { timeout: 120000 });
  assert.ok(stillRunning, 'the run was still going while we measured');
  assert.ok(busy.done[1] > busy.done[0], `training progressed meanwhile: ${busy.done}`);
  assert.ok(busy.frames >= Math.max(2, idle.frames / 4), `rAF frames in 1.5 s: ${idle.frames} idle, ${busy.frames} training`);
  console.log(`# rAF frames per 1.5 s: idle ${idle.frames}, while training ${busy.frames}`);
  const s = await status();
  assert.equal(s.errors, 0, `error: ${s.lastError}`);
  assert.ok(s.training.cancelled, 'Stop cancelled the run');
  await page.fill('#train-rows tr:first-child input[type=number]', '2000');
});

test('uploading a malformed file shows an error and the app keeps working', async () => {
  const errorsBefore = (await status()).errors;
  await page.setInputFiles('#file-input', [{ name: 'broken.bvh', mimeType: 'text/plain',
    buffer: Buffer.from('HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 zero\n  CHANNELS 6 Xposition\n') }]);
  await page.waitForFunction((n) => window.appStatus.errors > n, errorsBefore, { timeout: 30000 });
  await idle();
  const s = await status();
  assert.match(s.lastError, /broken\.bvh/);
  assert.ok(await page.locator('.message', { hasText: 'broken.bvh' }).isVisible(), 'the message is on the page');
  await page.screenshot({ path: `${shots}/error.png`, fullPage: true });
  assert.equal(s.motions[0].name, 'walker', 'the old data stays');
  // Still works: replay again.
  await page.click('#replay-button');
  await idle();
  assert.equal((await status()).errors, s.errors);
});

test('uploading a real ASF + AMC from ../shared/mocap works', async (t) => {
  const asf = mocap(t, 'cmu/asf_amc/16.asf');
  if (!asf) return;
  const amc = mocap(t, 'cmu/asf_amc/16_15.amc');
  const errorsBefore = (await status()).errors;
  // Given in the "wrong" order: the page puts the ASF first.
  await page.setInputFiles('#file-input', [amc, asf]);
  await page.waitForFunction(() => window.appStatus.motions?.[0]?.name !== 'walker' || window.appStatus.errors, null, { timeout: 60000 });
  await idle();
  const s = await status();
  assert.equal(s.errors, errorsBefore, `error: ${s.lastError}`);
  assert.equal(s.motions.length, 1);
  assert.equal(s.motions[0].frames, 471);
  assert.ok(s.graph && s.graph.node_count > 2, `graph ${JSON.stringify(s.graph)}`);
  await page.waitForTimeout(500);
  await page.screenshot({ path: `${shots}/amc-page.png`, fullPage: true });
  await page.locator('#view-panel').screenshot({ path: `${shots}/amc-view3d.png` });
});

test('hovering the distance grid names a frame pair and its distance', async () => {
  await page.click('#walker-button');
  await idle();
  const s = await status();
  assert.equal(s.gridPasses, s.browserBuilds, `${s.gridPasses} grid passes for ${s.browserBuilds} builds`);
  await page.locator('#grid-canvas').scrollIntoViewIfNeeded();
  const box = await page.locator('#grid-canvas').boundingBox();
  await page.mouse.move(box.x + box.width * 0.3, box.y + box.height * 0.6);
  const tip = page.locator('.tooltip');
  await tip.waitFor({ state: 'visible', timeout: 5000 });
  // The walker's grid is drawn 2 x 2 entries per pixel: the pixel's exact minimum.
  assert.match(await tip.textContent(), /frame \d+ → frame \d+ · min D = \d+\.\d{3}/);
  await page.mouse.move(0, 0);
});

test('live steering follows the arrow keys', async () => {
  const errorsBefore = (await status()).errors;
  await page.check('#steer-toggle');
  await page.waitForFunction(() => window.appStatus.steering, null, { timeout: 60000 });
  await page.locator('#view3d').click({ position: { x: 5, y: 5 } }).catch(() => {});
  await page.keyboard.press('ArrowLeft');
  await page.waitForTimeout(2500);
  const s = await status();
  assert.equal(s.errors, errorsBefore, `error: ${s.lastError}`);
  assert.match(s.clip.label, /steering toward/);
  await page.locator('#view-panel').screenshot({ path: `${shots}/steering.png` });
  await page.uncheck('#steer-toggle');
  assert.equal((await status()).steering, false);
});

test('uploading a C3D shows its markers as points', async (t) => {
  const c3d = mocap(t, 'cmu/c3d/85_02.c3d');
  if (!c3d) return;
  const errorsBefore = (await status()).errors;
  await page.setInputFiles('#file-input', [c3d]);
  await page.waitForFunction(() => window.appStatus.motions?.[0]?.name === '85_02.c3d' || window.appStatus.errors, null, { timeout: 60000 });
  await idle();
  const s = await status();
  assert.equal(s.errors, errorsBefore, `error: ${s.lastError}`);
  assert.equal(s.clip.joints, 42);
  assert.equal(await page.evaluate(() => window.app.view.boneMeshes.count), 0, 'markers: no bones');
  await page.waitForTimeout(500);
  await page.locator('#view-panel').screenshot({ path: `${shots}/c3d-view3d.png` });
});
