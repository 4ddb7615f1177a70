// End to end: the paper's experiment in lockstep with `--view`, the page in Debian's headless
// Chromium (playwright-core), then `selfmotion replay` over the run's recording.
//
// Checks, live and in replay: WebSocket frames arrive; the canvas is not blank (pixels differ
// from the background); the panel's closest approach (the least min_distance over every
// DistanceReport of the run) matches the run summary within 1 mm, both the controller's
// (controller_min_distance_m: the same reports, seen by the controller) and the simulator's true
// minimum (min_distance_m: MuJoCo's geometry, an independent measure). Saves screenshots: the
// live one at the smallest d_min the page showed, the replay one at the closest approach.
//
// Environment (set by CTest): SELFMOTION_CLI, SELFMOTION_SOURCE_DIR, VIEWER_NODE_MODULES, OUT_DIR,
// SELFMOTION_DOMAIN. Ports: HTTP 47800 (live) and 47801 (replay), UDP 47820 / 47821.
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';

const require = createRequire(path.join(process.env.VIEWER_NODE_MODULES, '..', 'package.json'));
const { chromium } = require('playwright-core');

const cli = process.env.SELFMOTION_CLI;
const src = process.env.SELFMOTION_SOURCE_DIR;
const out = process.env.OUT_DIR;
const recording = path.join(out, 'recording');
const summaryFile = path.join(out, 'summary.json');
const BACKGROUND = [0x1b, 0x1f, 0x24];
let failures = 0, passes = 0;

function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (ok) passes++; else failures++;
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function start(args, log) {
  const child = spawn(cli, args, { env: process.env, stdio: ['ignore', 'pipe', 'pipe'] });
  const file = fs.createWriteStream(path.join(out, log));
  child.stdout.pipe(file);
  child.stderr.pipe(file);
  child.done = new Promise((resolve) => child.on('exit', (code) => resolve(code)));
  return child;
}

async function waitForPage(url, child, seconds) {
  const until = Date.now() + seconds * 1000;
  while (Date.now() < until) {
    if (child.exitCode !== null) return false;
    try { if ((await fetch(url)).ok) return true; } catch { /* not listening yet */ }
    await sleep(200);
  }
  return false;
}

