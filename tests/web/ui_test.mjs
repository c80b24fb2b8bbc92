// The web UI in a real browser: Playwright (playwright-core) drives Debian's chromium
// headless against `coveritd --dry-run` on a free port with a temporary data folder.
// It makes a project from the bundled bunny, places seeds (the chart count changes; the
// time from the click to the new charts on screen is measured and reported, not
// asserted), brushes a seam (every hard edge ends up a chart boundary), drags a patch on
// the layout (onto another: refused; into free space: moved), plays the fold animation,
// and sends a cut to the simulated cutter, which finishes. Screenshots go to --out.
//
//   node tests/web/ui_test.mjs --coveritd BIN --web-dir DIR --models-dir DIR --web-src web/ --out DIR [--with-print 1]
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';

const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
for (const k of ['coveritd', 'web-dir', 'models-dir', 'web-src', 'out'])
  if (!args[k]) { console.error(`ui_test: --${k} is required`); process.exit(2); }
const chromiumPath = args.chromium || '/usr/bin/chromium';
const { chromium } = createRequire(resolve(args['web-src'], 'package.json'))('playwright-core');

const out = resolve(args.out);
mkdirSync(out, { recursive: true });
const data = mkdtempSync(join(tmpdir(), 'coverit-web-'));
writeFileSync(join(data, 'cfg.json'), JSON.stringify({ devices: { cutter: 'sim:silhouette-cameo-4', printer: 'sim:generic-marlin2' }, sim_speed: 400 }));

