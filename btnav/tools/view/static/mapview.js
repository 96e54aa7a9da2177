// btnav view: the map. Walls are filled squares; the planned tour dashed, the current leg bright, the path
// driven in teal, the simulator's true path in magenta; key points visited / next / pending; the believed
// pose with its spread and the true pose. Wheel to zoom, drag to pan, double-click to fit.
"use strict";
(function (BT) {
  const RULER_LEFT = 36, RULER_TOP = 20, STEPS = [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000];

  class MapView {
    constructor(canvas, hover, legend, follow) {
      this.canvas = canvas; this.hover = hover; this.legend = legend; this.follow = follow;
      this.ctx = canvas.getContext("2d");
      this.mission = null; this.snap = null; this.scale = 10; this.ox = 0; this.oy = 0;
      this.dirty = true; this.moved = false;
      new ResizeObserver(() => { this.resize(); }).observe(canvas.parentElement);
      this.bindInput();
      const loop = (t) => { this.frame(t); requestAnimationFrame(loop); };
      requestAnimationFrame(loop);
    }

    setMission(m) {
      this.mission = m;
      this.kp = Object.entries(m.keypoints);
      const off = document.createElement("canvas");
      off.width = m.cols; off.height = m.rows;
      const g = off.getContext("2d");
      const img = g.createImageData(m.cols, m.rows);
      const hex = (h) => [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16));
      const wall = hex(BT.colours.wall), floor = hex(BT.colours.floor);
      for (let r = 0; r < m.rows; r++) {
        const row = m.grid[r];
        for (let c = 0; c < m.cols; c++) {
          const px = wall && row.charCodeAt(c) === 35 ? wall : floor; // '#'
          const i = 4 * (r * m.cols + c);
          img.data[i] = px[0]; img.data[i + 1] = px[1]; img.data[i + 2] = px[2]; img.data[i + 3] = 255;
        }
      }
      g.putImageData(img, 0, 0);
      this.gridImage = off;
      this.resize(); this.fit();
    }

    setLegend(hasTruth) {
      const live = this.mission && this.mission.mode === "live";
      const sw = (svg) => `<svg width="22" height="14" viewBox="0 0 22 14">${svg}</svg>`;
      const c = BT.colours;
      const items = [
        [sw(`<rect x="4" y="0" width="14" height="14" fill="${c.wall}"/>`), "wall"],
        [sw(`<rect x="4" y="0" width="14" height="14" fill="${c.floor}" stroke="${c.line}"/>`), "floor"],
        [sw(`<line x1="1" y1="7" x2="21" y2="7" stroke="${c.route}" stroke-width="2" stroke-dasharray="4 3"/>`), "planned tour"],
        [sw(`<line x1="1" y1="7" x2="21" y2="7" stroke="${c.leg}" stroke-width="3"/>`), "current leg"],
        [sw(`<line x1="1" y1="7" x2="21" y2="7" stroke="${c.path}" stroke-width="3"/>`), "path driven (believed)"],
      ];
      if (hasTruth) items.push([sw(`<line x1="1" y1="7" x2="21" y2="7" stroke="${c.truth}" stroke-width="2"/>`), "true path (simulator)"]);
      items.push(
        [sw(`<circle cx="11" cy="7" r="5.5" fill="${c.success}"/>`), "visited"],
        [sw(`<circle cx="11" cy="7" r="5" fill="none" stroke="${c.leg}" stroke-width="2.5"/>`), "next"],
        [sw(`<circle cx="11" cy="7" r="5" fill="${c.panel}" stroke="${c.muted}" stroke-width="1.5"/>`), "pending (tour order)"],
        [sw(`<circle cx="11" cy="7" r="6.5" fill="${c.running}" fill-opacity=".2"/><path d="M11 1 L15.5 12 L11 9.5 L6.5 12 Z" fill="${c.running}" stroke="#fff" stroke-width=".8"/>`), "robot, believed (± spread)"],
      );
      if (hasTruth) items.push([sw(`<path d="M11 1 L15.5 12 L11 9.5 L6.5 12 Z" fill="none" stroke="${c.truth}" stroke-width="1.5"/>`), "robot, true"]);
      if (hasTruth && live) items.push([sw(`<path d="M11 1 L17 7 L11 13 L5 7 Z" fill="#ffa657"/>`), "obstacle (simulator)"]);
      items.push([sw(`<rect x="4" y="0" width="14" height="14" fill="${c.failure}" fill-opacity=".45"/>`), "seen blocked"]);
      this.legend.innerHTML = items.map(([s, t]) => `<span>${s}${t}</span>`).join("");
      this.legendTruth = hasTruth;
    }

    update(snap) {
      this.snap = snap;
      const truth = snap.true_pose != null;
      if (this.legendTruth !== truth) this.setLegend(truth);
      if (this.follow.checked && snap.pose) this.keepInView(snap.pose[0], snap.pose[1]);
      this.dirty = true;
    }

    // --- geometry ---------------------------------------------------------------------------------
    resize() {
      const r = this.canvas.parentElement.getBoundingClientRect();
      const dpr = window.devicePixelRatio || 1;
      this.w = Math.max(1, r.width); this.h = Math.max(1, r.height);
      this.canvas.width = Math.round(this.w * dpr); this.canvas.height = Math.round(this.h * dpr);
      this.ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
      if (!this.moved && this.mission) this.fit(); // until the user zooms or pans, the whole map stays in view
      this.dirty = true;
    }

    fit() {
      const m = this.mission;
      if (!m || this.w < 10) return;
      const aw = this.w - RULER_LEFT - 12, ah = this.h - RULER_TOP - 12;
      this.scale = Math.max(0.05, Math.min(aw / m.cols, ah / m.rows));
      this.ox = RULER_LEFT + 6 + (aw - m.cols * this.scale) / 2;
      this.oy = RULER_TOP + 6 + (ah - m.rows * this.scale) / 2;
      this.moved = false; this.dirty = true;
    }

    // cell units (row, col; cell (r, c) centred at (r, c)) -> screen pixels
    sx(col) { return this.ox + (col + 0.5) * this.scale; }
    sy(row) { return this.oy + (row + 0.5) * this.scale; }

    keepInView(row, col) {
      const x = this.sx(col), y = this.sy(row);
      const mx = this.w * 0.2, my = this.h * 0.2;
      if (x < RULER_LEFT + mx || x > this.w - mx || y < RULER_TOP + my || y > this.h - my) {
        this.ox += (RULER_LEFT + this.w) / 2 - x; this.oy += (RULER_TOP + this.h) / 2 - y;
      }
    }

    bindInput() {
      const cv = this.canvas;
      cv.addEventListener("wheel", (e) => {
        e.preventDefault();
        const rect = cv.getBoundingClientRect();
        const x = e.clientX - rect.left, y = e.clientY - rect.top;
        const k = Math.pow(1.0015, -e.deltaY);
        const s = Math.min(200, Math.max(0.02, this.scale * k));
        this.ox = x - ((x - this.ox) * s) / this.scale; this.oy = y - ((y - this.oy) * s) / this.scale;
        this.scale = s; this.moved = true; this.dirty = true;
      }, { passive: false });
      let drag = null;
      cv.addEventListener("mousedown", (e) => { drag = { x: e.clientX, y: e.clientY, ox: this.ox, oy: this.oy }; cv.classList.add("dragging"); });
      window.addEventListener("mouseup", () => { drag = null; cv.classList.remove("dragging"); });
      window.addEventListener("mousemove", (e) => {
        if (drag) { this.ox = drag.ox + e.clientX - drag.x; this.oy = drag.oy + e.clientY - drag.y; this.moved = true; this.dirty = true; }
      });
      cv.addEventListener("mousemove", (e) => this.showHover(e));
      cv.addEventListener("mouseleave", () => { this.hover.hidden = true; });
      cv.addEventListener("dblclick", () => this.fit());
    }

    showHover(e) {
      const m = this.mission;
      if (!m) return;
      const rect = this.canvas.getBoundingClientRect();
      const col = Math.floor((e.clientX - rect.left - this.ox) / this.scale);
      const row = Math.floor((e.clientY - rect.top - this.oy) / this.scale);
      if (row < 0 || col < 0 || row >= m.rows || col >= m.cols) { this.hover.hidden = true; return; }
      const kp = this.kp.filter(([, p]) => p[0] === row && p[1] === col).map(([n]) => n);
      const what = m.grid[row][col] === "#" ? "wall" : "floor";
      this.hover.textContent = `row ${row}, col ${col} · ${what}${kp.length ? " · " + kp.join(", ") : ""}`;
      this.hover.hidden = false;
    }

    // --- drawing ----------------------------------------------------------------------------------
    frame(t) {
      const pulsing = this.snap && this.snap.next && this.snap.status == null;
      if (!this.dirty && !(pulsing && t - (this.lastPulse || 0) > 80)) return;
      this.lastPulse = t; this.dirty = false;
      this.draw(t);
    }

    line(points, colour, width, dash, alpha) {
      if (!points || points.length < 2) return;
      const g = this.ctx;
      g.save();
      g.globalAlpha = alpha == null ? 1 : alpha;
      g.strokeStyle = colour; g.lineWidth = width; g.lineJoin = "round"; g.lineCap = "round";
      g.setLineDash(dash || []);
      g.beginPath();
      points.forEach((p, i) => (i ? g.lineTo(this.sx(p[1]), this.sy(p[0])) : g.moveTo(this.sx(p[1]), this.sy(p[0]))));
      g.stroke();
      g.restore();
    }

    robot(pose, size, fill, stroke, dash) {
      const g = this.ctx, x = this.sx(pose[1]), y = this.sy(pose[0]), th = (pose[2] * Math.PI) / 180;
      g.save();
      g.translate(x, y); g.rotate(th); // theta 0 = map-forward = up the screen, clockwise
      g.beginPath();
      g.moveTo(0, -size); g.lineTo(size * 0.7, size * 0.75); g.lineTo(0, size * 0.4); g.lineTo(-size * 0.7, size * 0.75);
      g.closePath();
      if (fill) { g.fillStyle = fill; g.fill(); }
      g.setLineDash(dash || []); g.strokeStyle = stroke; g.lineWidth = 1.5; g.stroke();
      g.restore();
    }

    draw(t) {
      const g = this.ctx, m = this.mission, c = BT.colours, s = this.scale;
      g.clearRect(0, 0, this.w, this.h);
      if (!m) return;
      g.imageSmoothingEnabled = s < 1;
      g.drawImage(this.gridImage, this.ox, this.oy, m.cols * s, m.rows * s);
      if (s >= 14) this.gridLines();
      const snap = this.snap;
      const lw = (k, min) => Math.max(min, s * k);
      this.line(m.route, c.route, lw(0.07, 1.2), [Math.max(3, s * 0.25), Math.max(3, s * 0.2)], 0.75);
      if (snap) {
        for (const b of snap.blocked) {
          g.fillStyle = c.failure; g.globalAlpha = 0.45;
          g.fillRect(this.ox + b.cell[1] * s, this.oy + b.cell[0] * s, s, s);
          g.globalAlpha = 1;
        }
        for (const [row, col] of snap.obstacles || []) { // the simulator's people and carts, where they truly are
          const x = this.sx(col), y = this.sy(row), r = Math.max(4, s * 0.3);
          g.fillStyle = "#ffa657"; g.beginPath(); g.moveTo(x, y - r); g.lineTo(x + r, y); g.lineTo(x, y + r); g.lineTo(x - r, y); g.closePath(); g.fill();
        }
        this.line(snap.true_path, c.truth, lw(0.06, 1.2), null, 0.8);
        this.line(snap.path, c.path, lw(0.13, 2), null, 0.9);
        const at = snap.leg.findIndex((p) => p[0] === snap.cell[0] && p[1] === snap.cell[1]);
        const ahead = at >= 0 ? snap.leg.slice(at) : snap.leg;
        if (snap.status == null && ahead.length > 1) {
          this.line([[snap.pose[0], snap.pose[1]], ...ahead.slice(1)], c.leg, lw(0.16, 2.5), null, 0.95);
        }
      }
      this.keypoints(snap, t);
      if (snap) {
        if (snap.status != null) this.endMark(snap);
        if (snap.true_pose) this.robot(snap.true_pose, Math.max(7, s * 0.42), null, c.truth, [3, 2]);
        if (snap.pose_sd_cm != null) {
          const r = Math.max(2, (snap.pose_sd_cm / m.cell_size_cm) * s);
          g.beginPath(); g.arc(this.sx(snap.pose[1]), this.sy(snap.pose[0]), r, 0, 2 * Math.PI);
          g.fillStyle = "rgba(88,166,255,.18)"; g.fill(); g.strokeStyle = "rgba(88,166,255,.6)"; g.lineWidth = 1; g.stroke();
        }
        this.robot(snap.pose, Math.max(8, s * 0.45), c.running, "#fff");
      }
      this.rulers();
    }

    gridLines() {
      const g = this.ctx, m = this.mission, s = this.scale;
      const c0 = Math.max(0, Math.floor(-this.ox / s)), c1 = Math.min(m.cols, Math.ceil((this.w - this.ox) / s));
      const r0 = Math.max(0, Math.floor(-this.oy / s)), r1 = Math.min(m.rows, Math.ceil((this.h - this.oy) / s));
      g.save(); g.strokeStyle = "rgba(255,255,255,.06)"; g.lineWidth = 1; g.beginPath();
      for (let col = c0; col <= c1; col++) { const x = Math.round(this.ox + col * s) + 0.5; g.moveTo(x, this.oy + r0 * s); g.lineTo(x, this.oy + r1 * s); }
      for (let row = r0; row <= r1; row++) { const y = Math.round(this.oy + row * s) + 0.5; g.moveTo(this.ox + c0 * s, y); g.lineTo(this.ox + c1 * s, y); }
      g.stroke(); g.restore();
    }

    keypoints(snap, t) {
      const g = this.ctx, c = BT.colours, s = this.scale;
      const visited = new Set(snap ? snap.visited : []);
      const order = new Map((snap ? snap.remaining : this.mission.tour.slice(1)).map((n, i) => [n, i + 1]));
      const next = snap ? snap.next : null;
      const r = Math.max(5, s * 0.32);
      const labels = this.kp.length <= 80 || s >= 8;
      g.font = `600 ${Math.max(10, Math.min(14, s * 0.45))}px ${getComputedStyle(document.body).fontFamily}`;
      for (const [name, [row, col]] of this.kp) {
        const x = this.sx(col), y = this.sy(row);
        if (x < -50 || y < -50 || x > this.w + 50 || y > this.h + 50) continue;
        const state = name === next && snap && snap.status == null ? "next" : visited.has(name) ? "visited" : "pending";
        g.beginPath(); g.arc(x, y, r, 0, 2 * Math.PI);
        if (state === "visited") {
          g.fillStyle = c.success; g.fill();
          g.strokeStyle = "#fff"; g.lineWidth = Math.max(1.5, r * 0.25); g.beginPath();
          g.moveTo(x - r * 0.45, y); g.lineTo(x - r * 0.1, y + r * 0.38); g.lineTo(x + r * 0.5, y - r * 0.4); g.stroke();
        } else if (state === "next") {
          g.fillStyle = c.panel; g.fill(); g.strokeStyle = c.leg; g.lineWidth = Math.max(2.5, r * 0.3); g.stroke();
          const k = (t % 1400) / 1400;
          g.beginPath(); g.arc(x, y, r * (1.2 + k * 0.9), 0, 2 * Math.PI);
          g.strokeStyle = c.leg; g.globalAlpha = 1 - k; g.lineWidth = 2; g.stroke(); g.globalAlpha = 1;
        } else {
          g.fillStyle = c.panel; g.fill(); g.strokeStyle = c.muted; g.lineWidth = 1.5; g.stroke();
          const n = order.get(name);
          if (n && r >= 7) {
            g.fillStyle = c.text; g.textAlign = "center"; g.textBaseline = "middle";
            const f = g.font; g.font = `700 ${Math.round(r * 1.05)}px ${getComputedStyle(document.body).fontFamily}`;
            g.fillText(String(n), x, y + 0.5); g.font = f;
          }
        }
        if (labels) {
          g.textAlign = "left"; g.textBaseline = "middle";
          const w = g.measureText(name).width;
          const lx = x + r + 4, ly = y - r * 0.9;
          g.fillStyle = "rgba(13,17,23,.78)"; g.fillRect(lx - 3, ly - 8, w + 6, 16);
          g.fillStyle = state === "pending" ? c.muted : state === "next" ? c.leg : c.success;
          g.fillText(name, lx, ly);
        }
      }
    }

    endMark(snap) {
      const g = this.ctx, c = BT.colours, last = snap.path.length ? snap.path[snap.path.length - 1] : snap.cell;
      const x = this.sx(last[1]), y = this.sy(last[0]), r = Math.max(10, this.scale * 0.6);
      const colour = snap.status === "success" ? c.success : snap.status === "interrupted" ? c.warn : c.failure;
      g.save(); g.strokeStyle = colour; g.lineWidth = 2.5; g.setLineDash([4, 3]);
      g.beginPath(); g.arc(x, y, r, 0, 2 * Math.PI); g.stroke(); g.setLineDash([]);
      g.fillStyle = colour; g.font = `700 11px ${getComputedStyle(document.body).fontFamily}`; g.textAlign = "center";
      g.fillText(`end: ${snap.status === "interrupted" ? "stopped" : snap.status}`, x, y + r + 11); g.restore();
    }

    rulers() {
      const g = this.ctx, m = this.mission, s = this.scale, c = BT.colours;
      g.save();
      g.fillStyle = c.panel; g.fillRect(0, 0, this.w, RULER_TOP); g.fillRect(0, 0, RULER_LEFT, this.h);
      g.fillStyle = c.muted; g.font = `10px ${getComputedStyle(document.body).fontFamily}`;
      const step = STEPS.find((k) => k * s >= 26) || STEPS[STEPS.length - 1];
      g.textAlign = "center"; g.textBaseline = "middle";
      for (let col = 0; col < m.cols; col += step) { const x = this.sx(col); if (x > RULER_LEFT && x < this.w) g.fillText(String(col), x, RULER_TOP / 2); }
      g.textAlign = "right";
      for (let row = 0; row < m.rows; row += step) { const y = this.sy(row); if (y > RULER_TOP && y < this.h) g.fillText(String(row), RULER_LEFT - 5, y); }
      g.fillStyle = c.panel; g.fillRect(0, 0, RULER_LEFT, RULER_TOP);
      g.fillStyle = c.muted; g.textAlign = "left"; g.fillText("row\\col", 2, RULER_TOP / 2);
      g.restore();
    }
  }
  BT.MapView = MapView;
})(window.BT);
