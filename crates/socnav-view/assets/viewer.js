// socnav view: the episode player (embedded in the page; no network, no library).
// Reads the episodes from <script id="episodes">, draws each shown episode on a canvas with
// one shared time slider, and shows the step's decision beside it: the action, the
// rewards, the attention on each human and the polar heat map of the action values.
// Goal-seeking episodes (kind "goal") are drawn by SocnavGoal (viewer_goal.js).
// `#frame=K` in the address opens paused at frame K (what the browser test uses).
"use strict";
(function () {
  const EPISODES = JSON.parse(document.getElementById("episodes").textContent);
  const COLORS = {
    robot: "rgb(240,180,0)", goal: "rgb(214,39,40)", human: "rgb(31,119,180)",
    ring: "rgb(255,127,14)", obstacle: "rgb(90,90,90)", ink: "rgb(34,34,34)", grid: "rgb(225,225,225)",
  };
  const ATTN_LOW = [198, 219, 239], ATTN_HIGH = [214, 39, 40];
  const VIRIDIS = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
  const SIZE = 480;
  const state = { frame: 0, playing: false, speed: 1, trails: true, shown: [] };

  const el = (tag, attrs, ...kids) => {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === "class") e.className = v; else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
      else e.setAttribute(k, v);
    }
    for (const k of kids) e.append(k);
    return e;
  };
  const fmt = (v, d = 3) => (v === null || v === undefined || Number.isNaN(v)) ? "–" : Number(v).toFixed(d);
  const mix = (a, b, t) => a.map((x, i) => Math.round(x + (b[i] - x) * t));
  const rgb = (c) => `rgb(${c[0]},${c[1]},${c[2]})`;
  const viridis = (t) => {
    const x = Math.min(Math.max(t, 0), 1) * (VIRIDIS.length - 1), i = Math.min(Math.floor(x), VIRIDIS.length - 2);
    return mix(VIRIDIS[i], VIRIDIS[i + 1], x - i);
  };
  const outcomeName = (o) => (o && o.kind) ? o.kind : String(o);
  const frames = (ep) => ep.log.frames.length;
  const maxFrames = () => Math.max(1, ...state.shown.map((i) => frames(EPISODES[i])));

  // World-to-pixel view of an episode: everything it shows, with a margin, in a square.
  function viewOf(ep) {
    if (ep.kind === "goal") return SocnavGoal.viewOf(ep);
    const log = ep.log, xs = [], ys = [];
    const add = (p) => { xs.push(p[0]); ys.push(p[1]); };
    add(log.robot.start); add(log.robot.goal);
    for (const h of log.humans) { add(h.start); add(h.goal); }
    for (const f of log.frames) { add(f.robot); for (const h of f.humans) add(h); }
    for (const poly of log.obstacles) for (const p of poly) add(p);
    const pad = 1.0;
    const x0 = Math.min(...xs) - pad, x1 = Math.max(...xs) + pad, y0 = Math.min(...ys) - pad, y1 = Math.max(...ys) + pad;
    const span = Math.max(x1 - x0, y1 - y0), cx = (x0 + x1) / 2, cy = (y0 + y1) / 2, scale = SIZE / span;
    return {
      scale, px: (x, y) => [(x - (cx - span / 2)) * scale, ((cy + span / 2) - y) * scale], len: (m) => m * scale,
    };
  }

  function disc(g, x, y, r, fill) { g.beginPath(); g.arc(x, y, r, 0, 2 * Math.PI); g.fillStyle = fill; g.fill(); }

  function star(g, x, y, r, fill) {
    g.beginPath();
    for (let i = 0; i < 10; i++) {
      const a = Math.PI * (i / 5 - 0.5), rr = i % 2 === 0 ? r : r * 0.45;
      g[i ? "lineTo" : "moveTo"](x + rr * Math.cos(a), y + rr * Math.sin(a));
    }
    g.closePath(); g.fillStyle = fill; g.fill();
  }

  // Where the robot is drawn, for tests and tools: in the canvas and on the page.
  function markRobot(panel, rx, ry) {
    const box = panel.scene.getBoundingClientRect();
    panel.scene.dataset.robotPx = rx.toFixed(1);
    panel.scene.dataset.robotPy = ry.toFixed(1);
    panel.scene.dataset.robotPageX = (box.left + window.scrollX + panel.scene.clientLeft + rx).toFixed(1);
    panel.scene.dataset.robotPageY = (box.top + window.scrollY + panel.scene.clientTop + ry).toFixed(1);
  }

  function drawScene(panel, k) {
    const ep = EPISODES[panel.episode], log = ep.log, view = panel.view, g = panel.scene.getContext("2d");
    if (ep.kind === "goal") { markRobot(panel, ...SocnavGoal.drawScene(g, ep, k, view, state.trails)); return; }
    const f = log.frames[Math.min(k, log.frames.length - 1)];
    const step = log.steps[Math.min(k, log.steps.length - 1)];
    const info = (k < log.steps.length && step) ? step.policy_info : null;
    g.fillStyle = "#fff"; g.fillRect(0, 0, SIZE, SIZE);
    g.strokeStyle = COLORS.grid; g.lineWidth = 1;
    for (let m = -20; m <= 20; m += 2) {
      const [a] = view.px(m, 0), [, b] = view.px(0, m);
      g.beginPath(); g.moveTo(a, 0); g.lineTo(a, SIZE); g.moveTo(0, b); g.lineTo(SIZE, b); g.stroke();
    }
    for (const poly of log.obstacles) {
      g.beginPath(); poly.forEach((p, i) => { const [x, y] = view.px(p[0], p[1]); g[i ? "lineTo" : "moveTo"](x, y); });
      g.closePath(); g.fillStyle = COLORS.obstacle; g.fill();
    }
    const upto = Math.min(k, log.frames.length - 1);
    if (state.trails && upto > 0) {
      const trail = (get, color) => {
        g.beginPath();
        for (let j = 0; j <= upto; j++) { const [x, y] = view.px(...get(log.frames[j])); g[j ? "lineTo" : "moveTo"](x, y); }
        g.strokeStyle = color; g.lineWidth = 1.5; g.stroke();
      };
      log.humans.forEach((_, i) => trail((fr) => [fr.humans[i][0], fr.humans[i][1]], "rgba(31,119,180,0.35)"));
      trail((fr) => [fr.robot[0], fr.robot[1]], "rgba(240,180,0,0.8)");
    }
    const gpx = view.px(log.robot.goal[0], log.robot.goal[1]);
    star(g, gpx[0], gpx[1], Math.max(view.len(0.2), 6), COLORS.goal);
    const att = info && info.attention ? info.attention : null;
    const amax = att ? Math.max(...att) : 0;
    f.humans.forEach((h, i) => {
      const [x, y] = view.px(h[0], h[1]);
      const color = att ? rgb(mix(ATTN_LOW, ATTN_HIGH, amax > 0 ? att[i] / amax : 0)) : COLORS.human;
      disc(g, x, y, view.len(log.humans[i].radius), color);
      g.fillStyle = COLORS.ink; g.font = "11px sans-serif"; g.textAlign = "center"; g.textBaseline = "middle";
      g.fillText(String(i), x, y);
    });
    const [rx, ry] = view.px(f.robot[0], f.robot[1]), rr = view.len(log.robot.radius);
    g.setLineDash([4, 3]); g.strokeStyle = COLORS.ring; g.lineWidth = 1.2;
    g.beginPath(); g.arc(rx, ry, view.len(log.robot.radius + log.discomfort_dist), 0, 2 * Math.PI); g.stroke();
    g.setLineDash([]);
    disc(g, rx, ry, Math.max(rr, 3), COLORS.robot);
    const th = f.robot[4];
    g.strokeStyle = COLORS.ink; g.lineWidth = 2; g.beginPath();
    g.moveTo(rx + 0.45 * rr * Math.cos(th), ry - 0.45 * rr * Math.sin(th));
    g.lineTo(rx + rr * Math.cos(th), ry - rr * Math.sin(th)); g.stroke();
    g.fillStyle = COLORS.ink; g.font = "12px sans-serif"; g.textAlign = "left"; g.textBaseline = "top";
    g.fillText(`t = ${fmt(f.t, 2)} s`, 8, 8);
    markRobot(panel, rx, ry);
  }

  // The polar heat map: stop in the centre, five speed rings, the 16 headings (holonomic,
  // world frame, east to the right) or rotations (unicycle, heading up).
  function drawValues(panel, q) {
    const ep = EPISODES[panel.episode], g = panel.q.getContext("2d"), W = panel.q.width, R = W / 2 - 6, c = W / 2;
    g.clearRect(0, 0, W, W);
    if (!ep.cells || !q) { panel.qnote.textContent = "no action values in this log (socnav eval --log-action-values)"; return -1; }
    const lo = Math.min(...q), hi = Math.max(...q), best = q.indexOf(hi), r0 = 0.16 * R;
    const toCanvas = (a) => ep.kinematics === "unicycle" ? -(Math.PI / 2 + a) : -a;
    const cell = (i) => {
      const cl = ep.cells[i];
      g.beginPath();
      if (cl.ring === null) { g.arc(c, c, r0, 0, 2 * Math.PI); return; }
      const ra = r0 + (R - r0) * cl.ring / 5, rb = r0 + (R - r0) * (cl.ring + 1) / 5;
      const a0 = toCanvas(cl.angle - cl.width / 2), a1 = toCanvas(cl.angle + cl.width / 2);
      g.arc(c, c, rb, Math.min(a0, a1), Math.max(a0, a1)); g.arc(c, c, ra, Math.max(a0, a1), Math.min(a0, a1), true);
      g.closePath();
    };
    q.forEach((v, i) => { cell(i); g.fillStyle = rgb(viridis(hi > lo ? (v - lo) / (hi - lo) : 1)); g.fill(); });
    cell(best); g.strokeStyle = "#000"; g.lineWidth = 2.5; g.stroke();
    panel.qnote.textContent = `values ${fmt(lo)} (dark) to ${fmt(hi)} (yellow); chosen: action ${best} (outlined)` +
      (ep.kinematics === "unicycle" ? "; heading up" : "; world frame, east right");
    return best;
  }

  function drawInfo(panel, k) {
    const ep = EPISODES[panel.episode], log = ep.log, n = log.steps.length;
    panel.root.dataset.frame = String(Math.min(k, frames(ep) - 1));
    panel.root.dataset.kind = ep.kind;
    const goal = ep.kind === "goal";
    panel.q.style.display = goal ? "none" : ""; panel.qnote.style.display = goal ? "none" : "";
    if (goal) { SocnavGoal.drawInfo(panel, ep, k); panel.root.dataset.chosen = "-1"; return; }
    const last = k >= n;
    const s = last ? null : log.steps[k];
    panel.outcome.className = "outcome " + outcomeName(log.outcome);
    panel.outcome.textContent = `episode: ${outcomeName(log.outcome)} in ${fmt(log.time, 2)} s` +
      (last ? " — final frame" : ` — step ${k}: ${outcomeName(s.outcome)}`);
    const rows = [];
    const put = (name, value, field) => rows.push(el("tr", {}, el("td", {}, name), el("td", { "data-field": field }, value)));
    if (s) {
      const a = s.action, pair = "vx" in a ? [a.vx, a.vy] : [a.v, a.r];
      put("action", `(${fmt(pair[0])}, ${fmt(pair[1])})`, "action");
      put("reward", fmt(s.reward, 4), "reward");
      put("d_min", s.d_min === null ? "–" : fmt(s.d_min), "d_min");
      for (const [name, v] of Object.entries(s.reward_vector)) put(`r.${name}`, fmt(v, 4), `rv.${name}`);
      if (s.policy_info && s.policy_info.value !== undefined) put("value", fmt(s.policy_info.value, 4), "value");
    }
    panel.table.replaceChildren(...rows);
    const att = s && s.policy_info && s.policy_info.attention;
    panel.attention.replaceChildren(...(att ? [el("div", { class: "muted" }, "attention")].concat(att.map((w, i) =>
      el("div", { class: "bar" }, el("span", {}, `h${i}`), el("div", { style: `width:${Math.round(180 * w)}px` }),
        el("span", { "data-field": `attention.${i}` }, fmt(w)))))
      : [el("div", { class: "muted" }, "no attention in this log")]));
    const best = drawValues(panel, s && s.policy_info ? s.policy_info.action_values : null);
    panel.root.dataset.chosen = String(best);
  }

  function render() {
    const started = performance.now();
    const m = maxFrames();
    state.frame = Math.min(Math.max(state.frame, 0), m - 1);
    slider.max = String(m - 1); slider.value = String(state.frame);
    const dt = EPISODES.length ? EPISODES[state.shown[0] ?? 0].log.time_step : 0.25;
    clock.textContent = `frame ${state.frame} / ${m - 1} (t = ${fmt(state.frame * dt, 2)} s)`;
    for (const p of panels) { drawScene(p, state.frame); drawInfo(p, state.frame); }
    document.body.dataset.frame = String(state.frame);
    document.body.dataset.renderMs = (performance.now() - started).toFixed(1);  // this frame's drawing
  }

  function makePanel(index) {
    const select = el("select", {}, ...EPISODES.map((ep, i) => {
      const o = el("option", { value: String(i) }, `${ep.label} — ${outcomeName(ep.log.outcome)}`);
      if (i === index) o.selected = true;
      return o;
    }));
    const p = {
      episode: index, select, scene: el("canvas", { class: "scene", width: SIZE, height: SIZE }),
      q: el("canvas", { class: "q", width: 230, height: 230 }), qnote: el("div", { class: "muted" }),
      outcome: el("div", { class: "outcome" }), table: el("table"), attention: el("div"),
    };
    p.view = viewOf(EPISODES[index]);
    p.root = el("section", { class: "panel" }, el("div", {}, el("h2", {}, select), p.scene),
      el("div", { class: "side" }, p.outcome, p.table, p.attention, p.q, p.qnote));
    select.addEventListener("change", () => {
      p.episode = Number(select.value); p.view = viewOf(EPISODES[p.episode]);
      state.shown = panels.map((x) => x.episode); render();
    });
    return p;
  }

  // Controls.
  const slider = el("input", { type: "range", min: "0", max: "0", value: "0", "aria-label": "time" });
  const clock = el("span", { id: "clock" });
  const play = el("button", { id: "play" }, "play");
  const speed = el("select", { id: "speed", "aria-label": "speed" },
    ...[0.25, 0.5, 1, 2, 4].map((s) => { const o = el("option", { value: String(s) }, `${s}x`); if (s === 1) o.selected = true; return o; }));
  const trails = el("input", { type: "checkbox", id: "trails", checked: "" });
  const step = (d) => { state.playing = false; play.textContent = "play"; state.frame += d; render(); };
  document.getElementById("controls").append(
    el("button", { id: "back", onclick: () => step(-1) }, "◀ step"), play,
    el("button", { id: "forward", onclick: () => step(1) }, "step ▶"), slider, clock,
    el("label", {}, "speed ", speed), el("label", {}, trails, " trails"),
    el("button", { id: "add", onclick: () => { if (EPISODES.length) { const p = makePanel(panels.length % EPISODES.length); panels.push(p); main.append(p.root); state.shown.push(p.episode); render(); } } }, "+ panel"),
    el("button", { id: "remove", onclick: () => { if (panels.length > 1) { panels.pop().root.remove(); state.shown.pop(); render(); } } }, "− panel"));
  slider.addEventListener("input", () => { state.playing = false; play.textContent = "play"; state.frame = Number(slider.value); render(); });
  speed.addEventListener("change", () => { state.speed = Number(speed.value); });
  trails.addEventListener("change", () => { state.trails = trails.checked; render(); });
  let last = 0;
  play.addEventListener("click", () => {
    state.playing = !state.playing; play.textContent = state.playing ? "pause" : "play";
    if (state.frame >= maxFrames() - 1) state.frame = 0;
    last = performance.now(); if (state.playing) requestAnimationFrame(tick);
  });
  function tick(now) {
    if (!state.playing) return;
    const dt = EPISODES[state.shown[0]].log.time_step * 1000 / state.speed;
    if (now - last >= dt) {
      last = now; state.frame += 1;
      if (state.frame >= maxFrames() - 1) { state.frame = maxFrames() - 1; state.playing = false; play.textContent = "play"; }
      render();
    }
    requestAnimationFrame(tick);
  }
  document.addEventListener("keydown", (e) => {
    if (e.key === "ArrowRight") step(1); else if (e.key === "ArrowLeft") step(-1);
    else if (e.key === " ") { e.preventDefault(); play.click(); }
  });

  SocnavGoal.init({ el, fmt, disc, star, mix, rgb, COLORS, SIZE });
  const main = document.getElementById("panels");
  const panels = [];
  if (!EPISODES.length) { main.append(el("p", {}, "No episodes.")); return; }
  const initial = Math.min(EPISODES.length, 4);
  for (let i = 0; i < initial; i++) { const p = makePanel(i); panels.push(p); main.append(p.root); }
  state.shown = panels.map((p) => p.episode);
  const hash = new URLSearchParams(location.hash.slice(1));
  if (hash.has("frame")) state.frame = Number(hash.get("frame")) || 0;
  render();
  document.body.dataset.ready = "1";
  document.body.dataset.loadMs = performance.now().toFixed(0);  // navigation start to first frame
})();
