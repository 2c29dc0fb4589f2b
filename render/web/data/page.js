// pictoon's live page: draws the outlines `pictoon serve` sends and glides between them, the
// whole drawing under the head transform the server sends with them (life's nods and sway).
// The server computes every outline (protocol/outlines.py); this script only turns polygons
// into SVG paths, tweens a path's points towards its newest outline over the frame's glide
// time at the display rate, reconnects by itself, tells the server how many messages it has
// taken (so a page that lags is skipped rather than fed a backlog), and sends keys 0-9.
// `window.pictoon` holds counters for tests and benchmarks.
"use strict";
(() => {
  const SVG_NS = "http://www.w3.org/2000/svg";
  const KEEP = 20000;  // how many per-frame records the counters keep
  const svg = document.getElementById("cartoon");
  const layers = new Map();  // id -> {el, sizes, from, to, t0, glide, dirty}
  const IDENTITY = [1, 0, 0, 1, 0, 0];
  let group = null;  // every path, under the head's transform (SVG matrix a b c d e f)
  const head = {from: null, to: IDENTITY, t0: 0, glide: 1, dirty: false};
  const stats = {connected: false, connects: 0, scenes: 0, frames: 0, rafs: 0,
                 applied: [], drawn: [], bad: 0};
  window.pictoon = stats;
  let pending = [];  // frames taken since the last animation frame: [stream, seq, t_wall, t]
  const ACK_EVERY = 100;  // messages between two {"got": n} (four seconds of frames: each
                          // wakes the server, some 1 ms beside 20 busy pages), and ...
  const ACK_IDLE = 200;  // ... ms without a message: a page the server skips says it caught up
  let ws = null, retry = 250, resizeTimer = null, taken = 0, acked = 0, idleTimer = null;

  const wallNow = () => (performance.timeOrigin + performance.now()) / 1000;
  const keep = (list, item) => { list.push(item); if (list.length > KEEP) list.shift(); };

  function socketURL() {
    const q = new URLSearchParams(location.search);
    if (!q.has("size")) { q.set("vw", innerWidth); q.set("vh", innerHeight); }
    return (location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/ws?" + q;
  }

  // u32 header length, JSON header, then f32 x, y pairs of every listed layer, in order
  function decode(buffer) {
    const n = new DataView(buffer).getUint32(0, true);
    const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 4, n)));
    const points = new Float32Array(buffer, 4 + n);
    let at = 0;
    for (const entry of header.layers) {
      const count = 2 * entry.sizes.reduce((a, b) => a + b, 0);
      if (at + count > points.length) throw new Error("sizes exceed the points sent");
      entry.coords = points.subarray(at, at + count);
      at += count;
    }
    return header;
  }

  const r2 = (v) => Math.round(v * 100) / 100;  // 0.01 canvas units, quicker than toFixed
  function pathData(coords, sizes) {
    let d = "", at = 0;
    for (const n of sizes) {
      d += "M";
      for (let i = 0; i < n; i++, at += 2) d += (i ? " " : "") + r2(coords[at]) + "," + r2(coords[at + 1]);
      d += "Z";
    }
    return d;
  }

  function shown(layer, t) {  // a layer's points (or the head's matrix) at time t (ms)
    if (!layer.from) return layer.to;
    const w = Math.min(Math.max((t - layer.t0) / layer.glide, 0), 1);
    if (w >= 1) { layer.from = null; return layer.to; }
    const out = new Float32Array(layer.to.length);
    for (let i = 0; i < out.length; i++) out[i] = layer.from[i] + (layer.to[i] - layer.from[i]) * w;
    return out;
  }

  function moveHead(matrix, t, glide) {  // the whole drawing glides to a new transform
    head.from = glide > 0 ? shown(head, t) : null;
    head.to = matrix || IDENTITY;
    head.t0 = t;
    head.glide = Math.max(glide * 1000, 1);
    head.dirty = true;
  }

  function scene(h) {
    svg.setAttribute("viewBox", `0 0 ${h.canvas[0]} ${h.canvas[1]}`);
    svg.setAttribute("width", h.size ? h.size[0] : "100%");
    svg.setAttribute("height", h.size ? h.size[1] : "100%");
    const bg = h.background || "transparent";
    document.documentElement.style.background = bg;
    document.body.style.background = bg;
    svg.style.background = bg;
    const paths = [];
    layers.clear();
    for (const e of h.layers) {
      const el = document.createElementNS(SVG_NS, "path");
      el.setAttribute("fill", e.fill);
      if (e.opacity < 1) el.setAttribute("fill-opacity", e.opacity);
      el.dataset.id = e.id;
      el.setAttribute("d", pathData(e.coords, e.sizes));
      layers.set(e.id, {el, sizes: e.sizes, from: null, to: e.coords, t0: 0, glide: 1, dirty: false});
      paths.push(el);
    }
    group = document.createElementNS(SVG_NS, "g");
    group.replaceChildren(...paths);
    svg.replaceChildren(group);
    moveHead(h.head, 0, 0);
    stats.scenes++;
  }

  function frame(h, t) {
    if (h.head !== undefined) moveHead(h.head, t, h.glide);
    for (const e of h.layers) {
      const layer = layers.get(e.id);
      if (!layer) continue;
      const same = layer.sizes.length === e.sizes.length && layer.sizes.every((n, i) => n === e.sizes[i]);
      layer.from = same && h.glide > 0 ? shown(layer, t) : null;
      layer.to = e.coords;
      layer.sizes = e.sizes;
      layer.t0 = t;
      layer.glide = Math.max(h.glide * 1000, 1);
      layer.dirty = true;
    }
  }

  function onMessage(event) {
    const t = performance.now();
    let h;
    try {
      h = decode(event.data);
    } catch (err) {
      stats.bad++;
      console.warn("pictoon: ignored a malformed message:", err);
      return;
    }
    if (h.type === "scene") scene(h); else frame(h, t);
    taken++;
    if (taken % ACK_EVERY === 0) ack();
    clearTimeout(idleTimer);
    idleTimer = setTimeout(ack, ACK_IDLE);
    if (h.seq !== null && h.seq !== undefined) {
      stats.frames++;
      keep(stats.applied, [h.stream, h.seq, h.t_wall, wallNow()]);
      pending.push([h.stream, h.seq, h.t_wall]);
    }
  }

  function ack() {  // lets the server skip us while we lag, and catch us up after
    if (taken !== acked && ws && ws.readyState === WebSocket.OPEN) {
      ws.send(JSON.stringify({got: taken}));
      acked = taken;
    }
  }

  function animate(t) {
    stats.rafs++;
    if (group && (head.from || head.dirty)) {
      const m = shown(head, t);
      group.setAttribute("transform", `matrix(${Array.from(m, (v) => +v.toFixed(5)).join(" ")})`);
      head.dirty = false;
    }
    for (const layer of layers.values()) {
      if (layer.from || layer.dirty) {
        layer.el.setAttribute("d", pathData(shown(layer, t), layer.sizes));
        layer.dirty = false;
      }
    }
    if (pending.length) {
      const wall = wallNow();
      for (const [stream, seq, tWall] of pending) keep(stats.drawn, [stream, seq, tWall, wall]);
      pending = [];
    }
    requestAnimationFrame(animate);
  }

  function connect() {
    ws = new WebSocket(socketURL());
    taken = acked = 0;
    ws.binaryType = "arraybuffer";
    ws.onopen = () => { stats.connected = true; stats.connects++; retry = 250; };
    ws.onmessage = onMessage;
    ws.onclose = () => {
      stats.connected = false;
      ws = null;
      setTimeout(connect, retry);
      retry = Math.min(2 * retry, 2000);
    };
  }

  addEventListener("keydown", (event) => {
    if (/^[0-9]$/.test(event.key) && ws && ws.readyState === WebSocket.OPEN) {
      ws.send(JSON.stringify({key: Number(event.key)}));
    }
  });
  addEventListener("resize", () => {  // a page that fills its window asks for the new size
    if (new URLSearchParams(location.search).has("size")) return;
    clearTimeout(resizeTimer);
    resizeTimer = setTimeout(() => { if (ws) ws.close(); }, 200);
  });

  connect();
  requestAnimationFrame(animate);
})();
