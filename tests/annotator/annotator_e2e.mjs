// End-to-end test of the annotator in a real headless Chromium: export a
// bundle of a synthetic rig sequence, serve it with `rir annotate serve`,
// draw polygons with the mouse, pick and type categories, join an
// instance, drag a vertex and undo, save, reload, and check the LabelMe
// JSON on disk. Leaves a screenshot for a human to look at.
//
//   node annotator_e2e.mjs --rir BIN --make-seq BIN --work DIR --shot PNG
import { spawn, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import assert from 'node:assert/strict';
import { chromium } from 'playwright-core';

const arg = (name) => {
  const i = process.argv.indexOf(`--${name}`);
  if (i < 0 || i + 1 >= process.argv.length) throw new Error(`missing --${name}`);
  return process.argv[i + 1];
};
const rir = arg('rir'), makeSeq = arg('make-seq'), work = arg('work'), shot = arg('shot');

function run(cmd, args) {
  const r = spawnSync(cmd, args, { encoding: 'utf8' });
  if (r.status !== 0) throw new Error(`${cmd} ${args.join(' ')} failed (${r.status}):\n${r.stdout}${r.stderr}`);
  return r.stdout;
}

// Starts the server on a free port; resolves with {proc, url}.
function serve(bundle) {
  return new Promise((resolve, reject) => {
    const proc = spawn(rir, ['annotate', 'serve', bundle, '--port', '0'], { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '';
    const timer = setTimeout(() => reject(new Error(`server did not start:\n${out}`)), 20000);
    const onData = (d) => {
      out += d;
      const m = out.match(/at (http:\/\/127\.0\.0\.1:\d+\/)/);
      if (m) { clearTimeout(timer); resolve({ proc, url: m[1] }); }
    };
    proc.stdout.on('data', onData);
    proc.stderr.on('data', onData);
    proc.on('exit', (code) => reject(new Error(`server exited (${code}):\n${out}`)));
  });
}

fs.rmSync(work, { recursive: true, force: true });
fs.mkdirSync(work, { recursive: true });
const seq = path.join(work, 'seq'), bundle = path.join(work, 'bundle');
run(makeSeq, [seq]);
console.log(run(rir, ['annotate', 'export', seq, '--out', bundle, '--stride', '2']).trim());
const { proc, url } = await serve(bundle);
const userData = fs.mkdtempSync(path.join(work, 'chromium-profile-'));
const context = await chromium.launchPersistentContext(userData, {
  executablePath: '/usr/bin/chromium',
  headless: true,
  viewport: { width: 1280, height: 800 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
let failed = false;
try {
  const page = context.pages()[0] || (await context.newPage());
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(url);
  await page.waitForSelector('body[data-ready="true"]', { timeout: 15000 });
  assert.equal(await page.textContent('#progress-text'), '0 / 4 done');

  // Image pixel -> page coordinates, from the page's own transform.
  const toPage = async (x, y) => page.evaluate(([x, y]) => {
    const r = document.getElementById('canvas').getBoundingClientRect();
    const [sx, sy] = window.RA.toScreen([x, y]);
    return [r.left + sx, r.top + sy];
  }, [x, y]);
  const click = async (x, y) => { const [px, py] = await toPage(x, y); await page.mouse.click(px, py); };
  const shapes = () => page.evaluate(() => window.RA.state.shapes);

  // 1. The red box of tick 0 (x 60..159, y 60..139), category from the list.
  await page.click('#cat-list li[data-category="box"]');
  for (const [x, y] of [[60, 60], [159, 60], [159, 139], [60, 139]]) await click(x, y);
  await page.keyboard.press('Enter');
  // 2. A new category typed by hand, for the blue disc; closed by clicking
  //    the first vertex.
  await page.fill('#cat-input', 'disc');
  await page.press('#cat-input', 'Enter');
  for (const [x, y] of [[240, 120], [270, 170], [210, 170]]) await click(x, y);
  await click(240, 120);
  // 3. A second part of the box's instance: select it, G, draw.
  await page.keyboard.down('Shift');  // mouse.click takes no modifiers
  await click(100, 100);
  await page.keyboard.up('Shift');
  assert.equal(await page.evaluate(() => window.RA.state.selected), 0);
  await page.keyboard.press('g');
  for (const [x, y] of [[20, 200], [50, 200], [35, 225]]) await click(x, y);
  await page.keyboard.press('Enter');
  let s = await shapes();
  assert.equal(s.length, 3);
  assert.equal(s[2].group_id, s[0].group_id, 'joined instance shares group_id');
  assert.notEqual(s[1].group_id, s[0].group_id);
  // Picking a category for the next polygon leaves the last one alone, but
  // relabels a polygon the user selected (undoable).
  assert.equal(s[0].label, 'box');
  await page.keyboard.down('Shift');
  await click(240, 150);
  await page.keyboard.up('Shift');
  await page.click('#cat-list li[data-category="mug"]');
  assert.equal((await shapes())[1].label, 'mug');
  await page.keyboard.press('Control+z');
  assert.equal((await shapes())[1].label, 'disc');
  // 4. Drag a vertex, then undo the drag.
  const [vx, vy] = await toPage(159, 139);
  const [tx, ty] = await toPage(175, 150);
  await page.mouse.move(vx, vy);
  await page.mouse.down();
  await page.mouse.move(tx, ty, { steps: 5 });
  await page.mouse.up();
  s = await shapes();
  assert.ok(Math.abs(s[0].points[2][0] - 175) < 1, `dragged to ${s[0].points[2]}`);
  await page.keyboard.press('Control+z');
  s = await shapes();
  assert.ok(Math.abs(s[0].points[2][0] - 159) < 1, `undo restored ${s[0].points[2]}`);
  // 5. Save, look at it, reload, check the page and the file.
  await page.keyboard.press('Control+s');
  await page.waitForSelector('#status.ok', { timeout: 10000 });
  assert.match(await page.textContent('#status'), /Saved cam0_000000: 3 polygons/);
  assert.equal(await page.textContent('#progress-text'), '1 / 4 done');
  await page.screenshot({ path: shot });
  await page.reload();
  await page.waitForSelector('body[data-ready="true"]', { timeout: 15000 });
  assert.equal(await page.locator('#shape-list li').count(), 3);
  assert.equal(await page.textContent('#progress-text'), '1 / 4 done');

  // A save without the session token the page carries is refused, and
  // the file stays as the page saved it.
  const annotationFile = path.join(bundle, 'tasks', 'cam0_000000.json');
  const saved = fs.readFileSync(annotationFile, 'utf8');
  const refused = await page.evaluate(async () => {
    const r = await fetch('/api/annotation/cam0_000000', {
      method: 'PUT', headers: { 'Content-Type': 'application/json' }, body: '{}' });
    return [r.status, (await r.json()).error];
  });
  assert.equal(refused[0], 403, `save without token: ${refused}`);
  assert.match(refused[1], /X-Rir-Token/);
  assert.equal(fs.readFileSync(annotationFile, 'utf8'), saved);

  const doc = JSON.parse(saved);
  assert.equal(doc.imagePath, 'cam0_000000.png');
  assert.equal(doc.imageWidth, 320);
  assert.deepEqual(doc.shapes.map((x) => x.label), ['box', 'disc', 'box']);
  const expected = [[60, 60], [159, 60], [159, 139], [60, 139]];
  doc.shapes[0].points.forEach(([x, y], i) => {
    assert.ok(Math.hypot(x - expected[i][0], y - expected[i][1]) < 1, `vertex ${i}: ${x},${y}`);
  });
  assert.equal(doc.shapes[2].group_id, doc.shapes[0].group_id);
  assert.equal(doc.shapes[1].shape_type, 'polygon');

  // Wheel zooms around the cursor (the image point under it stays put); 0 fits.
  const fit = await page.evaluate(() => window.RA.state.view.scale);
  const [cx, cy] = await toPage(160, 120);
  await page.mouse.move(cx, cy);
  await page.mouse.wheel(0, -400);
  await page.waitForFunction((f) => window.RA.state.view.scale > f * 1.5, fit);
  const [cx2, cy2] = await toPage(160, 120);
  assert.ok(Math.hypot(cx2 - cx, cy2 - cy) < 1.5, `zoom moved the point to ${cx2},${cy2}`);
  await page.keyboard.press('0');
  assert.ok(Math.abs((await page.evaluate(() => window.RA.state.view.scale)) - fit) < 1e-9);

  // 6. N opens the next task; nothing was lost on the first.
  await page.keyboard.press('n');
  await page.waitForFunction(() => location.hash === '#cam1_000000');
  assert.equal(await page.locator('#shape-list li').count(), 0);
  assert.deepEqual(errors, [], 'no script errors');
  console.log(`ok: 3 polygons saved and reloaded; screenshot ${shot}`);
} catch (err) {
  failed = true;
  console.error(err);
} finally {
  await context.close();
  proc.kill('SIGTERM');
}
process.exit(failed ? 1 : 0);
