// socnav view: goal-seeking episodes (embedded before viewer.js, which calls it for
// episodes of kind "goal"). Draws the map's walls and static obstacles, the goal region and
// the goal, the moving obstacles, the robot with its heading and the sensor rays coloured
// by their reading (red: touching, green: free to the range), and fills the panel with the
// step's command, reward and outcome and every sensor's reading.
"use strict";
const SocnavGoal = (function () {
  const NEAR = [214, 39, 40], MID = [255, 127, 14], FAR = [44, 160, 44], MOVING = "rgb(148,103,189)", WALL = "rgb(60,60,60)";
  let h = null;  // the viewer's helpers: el, fmt, disc, star, mix, rgb, COLORS, SIZE

  function init(helpers) { h = helpers; }

  // World-to-pixel view: the map's walls with a margin, in a square.
  function viewOf(ep) {
    const [x0, y0, x1, y1] = ep.log.map.bounds, pad = 0.6, size = h.SIZE;
    const span = Math.max(x1 - x0, y1 - y0) + 2 * pad, cx = (x0 + x1) / 2, cy = (y0 + y1) / 2, scale = size / span;
    return {
      scale, px: (x, y) => [(x - (cx - span / 2)) * scale, ((cy + span / 2) - y) * scale], len: (m) => m * scale,
    };
  }

  // Red (touching) through orange (half the range) to green (free to the range).
  const rayColor = (reading, range) => {
    const t = range > 0 ? Math.min(Math.max(reading / range, 0), 1) : 1;
    return t < 0.5 ? h.mix(NEAR, MID, 2 * t) : h.mix(MID, FAR, 2 * t - 1);
  };

  // Draws frame k of a goal episode; returns the robot's canvas position.
  function drawScene(g, ep, k, view, trails) {
    const log = ep.log, size = h.SIZE, map = log.map;
    const f = log.frames[Math.min(k, log.frames.length - 1)];
    g.fillStyle = "#fff"; g.fillRect(0, 0, size, size);
    const [bx0, by0, bx1, by1] = map.bounds;
    g.strokeStyle = h.COLORS.grid; g.lineWidth = 1; g.beginPath();  // a 1 m grid, one path
    for (let m = Math.ceil(bx0); m <= bx1; m += 1) {
      const [a, t] = view.px(m, by0), [, b] = view.px(m, by1);
      g.moveTo(a, t); g.lineTo(a, b);
    }
    for (let m = Math.ceil(by0); m <= by1; m += 1) {
      const [l, a] = view.px(bx0, m), [r] = view.px(bx1, m);
      g.moveTo(l, a); g.lineTo(r, a);
    }
    g.stroke();
    const [wx, wy] = view.px(bx0, by1), [wx1, wy1] = view.px(bx1, by0);
    g.strokeStyle = WALL; g.lineWidth = 3; g.strokeRect(wx, wy, wx1 - wx, wy1 - wy);
    const [gx0, gy0, gx1, gy1] = map.goal_region, [rx0, ry0] = view.px(gx0, gy1), [rx1, ry1] = view.px(gx1, gy0);
    g.setLineDash([5, 4]); g.strokeStyle = "rgba(214,39,40,0.6)"; g.lineWidth = 1.2;
    g.strokeRect(rx0, ry0, rx1 - rx0, ry1 - ry0); g.setLineDash([]);
    for (const poly of map.obstacles) {
      g.beginPath(); poly.forEach((p, i) => { const [x, y] = view.px(p[0], p[1]); g[i ? "lineTo" : "moveTo"](x, y); });
      g.closePath(); g.fillStyle = h.COLORS.obstacle; g.fill();
    }
    const upto = Math.min(k, log.frames.length - 1);
    if (trails && upto > 0) {
      g.beginPath();
      for (let j = 0; j <= upto; j++) { const [x, y] = view.px(log.frames[j].robot[0], log.frames[j].robot[1]); g[j ? "lineTo" : "moveTo"](x, y); }
      g.strokeStyle = "rgba(240,180,0,0.8)"; g.lineWidth = 1.5; g.stroke();
    }
    const [gx, gy] = view.px(f.goal[0], f.goal[1]);
    g.beginPath(); g.arc(gx, gy, Math.max(view.len(map.goal_tolerance), 2), 0, 2 * Math.PI);
    g.strokeStyle = h.COLORS.goal; g.lineWidth = 1; g.stroke();
    h.star(g, gx, gy, Math.max(view.len(0.2), 6), h.COLORS.goal);
    f.moving.forEach((d, i) => {
      const [x, y] = view.px(d[0], d[1]);
      h.disc(g, x, y, Math.max(view.len(d[2]), 2), MOVING);
      g.fillStyle = "#fff"; g.font = "10px sans-serif"; g.textAlign = "center"; g.textBaseline = "middle";
      g.fillText(String(i), x, y);
    });
    const [x, y, th] = f.robot, rr = view.len(log.robot_radius), [px, py] = view.px(x, y), s = log.sensors;
    // The rays start at the robot's rim; a sweeping sensor's sector is shaded.
    s.bearings.forEach((b, i) => {
      const r = f.readings[i], a = th + b, c = h.rgb(rayColor(r, s.range));
      const [sx, sy] = view.px(x + log.robot_radius * Math.cos(a), y + log.robot_radius * Math.sin(a));
      const [ex, ey] = view.px(x + (log.robot_radius + r) * Math.cos(a), y + (log.robot_radius + r) * Math.sin(a));
      if (s.sweep > 0) {
        g.beginPath(); g.moveTo(px, py);
        g.arc(px, py, view.len(log.robot_radius + r), -(a + s.sweep / 2), -(a - s.sweep / 2));
        g.closePath(); g.fillStyle = c.replace("rgb", "rgba").replace(")", ",0.12)"); g.fill();
      }
      g.beginPath(); g.moveTo(sx, sy); g.lineTo(ex, ey); g.strokeStyle = c; g.lineWidth = 2; g.stroke();
      if (r < s.range - 1e-6) h.disc(g, ex, ey, 3, c);
    });
    h.disc(g, px, py, Math.max(rr, 3), h.COLORS.robot);
    g.strokeStyle = h.COLORS.ink; g.lineWidth = 2; g.beginPath();
    g.moveTo(px + 0.45 * rr * Math.cos(th), py - 0.45 * rr * Math.sin(th));
    g.lineTo(px + rr * Math.cos(th), py - rr * Math.sin(th)); g.stroke();
    g.fillStyle = h.COLORS.ink; g.font = "12px sans-serif"; g.textAlign = "left"; g.textBaseline = "top";
    g.fillText(`t = ${h.fmt(f.t, 2)} s  ·  ${map.name}`, 8, 8);
    return [px, py];
  }

  // `"wall"`, `{"obstacle": 3}` (static polygon 3), `{"dynamic": 1}` (moving obstacle 1).
  const colliderName = (c) => typeof c === "string" ? `the ${c}` :
    Object.entries(c).map(([k, i]) => `${k === "dynamic" ? "moving obstacle" : "obstacle"} ${i}`).join(", ");
  const deg = (r) => `${r >= 0 ? "+" : ""}${Math.round(r * 180 / Math.PI)}°`;

  // The panel at frame k: the step's command, reward and outcome, the robot's goal
  // distance and heading error, and each sensor's bearing and reading.
  function drawInfo(panel, ep, k) {
    const log = ep.log, n = log.steps.length, last = k >= n, s = last ? null : log.steps[k];
    const f = log.frames[Math.min(k, log.frames.length - 1)];
    panel.outcome.className = "outcome " + log.outcome;
    panel.outcome.textContent = `episode: ${log.outcome} in ${h.fmt(log.time, 2)} s` +
      (log.collider ? ` (hit ${colliderName(log.collider)})` : "") +
      (last ? " — final frame" : ` — step ${k}: ${s.outcome}`);
    const rows = [];
    const put = (name, value, field) => rows.push(h.el("tr", {}, h.el("td", {}, name), h.el("td", { "data-field": field }, value)));
    if (s) {
      put("v (m/s)", h.fmt(s.command[0]), "command.v");
      put("omega (rad/s)", h.fmt(s.command[1]), "command.omega");
      put("reward", h.fmt(s.reward, 4), "reward");
    }
    const dx = f.goal[0] - f.robot[0], dy = f.goal[1] - f.robot[1];
    let err = Math.atan2(dy, dx) - f.robot[2];
    err = Math.atan2(Math.sin(err), Math.cos(err));
    put("goal distance (m)", h.fmt(Math.hypot(dx, dy)), "goal_distance");
    put("heading error", deg(err), "heading_error");
    const travelled = log.steps.slice(0, k).reduce((a, st) => a + Math.abs(st.command[0]) * log.time_step, 0);
    put("travelled (m)", h.fmt(travelled), "travelled");
    panel.table.replaceChildren(...rows);
    const range = log.sensors.range;
    panel.attention.replaceChildren(h.el("div", { class: "muted" }, `sensors (range ${h.fmt(range, 1)} m)`),
      ...log.sensors.bearings.map((b, i) => {
        const r = f.readings[i];
        return h.el("div", { class: "bar sensor" }, h.el("span", {}, deg(b)),
          h.el("div", { style: `width:${Math.round(150 * Math.min(r / range, 1))}px;background:${h.rgb(rayColor(r, range))}` }),
          h.el("span", { "data-field": `reading.${i}` }, h.fmt(r)));
      }));
  }

  return { init, viewOf, drawScene, drawInfo };
})();
