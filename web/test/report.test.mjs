// Browser tests of csqmi's HTML run reports, in Debian's chromium (headless, SwiftShader WebGL),
// driven by puppeteer-core. Run by tests/report/test_report_browser.sh, which makes the runs and
// sets the environment:
//   CSQMI            the csqmi binary (the oracle: `csqmi report DIR --dump-counts --at T`)
//   REPORT_EXPLORE   an explore run directory with report.html
//   REPORT_PLAN      a plan run directory with report.html
//   REPORT_OLD       an explore run directory without map_history.bin (an older run)
//   REPORT_COMPARE   a compare directory with index.html (optional)
//   REPORT_SCREENSHOT  where to save the explore report's screenshot (optional)
//   CHROMIUM         the browser (default /usr/bin/chromium)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { readFileSync, writeFileSync } from 'node:fs';
import { pathToFileURL } from 'node:url';
import puppeteer from 'puppeteer-core';

const env = process.env;
let browser;

before(async () => {
  browser = await puppeteer.launch({
    executablePath: env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    // Recent Chromium no longer falls back to SwiftShader (software WebGL) by itself.
    args: ['--no-sandbox', '--enable-unsafe-swiftshader', '--use-angle=swiftshader', '--window-size=1400,900'],
  });
});
after(async () => {
  if (browser) await browser.close();
});

/**
 * Opens a report: every console error and page error is collected, and every request other than
 * the page's own file, data: and blob: is recorded and refused (request interception).
 */
async function open(file) {
  const page = await browser.newPage();
  await page.setViewport({ width: 1400, height: 900 });
  const errors = [], foreign = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  const url = pathToFileURL(file).href;
  await page.setRequestInterception(true);
  page.on('request', (r) => {
    const u = r.url();
    if (u === url || u.startsWith('data:') || u.startsWith('blob:')) r.continue();
    else { foreign.push(u); r.abort(); }
  });
  await page.goto(url, { waitUntil: 'load', timeout: 120000 });
  await page.waitForFunction(() => document.body.dataset.ready, { timeout: 120000 });
  const ready = await page.evaluate(() => document.body.dataset.ready);
  return { page, errors, foreign, ready };
}

function dumpCounts(dir, t) {
  const out = execFileSync(env.CSQMI, ['report', dir, '--dump-counts', '--at', String(t)], { encoding: 'utf8' });
  const [header, row] = out.trim().split('\n');
  assert.equal(header, 't_s,known,occupied');
  const [ts, known, occupied] = row.split(',').map(Number);
  return { t_s: ts, known, occupied };
}

/** Pixel variance of a PNG screenshot, decoded by the browser in a page of its own. */
async function pixelStats(png) {
  const p = await browser.newPage();
  const stats = await p.evaluate(async (b64) => {
    const img = new Image();
    img.src = 'data:image/png;base64,' + b64;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width; c.height = img.height;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let n = 0, s = 0, s2 = 0;
    const distinct = new Set();
    for (let i = 0; i < d.length; i += 4) {
      const v = 0.299 * d[i] + 0.587 * d[i + 1] + 0.114 * d[i + 2];
      s += v; s2 += v * v; ++n;
      if (distinct.size < 5000) distinct.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
    }
    const mean = s / n;
    return { variance: s2 / n - mean * mean, colours: distinct.size, width: c.width, height: c.height };
  }, Buffer.from(png).toString('base64'));
  await p.close();
  return stats;
}

/** Moves the time slider with the mouse to a fraction of its width. */
async function clickSlider(page, fraction) {
  const el = await page.$('#time');
  const b = await el.boundingBox();
  await page.mouse.click(b.x + 8 + fraction * (b.width - 16), b.y + b.height / 2);
  return page.evaluate(() => window.csqmiReport.state());
}

test('explore report: WebGL2, no console error, no request but data:/blob:, canvas not blank', async () => {
  const { page, errors, foreign, ready } = await open(`${env.REPORT_EXPLORE}/report.html`);
  assert.equal(ready, '1', 'the page did not finish loading: ' + errors.join('\n'));
  assert.deepEqual(errors, []);
  assert.equal(await page.evaluate(() => window.csqmiReport.webgl2), true, 'no WebGL2 context');
  const st = await page.evaluate(() => window.csqmiReport.state());
  assert.equal(st.replay, true);
  assert.ok(st.occupied_drawn > 100, `only ${st.occupied_drawn} occupied voxels drawn`);
  const canvas = await page.$('#view');
  const png = await canvas.screenshot({ type: 'png' });
  const px = await pixelStats(png);
  assert.ok(px.variance > 50 && px.colours > 50, `the canvas looks blank: ${JSON.stringify(px)}`);
  if (env.REPORT_SCREENSHOT) writeFileSync(env.REPORT_SCREENSHOT, await page.screenshot({ type: 'png' }));
  assert.deepEqual(foreign, [], 'requests other than data:/blob:');
  await page.close();
});

