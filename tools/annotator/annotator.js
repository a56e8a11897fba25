// rir annotator, page part: tasks, categories, instances, undo, saving and
// the keyboard. The canvas (drawing, mouse) is annotator_canvas.js.
'use strict';
(() => {
const RA = window.RA;
const s = RA.state;
const $ = (id) => document.getElementById(id);

// ---- undo: snapshots of the shape list, taken before every change ----
RA.snapshot = () => JSON.stringify({ shapes: s.shapes, selected: s.selected });
function restore(snap) {
  const v = JSON.parse(snap);
  s.shapes = v.shapes;
  s.selected = Math.min(v.selected, s.shapes.length - 1);
}
RA.commit = (before) => {
  s.history.push(before);
  if (s.history.length > 200) s.history.shift();
  s.future = [];
  s.dirty = true;
};
function undo() {
  if (s.drawing) {  // while drawing, undo takes back the last vertex
    s.drawing.pop();
    if (s.drawing.length === 0) s.drawing = null;
    return RA.refresh();
  }
  if (!s.history.length) return status('Nothing to undo', 'info');
  s.future.push(RA.snapshot());
  restore(s.history.pop());
  s.dirty = true;
  RA.refresh();
}
function redo() {
  if (!s.future.length) return status('Nothing to redo', 'info');
  s.history.push(RA.snapshot());
  restore(s.future.pop());
  s.dirty = true;
  RA.refresh();
}

// ---- editing ----
const nextGroup = () => s.shapes.reduce((m, sh) => Math.max(m, sh.group_id), 0) + 1;

RA.closePolygon = () => {
  if (!s.drawing || s.drawing.length < 3) {
    return status('A polygon needs at least 3 vertices', 'err');
  }
  if (!s.category) {
    return status('Pick a category first (click one on the right, or type a new one)', 'err');
  }
  const join = $('join-group').checked && s.selected >= 0;
  const group = join ? s.shapes[s.selected].group_id : nextGroup();
  const before = RA.snapshot();
  const label = join ? s.shapes[s.selected].label : s.category;
  s.shapes.push({ label, points: s.drawing.map((p) => [round2(p[0]), round2(p[1])]),
                  group_id: group, shape_type: 'polygon', flags: {} });
  RA.commit(before);
  s.drawing = null;
  // Selected for G (join the next polygon), but not for relabelling: the
  // next category pick is for the next polygon, not this one.
  s.selected = s.shapes.length - 1;
  s.relabel = false;
  RA.refresh();
};
const round2 = (v) => Math.round(v * 100) / 100;

RA.deleteVertex = (shape, vertex) => {
  const pts = s.shapes[shape].points;
  if (pts.length <= 3) return status('A polygon keeps at least 3 vertices (Del removes it)', 'err');
  const before = RA.snapshot();
  pts.splice(vertex, 1);
  RA.commit(before);
  RA.refresh();
};

function deleteShape(i) {
  if (i < 0) return;
  const before = RA.snapshot();
  s.shapes.splice(i, 1);
  s.selected = -1;
  RA.commit(before);
  RA.refresh();
}

// Picking a category relabels the polygon the user selected (Shift+click,
// the list, a vertex drag) and the rest of its instance: all polygons of
// one group_id share their label in LabelMe.
function pickCategory(name) {
  name = name.trim();
  if (!name) return;
  if (!s.categories.includes(name)) s.categories.push(name);
  s.category = name;
  if (s.selected >= 0 && s.relabel && !s.drawing && s.shapes[s.selected].label !== name) {
    const group = s.shapes[s.selected].group_id;
    const before = RA.snapshot();
    s.shapes.forEach((sh) => { if (sh.group_id === group) sh.label = name; });
    RA.commit(before);
  }
  RA.refresh();
}

// ---- sidebar and bar ----
let statusTimer = null;
function status(text, kind) {
  const el = $('status');
  el.textContent = text;
  el.className = kind;
  clearTimeout(statusTimer);
  if (kind !== 'err') statusTimer = setTimeout(() => { el.textContent = ''; el.className = ''; }, 6000);
}

function renderCategories() {
  const list = $('cat-list');
  list.replaceChildren();
  s.categories.forEach((c, i) => {
    const li = document.createElement('li');
    li.dataset.category = c;
    if (c === s.category) li.className = 'active';
    li.innerHTML = `<kbd>${i < 9 ? i + 1 : ''}</kbd><span></span>`;
    li.querySelector('span').textContent = c;
    li.onclick = () => pickCategory(c);
    list.appendChild(li);
  });
  const dl = $('cat-datalist');
  dl.replaceChildren(...s.categories.map((c) => Object.assign(document.createElement('option'), { value: c })));
}

function renderShapes() {
  const list = $('shape-list');
  list.replaceChildren();
  s.shapes.forEach((sh, i) => {
    const li = document.createElement('li');
    if (i === s.selected) li.className = 'selected';
    li.innerHTML = '<span class="swatch"></span><span class="shape-label"></span>' +
                   '<span class="shape-group"></span><button class="shape-del" title="Delete">&times;</button>';
    li.querySelector('.swatch').style.background = RA.groupColor(sh.group_id);
    li.querySelector('.shape-label').textContent = sh.label;
    li.querySelector('.shape-group').textContent = `#${sh.group_id} · ${sh.points.length} pts`;
    li.onclick = () => { s.selected = i; s.relabel = true; RA.refresh(); };
    li.querySelector('.shape-del').onclick = (e) => { e.stopPropagation(); deleteShape(i); };
    list.appendChild(li);
  });
  $('shape-count').textContent = s.shapes.length ? `(${s.shapes.length})` : '';
  const info = $('instance-info');
  if (s.selected >= 0) {
    const g = s.shapes[s.selected].group_id;
    const n = s.shapes.filter((sh) => sh.group_id === g).length;
    info.textContent = `selected: instance #${g} (${n} polygon${n > 1 ? 's' : ''})`;
  } else {
    info.textContent = 'no polygon selected: each new polygon is a new instance';
  }
}

function renderBar() {
  const done = s.tasks.filter((t) => t.done).length;
  $('progress-text').textContent = `${done} / ${s.tasks.length} done`;
  $('progress-fill').style.width = s.tasks.length ? `${(100 * done) / s.tasks.length}%` : '0';
  const sel = $('task-select');
  sel.replaceChildren(...s.tasks.map((t, i) =>
    Object.assign(document.createElement('option'),
                  { value: i, textContent: `${t.done ? '\u2713' : '\u2003'} ${i + 1}. ${t.id}` })));
  sel.value = s.index;
  $('prev').disabled = s.index <= 0;
  $('next').disabled = s.index >= s.tasks.length - 1;
  $('save').classList.toggle('dirty', s.dirty);
}

function renderHint() {
  const hint = s.drawing
    ? `${s.drawing.length} vertices · Enter or click the first vertex to close · Backspace removes the last`
    : s.category ? `category: ${s.category} · click to start a polygon` : 'pick a category, then click to start a polygon';
  $('hint').textContent = hint;
}

RA.refresh = () => { renderCategories(); renderShapes(); renderBar(); renderHint(); RA.draw(); };

// ---- server ----
// Saves carry the token the server put in the page: a page of another site
// can send requests here but cannot read this page to learn it.
const token = document.querySelector('meta[name="rir-session-token"]').content;
async function fetchJson(url, init) {
  const res = await fetch(url, init);
  const body = await res.json().catch(() => ({}));
  if (!res.ok) throw new Error(body.error || `${res.status} ${res.statusText}`);
  return body;
}

async function loadTaskList() {
  const body = await fetchJson('/api/tasks');
  s.tasks = body.tasks;
  for (const c of body.categories.concat(body.new_categories)) {
    if (!s.categories.includes(c)) s.categories.push(c);
  }
}

async function openTask(index) {
  if (index < 0 || index >= s.tasks.length) return;
  const task = s.tasks[index];
  const [doc, image] = await Promise.all([
    fetchJson(`/api/annotation/${encodeURIComponent(task.id)}`),
    new Promise((resolve, reject) => {
      const img = new Image();
      img.onload = () => resolve(img);
      img.onerror = () => reject(new Error(`cannot load image ${task.image_url}`));
      img.src = task.image_url;
    }),
  ]);
  s.index = index;
  s.image = image;
  s.width = task.width;
  s.height = task.height;
  let group = 0;
  const shapes = doc.shapes || [];
  shapes.forEach((sh) => { if (sh.group_id != null) group = Math.max(group, sh.group_id); });
  s.shapes = shapes.map((sh) => ({ label: sh.label, points: sh.points, shape_type: sh.shape_type || 'polygon',
                                   flags: sh.flags || {}, group_id: sh.group_id != null ? sh.group_id : ++group }));
  s.drawing = null; s.selected = -1; s.history = []; s.future = []; s.dirty = false;
  history.replaceState(null, '', `#${task.id}`);
  RA.layout();
  RA.refresh();
}

async function save() {
  if (s.index < 0) return false;
  const task = s.tasks[s.index];
  const doc = { version: '5.2.1', flags: {}, shapes: s.shapes,
                imagePath: task.image_url.split('/').pop(), imageData: null,
                imageHeight: task.height, imageWidth: task.width };
  try {
    const body = await fetchJson(`/api/annotation/${encodeURIComponent(task.id)}`, {
      method: 'PUT', headers: { 'Content-Type': 'application/json', 'X-Rir-Token': token },
      body: JSON.stringify(doc) });
    s.dirty = false;
    task.done = body.shapes > 0;
    status(`Saved ${task.id}: ${body.shapes} polygon${body.shapes === 1 ? '' : 's'} · ${new Date().toLocaleTimeString()}`, 'ok');
    RA.refresh();
    return true;
  } catch (err) {
    status(`Not saved: ${err.message}`, 'err');
    return false;
  }
}

async function go(delta) {
  const target = s.index + delta;
  if (target < 0 || target >= s.tasks.length) return;
  if (s.drawing) return status('Finish (Enter) or cancel (Esc) the polygon first', 'err');
  if (s.dirty && !(await save())) return;
  await openTask(target).catch((err) => status(err.message, 'err'));
}

// ---- keyboard ----
document.addEventListener('keydown', (e) => {
  const t = e.target;
  if ((t.tagName === 'INPUT' && t.type !== 'checkbox') || t.tagName === 'SELECT') return;
  const k = e.key.toLowerCase(), mod = e.ctrlKey || e.metaKey;
  if (mod && k === 'z' && !e.shiftKey) { e.preventDefault(); return undo(); }
  if (mod && (k === 'y' || (k === 'z' && e.shiftKey))) { e.preventDefault(); return redo(); }
  if (mod && k === 's') { e.preventDefault(); return save(); }
  if (mod || e.altKey) return;
  if (k === 'enter') { e.preventDefault(); return RA.closePolygon(); }
  if (k === 'escape') { s.drawing = null; s.selected = -1; return RA.refresh(); }
  if (k === 'backspace' && s.drawing) { e.preventDefault(); return undo(); }
  if (k === 'delete' || k === 'backspace') { e.preventDefault(); return deleteShape(s.selected); }
  if (k === 'n') return go(1);
  if (k === 'p') return go(-1);
  if (k === '0') return RA.layout();
  if (k === 'g') { $('join-group').checked = !$('join-group').checked; return RA.refresh(); }
  if (/^[1-9]$/.test(k) && s.categories[+k - 1]) return pickCategory(s.categories[+k - 1]);
});

$('cat-form').addEventListener('submit', (e) => {
  e.preventDefault();
  pickCategory($('cat-input').value);
  $('cat-input').value = '';
  $('cat-input').blur();
});
$('save').onclick = () => save();
$('prev').onclick = () => go(-1);
$('next').onclick = () => go(1);
$('task-select').onchange = (e) => { go(+e.target.value - s.index); e.target.blur(); };
$('join-group').onchange = (e) => { e.target.blur(); RA.refresh(); };
// Buttons give the focus back, so that Enter closes a polygon instead of
// pressing the last clicked button again.
for (const id of ['save', 'prev', 'next']) $(id).addEventListener('click', (e) => e.currentTarget.blur());
window.addEventListener('beforeunload', (e) => { if (s.dirty) { e.preventDefault(); e.returnValue = ''; } });

(async () => {
  try {
    await loadTaskList();
    if (!s.tasks.length) return status('This bundle has no tasks', 'err');
    const fromHash = s.tasks.findIndex((t) => `#${t.id}` === location.hash);
    const firstOpen = s.tasks.findIndex((t) => !t.done);
    await openTask(fromHash >= 0 ? fromHash : Math.max(firstOpen, 0));
    document.body.dataset.ready = 'true';
  } catch (err) {
    status(`Cannot load the bundle: ${err.message}`, 'err');
  }
})();
})();
