// Loads web/wasm/mograph.mjs in node (emscripten 3.1.6's ES module output needs __dirname and
// the binary handed over; see TOOLCHAIN.md §5). Also: where the real mocap data is.
import { existsSync, readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';
import { resolve } from 'node:path';

export const repoRoot = fileURLToPath(new URL('../../', import.meta.url));
export const wasmUrl = new URL('../../web/wasm/mograph.mjs', import.meta.url);

export async function loadWasm(mjsUrl = wasmUrl, opts = {}) {
  const url = new URL(mjsUrl);
  globalThis.__dirname ??= fileURLToPath(new URL('.', url));
  globalThis.require ??= createRequire(url);
  const { default: factory } = await import(url.href);
  const wasmBinary = readFileSync(new URL(url.pathname.replace(/\.m?js$/, '.wasm'), url));
  return factory({ wasmBinary, ...opts });
}

// $MOGRAPH_DATA_DIR or ../shared/mocap beside the repository.
export const dataDir = process.env.MOGRAPH_DATA_DIR || resolve(repoRoot, '../shared/mocap');

// Path of a data file, or null after skipping the test (t.skip) when it is missing; with
// MOGRAPH_REQUIRE_DATA=1 a missing file fails the test instead.
export function mocap(t, rel) {
  const p = resolve(dataDir, rel);
  if (existsSync(p)) return p;
  if (process.env.MOGRAPH_REQUIRE_DATA === '1') throw new Error(`required data missing: ${p}`);
  t.skip(`data missing: ${p} (set MOGRAPH_DATA_DIR)`);
  return null;
}

// Core results are values or {error}; fail loudly on the latter.
export function ok(r) {
  if (r && typeof r === 'object' && typeof r.error === 'string') throw new Error(r.error);
  return r;
}
