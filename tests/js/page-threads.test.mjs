// The page picks its WASM module by cross-origin isolation (issue 12): served with COOP/COEP it
// runs the -pthread module on navigator.hardwareConcurrency threads (at most 8); served without,
// the single-threaded module, and it says so in the page. ?threads=1 asks for the single-threaded
// module (no message). All train the same walker graph to the same Q-table hash (threads never
// change the bits).
import { test, after } from 'node:test';
import assert from 'node:assert/strict';
import { resolve } from 'node:path';
import { launch } from './browser.mjs';
import { startStaticServer } from './static-server.mjs';
import { repoRoot } from './load-wasm.mjs';

const servers = [];
let browser;
after(async () => {
  await browser?.close();
  for (const s of servers) s.close();
});

// Opens the page from a server with or without isolation, trains exp 1 for 1000 episodes.
async function run(isolated, query = '') {
  const { server, url } = await startStaticServer(resolve(repoRoot, 'web'), 0, '127.0.0.1', { isolated });
  servers.push(server);
  browser ??= await launch();
  const page = await browser.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(url + query);
  await page.waitForFunction(() => window.appStatus?.ready || window.appStatus?.error, null, { timeout: 90000 });
  const messages = await page.textContent('#messages');  // before info messages time out
  await page.click('[data-preset="exp1"]');
  await page.fill('#train-rows tr:first-child input[type=number]', '1000');
  await page.click('#train-button');
  await page.waitForFunction(() => window.appStatus.training && !window.appStatus.training.running && !window.appStatus.busy, null, { timeout: 120000 });
  const s = await page.evaluate(() => JSON.parse(JSON.stringify(window.appStatus)));
  const shown = { threads: await page.textContent('#threads'), messages };
  const cores = await page.evaluate(() => navigator.hardwareConcurrency);
  await page.close();
  assert.equal(s.error, null, `fatal error: ${s.error}`);
  assert.equal(s.errors, 0, `error: ${s.lastError}`);
  assert.deepEqual(errors, []);
  return { s, shown, cores };
}

let isolatedRun;
test('served with COOP/COEP, the page computes with the threaded module', async () => {
  isolatedRun = await run(true);
  const { s, shown, cores } = isolatedRun;
  assert.equal(s.wasm.isolated, true);
  if (cores < 2) return void console.log('# one core: the threaded module is not used');
  assert.equal(s.wasm.module, 'mograph-mt');
  assert.equal(s.wasm.threads, Math.min(8, cores));
  assert.equal(shown.threads, `WASM: ${Math.min(8, cores)} threads`);
  assert.equal(s.wasm.note, null);
  console.log(`# isolated page: ${s.wasm.module} on ${s.wasm.threads} threads, q hash ${s.hash}`);
});

test('served without isolation, the page falls back to one thread and says why', async () => {
  const { s, shown } = await run(false);
  assert.equal(s.wasm.isolated, false);
  assert.equal(s.wasm.module, 'mograph');
  assert.equal(s.wasm.threads, 1);
  assert.equal(shown.threads, 'WASM: 1 thread');
  assert.match(shown.messages, /one thread: the page is not cross-origin isolated/);
  assert.match(s.hash, /^[0-9a-f]{16}$/);
  assert.ok(isolatedRun, 'the isolated run ran first');
  assert.equal(s.hash, isolatedRun.s.hash, 'threads changed the Q-table');
  const counts = (g) => ({ nodes: g.node_count, edges: g.edge_count, transitions: g.transition_count });
  assert.deepEqual(counts(s.graph), counts(isolatedRun.s.graph));
  console.log(`# plain page: ${s.wasm.module}, q hash ${s.hash} (same as threaded)`);
});

test('with ?threads=1 an isolated page runs the single-threaded module and says nothing of it', async () => {
  const { s, shown } = await run(true, '?threads=1');
  assert.equal(s.wasm.module, 'mograph');
  assert.equal(s.wasm.note, null);
  assert.equal(shown.threads, 'WASM: 1 thread');
  assert.doesNotMatch(shown.messages, /one thread/);
  assert.equal(s.hash, isolatedRun.s.hash);
});
