// What the page costs the machine while nobody computes: the CPU time of each kind of Chromium
// process (browser, renderer, GPU process) over a few seconds of the loaded page, playing the
// walker and paused. Where WebGL runs in software (headless here), every repaint of the page is
// composited on the CPU, so a page that redraws without need takes the cores a build needs.
// Linux only (reads /proc); asserts nothing (timings vary).
//   node tests/js/bench-page-cpu.mjs [seconds per state (default 3)]
import { readFileSync, readdirSync } from 'node:fs';
import { resolve } from 'node:path';
import { launch } from './browser.mjs';
import { repoRoot } from './load-wasm.mjs';
import { startStaticServer } from './static-server.mjs';

const seconds = Number(process.argv[2] ?? 3);

// CPU seconds so far of the Chromium processes, by process type.
function cpuByType() {
  const out = {};
  for (const pid of readdirSync('/proc')) {
    if (!/^\d+$/.test(pid)) continue;
    try {
      const cmd = readFileSync(`/proc/${pid}/cmdline`, 'utf8');
      if (!cmd.includes('chromium')) continue;
      const type = cmd.match(/--type=([a-z-]+)/)?.[1] ?? 'browser';
      const f = readFileSync(`/proc/${pid}/stat`, 'utf8').split(') ')[1].split(' ');
      out[type] = (out[type] ?? 0) + (Number(f[11]) + Number(f[12])) / 100;  // utime + stime, in ticks of 10 ms
    } catch { /* the process ended meanwhile */ }
  }
  return out;
}

const { server, url } = await startStaticServer(resolve(repoRoot, 'web'));
const browser = await launch();
try {
  const page = await browser.newPage({ viewport: { width: 1440, height: 980 } });
  await page.goto(url);
  await page.waitForFunction(() => window.appStatus?.ready || window.appStatus?.error, null, { timeout: 120000 });
  await page.waitForTimeout(1000);
  for (const state of ['playing', 'paused']) {
    if (state === 'paused') {
      await page.evaluate(() => window.app.playback.pause());
      await page.waitForTimeout(1000);  // the camera's damping settles
    }
    const count = () => page.evaluate(() => [window.appStatus.rafCount, window.app.view.framesDrawn]);
    const [a, [r0, d0]] = [cpuByType(), await count()];
    await page.waitForTimeout(seconds * 1000);
    const [b, [r1, d1]] = [cpuByType(), await count()];
    const cores = Object.keys(b).map((t) => `${t} ${((b[t] - (a[t] ?? 0)) / seconds).toFixed(2)}`).join(', ');
    console.log(`${state}: cores busy: ${cores}; ${((r1 - r0) / seconds).toFixed(0)} animation frames/s, ` +
      `${((d1 - d0) / seconds).toFixed(1)} 3D draws/s`);
  }
} finally {
  await browser.close();
  server.close();
}
