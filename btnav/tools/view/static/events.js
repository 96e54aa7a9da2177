// btnav view: the timeline. Signals over time (heading against the target bearing, the range against the
// obstacle threshold, the motor command) with the events marked, and the list of events (waits, replans,
// visits, faults). On a recorded trace a click on either goes to that moment.
"use strict";
(function (BT) {
  const MAX_POINTS = 20000;
  const CMD_COLOUR = () => ({ forward: BT.colours.success, left: BT.colours.running, right: BT.colours.running, stop: BT.colours.line });

  class Timeline {
    constructor(canvas, list, onSeek) {
      this.canvas = canvas; this.list = list; this.onSeek = onSeek;
      this.ctx = canvas.getContext("2d");
      this.series = { tick: [], time_s: [], heading_deg: [], target_deg: [], range_cm: [], command: [] };
      this.events = []; this.now = null; this.listKey = ""; this.recorded = false;
      new ResizeObserver(() => this.draw()).observe(canvas);
      canvas.addEventListener("click", (e) => {
        if (!this.onSeek || !this.series.time_s.length) return;
        const rect = canvas.getBoundingClientRect();
        const t = this.t0 + ((e.clientX - rect.left - this.left) / (rect.width - this.left - 6)) * (this.t1 - this.t0);
        this.onSeek(this.tickAt(t));
      });
      list.addEventListener("click", (e) => {
        const ev = e.target.closest(".ev");
        if (ev && ev.dataset.tick && this.onSeek) this.onSeek(Number(ev.dataset.tick));
      });
    }

    setMission(m) { this.mission = m; }

    // A recorded trace: the whole run's signals and events, known up front.
    setRecording(timeline) {
      this.recorded = true; this.series = timeline.series; this.events = timeline.events;
      this.draw();
    }

    tickAt(t) {
      const ts = this.series.time_s;
      let lo = 0, hi = ts.length - 1;
      while (lo < hi) { const mid = (lo + hi) >> 1; if (ts[mid] < t) lo = mid + 1; else hi = mid; }
      return this.series.tick[lo];
    }

    update(snap) {
      this.now = snap.time_s;
      if (!this.recorded) {
        const s = this.series;
        if (!s.tick.length || snap.tick > s.tick[s.tick.length - 1]) {
          s.tick.push(snap.tick); s.time_s.push(snap.time_s); s.heading_deg.push(snap.sensors.heading_deg);
          s.target_deg.push(snap.compass.target_deg); s.range_cm.push(snap.sensors.range_cm); s.command.push(snap.command);
          if (s.tick.length > MAX_POINTS) for (const k of Object.keys(s)) s[k].splice(0, s[k].length - MAX_POINTS);
        }
        this.events = snap.events;
      }
      this.renderList(snap);
      this.draw();
    }

    // Live: newest first. A trace: in order, the moments after the current tick dimmed, the last one past in view.
    renderList(snap) {
      const key = `${this.events.length}:${this.recorded ? snap.tick : ""}`;
      if (key === this.listKey) return;
      this.listKey = key;
      if (!this.events.length) { this.list.innerHTML = `<div class="muted">no events yet: waits, replans, visits and faults appear here</div>`; return; }
      let current = -1;
      const rows = this.events.map((e, i) => {
        const future = this.recorded && e.tick > snap.tick;
        if (this.recorded && !future) current = i;
        return { e, future };
      });
      const html = rows.map(({ e, future }, i) =>
        `<div class="ev ev-${BT.esc(e.kind)}${this.recorded ? " seekable" : ""}${future ? " future" : ""}${i === current ? " now" : ""}" ${e.tick != null ? `data-tick="${e.tick}"` : ""}>` +
        `<span class="t">${BT.fmtTime(e.time_s)}</span><span class="k">${BT.esc(e.kind)}</span><span class="d" title="${BT.esc(e.detail)}">${BT.esc(e.detail)}</span></div>`);
      this.list.innerHTML = (this.recorded ? html : html.reverse()).join("");
      if (this.recorded && current >= 0) BT.scrollInto(this.list, this.list.querySelector(".ev.now"));
    }

    draw() {
      const cv = this.canvas, g = this.ctx, c = BT.colours, dpr = window.devicePixelRatio || 1;
      const w = cv.clientWidth, h = cv.clientHeight;
      if (!w || !h) return;
      if (cv.width !== Math.round(w * dpr)) { cv.width = Math.round(w * dpr); cv.height = Math.round(h * dpr); }
      g.setTransform(dpr, 0, 0, dpr, 0, 0);
      g.clearRect(0, 0, w, h);
      const s = this.series, n = s.time_s.length, left = 54;
      this.left = left;
      g.font = `10px ${getComputedStyle(document.body).fontFamily}`; g.fillStyle = c.muted; g.textBaseline = "middle";
      if (!n || !this.mission) { g.fillText("signals appear here as the robot runs", left, h / 2); return; }
      const t0 = s.time_s[0], t1 = Math.max(s.time_s[n - 1], t0 + 1e-6);
      this.t0 = t0; this.t1 = t1;
      const X = (t) => left + ((t - t0) / (t1 - t0)) * (w - left - 6);
      const lane = (y0, y1, label, sub) => {
        g.fillStyle = c.panel2; g.fillRect(left, y0, w - left - 6, y1 - y0);
        g.fillStyle = c.muted; g.textAlign = "right"; g.fillText(label, left - 6, (y0 + y1) / 2 - (sub ? 6 : 0));
        if (sub) g.fillText(sub, left - 6, (y0 + y1) / 2 + 6);
      };
      const hTop = 4, hBot = h * 0.46, cTop = h * 0.5, cBot = h * 0.56, rTop = h * 0.6, rBot = h - 14;
      lane(hTop, hBot, "heading", "0–360°"); lane(cTop, cBot, "cmd"); lane(rTop, rBot, "range", "cm");
      const plot = (key, y0, y1, vmax, colour, width, dots) => {
        g.strokeStyle = colour; g.fillStyle = colour; g.lineWidth = width; g.beginPath();
        let pen = false, lastV = null;
        for (let i = 0; i < n; i++) {
          const v = s[key][i];
          if (v == null) { pen = false; continue; }
          const x = X(s.time_s[i]), y = y1 - (Math.min(v, vmax) / vmax) * (y1 - y0);
          if (dots) { g.fillRect(x - 0.6, y - 0.6, 1.2, 1.2); continue; }
          if (pen && lastV != null && Math.abs(v - lastV) < vmax / 2) g.lineTo(x, y); else g.moveTo(x, y);
          pen = true; lastV = v;
        }
        if (!dots) g.stroke();
      };
      plot("target_deg", hTop, hBot, 360, c.leg, 2, false);
      plot("heading_deg", hTop, hBot, 360, c.running, 1, false);
      const thr = this.mission.obstacle_range_cm, rmax = thr * 3;
      const yThr = rBot - (thr / rmax) * (rBot - rTop);
      g.strokeStyle = c.failure; g.lineWidth = 1; g.setLineDash([3, 3]); g.beginPath(); g.moveTo(left, yThr); g.lineTo(w - 6, yThr); g.stroke(); g.setLineDash([]);
      plot("range_cm", rTop, rBot, rmax, c.path, 1, true);
      const colours = CMD_COLOUR();
      for (let i = 0; i < n; i++) {
        const x = X(s.time_s[i]), x2 = i + 1 < n ? X(s.time_s[i + 1]) : x + 1;
        g.fillStyle = colours[BT.parseCommand(s.command[i]).action] || c.line;
        g.fillRect(x, cTop, Math.max(1, x2 - x), cBot - cTop);
      }
      for (const e of this.events) {
        const x = X(e.time_s);
        g.strokeStyle = BT.eventColour(e.kind); g.globalAlpha = 0.8; g.lineWidth = 1.5;
        g.beginPath(); g.moveTo(x, hTop); g.lineTo(x, rBot); g.stroke(); g.globalAlpha = 1;
      }
      g.fillStyle = c.muted; g.textAlign = "left"; g.fillText(BT.fmtTime(t0), left, h - 5);
      g.textAlign = "right"; g.fillText(BT.fmtTime(t1), w - 6, h - 5);
      if (this.now != null) {
        const x = X(this.now);
        g.strokeStyle = c.text; g.lineWidth = 1.5; g.beginPath(); g.moveTo(x, 0); g.lineTo(x, h - 12); g.stroke();
      }
    }
  }
  BT.Timeline = Timeline;
})(window.BT);
