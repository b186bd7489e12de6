// The page as a classroom (issue 14), in headless Chromium: the plan view, the paper's
// experiments in the page against the CLI, the clip-lane graph, transition previews, compare
// runs, the link, the phone layout, the keyboard, and an idle worker. Screenshots go to
// build/screenshots/classroom-*.png.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { launch } from './browser.mjs';
import { startStaticServer } from './static-server.mjs';
import { repoRoot } from './load-wasm.mjs';

const shots = resolve(repoRoot, 'build/screenshots');
mkdirSync(shots, { recursive: true });
let server, browser, page, base;
const pageErrors = [];
// A plain static server answers the page's probe of mograph-server (GET /api/health) with 404, as
// it should; Chromium logs that as a console error, which is not one of the page's.
const notFound = [];
const watch = (p) => {
  p.on('pageerror', (e) => pageErrors.push(e.message));
  p.on('response', (r) => { if (r.status() === 404) notFound.push(new URL(r.url()).pathname); });
  p.on('console', (m) => {
    if (m.type() !== 'error') return;
    if (/Failed to load resource.*404/.test(m.text()) && notFound.length && notFound.every((u) => u === '/api/health')) return;
    pageErrors.push(`console: ${m.text()}`);
  });
};

before(async () => {
  ({ server, url: base } = await startStaticServer(resolve(repoRoot, 'web')));
  browser = await launch();
  page = await browser.newPage({ viewport: { width: 1280, height: 800 }, acceptDownloads: true });
  watch(page);
  await page.goto(base);
  await page.waitForFunction(() => window.appStatus?.ready || window.appStatus?.error, null, { timeout: 60000 });
});

after(async () => {
  await browser?.close();
  server?.close();
});

const status = (p = page) => p.evaluate(() => JSON.parse(JSON.stringify(window.appStatus)));
const idle = (p = page) => p.waitForFunction(() => !window.appStatus.busy, null, { timeout: 240000 });
const nextFrames = (p = page) => p.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));

// The plan SVG's path as numbers: every polyline point in order, the join point of each run once.
const svgPath = (sel) => page.evaluate((sel) => {
  const pts = [];
  for (const [k, pl] of [...document.querySelectorAll(`${sel} polyline.path`)].entries()) {
    const p = pl.getAttribute('points').trim().split(/\s+/).map((s) => s.split(',').map(Number));
    pts.push(...(k ? p.slice(1) : p));
  }
  return pts;
}, sel);

// Screen points against metres: one scale for both axes (metres as long across as up), z up.
function assertAffine(points, xs, zs, label) {
  assert.equal(points.length, xs.length, `${label}: ${points.length} SVG points for ${xs.length} positions`);
  const i0 = xs.indexOf(Math.min(...xs)), i1 = xs.indexOf(Math.max(...xs));
  const s = (points[i1][0] - points[i0][0]) / (xs[i1] - xs[i0]);
  assert.ok(s > 0, `${label}: scale ${s}`);
  let worst = 0;
  for (let i = 0; i < xs.length; i++) {
    worst = Math.max(worst, Math.abs(points[i][0] - (points[0][0] + (xs[i] - xs[0]) * s)),
      Math.abs(points[i][1] - (points[0][1] - (zs[i] - zs[0]) * s)));
  }
  assert.ok(worst < 0.2, `${label}: an SVG point is ${worst.toFixed(3)} px from its position (scale ${s.toFixed(2)} px/m)`);
  return s;
}

let firstRun = null;  // exp 2-2 in relative mode: {hash, link}

