// rir annotator, canvas part: the image-to-screen transform, drawing of
// the polygons, hit tests and the mouse. The page logic (tasks, saving,
// sidebar, keys) is in annotator.js; both share the global RA.
'use strict';
const RA = (window.RA = window.RA || {});

RA.state = {
  tasks: [], index: -1, categories: [], category: null,
  shapes: [],        // LabelMe shapes of the open task
  drawing: null,     // vertices [[x, y], ...] of the polygon being drawn
  selected: -1,      // index into shapes
  relabel: false,    // the user picked the selection: a category click relabels it
  mouse: null,       // last mouse position, image pixels
  drag: null,        // {shape, vertex, before, moved}
  history: [], future: [], dirty: false,
  image: null, width: 0, height: 0,
  view: { scale: 1, ox: 0, oy: 0 },
};

const canvas = document.getElementById('canvas');
const ctx = canvas.getContext('2d');
const VERTEX_HIT_PX = 8;  // screen pixels

// Distinct, stable colour per instance (golden-angle hues).
RA.groupColor = (group, alpha = 1) =>
  `hsla(${(group * 137.508 + 200) % 360}, 78%, 55%, ${alpha})`;

RA.toScreen = (p) => [p[0] * RA.state.view.scale + RA.state.view.ox,
                      p[1] * RA.state.view.scale + RA.state.view.oy];
RA.toImage = (x, y) => [(x - RA.state.view.ox) / RA.state.view.scale,
                        (y - RA.state.view.oy) / RA.state.view.scale];

// Fits the image into the stage with a margin; pixel centres at integers,
// so the image spans [-0.5, w - 0.5] in image coordinates.
RA.layout = () => {
  const s = RA.state, dpr = window.devicePixelRatio || 1;
  const w = canvas.clientWidth, h = canvas.clientHeight;
  canvas.width = Math.round(w * dpr);
  canvas.height = Math.round(h * dpr);
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  if (s.width > 0) {
    const scale = Math.min((w - 24) / s.width, (h - 24) / s.height);
    s.view.scale = Math.max(scale, 0.05);
    s.view.ox = (w - s.width * s.view.scale) / 2 + 0.5 * s.view.scale;
    s.view.oy = (h - s.height * s.view.scale) / 2 + 0.5 * s.view.scale;
  }
  RA.draw();
};

function clampToImage(p) {
  const s = RA.state;
  return [Math.min(Math.max(p[0], -0.5), s.width - 0.5),
          Math.min(Math.max(p[1], -0.5), s.height - 0.5)];
}

function tracePath(points, close) {
  ctx.beginPath();
  points.forEach((p, i) => {
    const [x, y] = RA.toScreen(p);
    if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
  });
  if (close) ctx.closePath();
}

function drawVertices(points, color, size) {
  ctx.fillStyle = '#fff';
  ctx.strokeStyle = color;
  ctx.lineWidth = 1.5;
  for (const p of points) {
    const [x, y] = RA.toScreen(p);
    ctx.fillRect(x - size / 2, y - size / 2, size, size);
    ctx.strokeRect(x - size / 2, y - size / 2, size, size);
  }
}

function drawTag(shape, color) {
  let top = shape.points[0];
  for (const p of shape.points) if (p[1] < top[1]) top = p;
  const [x, y] = RA.toScreen(top);
  const text = `${shape.label} #${shape.group_id}`;
  ctx.font = '600 12px system-ui, sans-serif';
  const w = ctx.measureText(text).width + 10;
  ctx.fillStyle = color;
  ctx.fillRect(x - w / 2, y - 24, w, 18);
  ctx.fillStyle = '#fff';
  ctx.fillText(text, x - w / 2 + 5, y - 11);
}

RA.draw = () => {
  const s = RA.state;
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  if (!s.image) return;
  const [x0, y0] = RA.toScreen([-0.5, -0.5]);
  ctx.imageSmoothingEnabled = s.view.scale < 2;
  ctx.drawImage(s.image, x0, y0, s.width * s.view.scale, s.height * s.view.scale);
  s.shapes.forEach((shape, i) => {
    const sel = i === s.selected;
    tracePath(shape.points, true);
    ctx.fillStyle = RA.groupColor(shape.group_id, sel ? 0.45 : 0.28);
    ctx.fill();
    ctx.strokeStyle = RA.groupColor(shape.group_id);
    ctx.lineWidth = sel ? 3 : 2;
    ctx.stroke();
    drawVertices(shape.points, RA.groupColor(shape.group_id), sel ? 7 : 5);
  });
  s.shapes.forEach((shape) => drawTag(shape, RA.groupColor(shape.group_id, 0.9)));
  if (s.drawing) {
    const pts = s.mouse ? s.drawing.concat([s.mouse]) : s.drawing;
    tracePath(pts, false);
    ctx.strokeStyle = '#ffd23f';
    ctx.lineWidth = 2;
    ctx.setLineDash([6, 4]);
    ctx.stroke();
    ctx.setLineDash([]);
    drawVertices(s.drawing, '#ffd23f', 7);
    if (s.drawing.length >= 3 && s.mouse && nearFirstVertex(s.mouse)) {
      const [fx, fy] = RA.toScreen(s.drawing[0]);
      ctx.beginPath();
      ctx.arc(fx, fy, 9, 0, 2 * Math.PI);
      ctx.strokeStyle = '#ffd23f';
      ctx.stroke();
    }
  }
};