let failures = 0;
function check(cond, what) {
  console.log(`${cond ? 'ok  ' : 'FAIL'} ${what}`);
  if (!cond) failures++;
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

const daemon = spawn(args.coveritd, ['--config', join(data, 'cfg.json'), '--port', '0', '--data-dir', data, '--dry-run',
  '--web-dir', args['web-dir'], '--models-dir', args['models-dir']], { stdio: ['ignore', 'inherit', 'pipe'] });
let daemonLog = '';
daemon.stderr.on('data', (d) => { daemonLog += d; });
let browser = null;

async function main() {
  const t0 = Date.now();
  while (!existsSync(join(data, 'port')) && Date.now() - t0 < 20000) await sleep(50);
  if (!existsSync(join(data, 'port'))) throw new Error('coveritd did not start: ' + daemonLog);
  const port = Number(readFileSync(join(data, 'port'), 'utf8'));
  const token = readFileSync(join(data, 'token'), 'utf8').trim();
  const base = `http://127.0.0.1:${port}`;

  browser = await chromium.launch({ executablePath: chromiumPath, headless: true,
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'] });
  const page = await browser.newPage({ viewport: { width: 1440, height: 900 } });
  const consoleErrors = [];
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  page.on('pageerror', (e) => consoleErrors.push(String(e)));

  // Without the token the UI asks for it.
  await page.goto(base + '/');
  await page.waitForSelector('#token-modal:not([hidden])', { timeout: 10000 });
  check(true, 'without a token the UI asks for it');
  await page.goto(base + `/#token=${token}`);
  await page.reload();
  await page.waitForSelector('body[data-ready="1"]', { timeout: 20000 });

  // A project from the bundled bunny.
  await page.click('#new-bunny');
  await page.waitForFunction(() => window.__coverit.charts && window.__coverit.project, null, { timeout: 60000 });
  const info = await page.evaluate(() => ({ faces: window.__coverit.project.faces, charts: window.__coverit.charts.charts }));
  check(info.faces === 3674, `bunny loaded (${info.faces} faces, ${info.charts} charts)`);

  // Points on the mesh: scan the canvas for pixels that hit it.
  const hits = await page.evaluate(() => {
    const v = window.__coverit.view;
    const r = v.canvas.getBoundingClientRect();
    const pts = [];
    for (let gy = 0.3; gy <= 0.7; gy += 0.05)
      for (let gx = 0.3; gx <= 0.7; gx += 0.05) {
        const x = r.left + gx * r.width, y = r.top + gy * r.height;
        const h = v.pick({ clientX: x, clientY: y });
        if (h && h.face !== undefined) pts.push({ x, y, gx, gy });
      }
    return pts;
  });
  check(hits.length > 10, `the bunny covers the view (${hits.length} probe points hit it)`);

  // Seeds: click, the charts change; click → new charts on screen is measured.
  await page.click('[data-tool=seed]');
  const latencies = [];
  let countChanged = false;
  const picks = [hits[Math.floor(hits.length / 2)], hits[0], hits[hits.length - 1], hits[Math.floor(hits.length / 4)], hits[Math.floor((3 * hits.length) / 4)]];
  for (const p of picks) {
    const before = await page.evaluate(() => ({ rev: window.__coverit.charts.revision, charts: window.__coverit.charts.charts }));
    await page.mouse.click(p.x, p.y);
    await page.waitForFunction((rev) => window.__coverit.charts.revision > rev && window.__coverit.lastSeedLatencyMs !== null && window.__coverit.latencies.length > 0, before.rev, { timeout: 20000 });
    await page.waitForFunction((n) => window.__coverit.latencies.length >= n, latencies.length + 1);
    const after = await page.evaluate(() => ({ charts: window.__coverit.charts.charts, ms: window.__coverit.lastSeedLatencyMs, seeds: window.__coverit.charts.constraints.seeds.length,
      parts: window.__coverit.latencies[window.__coverit.latencies.length - 1] }));
    latencies.push(after.ms);
    const shown = await page.textContent('#chart-count');
    if (after.charts !== before.charts && shown.startsWith(`${after.charts} `)) countChanged = true;
    console.log(`     seed ${after.seeds}: ${before.charts} → ${after.charts} charts, click → charts shown ${after.ms.toFixed(1)} ms ` +
      `(request ${after.parts.request_ms.toFixed(0)} ms of which segmentation ${after.parts.server_ms.toFixed(0)} ms, redraw ${(after.parts.apply_ms + after.parts.render_ms).toFixed(0)} ms)`);
  }
  check(countChanged, 'placing a seed changed the chart count shown');
  const seeds = await page.evaluate(() => window.__coverit.charts.constraints.seeds.length);
  check(seeds === picks.length, `${seeds} seeds placed`);

  // A seam brushed across the surface: every hard edge is a chart boundary.
  await page.click('[data-tool=seam]');
  const row = hits.filter((h) => Math.abs(h.gy - 0.5) < 0.03).sort((a, b) => a.x - b.x);
  const from = row[0] || hits[0], to = row[row.length - 1] || hits[hits.length - 1];
  const revBefore = await page.evaluate(() => window.__coverit.charts.revision);
  await page.mouse.move(from.x, from.y);
  await page.mouse.down();
  for (let i = 1; i <= 30; ++i) await page.mouse.move(from.x + ((to.x - from.x) * i) / 30, from.y + ((to.y - from.y) * i) / 30);
  await page.mouse.up();
  await page.waitForFunction((rev) => window.__coverit.charts.revision > rev, revBefore, { timeout: 20000 });
  const seam = await page.evaluate(() => {
    const c = window.__coverit.charts;
    const key = (a, b) => (a < b ? `${a}-${b}` : `${b}-${a}`);
    const seams = new Set();
    for (let i = 0; i < c.seam_edges.length; i += 2) seams.add(key(c.seam_edges[i], c.seam_edges[i + 1]));
    let crossed = 0;
    for (let i = 0; i < c.hard_edges.length; i += 2) if (!seams.has(key(c.hard_edges[i], c.hard_edges[i + 1]))) crossed++;
    return { hard: c.hard_edges.length / 2, crossed, seams: c.constraints.seams.length };
  });
  check(seam.seams === 1 && seam.hard > 3, `a seam brushed (${seam.hard} hard edges)`);
  check(seam.crossed === 0, `the seam is respected: no chart crosses it (${seam.crossed} crossed)`);
  await page.click('[data-tool=orbit]');
  await sleep(200);
  await page.screenshot({ path: join(out, '3d-view.png') });

  // Undo and redo of the seam.
  await page.click('#undo');
  await page.waitForFunction(() => window.__coverit.charts.constraints.seams.length === 0);
  await page.click('#redo');
  await page.waitForFunction(() => window.__coverit.charts.constraints.seams.length === 1);
  check(true, 'undo removes the seam, redo brings it back');

  // The layout: drag a patch onto another (refused), then into free space (moved).
  await page.click('[data-testid=layout-tab]');
  await page.waitForFunction(() => window.__coverit.layout && document.querySelectorAll('#layout-svg .part').length > 1, null, { timeout: 120000 });
  const L = await page.evaluate(() => window.__coverit.layout);
  check(L.parts.length === L.patches + 1, `layout of ${L.patches} patches, waste ${(L.waste * 100).toFixed(1)} %`);
  const screenOf = (x, y) => page.evaluate(([x, y]) => window.__coverit.layoutView.screenOf(x, y), [x, y]);
  const clearMsg = () => page.evaluate(() => { document.querySelector('#layout-msg').textContent = ''; });
  const centreOf = (part) => {
    let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
    for (const [x, y] of part.cut) { x0 = Math.min(x0, x); y0 = Math.min(y0, y); x1 = Math.max(x1, x); y1 = Math.max(y1, y); }
    return { x: (x0 + x1) / 2, y: (y0 + y1) / 2, x1 };
  };
  // The grab point must be inside the patch: its label position is.
  const grab = (part) => (part.label_pos ? { x: part.label_pos[0], y: part.label_pos[1] } : centreOf(part));
  const patches = L.parts.filter((p) => p.kind === 'patch').sort((a, b) => b.area_mm2 - a.area_mm2);
  const big = patches[0], other = patches[1];
  const g0 = grab(other), g1 = grab(big);
  let a = await screenOf(g0.x, g0.y), b = await screenOf(g1.x, g1.y);
  const dragTo = async (p, q, beforeDrop) => {
    await page.mouse.move(p.x, p.y);
    await page.mouse.down();
    for (let i = 1; i <= 10; ++i) await page.mouse.move(p.x + ((q.x - p.x) * i) / 10, p.y + ((q.y - p.y) * i) / 10);
    if (beforeDrop) await beforeDrop();
    await page.mouse.up();
  };
  await clearMsg();
  let liveOverlap = false;
  await dragTo(a, b, async () => {
    // Shown while dragging, before the drop.
    liveOverlap = await page.waitForSelector('#layout-svg .part.dragging.overlap', { timeout: 10000 }).then(() => true, () => false);
    await page.screenshot({ path: join(out, 'layout-dragging.png') });
  });
  check(liveOverlap, 'the overlap is shown while dragging');
  await page.waitForFunction(() => /Refused/.test(document.querySelector('#layout-msg').textContent), null, { timeout: 10000 });
  await page.screenshot({ path: join(out, 'layout-refused.png') });
  await sleep(1200);
  const still = await page.evaluate((i) => window.__coverit.layout.parts[i].translation, other.index);
  check(still[0] === other.translation[0] && still[1] === other.translation[1], `dropping patch #${other.label} on #${big.label} is refused and it stays`);
  // Free space: to the right of everything, the roll is open-ended.
  const rightmost = L.parts.slice().sort((p, q) => centreOf(q).x1 - centreOf(p).x1)[0];
  const gr = grab(rightmost);
  let moved = false;
  for (const [dx, dy] of [[25, 0], [40, 0], [60, 0], [25, 20], [25, -20]]) {
    a = await screenOf(gr.x, gr.y);
    b = await screenOf(gr.x + dx, gr.y + dy);
    const before = await page.evaluate((i) => JSON.stringify(window.__coverit.layout.parts[i].translation), rightmost.index);
    await clearMsg();
    await dragTo(a, b);
    await page.waitForFunction(() => /moved|Refused/.test(document.querySelector('#layout-msg').textContent), null, { timeout: 10000 });
    const after = await page.evaluate((i) => JSON.stringify(window.__coverit.layout.parts[i].translation), rightmost.index);
    if (after !== before) { moved = true; break; }
    await sleep(1000);
  }
  const L2 = await page.evaluate(() => window.__coverit.layout);
  check(moved, `dragging ${rightmost.kind === 'patch' ? 'patch #' + rightmost.label : 'the square'} into free space moves it (waste now ${(L2.waste * 100).toFixed(1)} %)`);
  const wasteShown = await page.textContent('#waste');
  check(wasteShown.includes((L2.waste * 100).toFixed(1)), `waste shown live: "${wasteShown}"`);
  await page.click('#renest');
  await page.waitForFunction(() => /Re-nested/.test(document.querySelector('#layout-msg').textContent), null, { timeout: 60000 });
  await sleep(200);
  await page.screenshot({ path: join(out, 'layout-view.png') });

  // The fold animation of every patch.
  await page.click('#play-all');
  await page.waitForSelector('#anim-bar:not([hidden])', { timeout: 60000 });
  await sleep(2500);
  await page.screenshot({ path: join(out, 'fold-animation.png') });
  await page.click('#anim-stop');

  // A cut on the simulated cutter, followed live to its end.
  await page.selectOption('#cut-device', 'cutter');
  await page.click('[data-testid=send-cut]');
  await page.waitForSelector('.job[data-state="running"], .job[data-state="done"]', { timeout: 60000 });
  await page.waitForSelector('.job[data-state="done"]', { timeout: 240000 });
  const job = await page.evaluate(() => [...window.__coverit.jobs.values()].find((j) => j.state === 'done'));
  check(job && job.kind === 'cut' && job.progress.paths_acked === job.progress.paths_total && job.progress.paths_total > 0,
    `cut job ${job?.id} done on the simulated cutter (${job?.progress.paths_acked}/${job?.progress.paths_total} paths)`);
  await page.screenshot({ path: join(out, 'jobs.png') });

  // The print (off in ctest: the offset of the bunny takes ~10–50 s on 2 cores): --with-print 1.
  if (args['with-print']) {
    await page.fill('#simplify', '3000');
    await page.click('#make-print');
    await page.waitForSelector('#print-files button', { timeout: 300000 });
    const pr = await page.textContent('#print-result');
    check(/faces/.test(pr), `print made: ${pr}`);
    await page.screenshot({ path: join(out, 'print.png') });
  }

  // The refused drop's 409 is logged by the browser as a failed resource: expected.
  const unexpected = consoleErrors.filter((e) => !/status of 409/.test(e));
  check(unexpected.length === 0, `no errors in the browser console${unexpected.length ? ': ' + unexpected.join(' | ') : ''}`);
  const sorted = latencies.slice().sort((x, y) => x - y);
  console.log(`seed click → new charts shown: median ${sorted[Math.floor(sorted.length / 2)].toFixed(1)} ms, max ${sorted[sorted.length - 1].toFixed(1)} ms over ${sorted.length} clicks (target < 300 ms, reported, not asserted)`);
  console.log(`screenshots: ${out}/{3d-view,layout-view,layout-dragging,layout-refused,fold-animation,jobs}.png`);
}

let code = 0;
try {
  await main();
} catch (e) {
  console.error('FAIL', e.stack || e);
  console.error(daemonLog);
  code = 1;
} finally {
  await browser?.close().catch(() => {});
  daemon.kill('SIGTERM');
  await new Promise((r) => { daemon.once('exit', r); setTimeout(r, 5000); });
  rmSync(data, { recursive: true, force: true });
}
if (failures) code = 1;
console.log(code ? 'ui_test: FAILED' : 'ui_test: passed');
process.exit(code);
