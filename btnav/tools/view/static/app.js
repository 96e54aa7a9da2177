// btnav view: the wiring. A live run streams snapshots (GET /api/stream); a recorded trace is scrubbed tick by
// tick (GET /api/snapshot?tick=N) or played (GET /api/stream?tick=N&speed=X). Stop is POST /api/stop.
"use strict";
(function (BT) {
  const $ = BT.$;
  const map = new BT.MapView($("map"), $("map-hover"), $("map-legend"), $("map-follow"));
  const tree = new BT.TreeView($("tree"), $("tip"), $("tree-follow"));
  const sensors = new BT.Sensors();
  const timeline = new BT.Timeline($("signals"), $("events"), (tick) => (mode === "trace" ? seek(tick) : null));
  let mode = null, last = null, stream = null, reportShownFor = null, playing = false;

  // A run that a signal or the Stop button ended is "interrupted" in the report; people read "stopped".
  const shownStatus = (status) => (status === "interrupted" ? "stopped" : status);

  function setConn(text, cls) { const el = $("conn"); el.textContent = text; el.className = `conn ${cls || ""}`; }

  function render(snap) {
    last = snap;
    BT.snapshot = snap; // the snapshot on screen, for the console and for tests
    $("tick").textContent = snap.tick;
    $("time").textContent = BT.fmtTime(snap.time_s);
    $("cell").textContent = `${snap.cell[0]}, ${snap.cell[1]}`;
    const total = snap.visited.length + snap.remaining.length;
    $("progress").textContent = `${snap.visited.length} / ${total}`;
    const status = snap.status || (mode === "trace" ? "trace" : "running");
    const pill = $("run-status");
    pill.textContent = snap.status ? shownStatus(snap.status) : mode === "trace" ? "recorded" : "running";
    pill.className = `pill pill-${status}`;
    pill.title = snap.reason || "";
    map.update(snap); tree.update(snap); sensors.update(snap); timeline.update(snap);
    if (mode === "trace") { $("seek").value = snap.tick; }
    if (snap.status) {
      $("show-report").hidden = false;
      $("stop").disabled = true;
      $("stop").lastChild.textContent = snap.status === "interrupted" ? "Stopped" : "Ended";
      if (mode === "live" && reportShownFor !== snap.tick) showReport(snap);
      if (mode === "trace" && playing) { pause(); showReport(snap); }
    }
  }

  // A report value as people read it: a cell as (r, c), a list of names as a -> b, times to 2 decimals.
  function reportValue(v) {
    if (Array.isArray(v)) return v.length && v.every((x) => typeof x === "number") ? `(${v.join(", ")})` : v.join(" → ") || "–";
    return typeof v === "number" && !Number.isInteger(v) ? v.toFixed(2) : String(v);
  }

  function showReport(snap) {
    reportShownFor = snap.tick;
    const title = $("report-title");
    title.textContent = `${snap.mission}: ${shownStatus(snap.status)}`;
    title.className = `r-${snap.status}`;
    $("report-reason").textContent = snap.reason || "";
    const rows = Object.entries(snap.report || {}).filter(([k]) => !["status", "reason"].includes(k));
    $("report-table").innerHTML = rows
      .map(([k, v]) => `<tr><td>${BT.esc(k.replace(/_/g, " "))}</td><td>${BT.esc(reportValue(v))}</td></tr>`)
      .join("");
    $("report").hidden = false;
  }

  // --- a live run --------------------------------------------------------------------------------
  function live() {
    $("stop").hidden = false;
    const es = new EventSource(BT.url("/api/stream"));
    stream = es;
    es.onopen = () => setConn("live", "on");
    es.onmessage = (e) => {
      const snap = JSON.parse(e.data);
      render(snap);
      if (snap.status) { es.close(); setConn("run ended", ""); }
    };
    es.onerror = () => { if (!(last && last.status)) setConn("reconnecting…", "off"); };
    $("stop").addEventListener("click", async () => {
      const btn = $("stop");
      btn.disabled = true; btn.lastChild.textContent = "Stopping…";
      try { await BT.api("/api/stop", { method: "POST" }); }
      catch (err) { btn.disabled = false; btn.lastChild.textContent = "Stop"; $("run-status").title = String(err.message); setConn(`stop failed: ${err.message}`, "off"); }
    });
  }

  // --- a recorded trace --------------------------------------------------------------------------
  let want = null, busy = false;
  async function seek(tick) {
    pause();
    want = tick;
    if (busy) return;
    busy = true;
    try {
      while (want != null) { const t = want; want = null; render(await BT.api(BT.url("/api/snapshot", { tick: t }))); }
    } catch (err) { setConn(String(err.message), "off"); }
    finally { busy = false; }
  }

  function play() {
    if (!last) return;
    const seekEl = $("seek");
    let from = Number(seekEl.value);
    if (from >= Number(seekEl.max)) from = Number(seekEl.min);
    playing = true; $("play").textContent = "pause";
    stream = new EventSource(BT.url("/api/stream", { tick: from, speed: $("speed").value }));
    stream.onmessage = (e) => render(JSON.parse(e.data));
    stream.onerror = () => pause();
  }

  function pause() {
    if (stream) { stream.close(); stream = null; }
    playing = false; $("play").textContent = "play";
  }

  async function trace() {
    const tl = await BT.api(BT.url("/api/timeline"));
    const seekEl = $("seek");
    seekEl.min = tl.first_tick; seekEl.max = tl.last_tick;
    $("scrubber").hidden = false;
    timeline.setRecording(tl);
    seekEl.addEventListener("input", () => seek(Number(seekEl.value)));
    $("play").addEventListener("click", () => (playing ? pause() : play()));
    $("speed").addEventListener("change", () => { if (playing) { pause(); play(); } });
    const step = (k) => seek(Math.max(tl.first_tick, Math.min(tl.last_tick, Number(seekEl.value) + k)));
    $("step-back").addEventListener("click", () => step(-1));
    $("step-fwd").addEventListener("click", () => step(1));
    window.addEventListener("keydown", (e) => {
      if (e.target.tagName === "INPUT" && e.target.type !== "range") return;
      if (e.key === "ArrowLeft") { e.preventDefault(); step(e.shiftKey ? -20 : -1); }
      else if (e.key === "ArrowRight") { e.preventDefault(); step(e.shiftKey ? 20 : 1); }
      else if (e.key === " ") { e.preventDefault(); playing ? pause() : play(); }
      else if (e.key === "Home") { e.preventDefault(); seek(tl.first_tick); }
      else if (e.key === "End") { e.preventDefault(); seek(tl.last_tick); }
    });
    setConn("recorded trace", "on");
    const start = new URLSearchParams(location.search).get("tick");
    await seek(start ? Number(start) : tl.last_tick);
  }

  async function main() {
    $("map-fit").addEventListener("click", () => map.fit());
    $("tree-expand").addEventListener("click", () => tree.expandAll());
    $("tree-collapse").addEventListener("click", () => tree.collapseInactive());
    $("report-close").addEventListener("click", () => { $("report").hidden = true; });
    $("report").addEventListener("click", (e) => { if (e.target.id === "report") $("report").hidden = true; });
    $("show-report").addEventListener("click", () => last && showReport(last));
    window.addEventListener("keydown", (e) => { if (e.key === "Escape") $("report").hidden = true; });
    let mission;
    try { mission = await BT.api(BT.url("/api/mission")); }
    catch (err) { setConn(String(err.message), "off"); $("run-status").textContent = "no access"; return; }
    mode = mission.mode;
    document.title = `${mission.name} · btnav view`;
    $("mission-name").textContent = mission.name;
    map.setMission(mission); sensors.setMission(mission); timeline.setMission(mission);
    map.setLegend(false);
    if (mode === "trace") await trace(); else live();
    document.body.dataset.ready = "1";
  }
  main();
})(window.BT);