function screenDistance(a, b) {
  const [ax, ay] = RA.toScreen(a), [bx, by] = RA.toScreen(b);
  return Math.hypot(ax - bx, ay - by);
}

function nearFirstVertex(p) {
  return screenDistance(p, RA.state.drawing[0]) <= VERTEX_HIT_PX;
}

// The vertex under p, preferring the selected shape: {shape, vertex}.
function hitVertex(p) {
  const s = RA.state;
  const order = s.shapes.map((_, i) => i).reverse();
  if (s.selected >= 0) order.unshift(s.selected);
  for (const i of order) {
    const pts = s.shapes[i].points;
    for (let k = 0; k < pts.length; ++k) {
      if (screenDistance(p, pts[k]) <= VERTEX_HIT_PX) return { shape: i, vertex: k };
    }
  }
  return null;
}

function insidePolygon(p, pts) {
  let inside = false;
  for (let i = 0, j = pts.length - 1; i < pts.length; j = i++) {
    const [xi, yi] = pts[i], [xj, yj] = pts[j];
    if ((yi > p[1]) !== (yj > p[1]) &&
        p[0] < ((xj - xi) * (p[1] - yi)) / (yj - yi) + xi) inside = !inside;
  }
  return inside;
}

RA.hitShape = (p) => {
  const shapes = RA.state.shapes;
  for (let i = shapes.length - 1; i >= 0; --i) {
    if (insidePolygon(p, shapes[i].points)) return i;
  }
  return -1;
};

function eventPoint(e) {
  const r = canvas.getBoundingClientRect();
  return RA.toImage(e.clientX - r.left, e.clientY - r.top);
}

canvas.addEventListener('mousedown', (e) => {
  const s = RA.state;
  if (e.button !== 0 || !s.image) return;
  e.preventDefault();
  const p = eventPoint(e);
  if (s.drawing) {
    if (s.drawing.length >= 3 && nearFirstVertex(p)) return RA.closePolygon();
    s.drawing.push(clampToImage(p));
    return RA.refresh();
  }
  if (e.shiftKey) {
    s.selected = RA.hitShape(p);
    s.relabel = s.selected >= 0;
    return RA.refresh();
  }
  const hit = hitVertex(p);
  if (hit && e.altKey) return RA.deleteVertex(hit.shape, hit.vertex);
  if (hit) {
    s.selected = hit.shape;
    s.relabel = true;
    s.drag = { ...hit, before: RA.snapshot(), moved: false };
    canvas.classList.add('grab');
    return RA.refresh();
  }
  s.drawing = [clampToImage(p)];
  RA.refresh();
});

canvas.addEventListener('mousemove', (e) => {
  const s = RA.state;
  const p = eventPoint(e);
  s.mouse = clampToImage(p);
  if (s.drag) {
    s.shapes[s.drag.shape].points[s.drag.vertex] = clampToImage(p);
    s.drag.moved = true;
  }
  RA.draw();
});

window.addEventListener('mouseup', () => {
  const s = RA.state;
  if (!s.drag) return;
  if (s.drag.moved) RA.commit(s.drag.before);
  s.drag = null;
  canvas.classList.remove('grab');
  RA.refresh();
});

// Zoom around the cursor (wheel) and pan (middle button, or Space + drag);
// RA.layout() (key 0, resize, next task) fits the image again.
canvas.addEventListener('wheel', (e) => {
  const s = RA.state;
  if (!s.image) return;
  e.preventDefault();
  const r = canvas.getBoundingClientRect();
  const x = e.clientX - r.left, y = e.clientY - r.top;
  const [ix, iy] = RA.toImage(x, y);
  const factor = Math.exp(-e.deltaY * 0.0015);
  s.view.scale = Math.min(Math.max(s.view.scale * factor, 0.05), 40);
  s.view.ox = x - ix * s.view.scale;
  s.view.oy = y - iy * s.view.scale;
  RA.draw();
}, { passive: false });

let pan = null, spaceDown = false;
window.addEventListener('keydown', (e) => { if (e.code === 'Space' && e.target === document.body) { spaceDown = true; e.preventDefault(); } });
window.addEventListener('keyup', (e) => { if (e.code === 'Space') spaceDown = false; });
canvas.addEventListener('mousedown', (e) => {
  if (e.button === 1 || (e.button === 0 && spaceDown)) {
    e.stopImmediatePropagation();
    e.preventDefault();
    pan = { x: e.clientX, y: e.clientY };
  }
}, { capture: true });
window.addEventListener('mousemove', (e) => {
  if (!pan) return;
  RA.state.view.ox += e.clientX - pan.x;
  RA.state.view.oy += e.clientY - pan.y;
  pan = { x: e.clientX, y: e.clientY };
  RA.draw();
});
window.addEventListener('mouseup', () => { pan = null; });

canvas.addEventListener('mouseleave', () => { RA.state.mouse = null; RA.draw(); });
canvas.addEventListener('contextmenu', (e) => e.preventDefault());
window.addEventListener('resize', () => RA.layout());