test('explore report: after the slider moves, the drawn map matches csqmi report --dump-counts', async () => {
  const { page, errors, foreign } = await open(`${env.REPORT_EXPLORE}/report.html`);
  const seen = [];
  for (const f of [0.08, 0.3, 0.55, 0.8, 1.0]) {
    const st = await clickSlider(page, f);
    const want = dumpCounts(env.REPORT_EXPLORE, st.t_s);
    assert.equal(want.t_s, st.t_s);
    assert.equal(st.occupied_drawn, want.occupied, `occupied at t = ${st.t_s}`);
    assert.equal(st.known_drawn, want.known, `known at t = ${st.t_s}`);
    seen.push(st);
  }
  // The slider really moved through time: the map grew.
  assert.ok(seen[0].t_s < seen[4].t_s);
  assert.ok(seen[0].known_drawn < seen[4].known_drawn, JSON.stringify(seen));
  // Free voxels on: every known cell not occupied is drawn as a point.
  await page.click('#show-free');
  const st = await page.evaluate(() => window.csqmiReport.state());
  assert.equal(st.free_drawn, st.known_drawn - st.occupied_drawn);
  assert.deepEqual(errors, []);
  assert.deepEqual(foreign, []);
  await page.close();
});

test('explore report: the step panel shows the step at the slider time with every steps.csv column', async () => {
  const { page, errors } = await open(`${env.REPORT_EXPLORE}/report.html`);
  const st = await clickSlider(page, 0.6);
  const steps = readFileSync(`${env.REPORT_EXPLORE}/steps.csv`, 'utf8').trim().split('\n');
  const header = steps[0].split(',');
  const times = steps.slice(1).map((l) => Number(l.split(',')[header.indexOf('time_s')]));
  let k = -1;
  times.forEach((t, i) => { if (t <= st.t_s) k = i; });
  assert.equal(st.step, k);
  const text = await page.$eval('#step', (e) => e.textContent);
  if (k >= 0) {
    // Columns the page has no label for still appear by name.
    for (const c of ['wall_total_s', 'view_pose_samples', 'clusters_without_view_pose']) assert.ok(text.includes(c), c);
    const cands = readFileSync(`${env.REPORT_EXPLORE}/step_candidates.csv`, 'utf8').trim().split('\n').slice(1)
      .filter((l) => l.split(',')[0] === String(k)).length;
    assert.equal(st.candidates_drawn, cands);
  }
  assert.deepEqual(errors, []);
  await page.close();
});

test('plan report: every candidate drawn, no console error, no foreign request', async () => {
  const { page, errors, foreign, ready } = await open(`${env.REPORT_PLAN}/report.html`);
  assert.equal(ready, '1', errors.join('\n'));
  const st = await page.evaluate(() => window.csqmiReport.state());
  const rows = readFileSync(`${env.REPORT_PLAN}/candidates.csv`, 'utf8').trim().split('\n').length - 1;
  assert.equal(st.kind, 'plan');
  assert.equal(st.candidates_drawn, rows);
  assert.equal(st.occupied_drawn, dumpCounts(env.REPORT_PLAN, 0).occupied);
  const clusters = readFileSync(`${env.REPORT_PLAN}/clusters.csv`, 'utf8').trim().split('\n').length - 1;
  assert.equal(st.clusters_drawn, clusters);
  // Clicking a candidate's table row shows its whole candidates.csv row.
  await page.click('#step tbody tr[data-k]');
  const detail = await page.$eval('#candidate', (e) => e.textContent);
  assert.ok(detail.includes('cluster_cells') && detail.includes('reason'), detail);
  assert.deepEqual(errors, []);
  assert.deepEqual(foreign, []);
  await page.close();
});

test('older run directory (no map_history.bin): the final map, whatever the time', async () => {
  const { page, errors, foreign } = await open(`${env.REPORT_OLD}/report.html`);
  const st0 = await clickSlider(page, 0.0);
  const st1 = await clickSlider(page, 1.0);
  assert.equal(st0.replay, false);
  const want = dumpCounts(env.REPORT_OLD, st0.t_s);
  assert.equal(st0.occupied_drawn, want.occupied);
  assert.equal(st1.occupied_drawn, want.occupied);
  assert.deepEqual(errors, []);
  assert.deepEqual(foreign, []);
  await page.close();
});

test('compare index: links to every run report, no console error', { skip: !env.REPORT_COMPARE }, async () => {
  const { page, errors, foreign } = await open(`${env.REPORT_COMPARE}/index.html`);
  const runs = JSON.parse(readFileSync(`${env.REPORT_COMPARE}/runs.json`, 'utf8'));
  const links = await page.$$eval('#runs a', (as) => as.map((a) => a.getAttribute('href')));
  assert.equal(links.length, runs.length);
  for (const r of runs) assert.ok(links.includes(`seed${r.seed}_${r.policy}/report.html`));
  assert.deepEqual(errors, []);
  assert.deepEqual(foreign, []);
  await page.close();
});
