// btnav view: shared helpers. Every script adds to the one namespace BT; nothing is fetched from elsewhere.
"use strict";
window.BT = window.BT || {};
(function (BT) {
  const token = new URLSearchParams(location.search).get("token");

  // An API path with the token as a query parameter (EventSource cannot send headers).
  BT.url = function (path, params) {
    const q = new URLSearchParams(params || {});
    if (token) q.set("token", token);
    const s = q.toString();
    return s ? `${path}?${s}` : path;
  };

  // fetch() with the token as a bearer header; JSON in, JSON out; throws with the server's error text.
  BT.api = async function (path, options) {
    const opts = Object.assign({ headers: {} }, options || {});
    if (token) opts.headers.Authorization = `Bearer ${token}`;
    const res = await fetch(path, opts);
    const body = await res.json().catch(() => ({}));
    if (!res.ok) throw new Error(body.error || `${res.status} ${res.statusText}`);
    return body;
  };

  BT.$ = (id) => document.getElementById(id);

  // Scroll `box` (only) so that `el` inside it is in view; scrollIntoView would scroll the page too.
  BT.scrollInto = function (box, el) {
    if (!el) return;
    const b = box.getBoundingClientRect(), r = el.getBoundingClientRect();
    if (r.top < b.top) box.scrollTop -= b.top - r.top + 8;
    else if (r.bottom > b.bottom) box.scrollTop += r.bottom - b.bottom + 8;
  };

  BT.esc = function (s) {
    return String(s).replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" })[c]);
  };

  BT.fmtTime = function (s) {
    if (s == null) return "–";
    const m = Math.floor(s / 60);
    const sec = s - 60 * m;
    return m ? `${m}:${sec.toFixed(1).padStart(4, "0")}` : `${sec.toFixed(1)} s`;
  };

  BT.fmtNum = (v, digits, unit) => (v == null ? "–" : `${Number(v).toFixed(digits)}${unit || ""}`);

  // The signed shorter turn from `from` to `to` in degrees, in [-180, 180), positive clockwise (as btnav.angles).
  BT.signedDiff = (to, from) => ((((to - from + 180) % 360) + 360) % 360) - 180;

  // "forward 0.6" -> {action: "forward", pwm: 0.6}
  BT.parseCommand = function (cmd) {
    const [action, pwm] = String(cmd || "stop").split(/\s+/);
    return { action, pwm: pwm ? Number(pwm) : 0 };
  };

  BT.colours = (function () {
    const css = getComputedStyle(document.documentElement);
    const get = (n) => css.getPropertyValue(`--${n}`).trim();
    return {
      running: get("running"), success: get("success"), failure: get("failure"), invalid: get("invalid"),
      warn: get("warn"), leg: get("leg"), route: get("route"), path: get("path"), truth: get("truth"),
      wall: get("wall"), floor: get("floor"), text: get("text"), muted: get("muted"), line: get("line"),
      panel: get("panel"), panel2: get("panel2"), bg: get("bg"),
    };
  })();

  BT.eventColour = function (kind) {
    const c = BT.colours;
    return { visited: c.success, wait: c.warn, replan: c.running, unreachable: c.failure, fault: c.failure }[kind] || "#ffa657";
  };
})(window.BT);
