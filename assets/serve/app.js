// floc serve's page: the live frame over a WebSocket, controls through the JSON API (the
// same one scripts use). Every request carries the token; X-Floc-Client says which viewer
// asks, so that one controls at a time.
"use strict";
const token = new URLSearchParams(location.search).get("token") || "";
const client = Math.random().toString(36).slice(2) + Date.now().toString(36);
const $ = (id) => document.getElementById(id);
const q = (path) => path + (path.includes("?") ? "&" : "?") + "token=" + encodeURIComponent(token);

// Sliders: [key, label, min, max, step, scale]; scale "log" maps the slider logarithmically.
// Ranges are what is useful to steer; the server checks every value as a scene key.
const SLIDERS = [
  ["model.noise", "noise xi", 0, 2000, 1],
  ["model.delay", "delay t_d (s)", 0, 0.1, 0.001],
  ["model.speed", "speed v0 (m/s)", 0.5, 20, 0.1],
  ["model.cutoff", "cutoff R (m)", 0, 40, 0.5],
  ["model.repulsion", "repulsion c", 0.05, 20, 0.05],
  ["render.trail", "trail (s)", 0, 10, 0.1],
  ["render.highlight_trail", "highlight trail (s)", 0, 60, 0.5],
  ["render.others_alpha", "others' strength", 0, 1, 0.05],
  ["run.speed", "run speed (s/s)", 0.1, 1000, 0.01, "log"],
  ["camera.distance", "camera distance", 1.2, 8, 0.05],
];
const sliders = {};
let state = null, dragging = null, readonly = false, lastSet = 0, pendingSet = {}, setTimer = null;
let history = [], fpsFrames = 0, fpsSince = performance.now(), viewFps = 0;
const initialCamera = {};

