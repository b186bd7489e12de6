// Playwright in headless Chromium against the real mograph-server: the page switches to
// "Compute: on the server", the server builds the walker graph and trains exp 1, the worker's
// Session loads both, and the replay runs in the browser on the server's policy (same bits: the
// Q-table hash recomputed in the browser equals the server's q_hash).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdirSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { launch } from './browser.mjs';
import { startServer as startServerProcess } from './server-process.mjs';
import { startStaticServer } from './static-server.mjs';
import { repoRoot } from './load-wasm.mjs';

const binary = resolve(repoRoot, 'build/release/server/mograph-server');
const required = process.env.MOGRAPH_REQUIRE_DATA === '1';
const missing = existsSync(binary) ? false
  : `${binary} is missing (cmake --preset release && cmake --build --preset release --target mograph-server)`;
if (missing && required) throw new Error(`MOGRAPH_REQUIRE_DATA=1 but ${missing}`);

const shots = resolve(repoRoot, 'build/screenshots');
let server, store, base, browser, page;
const pageErrors = [];

// Starts the server on a free port (--port 0) and reads the URL it prints.
async function startServer() {
  store = mkdtempSync(join(tmpdir(), 'mograph-store-'));
  let url;
  ({ proc: server, url } = await startServerProcess(binary, ['--web', resolve(repoRoot, 'web'), '--store', store]));
  return url;
}

before(async () => {
  if (missing) return;
  mkdirSync(shots, { recursive: true });
  base = await startServer();
  browser = await launch();
  page = await browser.newPage({ viewport: { width: 1440, height: 980 } });
  page.on('pageerror', (e) => pageErrors.push(e.message));
  await page.goto(`${base}/`);
  await page.waitForFunction(() => window.appStatus?.ready || window.appStatus?.error, null, { timeout: 60000 });
});

after(async () => {
  await browser?.close();
  if (server && server.exitCode === null) {
    server.removeAllListeners('exit');
    server.kill('SIGTERM');
    await new Promise((r) => { server.once('exit', r); setTimeout(r, 3000); });
  }
  if (store) rmSync(store, { recursive: true, force: true });
});

const status = () => page.evaluate(() => JSON.parse(JSON.stringify(window.appStatus)));
const getJson = async (path) => {
  const res = await fetch(`${base}${path}`);
  assert.equal(res.status, 200, `GET ${path}: ${res.status}`);
  return res.json();
};

