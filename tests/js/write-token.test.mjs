// The page and a server started with --write-token: the first POST is 401, the page asks for
// the token once (a prompt), then sends it as a Bearer header; later POSTs do not ask again.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { existsSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { launch } from './browser.mjs';
import { repoRoot } from './load-wasm.mjs';

const binary = resolve(repoRoot, 'build/release/server/mograph-server');
const missing = existsSync(binary) ? false : `${binary} is missing`;
if (missing && process.env.MOGRAPH_REQUIRE_DATA === '1') throw new Error(`MOGRAPH_REQUIRE_DATA=1 but ${missing}`);
const TOKEN = 'class-token-7f3a9';
let server, dir, base, browser;

before(async () => {
  if (missing) return;
  dir = mkdtempSync(join(tmpdir(), 'mograph-token-'));
  writeFileSync(join(dir, 'token'), `${TOKEN}\n`);
  server = spawn(binary, ['--port', '0', '--web', resolve(repoRoot, 'web'), '--store', join(dir, 'store'),
    '--write-token', join(dir, 'token')], { stdio: ['ignore', 'pipe', 'inherit'] });
  base = await new Promise((ok) => {
    let out = '';
    server.stdout.on('data', (d) => { out += d; const m = out.match(/serving on (http:\/\/[^\s]+)/); if (m) ok(m[1].replace(/\/$/, '')); });
  });
  browser = await launch();
});

after(async () => {
  await browser?.close();
  server?.kill('SIGTERM');
  if (dir) rmSync(dir, { recursive: true, force: true });
});

test('the page asks for the write token once and then writes', { skip: missing }, async () => {
  const page = await browser.newPage();
  const asked = [];
  page.on('dialog', (d) => { asked.push(d.message()); d.accept(TOKEN); });
  await page.goto(`${base}/api/health`);  // same origin as the API
  const ids = await page.evaluate(async () => {
    const { ServerApi } = await import('/server-api.js');
    const api = new ServerApi();
    const a = await api.post('/graphs', { datasets: ['walker'], params: { ratio: 0.3 } });
    const b = await api.post('/graphs', { datasets: ['walker'], params: { ratio: 0.25 } });
    return [a.id, b.id];
  });
  assert.deepEqual(asked, ['This server needs its write token to build and train:']);
  assert.equal(ids.length, 2);
  assert.match(ids[0], /^[0-9a-f]{16}$/);
  const h = await (await fetch(`${base}/api/health`)).json();
  assert.equal(h.writes, 'token');
});
