// btnav view: the compass dial (heading, the target bearing and its ± tolerance band, the measured bearing
// of each map direction), the range against the obstacle threshold, the encoder counts, the motor command.
"use strict";
(function (BT) {
  const R = 88;
  const polar = (deg, r) => { const a = (deg * Math.PI) / 180; return [r * Math.sin(a), -r * Math.cos(a)]; };
  const arc = (from, to, r) => {
    const [x0, y0] = polar(from, r), [x1, y1] = polar(to, r);
    const large = ((to - from + 360) % 360) > 180 ? 1 : 0;
    return `M${x0.toFixed(2)} ${y0.toFixed(2)} A${r} ${r} 0 ${large} 1 ${x1.toFixed(2)} ${y1.toFixed(2)}`;
  };

  class Sensors {
    constructor() {
      this.dial = BT.$("dial"); this.dialText = BT.$("dial-text");
      this.rangeValue = BT.$("range-value"); this.rangeFill = BT.$("range-fill");
      this.encoders = BT.$("encoders"); this.encoderDiff = BT.$("encoder-diff");
      this.command = BT.$("command"); this.pwm = BT.$("pwm-fill"); this.failing = BT.$("failing");
      this.prev = null;
    }

    setMission(m) {
      this.mission = m;
      const c = BT.colours;
      let svg = `<circle r="${R + 14}" fill="${c.panel}" stroke="${c.line}"/><circle r="${R}" fill="none" stroke="${c.line}" stroke-width="1.5"/>`;
      for (let d = 0; d < 360; d += 10) {
        const major = d % 30 === 0;
        const [x0, y0] = polar(d, R - (major ? 9 : 5)), [x1, y1] = polar(d, R);
        svg += `<line x1="${x0}" y1="${y0}" x2="${x1}" y2="${y1}" stroke="${major ? c.muted : c.line}" stroke-width="${major ? 1.6 : 1}"/>`;
        if (major) { const [tx, ty] = polar(d, R - 19); svg += `<text x="${tx}" y="${ty}" font-size="9" fill="${c.muted}" text-anchor="middle" dominant-baseline="central">${d}</text>`; }
      }
      for (const [dir, bearing] of Object.entries(m.bearings)) {
        const [tx, ty] = polar(bearing, R + 8);
        svg += `<text x="${tx}" y="${ty}" font-size="9.5" font-weight="700" fill="${c.route}" text-anchor="middle" dominant-baseline="central"><title>${dir}: ${bearing}°</title>${dir[0].toUpperCase()}</text>`;
      }
      svg += `<path id="dial-band" fill="none" stroke="${c.success}" stroke-width="14" stroke-opacity=".75"/>`;
      svg += `<line id="dial-target" x1="0" y1="0" x2="0" y2="${-R + 2}" stroke="${c.leg}" stroke-width="2" stroke-dasharray="5 3" visibility="hidden"/>`;
      svg += `<g id="dial-needle" visibility="hidden"><path d="M0 ${-R + 6} L7 6 L0 1 L-7 6 Z" fill="${c.running}" stroke="#fff" stroke-width="1"/></g>`;
      svg += `<circle r="4" fill="${c.text}"/>`;
      this.dial.innerHTML = svg;
      this.band = this.dial.querySelector("#dial-band");
      this.target = this.dial.querySelector("#dial-target");
      this.needle = this.dial.querySelector("#dial-needle");
      const thr = m.obstacle_range_cm, max = thr * 3;
      BT.$("range-threshold").style.left = `${(100 * thr) / max}%`;
      const label = BT.$("range-threshold-label");
      label.style.left = `${(100 * thr) / max}%`;
      label.textContent = `${thr} cm: nearer is checked for obstacles`;
      BT.$("range-max").textContent = `${max} cm`;
    }

    update(snap) {
      const s = snap.sensors, c = BT.colours, m = this.mission;
      // compass
      const h = s.heading_deg, target = snap.compass.target_deg, tol = snap.compass.tolerance_deg;
      if (h != null) { this.needle.setAttribute("visibility", "visible"); this.needle.setAttribute("transform", `rotate(${h})`); }
      else this.needle.setAttribute("visibility", "hidden");
      let text = `heading <b>${h == null ? "unreadable" : h.toFixed(1) + "°"}</b>`;
      if (target != null) {
        const half = Math.max(tol, 1.5); // at least visible
        this.band.setAttribute("d", arc(target - half, target + half, R - 6));
        this.target.setAttribute("visibility", "visible"); this.target.setAttribute("transform", `rotate(${target})`);
        const err = h == null ? null : BT.signedDiff(h, target);
        const ok = err != null && Math.abs(err) <= tol;
        text += `<br>target <b>${target.toFixed(1)}°</b> ± ${tol}° · error <b style="color:${ok ? c.success : c.warn}">${err == null ? "–" : (err >= 0 ? "+" : "") + err.toFixed(1) + "°"}</b>`;
      } else {
        this.band.setAttribute("d", ""); this.target.setAttribute("visibility", "hidden");
        text += `<br><span class="muted">no target bearing</span>`;
      }
      this.dialText.innerHTML = text;
      // range
      const thr = m.obstacle_range_cm, max = thr * 3, rng = s.range_cm;
      const x = (v) => (Math.min(v, max) / max) * 100;
      const near = rng != null && rng < thr;
      this.rangeValue.innerHTML = rng == null ? `<span class="muted">no echo</span>` : `${rng.toFixed(1)} cm`;
      this.rangeValue.style.color = near ? c.warn : "";
      this.rangeFill.style.width = rng == null ? "0" : `${x(rng).toFixed(1)}%`;
      this.rangeFill.classList.toggle("near", near);
      // encoders
      const [l, r] = s.ticks;
      this.encoders.textContent = `${l} · ${r}`;
      let rate = "";
      if (this.prev && snap.time_s > this.prev.time_s && snap.tick > this.prev.tick) {
        const dt = snap.time_s - this.prev.time_s;
        rate = ` · ${((l - this.prev.ticks[0]) / dt).toFixed(0)} / ${((r - this.prev.ticks[1]) / dt).toFixed(0)} ticks/s`;
      }
      this.encoderDiff.textContent = `left − right ${l - r}${rate}`;
      this.prev = { time_s: snap.time_s, tick: snap.tick, ticks: [l, r] };
      // command
      const cmd = BT.parseCommand(snap.command);
      this.command.textContent = snap.command;
      this.command.className = `value cmd c-${cmd.action}`;
      this.pwm.style.width = `${Math.round(cmd.pwm * 100)}%`;
      this.failing.textContent = s.failing.length ? `failing: ${s.failing.join(", ")}` : "";
    }
  }
  BT.Sensors = Sensors;
})(window.BT);
