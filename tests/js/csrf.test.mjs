// Cross-site writes in a real browser (issue 17): a page served from another port, as any web
// site a student visits could be, tries to write to mograph-server on loopback with the two
// requests a browser sends without a CORS preflight: a fetch() POST with a text/plain body and a
// <form> POST. Both reach the server (its request counter grows) and are refused (403: the
// Origin is foreign; 415 would follow for the type), and the store is unchanged afterwards:
// the same files with the same bytes, and no build ever ran.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createServer } from 'node:http';
import { existsSync, mkdtempSync, readdirSync, readFileSync, rmSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { launch } from './browser.mjs';
import { startServer as startServerProcess } from './server-process.mjs';
import { repoRoot } from './load-wasm.mjs';

const binary = resolve(repoRoot, 'build/release/server/mograph-server');
const required = process.env.MOGRAPH_REQUIRE_DATA === '1';
const missing = existsSync(binary) ? false
  : `${binary} is missing (cmake --preset release && cmake --build --preset release --target mograph-server)`;
if (missing && required) throw new Error(`MOGRAPH_REQUIRE_DATA=1 but ${missing}`);

let server, store, base, evil, evilBase, browser;

async function startServer() {
  store = mkdtempSync(join(tmpdir(), 'mograph-csrf-'));
  let url;
  ({ proc: server, url } = await startServerProcess(binary, ['--store', store]));
  return url;
}

// The attacker's site: one page, on its own port (another origin).
function startEvilSite() {
  evil = createServer((req, res) => {
    res.writeHead(200, { 'Content-Type': 'text/html; charset=utf-8' });
    res.end('<!doctype html><title>not mograph</title><iframe name="sink"></iframe>');
  });
  return new Promise((ok) => evil.listen(0, '127.0.0.1', () => ok(`http://127.0.0.1:${evil.address().port}`)));
}

// Every file of the store with its bytes: "unchanged" means this is equal before and after.
function snapshot(dir = store, prefix = '') {
  const out = {};
  for (const name of readdirSync(dir).sort()) {
    const p = join(dir, name);
    if (statSync(p).isDirectory()) Object.assign(out, snapshot(p, `${prefix}${name}/`));
    else out[`${prefix}${name}`] = readFileSync(p).toString('base64');
  }
  return out;
}

const health = async () => (await fetch(`${base}/api/health`)).json();

before(async () => {
  if (missing) return;
  base = await startServer();
  evilBase = await startEvilSite();
  browser = await launch();
  // The store holds something worth protecting: one upload, made the honest way.
  const bvh = readFileSync(resolve(repoRoot, 'tests/data/bvh/orders.bvh'));
  const up = await fetch(`${base}/api/motions?name=mine.bvh`, { method: 'POST', headers: { 'Content-Type': 'application/octet-stream' }, body: bvh });
  assert.equal(up.status, 201, await up.text());
});

after(async () => {
  await browser?.close();
  evil?.close();
  if (server && server.exitCode === null) {
    server.removeAllListeners('exit');
    server.kill('SIGTERM');
    await new Promise((r) => { server.once('exit', r); setTimeout(r, 3000); });
  }
  if (store) rmSync(store, { recursive: true, force: true });
});

test('outside the browser: the same text/plain POST is 415, and with the foreign Origin 403', { skip: missing }, async () => {
  const body = JSON.stringify({ datasets: ['walker'] });
  let r = await fetch(`${base}/api/graphs`, { method: 'POST', headers: { 'Content-Type': 'text/plain' }, body });
  assert.equal(r.status, 415);
  assert.equal((await r.json()).error, "POST /api/graphs needs Content-Type: application/json (got 'text/plain')");
  r = await fetch(`${base}/api/graphs`, { method: 'POST', headers: { 'Content-Type': 'text/plain', Origin: evilBase }, body });
  assert.equal(r.status, 403);
  assert.equal((await r.json()).error, `cross-origin write refused: a page from ${evilBase} may not write to this server `
    + `(start it with --allow-origin ${evilBase} to allow that origin)`);
});

test('a cross-origin text/plain fetch() POST from another port leaves the store unchanged', { skip: missing }, async () => {
  const before = snapshot();
  const h0 = await health();
  const page = await browser.newPage();
  await page.goto(`${evilBase}/`);
  const outcome = await page.evaluate(async (target) => {
    const results = [];
    for (const [path, body] of [['/api/graphs', '{"datasets": ["walker"]}'], ['/api/motions?name=evil.bvh', 'HIERARCHY\nROOT x']]) {
      try {
        // "Simple" request: no preflight; the reply is opaque to the page.
        const r = await fetch(`${target}${path}`, { method: 'POST', mode: 'no-cors', headers: { 'Content-Type': 'text/plain' }, body });
        results.push(r.type);
      } catch (e) { results.push(`error: ${e.message}`); }
    }
    return results;
  }, base);
  await page.close();
  // The page learns nothing: an opaque reply, or none at all (the server's
  // Cross-Origin-Resource-Policy: same-origin makes Chromium drop it: "Failed to fetch").
  for (const o of outcome) assert.ok(o === 'opaque' || o === 'error: Failed to fetch', o);
  const h1 = await health();
  assert.ok(h1.requests >= h0.requests + 3, `both POSTs reached the server (requests ${h0.requests} -> ${h1.requests})`);
  assert.equal(h1.graph_builds, 0, 'no build started');
  assert.deepEqual(snapshot(), before);
});

test('a cross-origin <form> POST from another port leaves the store unchanged', { skip: missing }, async () => {
  const before = snapshot();
  const h0 = await health();
  const page = await browser.newPage();
  await page.goto(`${evilBase}/`);
  for (const [path, enctype] of [['/api/graphs', 'text/plain'], ['/api/motions?name=evil.bvh', 'multipart/form-data'],
    ['/api/graphs', 'application/x-www-form-urlencoded']]) {
    const answered = page.waitForEvent('response', (r) => r.url().startsWith(base) && r.request().method() === 'POST');
    await page.evaluate(([action, enctype]) => {
      const f = document.createElement('form');
      Object.assign(f, { method: 'POST', action, enctype, target: 'sink' });
      const i = document.createElement('input');
      Object.assign(i, { name: '{"datasets": ["walker"], "x": "', value: '"}' });  // text/plain: a JSON body
      f.append(i);
      document.body.append(f);
      f.submit();
    }, [`${base}${path}`, enctype]);
    const res = await answered;
    assert.equal(res.status(), 403, `${enctype} form POST to ${path}`);
    assert.match(await res.text(), /cross-origin write refused: a page from http:\/\/127\.0\.0\.1:\d+ may not write/);
  }
  await page.close();
  const h1 = await health();
  assert.ok(h1.requests >= h0.requests + 4, `the form POSTs reached the server (requests ${h0.requests} -> ${h1.requests})`);
  assert.equal(h1.graph_builds, 0, 'no build started');
  assert.deepEqual(snapshot(), before);
});
