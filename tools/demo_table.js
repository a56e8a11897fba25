// Prints the main job's table (tools/demo.sh) from the files its steps
// leave in OUT: one row per result, the paper's figures beside ours.
// Usage: node tools/demo_table.js OUT
'use strict';
const fs = require('fs');
const path = require('path');

const out = process.argv[2];
const read = (f) => {
  const p = path.join(out, f);
  return fs.existsSync(p) ? fs.readFileSync(p, 'utf8') : null;
};
const json = (f) => {
  const t = read(f);
  return t === null ? null : JSON.parse(t);
};
const pct = (x) => (100 * x).toFixed(2);
// "R / P" of a label_metrics.json block.
const rp = (b) => (b ? `${pct(b.recall)} / ${pct(b.precision)}` : 'n/a');

const rows = [];
const sfm = json('sfm_eval.json');
if (sfm) {
  rows.push(['SfM ATE, camera 0 (RMSE / max)',
             `${(100 * sfm.ate_camera0_rmse_m).toFixed(2)} / ` +
             `${(100 * sfm.ate_camera0_max_m).toFixed(2)} cm`, '']);
}
const train = json('train_result/label_metrics.json');
if (train) {
  rows.push(['training labels, instance R / P', rp(train.place.instance), '']);
}
const report = json('test_result/test_report.json');
if (report) {
  const e = report.localization_error;
  rows.push(['test localisation, median (worst)',
             e ? `${(100 * e.median_m).toFixed(2)} cm ${e.median_deg.toFixed(2)} deg ` +
                 `(${(100 * e.worst_m).toFixed(2)} cm)` : 'no ground truth', '']);
  rows.push(['test frames flagged', `${report.flagged} of ${report.frames}`, '']);
}
const test = json('test_result/label_metrics.json');
if (test) {
  const p = test.place;
  rows.push(['test instance R / P', rp(p.instance), '86.58 / 96.03']);
  rows.push(['test category R / P', rp(p.category), '']);
  rows.push(['test "no new" instance R / P', rp(p.instance_no_new), '']);
  const newPx = p.instance.evaluated_px - p.instance_no_new.evaluated_px;
  const newRight = p.instance.correct_px - p.instance_no_new.correct_px;
  rows.push(['new-object pixels left unlabelled',
             newPx > 0 ? `${pct(newRight / newPx)} %` : 'no new objects', '']);
}
if (report && report.requests) {
  rows.push(['annotation requests (frames / regions)',
             `${report.requests.frames} of ${report.frames} / ${report.requests.regions}`, '']);
}
if (report) {
  rows.push(['seconds per rig frame (median)',
             report.median_seconds_per_frame.total.toFixed(3), 'about 600']);
}
const baseline = (dir) => {
  const b = json(`baselines/${dir}/label_metrics.json`);
  return b ? rp(b.place.instance) : null;
};
const nn = baseline('nn_pose');
if (nn) rows.push(['baseline NN pose, instance R / P (GT poses)', nn, '63.95 / 68.56']);
const bg = baseline('bg_fgwarp');
if (bg) rows.push(['baseline bg+fgwarp, instance R / P (GT poses)', bg, '70.15 / 97.61']);
const apc = json('apc/label_metrics.json');
if (apc) rows.push(['APC scene (real), 2 views labelled, R / P', rp(apc.place.instance), '']);

const w0 = Math.max(...rows.map((r) => r[0].length));
const w1 = Math.max(...rows.map((r) => r[1].length), 'ours'.length);
const line = (a, b, c) => `${a.padEnd(w0)}  ${b.padEnd(w1)}  ${c}`;
console.log(line('', 'ours', 'paper'));
for (const r of rows) console.log(line(...r));