test('plan view after exp 2-2 (relative): the replay square, its points, the dot in step, episodes 1 / last, SVG + PNG', async () => {
  await page.click('[data-preset="exp2-2"]');
  await page.selectOption('#t-mode', 'relative');
  await page.click('#train-button');
  await idle();
  const s = await status();
  assert.ok(s.hash, 'trained');
  assert.equal(s.plan.source, 'replay');
  // Independent of the plan view: the worker's own rollout for the same schedule and seed.
  const r = await page.evaluate(async () => {
    const r = await window.app.worker.call('rollout', { schedule: window.app.replayRows.text(), seed: Number(document.getElementById('t-seed').value) });
    const x = [], z = [];
    for (let f = 0; f < r.frames.frames; f++) { x.push(r.trajectory[f * 3]); z.push(r.trajectory[f * 3 + 2]); }
    return { x, z, labels: r.labels, segment: Array.from(r.segment), metrics: r.metrics };
  });
  assert.deepEqual(r.labels, ['+x', '+z', '-x', '-z']);
  const pts = await svgPath('#plan-host');
  const scale = assertAffine(pts, r.x, r.z, 'replay');
  // One polyline per run of a segment, in the segment's class; four target arrows; start and end.
  const segs = await page.$$eval('#plan-host polyline.path', (l) => l.map((p) => p.getAttribute('class')));
  assert.deepEqual([...new Set(segs)], ['path seg0', 'path seg1', 'path seg2', 'path seg3']);
  assert.equal(await page.locator('#plan-host g.target').count(), 4);
  assert.equal(await page.locator('#plan-host circle.start').count(), 1);
  assert.equal(await page.locator('#plan-host rect.end').count(), 1);
  // A square: each leg goes its way (x grows, then z, then x falls, then z), and it closes.
  const leg = (k) => { const i = r.segment.indexOf(k), j = r.segment.lastIndexOf(k); return [r.x[j] - r.x[i], r.z[j] - r.z[i]]; };
  const legs = [0, 1, 2, 3].map(leg);
  console.log(`# exp 2-2 relative replay legs (m): ${legs.map(([dx, dz]) => `(${dx.toFixed(2)}, ${dz.toFixed(2)})`).join(' ')}; ` +
    `end/path ${r.metrics.end_distance_over_path.toFixed(3)}; ${pts.length} points at ${scale.toFixed(1)} px/m`);
  assert.ok(legs[0][0] > 1 && legs[1][1] > 1 && legs[2][0] < -1 && legs[3][1] < -1, `legs ${JSON.stringify(legs)}`);
  assert.ok(r.metrics.end_distance_over_path < 0.35, `end/path ${r.metrics.end_distance_over_path}`);
  await page.locator('#plan-panel').screenshot({ path: `${shots}/classroom-plan-exp2-2.png` });

  // The dot and the 3D view show the same frame: pause at frame 123 by the scrub bar.
  await page.evaluate(() => { window.app.playback.pause(); const sc = document.getElementById('scrub'); sc.value = '123'; sc.dispatchEvent(new Event('input')); });
  await nextFrames();
  const dot = await page.evaluate(() => ({ f: window.app.playback.frame, d: window.appStatus.plan.dot,
    cx: Number(document.querySelector('#plan-host .dot').getAttribute('cx')), cy: Number(document.querySelector('#plan-host .dot').getAttribute('cy')) }));
  assert.equal(dot.f, 123);
  assert.equal(dot.d.frame, 123);
  assert.ok(Math.abs(dot.cx - pts[123][0]) < 0.11 && Math.abs(dot.cy - pts[123][1]) < 0.11, `dot ${dot.cx},${dot.cy} vs ${pts[123]}`);
  // The dot is drawn in its own SVG layer (moving it does not repaint the plan), laid exactly over the plan.
  const boxes = await page.evaluate(() => [...document.querySelectorAll('#plan-host svg')].map((e) => {
    const r = e.getBoundingClientRect();
    return [e.getAttribute('class'), r.x, r.y, r.width, r.height];
  }));
  assert.deepEqual(boxes.map((b) => b[0]), ['plan-svg', 'plan-dot']);
  assert.deepEqual(boxes[1].slice(1), boxes[0].slice(1), 'the dot layer lies over the plan');
  await page.evaluate(() => window.app.playback.play());

  // Training episode 1 and the last episode (the seed's pairs of figures).
  for (const which of ['first', 'last']) {
    await page.click(`#plan-${which}`);
    await idle();
    const e = await page.evaluate(async (which) => {
      const r = await window.app.worker.call('trainingEpisode', { which });
      const x = [], z = [];
      for (let f = 0; f < r.frames.frames; f++) { x.push(r.trajectory[f * 3]); z.push(r.trajectory[f * 3 + 2]); }
      return { x, z, episode: r.metrics.episode };
    }, which);
    const st = await status();
    assert.equal(st.plan.source, which);
    assertAffine(await svgPath('#plan-host'), e.x, e.z, `episode ${which}`);
    assert.equal(e.episode, which === 'first' ? 0 : 9999);
    await page.locator('#plan-panel').screenshot({ path: `${shots}/classroom-plan-${which}.png` });
  }
  await page.click('#plan-replay');
  await idle();
  assert.equal((await status()).plan.source, 'replay');

  // Downloads: the SVG is the panel's picture; the PNG is a PNG of twice its size.
  const [svgDl] = await Promise.all([page.waitForEvent('download'), page.click('#plan-svg')]);
  const svgText = readFileSync(await svgDl.path(), 'utf8');
  assert.match(svgText, /^<svg[^>]*xmlns="http:\/\/www.w3.org\/2000\/svg"/);
  assert.equal((svgText.match(/<polyline class="path/g) ?? []).length, segs.length);
  assert.equal((svgText.match(/<circle class="dot"/g) ?? []).length, 1, 'the downloaded plan holds the dot');
  const [pngDl] = await Promise.all([page.waitForEvent('download'), page.click('#plan-png')]);
  const png = readFileSync(await pngDl.path());
  assert.equal(png.subarray(1, 4).toString(), 'PNG');
  assert.equal(png.readUInt32BE(16), 840);  // 420 px wide, twice
  firstRun = { hash: s.hash, link: s.link.hash };
});

test('the lane graph: clips as rows, the playing edge highlighted, hover names clip + frame and the out-edges\' Q', async () => {
  const st = await status();
  assert.equal(st.graphView.layout, 'lanes');
  // The highlighted edge is the one the replay plays at the shown frame.
  await page.evaluate(() => window.app.playback.pause());
  await nextFrames();
  const cur = await page.evaluate(() => ({ current: window.appStatus.graphView.current, f: window.app.playback.frame }));
  const want = await page.evaluate(async (f) => {
    const r = await window.app.worker.call('rollout', { schedule: window.app.replayRows.text(), seed: Number(document.getElementById('t-seed').value) });
    return r.edge[f];
  }, cur.f);
  assert.ok(cur.current >= 0, 'an edge is highlighted');
  assert.equal(cur.current, want, `frame ${cur.f}: the replay plays edge ${want}`);
  // Yellow (#facc15) ink on the canvas: only the playing edge has it.
  const yellow = await page.evaluate(() => {
    const c = document.getElementById('graph-canvas');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (Math.abs(d[i] - 250) < 12 && Math.abs(d[i + 1] - 204) < 12 && d[i + 2] < 60) n++;
    return n;
  });
  assert.ok(yellow > 20, `${yellow} yellow pixels`);
  await page.locator('#graph-panel').screenshot({ path: `${shots}/classroom-lanes-playing.png` });
  // Hover a node that has a transition out: the tip names it and lists every out-edge with Q.
  const node = await page.evaluate(() => {
    const s = window.app.graphPanel.summary;
    const t = s.edges.find((e) => e.kind === 'transition');
    const p = window.app.graphPanel.layout.pos[t.from];
    const out = s.edges.filter((e) => e.from === t.from).length;
    return { id: t.from, x: p.x, y: p.y, out, clip: s.clips[s.nodes[t.from].clip].name, frame: s.nodes[t.from].frame };
  });
  await page.locator('#graph-canvas').scrollIntoViewIfNeeded();
  const box = await page.locator('#graph-canvas').boundingBox();
  await page.mouse.move(box.x + node.x, box.y + node.y);
  await page.waitForFunction(() => /Q -?\d/.test(window.appStatus.graphView.tip), null, { timeout: 10000 });
  const tip = (await status()).graphView.tip;
  assert.match(tip, new RegExp(`^node ${node.id}: ${node.clip}, frame ${node.frame}`));
  const qs = [...tip.matchAll(/Q (-?\d+\.\d+)/g)].map((m) => Number(m[1]));
  assert.equal(qs.length, node.out, tip);
  // The greedy star sits on the largest Q.
  const starred = tip.split('\n').filter((l) => l.includes('★'));
  assert.equal(starred.length, 1, tip);
  assert.equal(Number(/Q (-?\d+\.\d+)/.exec(starred[0])[1]), Math.max(...qs));
  assert.ok(await page.locator('#graph-tip').isVisible());
  await page.locator('#graph-panel').screenshot({ path: `${shots}/classroom-lanes-hover.png` });
  await page.mouse.move(0, 0);
  // What the SCC prune cut is said and drawn grey.
  assert.match(await page.textContent('#graph-note'), /the SCC prune cut \d+ nodes and \d+ edges \(grey\)/);
  // The force layout stays as an option.
  await page.selectOption('#graph-layout', 'force');
  await nextFrames();
  assert.equal((await status()).graphView.layout, 'force');
  await page.selectOption('#graph-layout', 'lanes');
  await page.evaluate(() => window.app.playback.play());
});

test('clicking a red cross of the grid previews that transition: D and θ, x0, z0 beside it, windows then the blend', async () => {
  const e = await page.evaluate(() => {
    const s = window.app.graphPanel.summary;
    const i = s.edges.findIndex((e) => e.kind === 'transition');
    const px = window.app.gridView.pixelOfEdge(s.edges[i]);
    const c = document.getElementById('grid-canvas');
    return { i, edge: s.edges[i], ...px, w: c.width, h: c.height };
  });
  await page.locator('#grid-canvas').scrollIntoViewIfNeeded();
  const box = await page.locator('#grid-canvas').boundingBox();
  await page.mouse.click(box.x + ((e.px + 0.5) / e.w) * box.width, box.y + ((e.py + 0.5) / e.h) * box.height);
  await page.waitForFunction(() => window.appStatus.preview, null, { timeout: 20000 });
  await idle();
  const s = await status();
  assert.equal(s.preview.edge, e.i, `preview ${JSON.stringify(s.preview)}`);
  assert.equal(s.preview.frame_a, e.edge.a_first);
  assert.equal(s.preview.frame_b, e.edge.b_last);
  // The build's own distance for this transition (the graph summary), to the bit.
  assert.equal(s.preview.distance, e.edge.distance);
  assert.equal(s.clip.frames, s.preview.windowFrames + s.preview.blended_frames);
  assert.equal(s.clip.overlay, s.preview.windowFrames);
  const info = await page.textContent('#preview-info');
  assert.match(info, /Eq\. 1 distance D/);
  assert.match(info, /alignment θ-?\d+\.\d+°/);
  assert.match(info, /x₀, z₀-?\d+\.\d{3} m, -?\d+\.\d{3} m/);
  await page.waitForTimeout(700);
  await page.locator('#view-panel').screenshot({ path: `${shots}/classroom-preview-view.png` });
  await page.locator('#preview-panel').screenshot({ path: `${shots}/classroom-preview-info.png` });
  await page.locator('#grid-panel').screenshot({ path: `${shots}/classroom-grid.png` });
  // Shapes as well as colours: a cross at a transition (its diagonal inked), a ring at a minimum.
  const shape = await page.evaluate(({ px, py }) => {
    const g = document.getElementById('grid-canvas').getContext('2d');
    const red = (x, y) => { const d = g.getImageData(x, y, 1, 1).data; return d[0] > 150 && d[1] < 90; };
    return { diag: [[-2, -2], [2, 2], [2, -2], [-2, 2]].filter(([dx, dy]) => red(px + dx, py + dy)).length,
      side: [[-3, 0], [3, 0], [0, -3], [0, 3]].filter(([dx, dy]) => red(px + dx, py + dy)).length };
  }, e);
  assert.ok(shape.diag >= 3, `cross diagonal ${JSON.stringify(shape)}`);
});

test('the paper\'s experiments in the page equal the CLI\'s `experiment paper` for the same inputs and seed', async (t) => {
  const cli = process.env.MOGRAPH_CLI ?? resolve(repoRoot, 'build/release/mograph');
  if (!existsSync(cli)) {
    if (process.env.MOGRAPH_REQUIRE_DATA === '1') throw new Error(`native CLI missing (${cli})`);
    return t.skip('native CLI not built (build/release/mograph)');
  }
  // Two ratios: at 0.5 the selection cut falls among many near-equal distances, so this also checks
  // that the graph built in WASM is the native one bit for bit.
  await page.fill('#x-ratios', '0.2,0.5');
  await page.fill('#x-seeds', '2');
  await page.fill('#x-seed', '3');
  await page.fill('#x-episodes', '300');
  await page.fill('#x-steps', '50');
  const seen = [];
  await page.exposeFunction('__progress', (f) => seen.push(f));
  await page.evaluate(() => {
    const bar = document.getElementById('x-progress');
    new MutationObserver(() => window.__progress(bar.style.width)).observe(bar, { attributes: true });
  });
  await page.click('#x-run');
  await page.waitForFunction(() => window.appStatus.experiments.summary || window.appStatus.experiments.error, null, { timeout: 240000 });
  await idle();
  const s = await status();
  assert.equal(s.experiments.error, null);
  const widths = [...new Set(seen)];
  assert.ok(widths.length >= 3, `progress bar widths ${widths.join(' ')}`);
  const dir = mkdtempSync(join(tmpdir(), 'mograph-x-'));
  try {
    execFileSync(cli, ['experiment', 'paper', '--seeds', '2', '--seed', '3', '--episodes', '300', '--steps', '50',
      '--ratios', '0.2', '0.5', '-q', '--out', dir], { encoding: 'utf8' });
    const want = JSON.parse(readFileSync(join(dir, 'summary.json'), 'utf8'));
    const got = s.experiments.summary;
    assert.equal(got.configs.length, 24);
    assert.deepEqual(got.configs.map((c) => c.id), want.configs.map((c) => c.id));
    for (let k = 0; k < want.configs.length; k++) {
      assert.deepEqual(got.configs[k].stats, want.configs[k].stats, `stats of ${want.configs[k].id}`);
      assert.deepEqual(got.configs[k].q_hashes, want.configs[k].q_hashes, `Q hashes of ${want.configs[k].id}`);
    }
    assert.deepEqual(got.graphs, want.graphs);
    // The table the page shows carries the same numbers (the markdown table beside the CLI's).
    const table = readFileSync(join(dir, 'table.md'), 'utf8');
    assert.equal(s.experiments.table, table);
    // The CLI's summary.json handed to the page: every number marked equal.
    writeFileSync(join(dir, 'cli-summary.json'), JSON.stringify(want));
    await page.setInputFiles('#x-cli', join(dir, 'cli-summary.json'));
    await page.waitForFunction(() => window.appStatus.experiments.cli, null, { timeout: 10000 });
    const c = (await status()).experiments.cli;
    assert.ok(c.cells >= 24 * 6, `${c.cells} cells`);  // six headline numbers per configuration at least
    assert.equal(c.equal, c.cells);
    console.log(`# experiments: ${got.configs.length} configs x 2 seeds in ${s.experiments.seconds.toFixed(1)} s in the worker; ${c.equal}/${c.cells} cells equal the CLI's`);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
  assert.equal(await page.locator('#x-multiples figure svg').count(), 24);
  await page.locator('#experiments-panel').screenshot({ path: `${shots}/classroom-experiments.png` });
  await page.click('input[name="x-figure"][value="last"]');
  assert.equal((await status()).experiments.multiples.which, 'last');
});

test('compare runs: every run is kept, two side by side with what differs marked', async () => {
  await page.selectOption('#t-mode', 'paper');
  await page.click('#train-button');
  await idle();
  const s = await status();
  assert.equal(s.compare.runs.length, 2);
  assert.deepEqual(s.compare.runs.map((r) => r.mode), ['relative', 'paper']);
  assert.deepEqual(s.compare.shown, [1, 2]);
  assert.ok(s.compare.differing.includes('mode · start · seed'), s.compare.differing.join(', '));
  assert.ok(s.compare.differing.includes('Q-table'));
  assert.equal(await page.locator('#cmp-view .cmp-col svg').count(), 2);
  await page.locator('#compare-panel').screenshot({ path: `${shots}/classroom-compare.png` });
  // Either order, any pair.
  await page.selectOption('#cmp-a', '1');
  await page.selectOption('#cmp-b', '0');
  assert.deepEqual((await status()).compare.shown, [2, 1]);
});

test('the link rebuilds and retrains to the same Q-table hash', async () => {
  assert.ok(firstRun?.link, 'the plan test trained first');
  assert.match(firstRun.link, /data=walker/);
  assert.match(decodeURIComponent(firstRun.link), /train=2500:\+x,2500:\+z,2500:-x,2500:-z/);
  assert.match(firstRun.link, /mode=relative/);
  const p2 = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  watch(p2);
  await p2.goto(`${base}#${firstRun.link}`);
  await p2.waitForFunction(() => window.appStatus?.ready || window.appStatus?.error, null, { timeout: 240000 });
  const s = await status(p2);
  assert.equal(s.error, null);
  assert.equal(s.link.opened ?? s.link.hash, firstRun.link);
  assert.equal(s.hash, firstRun.hash, 'the same Q-table hash');
  assert.equal(await p2.inputValue('#t-mode'), 'relative');
  console.log(`# link round trip: Q-table ${s.hash} = ${firstRun.hash}`);
  await p2.close();
});

test('phone width 390 px: the panels stack, nothing runs off the side', async () => {
  const p3 = await browser.newPage({ viewport: { width: 390, height: 844 }, deviceScaleFactor: 1 });
  watch(p3);
  await p3.goto(base);
  await p3.waitForFunction(() => window.appStatus?.ready || window.appStatus?.error, null, { timeout: 60000 });
  const geo = await p3.evaluate(() => {
    const r = (id) => document.getElementById(id).getBoundingClientRect();
    return { scroll: document.documentElement.scrollWidth, plan: r('plan-panel'), graph: r('graph-panel'), data: r('data-panel'), view: r('view-panel'), x: r('experiments-panel') };
  });
  assert.ok(geo.scroll <= 391, `page scrolls sideways: ${geo.scroll} px`);
  for (const k of ['plan', 'graph', 'data', 'view', 'x']) assert.ok(geo[k].right <= 391 && geo[k].left >= -1, `${k} ${JSON.stringify(geo[k])}`);
  assert.ok(geo.graph.top >= geo.plan.bottom - 1, 'graph below the plan view');
  await p3.screenshot({ path: `${shots}/classroom-phone.png`, fullPage: true });
  await p3.screenshot({ path: `${shots}/classroom-phone-top.png` });
  await p3.close();
});

test('every control is reached by the keyboard with a visible focus', async () => {
  const ids = ['walker-button', 'build-button', 'train-button', 'plan-replay', 'plan-svg', 'graph-layout', 'graph-canvas', 'grid-canvas', 'preview-select', 'x-run', 'cmp-a', 'share-button'];
  const reached = new Set();
  await page.evaluate(() => document.activeElement?.blur());
  await page.focus('h1').catch(() => {});
  for (let i = 0; i < 200 && reached.size < ids.length; i++) {
    await page.keyboard.press('Tab');
    const f = await page.evaluate(() => {
      const a = document.activeElement;
      const cs = getComputedStyle(a);
      return { id: a.id, outline: cs.outlineStyle, width: parseFloat(cs.outlineWidth) };
    });
    if (ids.includes(f.id)) {
      assert.ok(f.outline !== 'none' && f.width >= 2, `${f.id}: focus outline ${f.outline} ${f.width}`);
      reached.add(f.id);
    }
  }
  assert.deepEqual(ids.filter((id) => !reached.has(id)), [], 'not reached by Tab');
  // The grid from the keyboard: the preview list plays a transition.
  await page.focus('#preview-select');
  await page.keyboard.press('ArrowDown');
  await page.waitForFunction(() => window.appStatus.preview && window.appStatus.busy === null, null, { timeout: 20000 });
});

test('no page errors, and the idle page leaves the worker alone', async () => {
  await idle();
  await page.waitForTimeout(300);
  const a = await page.evaluate(() => window.app.worker.call('stats'));
  const m0 = await page.evaluate(() => window.appStatus.workerMessages);
  await page.waitForTimeout(3000);
  const b = await page.evaluate(() => window.app.worker.call('stats'));
  const m1 = await page.evaluate(() => window.appStatus.workerMessages);
  console.log(`# idle 3 s: worker messages +${b.messages - a.messages}, timer wake-ups +${b.wakeups - a.wakeups}, busy +${(b.busyMs - a.busyMs).toFixed(2)} ms`);
  assert.equal(b.messages - a.messages, 1, 'only the stats call itself');
  assert.equal(b.wakeups - a.wakeups, 0);
  assert.ok(b.busyMs - a.busyMs < 5);
  assert.ok(m1 - m0 <= 2, `${m1 - m0} messages from the worker`);
  assert.deepEqual(pageErrors, []);
});