async function api(method, path, body) {
  const res = await fetch(q(path), {
    method,
    headers: { "X-Floc-Client": client, "Content-Type": "application/json" },
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  const text = await res.text();
  let json = {};
  try { json = JSON.parse(text); } catch (e) { json = { text }; }
  if (!res.ok) throw new Error(json.error || res.statusText);
  return json;
}
function showError(e) { $("error").textContent = e ? String(e.message || e) : ""; }

// Changes go out at most every 40 ms, merged (a drag sends its latest angles).
// Keys this page changed lately: the state polled meanwhile may not show them yet, so the
// controls keep what the viewer set for a moment instead of jumping back.
const touched = {};
const recentlyTouched = (key) => performance.now() - (touched[key] || -1e9) < 1500;
function set(changes) {
  for (const key of Object.keys(changes)) touched[key] = performance.now();
  Object.assign(pendingSet, changes);
  if (setTimer) return;
  const wait = Math.max(0, 40 - (performance.now() - lastSet));
  setTimer = setTimeout(async () => {
    const body = pendingSet;
    pendingSet = {}; setTimer = null; lastSet = performance.now();
    try { await api("POST", "/api/set", body); showError(null); } catch (e) { showError(e); }
  }, wait);
}

// The highlight field as a value of render.highlight: "3, 17" -> [3, 17], "random:5" as it
// is, "" -> [] (none); null when it is neither (the server checks the indices).
function highlightValue(text) {
  const t = text.trim();
  if (/^random:\d+$/.test(t)) return t;
  if (t === "") return [];
  const parts = t.split(/[\s,]+/).filter((p) => p !== "");
  if (!parts.every((p) => /^\d+$/.test(p))) return null;
  return parts.map(Number);
}

function buildSliders() {
  for (const [key, label, min, max, step, scale] of SLIDERS) {
    const row = document.createElement("label");
    row.className = "row";
    const input = document.createElement("input");
    input.type = "range"; input.dataset.key = key;
    const log = scale === "log";
    input.min = log ? Math.log10(min) : min; input.max = log ? Math.log10(max) : max;
    input.step = log ? 0.01 : step;
    const out = document.createElement("output");
    row.append(label, input, out);
    $("sliders").append(row);
    const value = () => {
      const v = log ? Math.pow(10, Number(input.value)) : Number(input.value);
      return Number(v.toPrecision(4));
    };
    input.addEventListener("input", () => { out.textContent = value(); set({ [key]: value() }); });
    sliders[key] = { input, out, log };
  }
  for (const sel of document.querySelectorAll("aside select[data-key]"))
    sel.addEventListener("change", (e) => set({ [sel.dataset.key]: e.target.value }));
  $("highlight").addEventListener("change", () => {
    const v = highlightValue($("highlight").value);
    if (v === null) showError("highlight: agent indices (3, 17) or random:K, e.g. random:5");
    else set({ "render.highlight": v });
  });
  for (const box of document.querySelectorAll(".toggles input"))
    box.addEventListener("change", () => set({ [box.dataset.key]: box.checked }));
}

function showState(s) {
  state = s;
  for (const [key, sl] of Object.entries(sliders)) {
    if (s.allowed && s.allowed[key]) sl.input.title = "allowed: " + s.allowed[key];
    const v = key === "run.speed" ? s.run_speed : s.keys[key];
    if (v === undefined || document.activeElement === sl.input || recentlyTouched(key)) continue;
    sl.input.value = sl.log ? Math.log10(v) : v;
    sl.out.textContent = Number(Number(v).toPrecision(4));
  }
  for (const sel of document.querySelectorAll("aside select[data-key]"))
    if (document.activeElement !== sel && !recentlyTouched(sel.dataset.key)) sel.value = s.keys[sel.dataset.key];
  const hl = $("highlight");
  if (document.activeElement !== hl && !recentlyTouched(hl.dataset.key)) {
    const v = s.keys["render.highlight"];
    hl.value = Array.isArray(v) ? v.join(", ") : (v === undefined ? "" : String(v));
  }
  for (const box of document.querySelectorAll(".toggles input"))
    if (!recentlyTouched(box.dataset.key)) box.checked = !!s.keys[box.dataset.key];
  $("pause").textContent = s.paused ? "resume" : "pause";
  $("pause").classList.toggle("on", s.paused);
  $("step").disabled = readonly || !s.paused;
  $("record").textContent = s.recording ? "stop recording" : "record";
  $("record").classList.toggle("on", !!s.recording);
  $("parameters").textContent = s.parameters;
  readonly = s.control === "another viewer";
  document.body.classList.toggle("readonly", readonly);
  for (const id of ["pause", "record", "restart"]) $(id).disabled = readonly;
  // A failed session (a change made the state non-finite) takes only a restart.
  $("restart").classList.toggle("on", !!s.failed);
  $("failure").hidden = !s.failed;
  $("failure").textContent = s.failed ? "the session failed: " + s.failure +
                                        " - restart starts again from the scene" : "";
  $("control-text").textContent = readonly ? "read-only: another viewer controls this session"
                                           : s.control === "you" ? "you control this session" : "";
  $("take").hidden = !readonly;
  $("recordings").innerHTML = "";
  if (s.recording_note) {  // a recording that ended by itself (a cap, a failure)
    const note = document.createElement("span");
    note.className = "note"; note.textContent = s.recording_note;
    $("recordings").append(note);
  }
  for (const name of s.recordings) {
    const a = document.createElement("a");
    a.href = q("/recordings/" + name); a.textContent = name; a.download = name;
    $("recordings").append(a);
  }
  if (initialCamera.azimuth === undefined) {
    initialCamera.azimuth = s.keys["camera.azimuth"];
    initialCamera.elevation = s.keys["camera.elevation"];
    initialCamera.distance = s.keys["camera.distance"];
  }
}

async function poll() {
  try { showState(await api("GET", "/api/state")); } catch (e) { $("status").textContent = "no session: " + e.message; }
  setTimeout(poll, 250);
}

function drawPlot() {
  const c = $("plot"), g = c.getContext("2d"), w = c.width, h = c.height, pad = 28;
  g.clearRect(0, 0, w, h);
  g.strokeStyle = "#394255"; g.fillStyle = "#8a93a6"; g.font = "11px DejaVu Sans, sans-serif";
  g.strokeRect(pad, 6, w - pad - 6, h - pad - 6);
  for (const e of [0, 0.5, 1]) {
    const y = 6 + (1 - e) * (h - pad - 6);
    g.fillText(e.toFixed(1), 4, y + 4);
  }
  if (history.length < 2) return;
  const t0 = history[0][0], t1 = history[history.length - 1][0];
  g.fillText("t = " + t0.toFixed(1) + " s", pad, h - 8);
  g.fillText(t1.toFixed(1) + " s", w - 60, h - 8);
  g.strokeStyle = "#f0a040"; g.lineWidth = 1.5; g.beginPath();
  history.forEach(([t, e], i) => {
    const x = pad + (t1 > t0 ? (t - t0) / (t1 - t0) : 0) * (w - pad - 6);
    const y = 6 + (1 - e) * (h - pad - 6);
    if (i) g.lineTo(x, y); else g.moveTo(x, y);
  });
  g.stroke();
}

function connect() {
  const ws = new WebSocket(q((location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/ws"));
  ws.binaryType = "blob";
  let meta = null;
  const canvas = $("frame"), g = canvas.getContext("2d");
  ws.onopen = () => { $("status").textContent = "connected"; };
  ws.onmessage = async (m) => {
    if (typeof m.data === "string") { meta = JSON.parse(m.data); return; }
    const bitmap = await createImageBitmap(m.data);
    if (canvas.width !== bitmap.width) { canvas.width = bitmap.width; canvas.height = bitmap.height; }
    g.drawImage(bitmap, 0, 0);
    bitmap.close();
    fpsFrames++;
    canvas.dataset.drawn = Number(canvas.dataset.drawn || 0) + 1;
    const now = performance.now();
    if (now - fpsSince > 1000) { viewFps = fpsFrames * 1000 / (now - fpsSince); fpsFrames = 0; fpsSince = now; }
    if (meta) {
      canvas.dataset.frame = meta.frame; canvas.dataset.seq = meta.seq;
      if (!history.length || meta.t > history[history.length - 1][0]) history.push([meta.t, meta.E]);
      else if (meta.t < history[history.length - 1][0]) history = [[meta.t, meta.E]];
      if (history.length > 3000) history = history.filter((_, i) => i % 2 === 0);
      $("readout").textContent = `t = ${meta.t.toFixed(2)} s   E = ${meta.E.toFixed(3)}   ${viewFps.toFixed(1)} frames/s`;
      $("readout").dataset.e = meta.E;
      $("readout").dataset.fps = viewFps.toFixed(2);
      drawPlot();
    }
  };
  ws.onclose = () => { $("status").textContent = "disconnected; retrying"; setTimeout(connect, 1000); };
}

function wireView() {
  const canvas = $("frame");
  canvas.addEventListener("mousedown", (e) => {
    if (readonly || !state) return;
    dragging = { x: e.clientX, y: e.clientY, az: state.keys["camera.azimuth"], el: state.keys["camera.elevation"] };
  });
  window.addEventListener("mouseup", () => { dragging = null; });
  window.addEventListener("mousemove", (e) => {
    if (!dragging) return;
    const az = ((dragging.az - (e.clientX - dragging.x) * 0.4) % 360 + 360) % 360;
    const el = Math.max(-89, Math.min(89, dragging.el + (e.clientY - dragging.y) * 0.4));
    state.keys["camera.azimuth"] = az; state.keys["camera.elevation"] = el;
    set({ "camera.azimuth": Number(az.toFixed(2)), "camera.elevation": Number(el.toFixed(2)) });
  });
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    if (readonly || !state) return;
    const d = Math.max(1.2, Math.min(8, state.keys["camera.distance"] * Math.exp(e.deltaY * 0.001)));
    state.keys["camera.distance"] = d;
    set({ "camera.distance": Number(d.toFixed(3)) });
  }, { passive: false });
  canvas.addEventListener("dblclick", () => {
    if (!readonly) set({ "camera.azimuth": initialCamera.azimuth, "camera.elevation": initialCamera.elevation,
                         "camera.distance": initialCamera.distance });
  });
  canvas.addEventListener("keydown", (e) => {
    const preset = { 1: "iso", 2: "front", 3: "top", 4: "side" }[e.key];
    if (preset && !readonly) set({ "camera.preset": preset });
  });
  $("pause").onclick = () => api("POST", state && state.paused ? "/api/resume" : "/api/pause").catch(showError);
  $("step").onclick = () => api("POST", "/api/step", {}).catch(showError);
  $("record").onclick = () => api("POST", state && state.recording ? "/api/record/stop" : "/api/record/start").catch(showError);
  $("take").onclick = () => api("POST", "/api/control").catch(showError);
  $("restart").onclick = () => api("POST", "/api/restart").then(() => showError(null)).catch(showError);
  $("snapshot").href = q("/api/frame.png");
  $("scene").href = q("/api/scene.toml");
}

buildSliders();
wireView();
connect();
poll();
