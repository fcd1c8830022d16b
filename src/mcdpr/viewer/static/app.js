// mcdpr view: the page. It draws what the server sends and sends what the user changes; it holds
// no physics. Frames carry the seq of the last change they include; a frame is drawn only if it
// is newer than the one on screen.
"use strict";

// The classes come with every frame (header.classes_shown: code, label, colour, worst first), from
// mcdpr.status and mcdpr.viz.plots.STATUS_COLOURS, so that the page and the figures agree.
const COLOURS = {}; // code -> [r, g, b]
const CODE = {}; // label -> code
let shownClasses = []; // best first, as the command line reports them
// Opacity of each class over the planar map's white and over the 3-D slices (by label).
const PLANAR_ALPHA = { infeasible: 110, tipping: 150, feasible: 160, slipping: 160, out_of_reach: 150, interference: 150 };
const SLICE_ALPHA = { infeasible: 28, tipping: 150, feasible: 185, slipping: 170, out_of_reach: 100, interference: 120 };
const OBSTACLE_FILL = "#c8b08a", OBSTACLE_EDGE = "#5a4326"; // as mcdpr.viz.plots.plot_obstacles
const BODY_FILL = "#dcdcdcd0", BODY_EDGE = "#333";

function learnClasses(h) {
  shownClasses = h.classes_shown.slice().reverse();
  for (const c of h.classes_shown) {
    const hex = c.colour.replace("#", "");
    COLOURS[c.code] = [0, 2, 4].map((k) => parseInt(hex.slice(k, k + 2), 16));
    CODE[c.label] = c.code;
  }
}

function classColour(label) { return `rgb(${(COLOURS[CODE[label]] || [128, 128, 128]).join(",")})`; }

const canvas = document.getElementById("scene");
const ctx = canvas.getContext("2d");
const viewer = {
  frames: [], // seq of every frame drawn, in order
  latencies: [], // ms from sending a change to the paint of the frame that includes it
  latencySeqs: [], // the seq of each of those frames
  pageTimes: [], // ms the page spends on each frame: decode, images, panel, drawing
  pageStages: [], // the same per stage: {decode, images, panel, draw}
  sentTimes: {}, // seq -> when it was sent (performance.now(), ms)
  sent: 0,
  header: null,
  errors: {}, // control field -> message
  connected: false,
  posePending: false, // a pose is selected and its analysis for the frame shown has not come yet
};
window.mcdprViewer = viewer;

let socket = null;
let seq = 0;
const sentAt = new Map();
let frame = null; // {header, arrays}
let mapImage = null; // offscreen canvas of the planar map
let sliceImages = [];
let transform = null; // planar world -> canvas pixels
let camera = { az: -0.6, el: 0.5, zoom: 1 };
let drag = null;
let structureKey = "";

// ---------------------------------------------------------------------------- connection

function connect() {
  const url = (location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/ws";
  socket = new WebSocket(url);
  socket.binaryType = "arraybuffer";
  socket.onopen = () => { viewer.connected = true; };
  socket.onclose = () => {
    viewer.connected = false;
    setStatus("connection to the server closed; restart `mcdpr view` and reload the page");
  };
  socket.onmessage = (event) => {
    if (typeof event.data === "string") {
      const msg = JSON.parse(event.data);
      if (msg.type === "download") saveText(msg.name, msg.text);
      if (msg.type === "pose") receivePose(msg);
      return;
    }
    const arrived = performance.now();
    receive(decode(event.data), arrived);
  };
}

function send(change) {
  if (!socket || socket.readyState !== WebSocket.OPEN) {
    showErrors({ connection: "not connected to the server" });
    return;
  }
  seq += 1;
  change.seq = seq;
  sentAt.set(seq, performance.now());
  viewer.sentTimes[seq] = sentAt.get(seq);
  viewer.sent = seq;
  socket.send(JSON.stringify(change));
}

function setField(field, value) { send({ op: "set", field, value }); }

function decode(buffer) {
  const view = new DataView(buffer);
  const n = view.getUint32(0, true);
  const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 4, n)));
  const base = 4 + n;
  const arrays = {};
  for (const a of header.arrays) {
    const count = a.shape.reduce((x, y) => x * y, 1);
    const Type = a.dtype === "float32" ? Float32Array : Uint8Array;
    arrays[a.name] = new Type(buffer, base + a.offset, count);
  }
  return { header, arrays };
}

// The pose's analysis comes after its frame's map; until then the last one is shown, greyed.
let lastPose = null;

function receivePose(msg) {
  if (!frame || msg.seq !== frame.header.seq) return; // for an older frame: a newer one is coming
  frame.header.pose = msg.pose;
  lastPose = msg.pose;
  viewer.posePending = false;
  poseResult(frame.header);
  draw();
}

function shownPose(h) {
  if (!h.pose) return null;
  if (!h.pose.pending) return h.pose;
  return lastPose ? { ...lastPose, pose: h.pose.pose, stale: true } : { pose: h.pose.pose, stale: true };
}

function receive(next, arrived) {
  const decoded = performance.now();
  const h = next.header;
  const last = viewer.frames.length ? viewer.frames[viewer.frames.length - 1] : -1;
  if (h.seq !== null && h.seq < last) return; // older than what is shown: never drawn
  frame = next;
  viewer.posePending = Boolean(h.pose && h.pose.pending);
  if (!h.pose) lastPose = null;
  else if (!h.pose.pending) lastPose = h.pose;
  viewer.header = h;
  learnClasses(h);
  for (const f of h.accepted) delete viewer.errors[f];
  if (h.accepted.length) delete viewer.errors.change; // a message about no control in particular
  for (const r of h.rejected) viewer.errors[r.field || "change"] = r.message;
  buildImages();
  const imaged = performance.now();
  updatePanel();
  const paneled = performance.now();
  draw();
  const drawn = performance.now();
  viewer.pageTimes.push(drawn - arrived);
  viewer.pageStages.push({ decode: decoded - arrived, images: imaged - decoded, panel: paneled - imaged, draw: drawn - paneled });
  const s = h.seq === null ? last : h.seq;
  viewer.frames.push(s);
  const status = `frame ${s} · map ${(1000 * h.map_seconds).toFixed(0)} ms · server ${(1000 * h.server_seconds).toFixed(0)} ms`;
  setStatus(status);
  if (sentAt.has(s)) {
    // Latency: from sending the change to the paint of its frame (the next animation frame).
    const t0 = sentAt.get(s);
    for (const k of sentAt.keys()) if (k <= s) sentAt.delete(k);
    requestAnimationFrame(() => {
      const ms = performance.now() - t0;
      viewer.latencies.push(ms);
      viewer.latencySeqs.push(s);
      setStatus(`${status} · latency ${ms.toFixed(0)} ms`);
    });
  }
}

function setStatus(text) { document.getElementById("status-line").textContent = text; }

