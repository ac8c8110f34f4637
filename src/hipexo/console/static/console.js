// hipexo console page: a WebSocket stream of decimated signals (100 Hz, batches at 50 Hz)
// drawn with uPlot at the browser's frame rate, the status panels, and the controls.
"use strict";
(function () {
  const cfg = window.HIPEXO;
  const token = new URLSearchParams(location.search).get("token") || "";
  const $ = (id) => document.getElementById(id);
  const KEYS = ["dr", "ar", "dl", "al", "fr", "fl", "sr", "sl"];
  const buf = { t: [] };
  KEYS.forEach((k) => (buf[k] = []));
  let heel = []; // [t, leg]
  let newestWall = null, dirty = false, ended = false;
  const stats = { messages: 0, ages_ms: [], recv_ages_ms: [], paints: 0, last_t: null, ended: null };
  window.hipexoStats = stats;

  function api(path, body) {
    const opts = { method: body === undefined ? "GET" : "POST",
      headers: { Authorization: "Bearer " + token, "Content-Type": "application/json" } };
    if (body !== undefined) opts.body = JSON.stringify(body);
    return fetch(path, opts).then((r) => r.json().then((j) => ({ status: r.status, body: j })));
  }

  // -- plots ------------------------------------------------------------------------------
  const width = () => Math.max(300, document.querySelector(".plots").clientWidth - 10);
  function heelHook(u) {
    const ctx = u.ctx, top = u.bbox.top, h = u.bbox.height;
    ctx.save();
    ctx.lineWidth = 1.5;
    for (const [t, leg] of heel) {
      const x = u.valToPos(t, "x", true);
      if (x < u.bbox.left || x > u.bbox.left + u.bbox.width) continue;
      ctx.strokeStyle = leg === "r" ? "#1565c0" : "#c62828";
      ctx.beginPath(); ctx.moveTo(x, top); ctx.lineTo(x, top + h); ctx.stroke();
    }
    ctx.restore();
  }
  function mk(el, series, opts) {
    return new uPlot(Object.assign({
      width: width(), height: 160, legend: { show: true, live: false }, cursor: { show: false },
      scales: { x: { time: false } }, axes: [{ label: "t (s)" }, {}],
      series: [{ label: "t" }].concat(series),
    }, opts || {}), [[]].concat(series.map(() => [])), $(el));
  }
  const pTr = mk("p_tr", [{ label: "desired", stroke: "#888", width: 2 },
                          { label: "actual", stroke: "#1565c0", width: 1.5 }]);
  const pTl = mk("p_tl", [{ label: "desired", stroke: "#888", width: 2 },
                          { label: "actual", stroke: "#c62828", width: 1.5 }]);
  const pF = mk("p_f", [{ label: "right", stroke: "#1565c0" }, { label: "left", stroke: "#c62828" },
                        { label: "fuse " + cfg.fuse_n + " N", stroke: "#000", dash: [6, 4] }]);
  const pS = mk("p_s", [{ label: "right", stroke: "#1565c0" }, { label: "left", stroke: "#c62828" }],
                { hooks: { draw: [heelHook] }, scales: { x: { time: false }, y: { range: [0, 100] } } });
  window.addEventListener("resize", () => [pTr, pTl, pF, pS].forEach((p) => p.setSize({ width: width(), height: 160 })));

  function trim() {
    const t = buf.t;
    if (!t.length) return;
    const tMin = t[t.length - 1] - cfg.window_s;
    let i = 0;
    while (i < t.length && t[i] < tMin) i++;
    if (i > 0) { for (const k in buf) buf[k].splice(0, i); }
    heel = heel.filter((h) => h[0] >= tMin);
  }
  function paint() {
    if (dirty) {
      dirty = false;
      trim();
      const p0 = performance.now();
      const t = buf.t, fuse = t.map(() => cfg.fuse_n);
      pTr.setData([t, buf.dr, buf.ar]);
      pTl.setData([t, buf.dl, buf.al]);
      pF.setData([t, buf.fr, buf.fl, fuse]);
      pS.setData([t, buf.sr, buf.sl]);
      stats.paints++;
      stats.paint_ms = (stats.paint_ms || 0) * 0.9 + 0.1 * (performance.now() - p0);
      if (newestWall !== null) { // sample time -> paint, both on this machine's wall clock
        const age = (performance.timeOrigin + performance.now()) - newestWall * 1000;
        stats.ages_ms.push(age);
        if (stats.ages_ms.length > 2000) stats.ages_ms.shift();
      }
    }
    requestAnimationFrame(paint);
  }
  requestAnimationFrame(paint);

  // -- stream -----------------------------------------------------------------------------
  function onData(m) {
    for (let i = 0; i < m.t.length; i++) {
      buf.t.push(m.t[i]);
      for (const k of KEYS) buf[k].push(m[k][i]);
    }
    heel = heel.concat(m.hs);
    if (m.t.length) stats.last_t = m.t[m.t.length - 1];
    newestWall = m.wall === undefined ? null : m.wall;
    if (newestWall !== null) {
      stats.recv_ages_ms.push((performance.timeOrigin + performance.now()) - newestWall * 1000);
      if (stats.recv_ages_ms.length > 2000) stats.recv_ages_ms.shift();
    }
    dirty = true;
  }
  function endStream(message) {
    ended = true;
    stats.ended = message;
    const b = $("banner");
    b.textContent = message;
    b.hidden = false;
    $("state").textContent = "ended";
    $("state").className = "state done";
    $("stop").disabled = true; $("ramp").disabled = true; $("apply").disabled = true;
  }
  function connect() {
    const ws = new WebSocket((location.protocol === "https:" ? "wss://" : "ws://") + location.host
                             + "/ws?token=" + encodeURIComponent(token));
    ws.onmessage = (ev) => {
      const m = JSON.parse(ev.data);
      stats.messages++;
      if (m.type === "data") onData(m);
      else if (m.type === "status") showStatus(m.status);
      else if (m.type === "reset") { for (const k in buf) buf[k].length = 0; heel = []; dirty = true; }
      else if (m.type === "end") endStream(m.message);
    };
    ws.onclose = (ev) => {
      if (!ended) endStream("The stream was closed (" + (ev.reason || "code " + ev.code)
                            + "): the console or the session has stopped.");
    };
  }

  // -- panels -----------------------------------------------------------------------------
  const fmt = (x, d) => (x === null || x === undefined || Number.isNaN(x)) ? "-" : Number(x).toFixed(d);
  function rows(el, pairs) {
    $(el).innerHTML = pairs.map(([k, v]) => "<tr><td>" + k + "</td><td>" + v + "</td></tr>").join("");
  }
  let formFilled = false;
  function showStatus(s) {
    if (s.error) return;
    $("clock").textContent = "t = " + fmt(s.t_s, 1) + " s";
    $("label").textContent = s.label || "";
    if (!ended) { $("state").textContent = s.state; $("state").className = "state " + s.state; }
    const legs = s.legs || {};
    rows("legs", ["r", "l"].map((leg) => [leg === "r" ? "right" : "left",
      (s.assist[leg] ? "assisting" : "off") + (legs[leg] ? ", stride " + fmt(legs[leg].stride_pct, 0) + " %" : "")]));
    $("faults").innerHTML = s.faults.length
      ? s.faults.map((f) => '<div class="fault">' + (f.leg === "r" ? "right" : "left") + ": " + f.reason + "</div>").join("")
      : "no fault";
    const l = s.loop || {};
    const ages = stats.ages_ms.slice(-100).sort((a, b) => a - b);
    rows("health", [["rate", fmt(l.rate_hz, 2) + " Hz"],
      ["p99 |T - 1 ms|", fmt(l.period_p99_error_ms === undefined ? null : l.period_p99_error_ms * 1000, 0) + " us"],
      ["overruns / skipped", (l.overruns ?? "-") + " / " + (l.skipped ?? "-")],
      ["log rows (dropped)", (l.rows ?? "-") + " (" + (l.dropped_rows ?? "-") + ")"],
      ["data age (median)", ages.length ? fmt(ages[ages.length >> 1], 0) + " ms" : "-"],
      ["stop reason", s.stop_reason || "-"]]);
    const p = s.profile || {};
    $("profile_now").textContent = "in force: onset " + fmt(p.onset_pct, 1) + " %, peak " + fmt(p.peak_pct, 1)
      + " %, end " + fmt(p.end_pct, 1) + " %, " + fmt(p.magnitude_nm_per_kg, 3) + " Nm/kg"
      + (s.profile_request && s.profile_request.seq ? "; request " + s.profile_request.seq + ": "
         + (s.profile_request.answered >= s.profile_request.seq ? s.profile_request.status : "pending") : "");
    if (!formFilled && s.profile && s.profile.onset_pct !== undefined) {
      for (const k of ["onset_pct", "peak_pct", "end_pct", "magnitude_nm_per_kg"])
        document.querySelector('#profile [name="' + k + '"]').value = s.profile[k];
      formFilled = true;
    }
    if (s.optimizer) {
      $("opt_panel").hidden = false;
      const o = s.optimizer, inc = o.incumbent || {}, last = o.last || {};
      rows("opt", [["evaluations", o.evaluations], ["walking", fmt(o.walking_min, 1) + " min"],
        ["last estimate", fmt(last.estimated_change_pct, 1) + " % (SE " + fmt(last.se_pct, 1) + ")"],
        ["incumbent", fmt(inc.estimated_change_pct, 1) + " %: " + JSON.stringify(inc.params || {})],
        ["", o.simulated ? "SIMULATED" : ""]]);
    }
    if (s.actions) $("actions").textContent = s.actions.map((a) => a.utc.slice(11, 23) + " " + a.client + " " + a.action).join("\n");
    if (s.replay) {
      const r = s.replay;
      $("scrub").min = r.start_s; $("scrub").max = r.end_s;
      if (!scrubbing) $("scrub").value = r.position_s;
      $("replay_pos").textContent = fmt(r.position_s, 1) + " / " + fmt(r.end_s, 1) + " s";
      $("pause").textContent = r.paused ? "Play" : "Pause";
    }
  }

  // -- controls ---------------------------------------------------------------------------
  $("stop").onclick = () => api("/api/stop", {}).then((r) => { $("profile_msg").textContent = r.status === 200 ? "STOP sent" : r.body.error; });
  $("ramp").onclick = () => api("/api/ramp-down", {}).then((r) => { $("profile_msg").textContent = r.status === 200 ? "ramping down" : r.body.error; });
  $("profile").onsubmit = (ev) => {
    ev.preventDefault();
    const body = {};
    for (const k of ["onset_pct", "peak_pct", "end_pct", "magnitude_nm_per_kg"])
      body[k] = parseFloat(document.querySelector('#profile [name="' + k + '"]').value);
    api("/api/profile", body).then((r) => {
      $("profile_msg").textContent = r.status === 202 ? "request " + r.body.request + " sent: " + r.body.applies : "refused: " + r.body.error;
    });
  };
  let scrubbing = false;
  if (cfg.replay) {
    $("controls").hidden = true; $("profile").hidden = true; $("replay_panel").hidden = false;
    $("mode").textContent = "(replay)";
    $("scrub").oninput = () => { scrubbing = true; };
    $("scrub").onchange = () => { scrubbing = false; api("/api/replay", { t_s: parseFloat($("scrub").value) }); };
    $("pause").onclick = () => api("/api/replay", { paused: $("pause").textContent === "Pause" });
    $("speed").onchange = () => api("/api/replay", { speed: parseFloat($("speed").value) });
  }
  connect();
})();