// Pixels of the WebGL canvas (preserveDrawingBuffer) that differ from the background.
async function nonBackgroundFraction(page) {
  return page.evaluate((bg) => {
    const gl = document.querySelector('#view canvas');
    const c = document.createElement('canvas');
    c.width = gl.width; c.height = gl.height;
    const g = c.getContext('2d');
    g.drawImage(gl, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let differ = 0;
    for (let i = 0; i < d.length; i += 4) {
      if (Math.abs(d[i] - bg[0]) + Math.abs(d[i + 1] - bg[1]) + Math.abs(d[i + 2] - bg[2]) > 24) differ++;
    }
    return differ / (d.length / 4);
  }, BACKGROUND);
}

const value = (page, id) => page.evaluate((i) => {
  const v = document.getElementById(i).dataset.value;
  return v === undefined || v === '' ? null : Number(v);
}, id);

async function openPage(browser, url) {
  const page = await browser.newPage();
  const ws = { frames: 0 };
  page.on('websocket', (socket) => socket.on('framereceived', () => ws.frames++));
  page.on('pageerror', (e) => console.log(`page error: ${e.message}`));
  await page.goto(url);
  return { page, ws };
}

async function live(browser) {
  fs.rmSync(recording, { recursive: true, force: true });
  const run = start([
    'run', path.join(src, 'configs/solar_panel.yaml'), '--view', '--summary', summaryFile,
    '--set', 'viewer.port=47800', '--set', 'sim.local_port=47820', '--set', 'sim.peer_port=47821',
    '--set', 'driver.local_port=47821', '--set', 'driver.peer_port=47820', '--set', 'task.settle_s=0.5',
    '--set', `recorder.output_dir=${JSON.stringify(recording)}`, '--duration', '150',
  ], 'run.log');
  check(await waitForPage('http://127.0.0.1:47800/', run, 60), 'live: the page is served on 127.0.0.1:47800');
  const { page, ws } = await openPage(browser, 'http://127.0.0.1:47800/');
  let lowest = Infinity, blank = 0;
  while (run.exitCode === null) {
    await sleep(100);
    const d = await value(page, 'd-min').catch(() => null);
    if (d !== null && d < lowest - 1e-4 && run.exitCode === null) {
      lowest = d;
      await page.screenshot({ path: path.join(out, 'viewer_live.png') }).catch(() => {});
    }
    const frames = await page.evaluate(() => window.viewerState.frames).catch(() => 0);
    if (frames > 10 && blank < 0.01) blank = await nonBackgroundFraction(page).catch(() => 0);
  }
  if (blank < 0.01) blank = await nonBackgroundFraction(page);
  const code = await run.done;
  check(code === 0, `live: the run exits 0 (got ${code})`);
  const frames = await page.evaluate(() => window.viewerState.frames);
  // The run is lockstep and as fast as the machine: the page sees what is left of it once
  // Chromium has loaded it (62 to 725 'frame' messages in the runs measured, at 30 a second).
  check(ws.frames > 10 && frames > 10, `live: WebSocket frames arrive (${ws.frames} frames, ${frames} of them 'frame')`);
  const voxels = await page.evaluate(() => window.viewerState.voxels);
  console.log(`     map voxel messages: ${voxels}`);
  check(blank > 0.01, `live: the canvas is not blank (${(100 * blank).toFixed(1)} % of pixels differ from the background)`);
  const closest = await value(page, 'closest');
  const summary = JSON.parse(fs.readFileSync(summaryFile, 'utf8'));
  const mm = (x) => (x * 1e3).toFixed(3);
  console.log(`     page closest ${mm(closest)} mm; summary controller_min_distance_m ${mm(summary.controller_min_distance_m)} mm, ` +
              `min_distance_m (truth) ${mm(summary.min_distance_m)} mm, viewer.closest_distance_m ${mm(summary['viewer.closest_distance_m'])} mm; ` +
              `lowest d_min seen on the page ${mm(lowest)} mm`);
  check(closest !== null && Math.abs(closest - summary.controller_min_distance_m) < 1e-3,
        'live: the panel\'s closest approach matches the summary\'s controller_min_distance_m within 1 mm');
  check(closest !== null && Math.abs(closest - summary.min_distance_m) < 1e-3,
        'live: the panel\'s closest approach matches the summary\'s true min_distance_m within 1 mm');
  await page.close();
  return summary;
}

async function replay(browser, summary) {
  const server = start(['replay', recording, '--graph', path.join(src, 'configs/solar_panel.yaml'),
                        '--port', '47801', '--speed', '4', '--duration', '90'], 'replay.log');
  check(await waitForPage('http://127.0.0.1:47801/', server, 30), 'replay: the page is served on 127.0.0.1:47801');
  const { page, ws } = await openPage(browser, 'http://127.0.0.1:47801/');
  await page.waitForFunction(() => window.viewerState.frames > 10, null, { timeout: 30000 });
  const hello = await page.evaluate(() => window.viewerState.hello);
  const t = hello.replay.closest.t;
  await page.evaluate((at) => { window.viewerSend({ cmd: 'pause' }); window.viewerSend({ cmd: 'seek', t: at }); }, t);
  await page.waitForFunction((at) => {
    const l = window.viewerState.last;
    return l && l.replay && !l.replay.playing && Math.abs(l.replay.t - at) < 0.05;
  }, t, { timeout: 20000 });
  await sleep(500);
  await page.screenshot({ path: path.join(out, 'viewer_replay.png') });
  const blank = await nonBackgroundFraction(page);
  check(blank > 0.01, `replay: the canvas is not blank (${(100 * blank).toFixed(1)} % of pixels differ)`);
  check(ws.frames > 10, `replay: WebSocket frames arrive (${ws.frames})`);
  const closest = await value(page, 'closest');
  console.log(`     replay closest ${(closest * 1e3).toFixed(3)} mm at ${t.toFixed(3)} s (seeked there)`);
  check(Math.abs(closest - summary.controller_min_distance_m) < 1e-3,
        'replay: the panel\'s closest approach matches the summary\'s controller_min_distance_m within 1 mm');
  check(Math.abs(closest - summary.min_distance_m) < 1e-3,
        'replay: the panel\'s closest approach matches the summary\'s true min_distance_m within 1 mm');
  await page.close();
  server.kill('SIGTERM');
  check((await server.done) === 0, 'replay: the server stops cleanly on SIGTERM');
}

// A fresh profile folder: playwright passes it as --user-data-dir.
const browser = await chromium.launchPersistentContext(fs.mkdtempSync(path.join(out, 'chromium-')), {
  executablePath: '/usr/bin/chromium',
  headless: true,
  viewport: { width: 1280, height: 800 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync',
         // WebGL without a GPU: ANGLE on SwiftShader, which Chromium wants asked for by name.
         '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
try {
  const summary = await live(browser);
  await replay(browser, summary);
} catch (e) {
  check(false, `unexpected: ${e.stack || e}`);
} finally {
  await browser.close();
}
console.log(`${passes} passed, ${failures} failed`);
process.exit(failures ? 1 : 0);