function saveText(name, text) {
  const url = URL.createObjectURL(new Blob([text], { type: "application/x-yaml" }));
  const a = document.createElement("a");
  a.href = url;
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

// ---------------------------------------------------------------------------- images

// One RGBA word per pixel (little-endian: 0xAABBGGRR), written through a Uint32Array view.
const rgba = (c, a) => ((a << 24) | (c[2] << 16) | (c[1] << 8) | c[0]) >>> 0;
const canvases = new Map(); // reused offscreen canvases, by role

function pixels(role, nx, ny) {
  let entry = canvases.get(role);
  if (!entry || entry.canvas.width !== nx || entry.canvas.height !== ny) {
    const canvas = document.createElement("canvas");
    canvas.width = nx;
    canvas.height = ny;
    const context = canvas.getContext("2d");
    const image = context.createImageData(nx, ny);
    entry = { canvas, context, image, words: new Uint32Array(image.data.buffer) };
    canvases.set(role, entry);
  }
  return entry;
}

function classImage(role, status, nx, ny, alpha) {
  const { canvas, context, image, words } = pixels(role, nx, ny);
  const lut = new Uint32Array(256); // codes the robot cannot have stay transparent
  for (const [label, code] of Object.entries(CODE)) lut[code] = rgba(COLOURS[code], alpha[label]);
  for (let i = 0; i < ny; i++) {
    const row = (ny - 1 - i) * nx; // image row 0 is the top: the largest y
    const src = i * nx;
    for (let k = 0; k < nx; k++) words[row + k] = lut[status[src + k]];
  }
  context.putImageData(image, 0, 0);
  return canvas;
}

function marginColour(m, lo, hi) {
  // Diverging: red below zero (scaled by the most negative finite margin), blue above (by the largest).
  if (m === -Infinity) return [68, 68, 68];
  const stops = m < 0
    ? [[247, 247, 247], [178, 24, 43]]
    : [[247, 247, 247], [33, 102, 172]];
  const t = m < 0 ? Math.min(1, lo < 0 ? m / lo : 1) : Math.min(1, hi > 0 ? m / hi : 0);
  const s = Math.sqrt(t);
  return stops[0].map((a, j) => Math.round(a + (stops[1][j] - a) * s));
}

const LEVELS = 256; // colours per side of the heat map's scale

function marginImage(role, margin, nx, ny, lo, hi) {
  const { canvas, context, image, words } = pixels(role, nx, ny);
  // A table of the scale: LEVELS colours from lo to 0, LEVELS from 0 to hi, and -inf.
  const below = new Uint32Array(LEVELS + 1), above = new Uint32Array(LEVELS + 1);
  for (let k = 0; k <= LEVELS; k++) {
    below[k] = rgba(marginColour(lo < 0 ? (lo * k) / LEVELS : -0.0001, lo, hi), 255);
    above[k] = rgba(marginColour(hi > 0 ? (hi * k) / LEVELS : 0, lo, hi), 255);
  }
  const empty = rgba(marginColour(-Infinity, lo, hi), 255);
  const toBelow = lo < 0 ? LEVELS / lo : 0, toAbove = hi > 0 ? LEVELS / hi : 0;
  for (let i = 0; i < ny; i++) {
    const row = (ny - 1 - i) * nx;
    const src = i * nx;
    for (let k = 0; k < nx; k++) {
      const m = margin[src + k];
      words[row + k] = m === -Infinity ? empty
        : m < 0 ? below[Math.min(LEVELS, Math.round(m * toBelow))]
          : above[Math.min(LEVELS, Math.round(m * toAbove))];
    }
  }
  context.putImageData(image, 0, 0);
  return canvas;
}

function buildImages() {
  const h = frame.header;
  if (h.robot.dim === 2) {
    const [ny, nx] = h.map.shape;
    if (h.view.mode === "margin" && frame.arrays.margin) {
      mapImage = marginImage("map", frame.arrays.margin, nx, ny, h.map.margin.min, h.map.margin.max);
    } else {
      mapImage = classImage("map", frame.arrays.status, nx, ny, PLANAR_ALPHA);
    }
    sliceImages = [];
  } else {
    mapImage = null;
    sliceImages = h.slices.map((s, k) => classImage("slice" + k, frame.arrays["slice" + k], s.shape[1], s.shape[0],
      SLICE_ALPHA));
  }
}

// ---------------------------------------------------------------------------- planar drawing

function resize() {
  const r = canvas.getBoundingClientRect();
  const dpr = window.devicePixelRatio || 1;
  canvas.width = Math.max(1, Math.round(r.width * dpr));
  canvas.height = Math.max(1, Math.round(r.height * dpr));
  if (frame) draw();
}

function planarTransform(h) {
  const [x0, x1] = h.view.x_range;
  const [y0, y1] = h.view.y_range;
  const pad = 0.08 * Math.max(x1 - x0, y1 - y0);
  const wx0 = x0 - pad, wx1 = x1 + pad, wy0 = y0 - pad, wy1 = y1 + 0.4 * pad;
  const dpr = window.devicePixelRatio || 1;
  const W = canvas.width, H = canvas.height;
  const s = Math.min(W / (wx1 - wx0), H / (wy1 - wy0));
  const ox = (W - s * (wx1 - wx0)) / 2 - s * wx0;
  const oy = (H - s * (wy1 - wy0)) / 2 + s * wy1;
  return {
    s, dpr,
    px: (x) => ox + s * x,
    py: (y) => oy - s * y,
    wx: (px) => (px - ox) / s,
    wy: (py) => (oy - py) / s,
  };
}

function baseBox(T, base, ground) {
  const xs = base.contacts.map((c) => c[0]);
  const top = ground + chassisHeight(base, ground);
  return { x0: T.px(Math.min(...xs)), x1: T.px(Math.max(...xs)), y0: T.py(top), y1: T.py(ground) };
}

function chassisHeight(base, ground) {
  // Up to a little above the centre of gravity, below the lowest exit point.
  const lowest = Math.min(...base.cables.map((c) => c.exit_point[1])) - ground;
  return Math.max(0.03, Math.min(1.25 * (base.center_of_mass[1] - ground), 0.9 * lowest));
}

function drawPlanar() {
  const h = frame.header;
  const T = planarTransform(h);
  transform = T;
  const W = canvas.width, H = canvas.height, u = T.dpr;
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.clearRect(0, 0, W, H);
  ctx.fillStyle = "#fff";
  ctx.fillRect(0, 0, W, H);
  const [x0, x1, y0, y1] = h.map.extent;
  ctx.imageSmoothingEnabled = false;
  ctx.drawImage(mapImage, T.px(x0), T.py(y1), T.px(x1) - T.px(x0), T.py(y0) - T.py(y1));
  ctx.strokeStyle = "#999";
  ctx.lineWidth = u;
  ctx.strokeRect(T.px(x0), T.py(y1), T.px(x1) - T.px(x0), T.py(y0) - T.py(y1));
  drawAxes(T, h.map.extent);
  const robot = h.robot;
  const ground = Math.min(...robot.bases.flatMap((b) => b.contacts.map((c) => c[1])));
  ctx.strokeStyle = "#777";
  ctx.lineWidth = 1.5 * u;
  ctx.beginPath(); ctx.moveTo(0, T.py(ground)); ctx.lineTo(W, T.py(ground)); ctx.stroke();
  const shown = shownPose(h);
  const tipping = new Set(shown && shown.tipping_bases ? shown.tipping_bases : []);
  const target = shown ? shown.pose : null;
  for (const o of robot.obstacles) { // hatched, named, as in the figures
    const path = () => {
      ctx.beginPath();
      o.vertices.forEach((q, k) => (k ? ctx.lineTo(T.px(q[0]), T.py(q[1])) : ctx.moveTo(T.px(q[0]), T.py(q[1]))));
      ctx.closePath();
    };
    path();
    ctx.fillStyle = OBSTACLE_FILL; ctx.fill();
    ctx.save(); path(); ctx.clip(); hatch(T, o.vertices); ctx.restore();
    path(); ctx.strokeStyle = OBSTACLE_EDGE; ctx.lineWidth = 1.5 * u; ctx.stroke();
    const top = Math.max(...o.vertices.map((q) => q[1]));
    const mid = o.vertices.reduce((a, q) => a + q[0], 0) / o.vertices.length;
    ctx.font = `${12 * u}px system-ui, sans-serif`;
    label(o.name, T.px(mid) - ctx.measureText(o.name).width / 2, T.py(top) - 4 * u, OBSTACLE_EDGE);
  }
  // cables; the one the conditions name is drawn thick, in the colour of its class
  const cond = shown && shown.condition && shown.condition.holds ? shown.condition : null;
  const named = (j, i, which) => which && which[0] === j && which[1] === i;
  if (target) {
    robot.bases.forEach((b, j) => b.cables.forEach((c, i) => {
      const hit = cond && (named(j, i, cond.cable) || named(j, i, cond.other_cable));
      ctx.strokeStyle = hit ? classColour(shown.status) : "#111";
      ctx.lineWidth = (hit ? 3.5 : 1.2) * u;
      ctx.setLineDash(hit ? [8 * u, 4 * u] : []);
      ctx.beginPath(); ctx.moveTo(T.px(c.exit_point[0]), T.py(c.exit_point[1]));
      ctx.lineTo(T.px(target[0]), T.py(target[1])); ctx.stroke();
      ctx.setLineDash([]);
    }));
  }
  robot.bases.forEach((b, j) => {
    const box = baseBox(T, b, ground);
    ctx.fillStyle = b.fixed ? "#c8c8c8d0" : BODY_FILL;
    ctx.strokeStyle = tipping.has(j) ? "#d62728" : BODY_EDGE;
    ctx.lineWidth = (tipping.has(j) ? 3 : 1.5) * u;
    if (b.body) { // the base's own outline, which cables must not cross
      ctx.beginPath();
      b.body.vertices.forEach((q, k) => (k ? ctx.lineTo(T.px(q[0]), T.py(q[1])) : ctx.moveTo(T.px(q[0]), T.py(q[1]))));
      ctx.closePath(); ctx.fill(); ctx.stroke();
    } else {
      ctx.fillRect(box.x0, box.y0, box.x1 - box.x0, box.y1 - box.y0);
      ctx.strokeRect(box.x0, box.y0, box.x1 - box.x0, box.y1 - box.y0);
    }
    if (!b.body) for (const c of b.cables) { // masts
      const ax = T.px(c.exit_point[0]);
      ctx.strokeStyle = "#555"; ctx.lineWidth = 2.5 * u;
      ctx.beginPath(); ctx.moveTo(Math.min(Math.max(ax, box.x0), box.x1), box.y0);
      ctx.lineTo(ax, T.py(c.exit_point[1])); ctx.stroke();
    }
    for (const c of b.contacts) { // wheels
      ctx.fillStyle = "#333";
      ctx.beginPath(); ctx.arc(T.px(c[0]), T.py(c[1]) - 4 * u, 4 * u, 0, 2 * Math.PI); ctx.fill();
    }
    if (!b.fixed) { // centre of gravity
      const gx = T.px(b.center_of_mass[0]), gy = T.py(b.center_of_mass[1]), r = 5 * u;
      ctx.fillStyle = "#fff"; ctx.strokeStyle = "#000"; ctx.lineWidth = u;
      ctx.beginPath(); ctx.arc(gx, gy, r, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
      ctx.fillStyle = "#000";
      ctx.beginPath(); ctx.moveTo(gx, gy); ctx.arc(gx, gy, r, 0, Math.PI / 2); ctx.fill();
      ctx.beginPath(); ctx.moveTo(gx, gy); ctx.arc(gx, gy, r, Math.PI, 1.5 * Math.PI); ctx.fill();
    }
    for (const c of b.cables) { // exit points: drag handles
      const ex = T.px(c.exit_point[0]), ey = T.py(c.exit_point[1]);
      ctx.fillStyle = "#000";
      ctx.fillRect(ex - 4 * u, ey - 4 * u, 8 * u, 8 * u);
      label(c.name, ex + 6 * u, ey - 5 * u, "#000");
    }
    const name = b.name + (b.fixed ? " (fixed)" : "") + (tipping.has(j) ? " tips" : "");
    label(name, box.x0, T.py(ground) + 16 * u, tipping.has(j) ? "#d62728" : "#000");
  });
  if (target) {
    const px = T.px(target[0]), py = T.py(target[1]);
    ctx.fillStyle = "#000"; ctx.strokeStyle = "#fff"; ctx.lineWidth = 1.5 * u;
    ctx.beginPath(); ctx.arc(px, py, 5 * u, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    label("P", px + 7 * u, py - 7 * u, "#000");
  }
}

function hatch(T, vertices) {
  // Diagonal lines over the bounding box of a polygon (the caller clips to it).
  const u = T.dpr;
  const xs = vertices.map((q) => T.px(q[0])), ys = vertices.map((q) => T.py(q[1]));
  const x0 = Math.min(...xs), x1 = Math.max(...xs), y0 = Math.min(...ys), y1 = Math.max(...ys);
  ctx.strokeStyle = OBSTACLE_EDGE; ctx.lineWidth = 0.8 * u;
  ctx.beginPath();
  for (let d = -(y1 - y0); d < x1 - x0; d += 6 * u) { ctx.moveTo(x0 + d, y1); ctx.lineTo(x0 + d + (y1 - y0), y0); }
  ctx.stroke();
}

function label(text, x, y, colour) {
  const u = window.devicePixelRatio || 1;
  ctx.font = `${12 * u}px system-ui, sans-serif`;
  ctx.lineWidth = 3 * u;
  ctx.strokeStyle = "#ffffffd0";
  ctx.strokeText(text, x, y);
  ctx.fillStyle = colour;
  ctx.fillText(text, x, y);
}

function niceStep(span, count) {
  const raw = span / count;
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  for (const m of [1, 2, 5, 10]) if (m * p >= raw) return m * p;
  return 10 * p;
}

function drawAxes(T, extent) {
  const [x0, x1, y0, y1] = extent;
  const u = T.dpr;
  ctx.fillStyle = "#333";
  ctx.font = `${11 * u}px system-ui, sans-serif`;
  const sx = niceStep(x1 - x0, 8), sy = niceStep(y1 - y0, 6);
  ctx.strokeStyle = "#999"; ctx.lineWidth = u;
  for (let x = Math.ceil(x0 / sx) * sx; x <= x1 + 1e-9; x += sx) {
    ctx.beginPath(); ctx.moveTo(T.px(x), T.py(y1)); ctx.lineTo(T.px(x), T.py(y1) - 5 * u); ctx.stroke();
    ctx.fillText(x.toFixed(sx < 1 ? 1 : 0), T.px(x) - 8 * u, T.py(y1) - 8 * u);
  }
  for (let y = Math.ceil(y0 / sy) * sy; y <= y1 + 1e-9; y += sy) {
    ctx.beginPath(); ctx.moveTo(T.px(x1), T.py(y)); ctx.lineTo(T.px(x1) + 5 * u, T.py(y)); ctx.stroke();
    ctx.fillText(y.toFixed(sy < 1 ? 1 : 0), T.px(x1) + 8 * u, T.py(y) + 4 * u);
  }
  ctx.fillText("x (m)", T.px(x1) - 34 * u, T.py(y1) - 22 * u);
  ctx.fillText("y (m)", T.px(x1) + 8 * u, T.py(y1) - 22 * u);
}

// ---------------------------------------------------------------------------- spatial drawing

function spatialProjection(h) {
  const [x0, x1] = h.view.x_range, [y0, y1] = h.view.y_range;
  const top = Math.max(...h.robot.bases.flatMap((b) => b.cables.map((c) => c.exit_point[2])), ...h.view.slices);
  const pts = [[x0, y0], [x1, y1], ...h.robot.bases.flatMap((b) => b.support.map((q) => [q[0], q[1]]))];
  const [bx0, bx1] = [Math.min(...pts.map((q) => q[0])), Math.max(...pts.map((q) => q[0]))];
  const [by0, by1] = [Math.min(...pts.map((q) => q[1])), Math.max(...pts.map((q) => q[1]))];
  let centre = [(bx0 + bx1) / 2, (by0 + by1) / 2, top / 2];
  let radius = 0.5 * Math.hypot(bx1 - bx0, by1 - by0, top);
  // While something is dragged the framing stays put, so that the point under the pointer
  // stays under it (moving a base or a post would otherwise re-centre the view).
  if (drag && drag.framing) ({ centre, radius } = drag.framing);
  const W = canvas.width, H = canvas.height;
  const s = camera.zoom * 0.95 * Math.min(W, H) / (2 * radius);
  const ca = Math.cos(camera.az), sa = Math.sin(camera.az), ce = Math.cos(camera.el), se = Math.sin(camera.el);
  const cx = W / 2, cy = H / 2;
  const P = (p) => {
    const X = p[0] - centre[0], Y = p[1] - centre[1], Z = p[2] - centre[2];
    const u = ca * X + sa * Y, d = -sa * X + ca * Y;
    return [cx + s * u, cy - s * (Z * ce + d * se), d * ce - Z * se];
  };
  // The point of the horizontal plane at height z under a canvas pixel (the inverse of P there).
  const plane = (px, py, z) => {
    const u = (px - cx) / s;
    const d = ((cy - py) / s - (z - centre[2]) * ce) / se;
    return [ca * u - sa * d + centre[0], sa * u + ca * d + centre[1]];
  };
  const ground = (px, py) => plane(px, py, 0);
  return { P, plane, ground, s, ca, sa, ce, se, cx, cy, centre, radius };
}

function poly3(points, fill, stroke, width) {
  const u = window.devicePixelRatio || 1;
  ctx.beginPath();
  points.forEach((p, k) => (k ? ctx.lineTo(p[0], p[1]) : ctx.moveTo(p[0], p[1])));
  ctx.closePath();
  if (fill) { ctx.fillStyle = fill; ctx.fill(); }
  if (stroke) { ctx.strokeStyle = stroke; ctx.lineWidth = (width || 1) * u; ctx.stroke(); }
}

function line3(a, b, colour, width) {
  const u = window.devicePixelRatio || 1;
  ctx.strokeStyle = colour; ctx.lineWidth = width * u;
  ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); ctx.stroke();
}

function rotation(roll, pitch, yaw) {
  const cr = Math.cos(roll), sr = Math.sin(roll), cp = Math.cos(pitch), sp = Math.sin(pitch);
  const cy = Math.cos(yaw), sy = Math.sin(yaw);
  return [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
    [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
    [-sp, cp * sr, cp * cr]];
}

function drawSpatial() {
  const h = frame.header;
  const V = spatialProjection(h);
  transform = V;
  const W = canvas.width, H = canvas.height, u = window.devicePixelRatio || 1;
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.fillStyle = "#fff";
  ctx.fillRect(0, 0, W, H);
  const [x0, x1] = h.view.x_range, [y0, y1] = h.view.y_range;
  // ground grid
  const step = niceStep(Math.max(x1 - x0, y1 - y0), 8);
  for (let x = Math.ceil(x0 / step) * step; x <= x1 + 1e-9; x += step) line3(V.P([x, y0, 0]), V.P([x, y1, 0]), "#e0e0e0", 1);
  for (let y = Math.ceil(y0 / step) * step; y <= y1 + 1e-9; y += step) line3(V.P([x0, y, 0]), V.P([x1, y, 0]), "#e0e0e0", 1);
  poly3([[x0, y0, 0], [x1, y0, 0], [x1, y1, 0], [x0, y1, 0]].map(V.P), null, "#aaa", 1);
  const o = V.P([x0, y0, 0]);
  line3(o, V.P([x0 + step, y0, 0]), "#d62728", 2); label("x", ...V.P([x0 + 1.15 * step, y0, 0]).slice(0, 2), "#d62728");
  line3(o, V.P([x0, y0 + step, 0]), "#2ca02c", 2); label("y", ...V.P([x0, y0 + 1.15 * step, 0]).slice(0, 2), "#2ca02c");
  line3(o, V.P([x0, y0, step]), "#1f5fbf", 2); label("z", ...V.P([x0, y0, 1.15 * step]).slice(0, 2), "#1f5fbf");
  const shown = shownPose(h);
  const tipping = new Set(shown && shown.tipping_bases ? shown.tipping_bases : []);
  // support polygons and bodies
  h.robot.bases.forEach((b, j) => {
    poly3(b.support.map(V.P), b.fixed ? "#c8c8c8" : "#d8d8d8", tipping.has(j) ? "#d62728" : "#333", tipping.has(j) ? 3 : 1.5);
    const g = V.P(b.center_of_mass);
    const gg = V.P([b.center_of_mass[0], b.center_of_mass[1], 0]);
    line3(gg, g, "#888", 1);
    ctx.fillStyle = "#000"; ctx.beginPath(); ctx.arc(g[0], g[1], 4 * u, 0, 2 * Math.PI); ctx.fill();
    const c = b.support.reduce((a, p) => [a[0] + p[0] / b.support.length, a[1] + p[1] / b.support.length, 0], [0, 0, 0]);
    const lc = V.P(c);
    label(b.name + (b.fixed ? " (fixed)" : ""), lc[0], lc[1] + 16 * u, "#000");
  });
  // obstacles and base bodies: translucent solids, edges, names
  for (const o of h.robot.obstacles) solid3(V, o, OBSTACLE_FILL + "70", OBSTACLE_EDGE, o.name);
  h.robot.bases.forEach((b) => { if (b.body) solid3(V, b.body, "#b4b4b450", "#555", ""); });
  // slices, lowest first when seen from above
  const order = h.slices.map((s, k) => k).sort((a, b) => (h.slices[a].z - h.slices[b].z) * Math.sign(V.se || 1));
  for (const k of order) {
    const sl = h.slices[k];
    const [ny, nx] = sl.shape;
    const [ex0, ex1, ey0, ey1] = sl.extent;
    const z = sl.z;
    const o0 = V.P([ex0, ey1, z]), oa = V.P([ex1, ey1, z]), ob = V.P([ex0, ey0, z]);
    ctx.save();
    ctx.setTransform((oa[0] - o0[0]) / nx, (oa[1] - o0[1]) / nx, (ob[0] - o0[0]) / ny, (ob[1] - o0[1]) / ny, o0[0], o0[1]);
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(sliceImages[k], 0, 0);
    ctx.restore();
    poly3([[ex0, ey0, z], [ex1, ey0, z], [ex1, ey1, z], [ex0, ey1, z]].map(V.P), null, "#666", 1);
    label(`z = ${z} m`, ...V.P([ex1, ey0, z]).slice(0, 2), "#333");
  }
  // legend of the slices
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  const entries = shownClasses.map((c) => c.label);
  entries.forEach((name, k) => {
    const c = COLOURS[CODE[name]];
    ctx.fillStyle = `rgba(${c.join(",")}, ${Math.max(0.25, SLICE_ALPHA[name] / 255)})`;
    ctx.fillRect(12 * u, (12 + 18 * k) * u, 12 * u, 12 * u);
    label(name + (SLICE_ALPHA[name] < 64 ? " (faint)" : ""), 30 * u, (22 + 18 * k) * u, "#000");
  });
  label(`slices at orientation (${h.view.orientation.join(", ") || "—"}) rad`, 12 * u, (26 + 18 * entries.length) * u, "#333");
  // cables to the platform
  const target = h.pose ? h.pose.pose : null;
  const R = target && target.length === 6 ? rotation(target[3], target[4], target[5]) : null;
  const attach = (c) => {
    if (!target) return null;
    if (!R || !c.attachment) return target.slice(0, 3);
    const a = c.attachment;
    return [0, 1, 2].map((r) => target[r] + R[r][0] * a[0] + R[r][1] * a[1] + R[r][2] * a[2]);
  };
  const platform = [];
  const cond = shown && shown.condition && shown.condition.holds ? shown.condition : null;
  const named = (j, i, which) => which && which[0] === j && which[1] === i;
  h.robot.bases.forEach((b, j) => b.cables.forEach((c, i) => {
    const e = V.P(c.exit_point);
    const foot = V.P([c.exit_point[0], c.exit_point[1], 0]);
    line3(foot, e, "#555", 2.5);
    const a = attach(c);
    if (a) {
      const hit = cond && (named(j, i, cond.cable) || named(j, i, cond.other_cable));
      ctx.setLineDash(hit ? [8 * u, 4 * u] : []);
      line3(e, V.P(a), hit ? classColour(shown.status) : "#111", hit ? 3.5 : 1.2);
      ctx.setLineDash([]);
      platform.push(a);
    }
    const held = drag && drag.hit && drag.hit.kind === "exit" && drag.hit.j === j && drag.hit.i === i;
    ctx.fillStyle = held ? "#d62728" : "#000";
    ctx.fillRect(e[0] - 4 * u, e[1] - 4 * u, 8 * u, 8 * u);
  }));
  if (target) {
    if (platform.length >= 3 && R) {
      const pts = platform.map(V.P);
      const hull = convexHull2(pts);
      poly3(hull, "#ffb00080", "#a06000", 1.5);
    }
    const p = V.P(target.slice(0, 3));
    ctx.fillStyle = "#000"; ctx.beginPath(); ctx.arc(p[0], p[1], 5 * u, 0, 2 * Math.PI); ctx.fill();
    label("P", p[0] + 7 * u, p[1] - 7 * u, "#000");
  }
}

function prismOutline(o) {
  // A solid as a footprint (x, y) and its heights: box, prism (a base's body) or cylinder.
  if (o.kind === "box") {
    const [x0, y0, z0] = o.lower, [x1, y1, z1] = o.upper;
    return { foot: [[x0, y0], [x1, y0], [x1, y1], [x0, y1]], z0, z1, round: false };
  }
  if (o.kind === "cylinder") {
    const foot = [];
    for (let k = 0; k < 48; k++) {
      const a = (2 * Math.PI * k) / 48;
      foot.push([o.center[0] + o.radius * Math.cos(a), o.center[1] + o.radius * Math.sin(a)]);
    }
    return { foot, z0: 0, z1: o.height, round: true };
  }
  return { foot: o.vertices, z0: 0, z1: o.height, round: false };
}

function solid3(V, o, fill, edge, name) {
  const { foot, z0, z1, round } = prismOutline(o);
  const bottom = foot.map((q) => V.P([q[0], q[1], z0])), top = foot.map((q) => V.P([q[0], q[1], z1]));
  // Side faces, then the top: enough for the convex solids of robot files (no depth sorting).
  for (let k = 0; k < foot.length; k++) {
    const n = (k + 1) % foot.length;
    poly3([bottom[k], bottom[n], top[n], top[k]], fill, round ? null : edge, 1);
  }
  poly3(bottom, null, edge, 1);
  poly3(top, fill, edge, 1.5);
  if (round) { // the silhouette: the two vertical lines furthest left and right on the screen
    const xs = bottom.map((q) => q[0]);
    for (const k of [xs.indexOf(Math.min(...xs)), xs.indexOf(Math.max(...xs))]) line3(bottom[k], top[k], edge, 1);
  }
  if (name) {
    const c = foot.reduce((a, q) => [a[0] + q[0] / foot.length, a[1] + q[1] / foot.length], [0, 0]);
    const p = V.P([c[0], c[1], z1]);
    label(name, p[0] + 4, p[1] - 6, OBSTACLE_EDGE);
  }
}

function convexHull2(points) {
  const pts = points.map((p) => [p[0], p[1]]).sort((a, b) => a[0] - b[0] || a[1] - b[1]);
  const cross = (o, a, b) => (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  const half = (list) => {
    const out = [];
    for (const p of list) {
      while (out.length >= 2 && cross(out[out.length - 2], out[out.length - 1], p) <= 0) out.pop();
      out.push(p);
    }
    return out;
  };
  const lower = half(pts), upper = half(pts.slice().reverse());
  return lower.slice(0, -1).concat(upper.slice(0, -1));
}

function draw() {
  if (!frame) return;
  if (frame.header.robot.dim === 2) drawPlanar();
  else drawSpatial();
}

// ---------------------------------------------------------------------------- the panel

const fmt = (v, digits = 6) => (typeof v === "string" ? v : Number(v.toPrecision(digits)).toString());

function updatePanel() {
  const h = frame.header;
  const robot = h.robot;
  document.getElementById("robot-name").textContent = `${robot.name} (${h.name})`;
  document.getElementById("slices-row").hidden = robot.dim !== 3;
  document.getElementById("orientation-row").hidden = robot.pose_columns.length === robot.dim;
  document.querySelector('input[name=mode][value=margin]').disabled = !(h.map && h.map.margin);
  for (const r of document.querySelectorAll("input[name=mode]")) r.checked = r.value === h.view.mode;
  setInput("view.resolution", h.view.resolution.join(", "));
  setInput("view.x_range", h.view.x_range.map((v) => fmt(v)).join(", "));
  setInput("view.y_range", h.view.y_range.map((v) => fmt(v)).join(", "));
  setInput("view.slices", h.view.slices.join(", "));
  setInput("view.orientation", h.view.orientation.join(", "));
  document.getElementById("pose-label").textContent = `pose (${robot.pose_columns.join(", ")})`;
  setInput("pose", h.pose ? h.pose.pose.map((v) => fmt(v)).join(", ") : "");
  document.getElementById("hint").textContent = robot.dim === 2
    ? "drag a base or an exit point (black square); click the map to analyse a pose"
    : "drag a base along the ground, or an exit point (black square; with Shift: up and down); drag elsewhere to turn the view, wheel to zoom; type a pose on the right";
  areas(h);
  colourBar(h);
  poseResult(h);
  robotControls(robot);
  showErrors(viewer.errors);
}

function setInput(field, value) {
  const input = document.querySelector(`input[data-field="${field}"]`);
  if (!input || document.activeElement === input || viewer.errors[field]) return;
  input.value = value;
}

function areas(h) {
  const el = document.getElementById("areas");
  const rows = [];
  const block = (classes, title) => {
    const key = Object.values(classes)[0].area_m2 !== undefined ? "area_m2" : "volume_m3";
    rows.push(`<table data-areas="${title}"><tr><th>${title}</th><th>cells</th><th>fraction</th><th>area (m²)</th></tr>`);
    for (const { label: name } of shownClasses) {
      if (!(name in classes)) continue;
      const c = classes[name];
      const colour = classColour(name);
      rows.push(`<tr data-class="${name}"><td><span class="swatch" style="background:${colour}"></span>${name}</td>` +
        `<td>${c.cells}</td><td>${c.fraction.toFixed(4)}</td><td class="area" data-value="${c[key]}">${c[key].toFixed(4)}</td></tr>`);
    }
    rows.push("</table>");
  };
  if (h.robot.dim === 2) block(h.classes, "map");
  else h.slices.forEach((s) => block(s.classes, `z = ${s.z} m`));
  el.innerHTML = rows.join("");
}

function colourBar(h) {
  const section = document.getElementById("colorbar-section");
  const show = h.robot.dim === 2 && h.view.mode === "margin" && h.map.margin;
  section.hidden = !show;
  if (!show) return;
  const { min, max, empty_cells } = h.map.margin;
  const bar = document.getElementById("colorbar");
  const bctx = bar.getContext("2d");
  for (let k = 0; k < bar.width; k++) {
    const m = min + (max - min) * (k + 0.5) / bar.width;
    bctx.fillStyle = `rgb(${marginColour(m, min, max).join(",")})`;
    bctx.fillRect(k, 0, 1, bar.height);
  }
  const at = (v) => `${(100 * (v - min)) / (max - min || 1)}%`;
  const zero = min < 0 && max > 0 ? `<span style="left:${at(0)}; transform: translateX(-50%)">0</span>` : "";
  document.getElementById("colorbar-ticks").innerHTML =
    `<span style="left:0">${fmt(min, 3)}</span>${zero}<span style="right:0">${fmt(max, 3)}</span>`;
  document.getElementById("colorbar-note").innerHTML = empty_cells
    ? `<span class="swatch" style="background:#444"></span>A<sub>2</sub> empty (margin −∞): ${empty_cells} cells`
    : "";
}

function poseResult(h) {
  const el = document.getElementById("pose-result");
  const aws = document.getElementById("aws");
  const p = shownPose(h);
  const below = document.getElementById("pose-tensions");
  below.innerHTML = "";
  for (const e of [el, aws, below]) e.classList.toggle("stale", Boolean(p && p.stale));
  if (!p) { el.innerHTML = "<i>no pose selected</i>"; aws.hidden = true; return; }
  if (p.status === undefined && !p.error) { el.innerHTML = "<i>computing…</i>"; aws.hidden = true; return; }
  if (p.error) { el.innerHTML = `<div class="neg">${escapeHtml(p.error)}</div>`; aws.hidden = true; return; }
  const rows = [];
  const colour = classColour(p.status);
  rows.push(`<div class="big"><span class="swatch" style="background:${colour}"></span><span id="pose-status">${p.status}</span></div>`);
  rows.push(`<table><tr><td>capacity margin of A<sub>2</sub> (with tipping)</td><td id="margin" data-value="${p.margin}">${fmt(p.margin)} N</td></tr>`);
  rows.push(`<tr><td>capacity margin of A<sub>1</sub> (cable limits)</td><td id="cable-margin" data-value="${p.cable_margin}">${fmt(p.cable_margin)} N</td></tr>`);
  rows.push("</table>");
  const cond = p.condition;
  if (cond) {
    const clearance = `clearance ${fmt(cond.clearance, 4)} m`;
    rows.push(cond.holds
      ? `<div id="condition" class="neg" data-reason="${escapeHtml(cond.reason)}">the pose is unusable: ` +
        `${escapeHtml(cond.reason)}; ${clearance}</div>` +
        `<div id="wrench-status">without the geometric conditions: ${p.wrench_status}</div>`
      : `<div id="condition" data-reason="">no cable touches anything, every length within its limits; ${clearance}</div>`);
  }
  const names = h.robot.bases.map((b) => b.name);
  rows.push(`<div id="tipping">${p.tipping_bases.length ? "base that tips: <b class=neg>" +
    p.tipping_bases.map((j) => escapeHtml(names[j])).join(", ") + "</b>" : "no base tips"}${p.reason ? " — " + escapeHtml(p.reason) : ""}</div>`);
  el.innerHTML = rows.join("");
  rows.length = 0;
  if (p.tensions) {
    const t = p.tensions;
    rows.push(`<div>${t.stabilising ? "stabilising tensions (analytic centre, every base down)"
      : "no tensions keep every base down; tensions within the cable limits only:"}</div>`);
    rows.push('<table id="tensions"><tr><th>cable</th><th>tension (N)</th></tr>');
    t.cables.forEach((c, k) => rows.push(`<tr><td>${escapeHtml(c)}</td><td>${fmt(t.values[k], 4)}</td></tr>`));
    rows.push('</table><table><tr><th>base</th><th>left contact (N)</th><th>right contact (N)</th></tr>');
    t.contact_forces.forEach((f, j) => {
      if (!f) return;
      const cell = (v) => `<td class="${v < 0 ? "neg" : ""}">${fmt(v, 4)}${v < 0 ? " lifts" : ""}</td>`;
      rows.push(`<tr><td>${escapeHtml(names[j])}</td>${cell(f[0])}${cell(f[1])}</tr>`);
    });
    rows.push("</table>");
  } else if (h.robot.dim === 3) {
    rows.push("<div><i>tension distribution: planar robots only (mcdpr.distribute_tensions)</i></div>");
  }
  below.innerHTML = rows.join("");
  aws.hidden = !p.A1;
  if (p.A1) drawAws(aws, p, h.robot.required_wrench_set);
}

function drawAws(el, p, R) {
  const c = el.getContext("2d");
  const W = el.width, H = el.height;
  c.setTransform(1, 0, 0, 1, 0, 0);
  c.fillStyle = "#fff"; c.fillRect(0, 0, W, H);
  const pts = [...p.A1, ...p.A2, ...R];
  let xs = pts.map((q) => q[0]), ys = pts.map((q) => q[1]);
  let fx0 = Math.min(...xs, 0), fx1 = Math.max(...xs, 0), fy0 = Math.min(...ys, 0), fy1 = Math.max(...ys, 0);
  const pad = 0.08 * Math.max(fx1 - fx0, fy1 - fy0, 1e-9);
  fx0 -= pad; fx1 += pad; fy0 -= pad; fy1 += pad;
  const L = 44, B = 30, T = 34, s = Math.min((W - L - 10) / (fx1 - fx0), (H - B - T) / (fy1 - fy0));
  // Equal scales; the unused room is split on both sides of the plot.
  const ox = L + ((W - L - 10) - s * (fx1 - fx0)) / 2, oy = H - B - ((H - B - T) - s * (fy1 - fy0)) / 2;
  const X = (x) => ox + s * (x - fx0), Y = (y) => oy - s * (y - fy0);
  c.strokeStyle = "#ccc"; c.lineWidth = 1;
  c.font = "11px system-ui, sans-serif"; c.fillStyle = "#333";
  const sx = niceStep(fx1 - fx0, 6), sy = niceStep(fy1 - fy0, 6);
  for (let x = Math.ceil(fx0 / sx) * sx; x <= fx1; x += sx) {
    c.beginPath(); c.moveTo(X(x), Y(fy0)); c.lineTo(X(x), Y(fy1)); c.stroke();
    c.fillText(fmt(x, 3), X(x) - 8, H - B + 13);
  }
  for (let y = Math.ceil(fy0 / sy) * sy; y <= fy1; y += sy) {
    c.beginPath(); c.moveTo(X(fx0), Y(y)); c.lineTo(X(fx1), Y(y)); c.stroke();
    c.fillText(fmt(y, 3), 4, Y(y) + 4);
  }
  c.fillText("f_x (N)", W - 52, H - 4);
  c.fillText("f_y (N)", 4, Y(fy1) - 6);
  const polygon = (v, fill, stroke) => {
    if (!v.length) return;
    c.beginPath(); v.forEach((q, k) => (k ? c.lineTo(X(q[0]), Y(q[1])) : c.moveTo(X(q[0]), Y(q[1])))); c.closePath();
    if (fill && v.length > 2) { c.fillStyle = fill; c.fill(); }
    c.strokeStyle = stroke; c.lineWidth = 2; c.stroke();
  };
  polygon(p.A1, "#1f5fbf22", "#1f5fbf");
  polygon(p.A2, "#2ca02c66", "#2ca02c");
  c.fillStyle = "#000";
  for (const r of R) { c.beginPath(); c.arc(X(r[0]), Y(r[1]), 4, 0, 2 * Math.PI); c.fill(); }
  if (R.length > 1) polygon(R, null, "#000");
  c.fillStyle = "#1f5fbf"; c.fillText("A_1: cable limits", 60, 12);
  c.fillStyle = "#2ca02c"; c.fillText(p.A2.length ? "A_2: with tipping" : "A_2: empty (a base tips)", 60, 26);
  c.fillStyle = "#000"; c.fillText("● R (required)", 190, 12);
}

function escapeHtml(s) {
  return String(s).replace(/[&<>"']/g, (ch) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" }[ch]));
}

function robotControls(robot) {
  const key = JSON.stringify([robot.name, robot.dim, robot.bases.map((b) => [b.name, b.cables.length]), frame.header.name]);
  const el = document.getElementById("robot-controls");
  if (key !== structureKey) {
    structureKey = key;
    const rows = [];
    const input = (field, text) => `<label class="row">${text} <input type="text" data-field="${field}"></label>`;
    rows.push(input("end_effector.mass", "end-effector mass (kg)"));
    rows.push(input("required_wrench_set", "required wrench set (N; vertices ; separated)"));
    robot.bases.forEach((b, j) => {
      rows.push(`<div class="base-block"><b>${escapeHtml(b.name)}${b.fixed ? " (fixed)" : ""}</b>`);
      rows.push(input(`bases[${j}].mass`, "mass (kg)"));
      rows.push(input(`bases[${j}].position`, robot.dim === 2 ? "position: left contact x (m)" : "position: centre x, y (m)"));
      b.cables.forEach((c, i) => {
        rows.push(input(`bases[${j}].cables[${i}].exit_point`, `${escapeHtml(c.name)} exit point (m)`));
        rows.push(input(`bases[${j}].cables[${i}].tension`, `${escapeHtml(c.name)} t_min, t_max (N)`));
      });
      rows.push("</div>");
    });
    el.innerHTML = rows.join("");
    for (const inp of el.querySelectorAll("input[data-field]")) inp.value = "";
  }
  setInput("end_effector.mass", fmt(robot.end_effector_mass));
  setInput("required_wrench_set", robot.required_wrench_set.map((r) => r.map((v) => fmt(v)).join(" ")).join("; "));
  robot.bases.forEach((b, j) => {
    setInput(`bases[${j}].mass`, fmt(b.mass));
    setInput(`bases[${j}].position`, b.position.map((v) => fmt(v)).join(", "));
    b.cables.forEach((c, i) => {
      setInput(`bases[${j}].cables[${i}].exit_point`, c.exit_point.map((v) => fmt(v)).join(", "));
      setInput(`bases[${j}].cables[${i}].tension`, c.tension.map((v) => fmt(v)).join(", "));
    });
  });
}

function showErrors(errors) {
  const el = document.getElementById("messages");
  el.innerHTML = Object.values(errors).map((m) => `<div>${escapeHtml(m)}</div>`).join("");
  for (const inp of document.querySelectorAll("input[data-field]")) {
    inp.classList.toggle("invalid", inp.dataset.field in errors);
  }
}

// ---------------------------------------------------------------------------- input

document.addEventListener("change", (event) => {
  const t = event.target;
  if (t.dataset && t.dataset.field) setField(t.dataset.field, t.value);
  else if (t.name === "mode") setField("view.mode", t.value);
});
document.addEventListener("keydown", (event) => {
  const t = event.target;
  if (event.key === "Enter" && t.dataset && t.dataset.field) t.blur();
});
document.getElementById("fit").addEventListener("click", () => send({ op: "fit" }));
document.getElementById("download").addEventListener("click", () => send({ op: "download" }));
document.getElementById("upload").addEventListener("change", (event) => {
  const file = event.target.files[0];
  if (!file) return;
  const reader = new FileReader();
  reader.onload = () => send({ op: "load", name: file.name, text: String(reader.result) });
  reader.onerror = () => showErrors({ file: `${file.name}: cannot be read` });
  reader.readAsText(file);
  event.target.value = "";
});

function canvasPoint(event) {
  const r = canvas.getBoundingClientRect();
  const dpr = window.devicePixelRatio || 1;
  return [(event.clientX - r.left) * dpr, (event.clientY - r.top) * dpr];
}

function hitPlanar(px, py) {
  const h = frame.header, T = transform, u = T.dpr;
  const ground = Math.min(...h.robot.bases.flatMap((b) => b.contacts.map((c) => c[1])));
  for (const [j, b] of h.robot.bases.entries()) {
    for (const [i, c] of b.cables.entries()) {
      if (Math.hypot(T.px(c.exit_point[0]) - px, T.py(c.exit_point[1]) - py) <= 8 * u) {
        return { kind: "exit", j, i };
      }
    }
  }
  for (const [j, b] of h.robot.bases.entries()) {
    const box = baseBox(T, b, ground);
    if (px >= box.x0 - 6 * u && px <= box.x1 + 6 * u && py >= box.y0 - 6 * u && py <= box.y1 + 10 * u) {
      return { kind: "base", j };
    }
    if (b.body && insidePolygon([T.wx(px), T.wy(py)], b.body.vertices)) return { kind: "base", j };
  }
  return null;
}

function hitExit3(px, py) {
  // The exit point drawn within 8 px of a canvas pixel (the nearest), or null.
  const u = window.devicePixelRatio || 1;
  let best = null, dist = 8 * u;
  frame.header.robot.bases.forEach((b, j) => b.cables.forEach((c, i) => {
    const q = transform.P(c.exit_point);
    const d = Math.hypot(q[0] - px, q[1] - py);
    if (d <= dist) { dist = d; best = { kind: "exit", j, i }; }
  }));
  return best;
}

function insidePolygon(pt, poly) {
  let inside = false;
  for (let a = 0, b = poly.length - 1; a < poly.length; b = a++) {
    const [xa, ya] = poly[a], [xb, yb] = poly[b];
    if ((ya > pt[1]) !== (yb > pt[1]) && pt[0] < ((xb - xa) * (pt[1] - ya)) / (yb - ya) + xa) inside = !inside;
  }
  return inside;
}

canvas.addEventListener("pointerdown", (event) => {
  if (!frame) return;
  const [px, py] = canvasPoint(event);
  const h = frame.header;
  canvas.setPointerCapture(event.pointerId);
  if (h.robot.dim === 2) {
    const hit = hitPlanar(px, py);
    drag = { hit, start: [px, py], moved: false, world: [transform.wx(px), transform.wy(py)] };
    if (hit && hit.kind === "base") drag.position = h.robot.bases[hit.j].position[0];
  } else {
    const framing = { centre: transform.centre, radius: transform.radius };
    const exit = hitExit3(px, py);
    if (exit) {
      // An exit point moves in its horizontal plane; with Shift held, up and down.
      const e = h.robot.bases[exit.j].cables[exit.i].exit_point;
      drag = { hit: exit, start: [px, py], moved: false, world: transform.plane(px, py, e[2]), exit: e.slice(),
        vertical: event.shiftKey, framing, camera: { ...camera } };
      return;
    }
    // A base is held by the top of its body (if it has one: the plane there moves with the
    // pointer) or by its support polygon on the ground.
    let j = -1, z = 0;
    h.robot.bases.forEach((b, k) => {
      if (j < 0 && b.body && insidePolygon(transform.plane(px, py, b.body.height), b.body.vertices)) {
        j = k; z = b.body.height;
      }
    });
    if (j < 0) j = h.robot.bases.findIndex((b) => insidePolygon(transform.ground(px, py), b.support.map((p) => [p[0], p[1]])));
    drag = { hit: j >= 0 ? { kind: "base", j } : null, start: [px, py], moved: false, world: transform.plane(px, py, z),
      z, camera: { ...camera }, framing };
    if (j >= 0) drag.position = h.robot.bases[j].position.slice();
  }
});

canvas.addEventListener("pointermove", (event) => {
  if (!frame) return;
  const [px, py] = canvasPoint(event);
  if (!drag) {
    const hit = frame.header.robot.dim === 2 ? hitPlanar(px, py) : hitExit3(px, py);
    canvas.style.cursor = hit ? "grab" : "crosshair";
    return;
  }
  const u = window.devicePixelRatio || 1;
  if (Math.hypot(px - drag.start[0], py - drag.start[1]) > 3 * u) drag.moved = true;
  if (!drag.moved) return;
  const h = frame.header;
  if (h.robot.dim === 2) {
    const wx = transform.wx(px), wy = transform.wy(py);
    if (!drag.hit) return;
    if (drag.hit.kind === "base") {
      setField(`bases[${drag.hit.j}].position`, [drag.position + wx - drag.world[0]]);
    } else {
      setField(`bases[${drag.hit.j}].cables[${drag.hit.i}].exit_point`, [wx, wy]);
    }
  } else if (drag.hit && drag.hit.kind === "exit") {
    const field = `bases[${drag.hit.j}].cables[${drag.hit.i}].exit_point`;
    const e = drag.exit;
    if (drag.vertical) {
      const dz = (drag.start[1] - py) / (transform.s * transform.ce);
      setField(field, [e[0], e[1], e[2] + dz]);
    } else {
      const g = transform.plane(px, py, e[2]);
      setField(field, [e[0] + g[0] - drag.world[0], e[1] + g[1] - drag.world[1], e[2]]);
    }
  } else if (drag.hit) {
    const g = transform.plane(px, py, drag.z);
    setField(`bases[${drag.hit.j}].position`, [drag.position[0] + g[0] - drag.world[0], drag.position[1] + g[1] - drag.world[1]]);
  } else {
    camera.az = drag.camera.az - (px - drag.start[0]) / (200 * u);
    camera.el = Math.max(0.05, Math.min(1.5, drag.camera.el + (py - drag.start[1]) / (200 * u)));
    draw();
  }
});

canvas.addEventListener("pointerup", (event) => {
  if (!frame || !drag) return;
  const h = frame.header;
  if (!drag.moved && h.robot.dim === 2 && !drag.hit) {
    setField("pose", [transform.wx(drag.start[0]), transform.wy(drag.start[1])]);
  }
  const framed = drag.framing && drag.moved;
  drag = null;
  if (framed) draw(); // the view frames the robot as it is now
});

canvas.addEventListener("wheel", (event) => {
  if (!frame || frame.header.robot.dim !== 3) return;
  event.preventDefault();
  camera.zoom = Math.max(0.3, Math.min(5, camera.zoom * Math.exp(-event.deltaY / 500)));
  draw();
}, { passive: false });

// For tests and scripts: page coordinates (CSS px) of a world point of the planar view.
viewer.toPage = (x, y) => {
  const r = canvas.getBoundingClientRect(), dpr = window.devicePixelRatio || 1;
  return [r.left + transform.px(x) / dpr, r.top + transform.py(y) / dpr];
};
viewer.toPage3 = (p) => {
  const r = canvas.getBoundingClientRect(), dpr = window.devicePixelRatio || 1;
  const q = transform.P(p);
  return [r.left + q[0] / dpr, r.top + q[1] / dpr];
};
viewer.setCamera = (az, el, zoom) => { camera = { az, el, zoom: zoom || 1 }; draw(); };
// The colour drawn at page coordinates (CSS px) on the scene: [r, g, b, a].
viewer.pixel = (x, y) => {
  const r = canvas.getBoundingClientRect(), dpr = window.devicePixelRatio || 1;
  return Array.from(ctx.getImageData(Math.round((x - r.left) * dpr), Math.round((y - r.top) * dpr), 1, 1).data);
};

window.addEventListener("resize", resize);
resize();
connect();