test('server mode: build the walker graph and train exp 1 on the server, replay here', { skip: missing }, async () => {
  let s = await status();
  assert.equal(s.error, null, `fatal error: ${s.error}`);
  assert.ok(s.server.available, 'GET /api/health answered, the switch is enabled');
  assert.equal(await page.isDisabled('#compute-server'), false);
  const health0 = await getJson('/api/health');
  const page0 = s;

  await page.check('#compute-server');
  assert.ok(await page.isVisible('#server-dataset'), 'the dataset select shows in server mode');
  assert.equal(await page.inputValue('#server-dataset'), 'walker');
  await page.click('#build-button');
  await page.waitForFunction(() => !window.appStatus.busy && window.appStatus.server.graphId, null, { timeout: 60000 });
  s = await status();
  assert.equal(s.errors, 0, `error: ${s.lastError}`);
  const summary = await getJson(`/api/graphs/${s.server.graphId}`);
  assert.equal(s.graph.source, 'server');
  assert.equal(s.graph.node_count, summary.node_count, 'the page shows the server summary\'s counts');
  assert.equal(s.graph.edge_count, summary.edge_count);
  assert.deepEqual(s.server.summary, { node_count: summary.node_count, edge_count: summary.edge_count, transition_count: summary.transition_count });
  assert.ok(summary.node_count > 10, `node_count ${summary.node_count}`);
  const health1 = await getJson('/api/health');
  assert.equal(health1.graph_builds, health0.graph_builds + 1, 'the graph was built on the server');
  // One grid pass on the server for that build, none in the page: it shows the server's picture.
  assert.equal(health1.grid_passes, health0.grid_passes + 1, 'one grid pass on the server');
  assert.equal(s.gridPasses, page0.gridPasses, 'no grid pass in the browser for a server graph');
  console.log(`# server grid_passes ${health0.grid_passes} -> ${health1.grid_passes}; page appStatus.gridPasses ${page0.gridPasses} -> ${s.gridPasses}`);
  const png = Buffer.from(await (await fetch(`${base}/api/graphs/${s.server.graphId}/grid.png`)).arrayBuffer());
  const shown = await page.evaluate(() => ({ w: document.getElementById('grid-canvas').width, h: document.getElementById('grid-canvas').height }));
  assert.deepEqual(shown, { w: png.readUInt32BE(16), h: png.readUInt32BE(20) }, 'the grid canvas holds the server\'s grid.png');
  assert.match(await page.textContent('#grid-note'), new RegExp(`^${summary.grid.local_minima} local minima`));
  // Hovering reads the server's per-pixel distances (grid.f32): the tooltip shows that value.
  const f32 = new Float32Array(await (await fetch(`${base}/api/graphs/${s.server.graphId}/grid.f32`)).arrayBuffer());
  assert.equal(f32.length, summary.grid.width * summary.grid.height);
  await page.locator('#grid-canvas').scrollIntoViewIfNeeded();  // below the fold since the classroom panels
  const box = await page.locator('#grid-canvas').boundingBox();
  const [px, py] = [Math.floor(0.3 * summary.grid.width), Math.floor(0.6 * summary.grid.height)];
  await page.mouse.move(box.x + ((px + 0.5) / summary.grid.width) * box.width, box.y + ((py + 0.5) / summary.grid.height) * box.height);
  await page.locator('.tooltip').waitFor({ state: 'visible', timeout: 5000 });
  // The mouse lands on whole CSS pixels, so read back which grid pixel it named: row frame =
  // y * block, column frame = x * block + window - 1 (one clip).
  const tip = await page.textContent('.tooltip');
  const m = tip.match(/frame (\d+) → frame (\d+) · min D = (\d+\.\d{3})/);
  assert.ok(m, `tooltip "${tip}"`);
  const { block, window_frames: k, width } = summary.grid;
  const [y, x] = [Number(m[1]) / block, (Number(m[2]) - k + 1) / block];
  assert.ok(Math.abs(y - py) <= 1 && Math.abs(x - px) <= 1, `tooltip "${tip}" for pixel (${px}, ${py})`);
  assert.equal(m[3], f32[y * width + x].toFixed(3), `tooltip "${tip}": the server's distance at pixel (${x}, ${y})`);
  await page.mouse.move(0, 0);

  await page.click('[data-preset="exp1"]');
  await page.fill('#train-rows tr:first-child input[type=number]', '2000');
  await page.selectOption('#t-mode', 'paper');  // the page defaults to relative mode
  await page.click('#train-button');
  await page.waitForFunction(() => window.appStatus.server.policyId && window.appStatus.replay && !window.appStatus.busy, null, { timeout: 120000 });
  s = await status();
  assert.equal(s.errors, 0, `error: ${s.lastError}`);
  const health2 = await getJson('/api/health');
  assert.equal(health2.policy_trains, health1.policy_trains + 1, 'the policy was trained on the server');
  const policy = await getJson(`/api/policies/${s.server.policyId}`);
  assert.equal(policy.episodes, 2000);
  assert.equal(policy.schedule, '2000:+x');
  assert.equal(s.server.qHash, policy.q_hash);
  assert.match(s.hash, /^[0-9a-f]{16}$/);
  assert.equal(s.hash, policy.q_hash, 'the Q-table hash recomputed in the browser equals the server\'s');
  assert.equal(s.curvePoints, 2000, 'the learning curve holds the server\'s 2000 returns');
  assert.match(await page.textContent('#train-note'), new RegExp(`here ${policy.q_hash}, server ${policy.q_hash}`));

  // The replay ran in the browser on the loaded policy. In paper mode after 2000 episodes its
  // greedy walk still mostly follows the walker's figure-8; the direction is checked below.
  const r = s.replay;
  assert.ok(r && r.steps === 150, `replay ${JSON.stringify(r)}`);
  console.log(`server: ${summary.node_count} nodes; paper mode, 2000 episodes, q_hash ${policy.q_hash}: replay moved ` +
    `(${(r.endX - r.startX).toFixed(2)}, ${(r.endZ - r.startZ).toFixed(2)}) m, mean reward ${r.meanReward.toFixed(3)}`);

  // The same training in the browser, on the graph loaded from the server: the same bits.
  await page.check('#compute-browser');
  await page.click('#train-button');
  await page.waitForFunction(() => window.appStatus.training?.where === undefined && window.appStatus.training?.done === 2000
    && !window.appStatus.busy, null, { timeout: 120000 });
  const local = await status();
  assert.equal(local.errors, 0, `error: ${local.lastError}`);
  assert.equal(local.hash, policy.q_hash, 'WASM training on the server graph gives the native q_hash');
  assert.equal(local.replay.endX, r.endX, 'and the same replay');
  assert.equal(local.replay.endZ, r.endZ);
  await page.check('#compute-server');

  // Relative mode (as in browser.test.mjs: its state holds the target's angle to the heading, so
  // the greedy walk turns toward +x from wherever it starts), exp 1 with 2000 episodes again.
  await page.selectOption('#t-mode', 'relative');
  await page.click('#train-button');
  await page.waitForFunction((id) => window.appStatus.server.policyId !== id && !window.appStatus.busy, s.server.policyId, { timeout: 120000 });
  const rel = await status();
  assert.equal(rel.errors, 0, `error: ${rel.lastError}`);
  const relPolicy = await getJson(`/api/policies/${rel.server.policyId}`);
  assert.equal(relPolicy.mode, 'relative');
  assert.equal(relPolicy.episodes, 2000);
  assert.equal(rel.hash, relPolicy.q_hash, 'relative mode: the same Q-table bits');
  assert.notEqual(relPolicy.q_hash, policy.q_hash);
  const rr = rel.replay;
  const dx = rr.endX - rr.startX, dz = rr.endZ - rr.startZ;
  assert.ok(dx > 5 && Math.abs(dz) < dx / 2, `root moved (${dx.toFixed(2)}, ${dz.toFixed(2)})`);
  console.log(`server: relative mode, 2000 episodes, q_hash ${relPolicy.q_hash}: replay moved (${dx.toFixed(2)}, ${dz.toFixed(2)}) m, mean reward ${rr.meanReward.toFixed(3)}`);
  await page.waitForTimeout(1500);
  await page.screenshot({ path: `${shots}/server-mode.png`, fullPage: true });

  // A policy for another graph, or a broken one, is refused and the loaded policy stays.
  const loadPolicy = (policy) => page.evaluate((pj) => window.app.worker.call('loadPolicy', { policy: pj })
    .then(() => 'loaded', (e) => e.message), policy);
  assert.match(await loadPolicy({ ...relPolicy, policy: { ...relPolicy.policy, graph_shape: '0123456789abcdef' } }),
    /trained on a different graph/);
  assert.match(await loadPolicy({ policy: { ...relPolicy.policy, q: [1, 2] } }), /'q'/);
  assert.equal(await page.evaluate(() => window.app.worker.call('qHash')), relPolicy.q_hash);

  // A server error shows as the page's usual message: a policy for a graph the server lacks.
  await page.evaluate(() => { window.appStatus.server.graphId = '0000000000000000'; });
  await page.click('#train-button');
  await page.waitForFunction((n) => window.appStatus.errors > n && !window.appStatus.busy, s.errors, { timeout: 30000 });
  const after = await status();
  assert.match(after.lastError, /^server: unknown graph/);
  assert.match(await page.textContent('#messages'), /server: unknown graph/);
  await page.evaluate((id) => { window.appStatus.server.graphId = id; }, s.server.graphId);
  assert.deepEqual(pageErrors, []);
});

test('from a plain static server the switch is disabled and says why', { skip: missing }, async () => {
  const { server: plain, url } = await startStaticServer(resolve(repoRoot, 'web'));
  const p = await browser.newPage();
  try {
    await p.goto(url);
    await p.waitForFunction(() => window.appStatus?.ready || window.appStatus?.error, null, { timeout: 60000 });
    const s = await p.evaluate(() => JSON.parse(JSON.stringify(window.appStatus)));
    assert.equal(s.server.available, false);
    assert.equal(await p.isDisabled('#compute-server'), true);
    assert.match(await p.getAttribute('#compute-switch', 'title'), /needs the page served by mograph-server/);
  } finally {
    await p.close();
    plain.close();
  }
});
