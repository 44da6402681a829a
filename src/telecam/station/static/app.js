// telecam station page: video, keyboard and gamepad input, the session's messages.
// Protocol: see src/telecam/station/protocol.py. Plain JS, no build step.
// Another page embeds the view by setting window.telecamOptions before this script (study.js):
// url() the websocket address, autoConnect, rememberSession (the tab's session id), onMessage(m)
// (every text message), onClose(code), finalCodes (close codes after which it does not reconnect).
"use strict";

(() => {
  const HEADER_BYTES = 24;
  const KEEPALIVE_MS = 250;         // held inputs are repeated this often (the station releases silent holds)
  const REQUEST_HOLD_MS = 300;      // the camera trigger held alone this long asks for a view (shorter: nothing)
  const NOTICE_MS = 3000;           // how long a notice stays on the video
  const ARROW_MIN_PX = 24;          // the shortest arrow drawn at the gripper (a step seen end-on is short)
  const DEADZONE = 0.15;            // gamepad sticks
  const MAX_SAMPLES = 500;

  const $ = (id) => document.getElementById(id);
  const canvas = $("view");
  const ctx2d = canvas.getContext("2d", { alpha: false });
  const params = new URLSearchParams(location.search);
  const token = params.get("token");
  const O = Object.assign({ url: null, autoConnect: true, rememberSession: true, onMessage: null, onClose: null,
    finalCodes: [] }, window.telecamOptions || {});
  const setText = (id, text) => { const el = $(id); if (el) el.textContent = text; };

  // What tests and the benchmark read (window.telecam).
  const T = window.telecam = {
    hello: null, status: null, connected: false, frames: 0, lastFrame: null, fps: 0,
    predictions: [], trials: [], recorded: [], rejected: [], models: [], errors: [], notices: [], arrows: [],
    delays: [], shownDelays: [], transit: [], decode: [], seq: 0, enabled: true,
    pending: () => pending.size,
  };

  let ws = null;
  let retryMs = 500;
  let stopRetry = false;
  const pending = new Map();        // input seq -> performance.now() of the input
  const keys = new Set();
  let lastSent = "";
  let keepalive = null;
  let camHold = { down: false, since: 0, usedDir: false, requested: false, timer: null };
  let pad = { gripper: false, camera: false, move: [0, 0, 0], yaw: 0, dir: [0, 0], buttons: [] };
  let padCam = { down: false, since: 0, usedDir: false, requested: false };

  // ---- connection ---------------------------------------------------------------------------
  function connect() {
    const q = new URLSearchParams();
    const sid = O.rememberSession ? sessionStorage.getItem("telecam.session") : null;
    if (sid) q.set("session", sid);
    if (token) q.set("token", token);
    stopRetry = false;
    const scheme = location.protocol === "https:" ? "wss" : "ws";
    const socket = new WebSocket(O.url ? O.url() : `${scheme}://${location.host}/ws?${q}`);
    ws = socket;
    socket.binaryType = "arraybuffer";
    socket.onopen = () => { retryMs = 500; setConn(true, "connected"); };
    socket.onclose = (ev) => {
      if (ws !== socket) return;  // an earlier connection, replaced (see T.disconnect)
      T.connected = false;
      setConn(false, ev.code === 4409 ? "taken over by another tab" : `disconnected (${ev.code})`);
      releaseAll(false);
      if (O.onClose) O.onClose(ev.code);
      if (ev.code === 4409 || O.finalCodes.includes(ev.code) || stopRetry) return;
      setTimeout(() => { if (ws === socket && !stopRetry) connect(); }, retryMs);
      retryMs = Math.min(retryMs * 2, 8000);
    };
    socket.onmessage = (ev) => {
      if (ws !== socket) return;
      if (typeof ev.data === "string") onText(JSON.parse(ev.data)); else onFrame(ev.data);
    };
  }

  function send(obj) {
    if (ws && ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(obj));
  }

  function setConn(on, text) {
    const el = $("connection");
    if (!el) return;
    el.textContent = text;
    el.className = `pill ${on ? "on" : "off"}`;
  }

  // ---- video ----------------------------------------------------------------------------------
  let decoding = false;
  let queued = null;
  let fpsCount = 0;
  let fpsSince = performance.now();

  function onFrame(buf, received) {
    const at = received === undefined ? performance.now() : received;
    if (decoding) { queued = [buf, at]; return; }   // keep only the newest while one decodes
    decoding = true;
    draw(buf, at).finally(() => {
      decoding = false;
      if (queued) { const [next, t] = queued; queued = null; onFrame(next, t); }
    });
  }

  async function draw(buf, received) {
    const view = new DataView(buf);
    const frame = view.getUint32(4, true);
    const seq = view.getUint32(8, true);
    const masked = (view.getUint32(12, true) & 1) === 1;
    const stamp = view.getFloat64(16, true);  // when the station made the frame, ms since the epoch
    push(T.transit, performance.timeOrigin + received - stamp);  // station -> page, ms
    const bitmap = await createImageBitmap(new Blob([new Uint8Array(buf, HEADER_BYTES)], { type: "image/jpeg" }));
    if (canvas.width !== bitmap.width || canvas.height !== bitmap.height) {
      canvas.width = bitmap.width; canvas.height = bitmap.height;
    }
    ctx2d.drawImage(bitmap, 0, 0);
    bitmap.close();
    const now = performance.now();
    push(T.decode, now - received);  // arrival -> drawn, ms (includes waiting for a decode under way)
    send({ type: "ack", frame });
    T.frames += 1;
    T.lastFrame = { frame, seq, masked, at: now, stamp };
    const reached = [];
    for (const [s, t] of pending) if (s <= seq) { reached.push(now - t); pending.delete(s); }
    if (reached.length) {
      push(T.delays, Math.max(...reached));
      requestAnimationFrame(() => push(T.shownDelays, performance.now() - now + Math.max(...reached)));
    }
    fpsCount += 1;
    if (now - fpsSince >= 1000) {
      T.fps = (1000 * fpsCount) / (now - fpsSince);
      fpsCount = 0; fpsSince = now;
      const d = T.delays.slice(-20);
      const med = d.length ? d.slice().sort((a, b) => a - b)[Math.floor(d.length / 2)] : NaN;
      setText("stream", `${T.fps.toFixed(1)} fps · delay ${isNaN(med) ? "–" : med.toFixed(0)} ms`);
    }
  }

  function push(list, value) { list.push(value); if (list.length > MAX_SAMPLES) list.shift(); }

  // ---- messages from the station ----------------------------------------------------------------
  function onText(m) {
    handle(m);
    if (O.onMessage) O.onMessage(m);
  }

  function handle(m) {
    switch (m.type) {
      case "hello": return onHello(m);
      case "status": return onStatus(m);
      case "prediction": return onPrediction(m);
      case "trial": return onTrial(m);
      case "trial_start": banner(null); return log(`trial ${m.trial}: ${m.task}, ${m.mode} camera`);
      case "recorded": push(T.recorded, m);
        if (m.late) banner(`saved ${m.id} after all (row ${m.row})`, "ok");
        return log(`recorded ${m.id} (row ${m.row}, ${m.total} in the database)${m.late ? ", after a wait" : ""}`);
      case "model": push(T.models, m); setText("model", `model v${m.version}`);
        return log(`the serving model is now v${m.version}`);
      case "rejected": push(T.rejected, m); showVideoNotice(`refused: ${m.reason}`, "bad");
        return log(`refused: ${m.reason}`);
      case "camera": return log(`camera: ${m.event}`);
      case "scores": return window.telecamPanel && window.telecamPanel.update(m);  // panel.js: the model's mind
      case "error": push(T.errors, m); showVideoNotice(`error: ${m.message}`, "bad"); return log(`error: ${m.message}`);
      case "notice": showVideoNotice(m.text, "bad"); return log(m.text);
      default: return undefined;
    }
  }

  function onHello(m) {
    T.hello = m; T.connected = true;
    if (O.rememberSession) sessionStorage.setItem("telecam.session", m.session);
    fill($("task"), m.tasks, m.task);
    fill($("mode"), m.modes, m.mode);
    setText("model", `model v${m.model_version}`);
    if (m.motion_frame === "gravity") {
      setText("motion-note", "W / S move the gripper straight up and down; the other keys move it in the camera's "
        + "view, level with the table, frozen when the trigger is pressed.");
    }
    pending.clear(); T.seq = 0; lastSent = "";
    log(`${m.resumed ? "resumed" : "new"} session ${m.session.slice(0, 8)} (${m.width}x${m.height} at ${m.fps} fps)`);
  }

  function fill(select, values, current) {
    if (select) select.replaceChildren(...values.map((v) => new Option(v, v, false, v === current)));
  }

  function onStatus(m) {
    T.status = m;
    setText("s-trial", m.trial);
    setText("s-phase", m.phase + (m.flying ? " (camera flying)" : ""));
    setText("s-time", `${m.time.toFixed(1)} s`);
    const p = m.gripper.position.map((v) => v.toFixed(3)).join(", ");
    setText("s-gripper", `(${p}) m, ${m.gripper.yaw_deg.toFixed(0)}°, open ${(m.gripper.opening * 1000).toFixed(0)} mm`);
    setText("s-camera", `θ ${m.camera.theta.toFixed(1)}°, φ ${m.camera.phi.toFixed(1)}°, r ${m.camera.r.toFixed(2)} m`);
    setText("s-records", `${m.recorded} this session`);
    setText("model", `model v${m.model_version}`);
    for (const [id, value] of [["task", m.task], ["mode", m.mode]]) {
      const el = $(id);
      if (el && document.activeElement !== el && el.value !== value) el.value = value;
    }
    drawArrows();
    const o = $("owner");
    if (!o) return;
    o.textContent = m.owner ? `${m.owner} control` : (m.flying ? "camera flying" : "no control");
    o.className = `overlay ${m.owner || ""}`;
  }

  function onPrediction(m) {
    push(T.predictions, m);
    const li = document.createElement("li");
    const who = m.version === null ? `${m.mode} (no model)` : `model v${m.version}`;
    const rank = m.rank ? ` · #${m.rank} of ${m.alternatives}` : "";
    const share = m.confidence === undefined || m.confidence === null || m.alternatives < 2 ? ""
      : ` · ${(100 * m.confidence).toFixed(0)}%`;
    li.textContent = `${who}: θ ${m.theta.toFixed(0)}°, φ ${m.phi.toFixed(0)}°${rank}${share}`;
    if (m.score !== null) {
      li.title = `the model's score ${m.score.toPrecision(3)} (0..1); the % is this view's share of the model's `
        + `confidence among the ${m.alternatives} alternatives`;
    }
    if ($("predictions")) $("predictions").prepend(li);
    if (m.alternatives > 1) {
      const more = m.alternatives - 1 - m.index;
      const where = m.why === "alternative" ? `view ${m.rank} of ${m.alternatives} · ` : "";
      showVideoNotice(`${where}N: ${more > 0 ? `next view, ${more} more` : "back to the first view"}`);
    }
  }

  function onTrial(m) {
    push(T.trials, m);
    const row = document.createElement("tr");
    const cells = [T.status ? T.status.trial : "", m.action, m.success ? "success" : "failure",
      m.iou === null ? "–" : m.iou.toFixed(2), m.task_time.toFixed(1), m.camera_time.toFixed(1),
      m.model_version === null ? "–" : `v${m.model_version}`];
    cells.forEach((c, i) => {
      const td = document.createElement("td");
      td.textContent = c;
      if (i === 2) td.className = m.success ? "ok" : "bad";
      row.append(td);
    });
    if ($("trials")) $("trials").tBodies[0].prepend(row);
    const what = m.action === "pick" ? "Pick" : m.action === "drop" ? "Cube dropped"
      : `Place (IoU ${m.iou === null ? "–" : m.iou.toFixed(2)})`;
    const over = T.hello && T.hello.new_trial === false ? " — trial over" : " — trial over, Enter for a new one";
    banner(`${what}: ${m.success ? "success" : "failure"}${m.done ? over : ""}`,
      m.success ? "ok" : "bad");
  }

  // A short notice on the video (a refusal, an error, what a key can do next): the newest replaces the last.
  let noticeTimer = null;
  function showVideoNotice(text, kind) {
    push(T.notices, { text, kind: kind || "", at: performance.now() });
    const video = $("video");
    if (!video) return;
    let box = $("notice");
    if (!box) {
      box = document.createElement("div");
      box.id = "notice";
      box.setAttribute("role", "status");
      video.append(box);
    }
    box.textContent = text;
    box.className = kind || "";
    box.hidden = false;
    if (noticeTimer) clearTimeout(noticeTimer);
    noticeTimer = setTimeout(() => { box.hidden = true; noticeTimer = null; }, NOTICE_MS);
  }
  T.showVideoNotice = showVideoNotice;

  function banner(text, kind) {
    const b = $("banner");
    if (!b) return;
    b.hidden = !text;
    b.textContent = text || "";
    b.className = kind || "";
  }

  function log(text) {
    const li = document.createElement("li");
    li.textContent = `${new Date().toLocaleTimeString()} ${text}`;
    const list = $("log");
    if (!list) return;
    list.prepend(li);
    while (list.children.length > 50) list.lastChild.remove();
  }

  // ---- input ---------------------------------------------------------------------------------------
  const MOVE_KEYS = { KeyD: [0, 1], KeyA: [0, -1], KeyW: [1, 1], KeyS: [1, -1], KeyF: [2, 1], KeyR: [2, -1] };
  const DIR_KEYS = { ArrowRight: [0, 1], ArrowLeft: [0, -1], ArrowUp: [1, 1], ArrowDown: [1, -1] };
  const HANDLED = new Set(["ShiftLeft", "ShiftRight", "KeyC", "KeyQ", "KeyE", "Space", "KeyV", "KeyN", "Enter",
    "Escape", ...Object.keys(MOVE_KEYS), ...Object.keys(DIR_KEYS)]);

  function clamp1(v) { return Math.max(-1, Math.min(1, v)); }

  function control() {
    const kGrip = keys.has("ShiftLeft") || keys.has("ShiftRight");
    const kCam = keys.has("KeyC");
    const move = [0, 0, 0];
    const dir = [0, 0];
    for (const [code, [axis, sign]] of Object.entries(MOVE_KEYS)) if (keys.has(code)) move[axis] += sign;
    for (const [code, [axis, sign]] of Object.entries(DIR_KEYS)) if (keys.has(code)) dir[axis] += sign;
    let yaw = (keys.has("KeyQ") ? 1 : 0) - (keys.has("KeyE") ? 1 : 0);
    const gripper = kGrip || pad.gripper;
    const camera = kCam || pad.camera;
    if (pad.gripper) { for (let i = 0; i < 3; i++) move[i] += pad.move[i]; yaw += pad.yaw; }
    if (pad.camera) { dir[0] += pad.dir[0]; dir[1] += pad.dir[1]; }
    const n = Math.hypot(dir[0], dir[1]);
    if (n > 1) { dir[0] /= n; dir[1] /= n; }
    return {
      gripper: { hold: gripper, move: gripper ? move.map(clamp1) : [0, 0, 0], yaw: gripper ? clamp1(yaw) : 0 },
      camera: { hold: camera, dir: camera ? dir.map(clamp1) : [0, 0] },
    };
  }

  // Arrows at the gripper for the held gripper keys, from the status's motion hint (telecam.station.motion):
  // drawn on their own canvas over the video. T.arrows: what is drawn, [key, x0, y0, x1, y1] in its pixels.
  const KEY_NAMES = { KeyD: "D", KeyA: "A", KeyW: "W", KeyS: "S", KeyF: "F", KeyR: "R" };
  function drawArrows() {
    const layer = $("arrows");
    if (!layer) return;
    if (layer.width !== canvas.width || layer.height !== canvas.height) {
      layer.width = canvas.width; layer.height = canvas.height;
    }
    const g = layer.getContext("2d");
    g.clearRect(0, 0, layer.width, layer.height);
    T.arrows = [];
    const hint = T.status && T.status.motion;
    const gripping = keys.has("ShiftLeft") || keys.has("ShiftRight");
    if (!hint || !hint.at.length || !gripping) return;
    const [w, h] = [layer.width, layer.height];
    const x0 = hint.at[0] * w, y0 = hint.at[1] * h;
    g.lineWidth = Math.max(2, w / 320); g.strokeStyle = g.fillStyle = "#e3b341";
    g.font = `bold ${Math.max(12, Math.round(w / 60))}px system-ui, sans-serif`;
    for (const [code, [axis, sign]] of Object.entries(MOVE_KEYS)) {
      if (!keys.has(code)) continue;
      let dx = sign * hint.axes[axis][0] * w, dy = sign * hint.axes[axis][1] * h;
      const n = Math.hypot(dx, dy);
      if (n < 1e-6) continue;
      if (n < ARROW_MIN_PX) { dx *= ARROW_MIN_PX / n; dy *= ARROW_MIN_PX / n; }
      const x1 = x0 + dx, y1 = y0 + dy, a = Math.atan2(dy, dx), head = Math.max(6, w / 120);
      g.beginPath(); g.moveTo(x0, y0); g.lineTo(x1, y1); g.stroke();
      g.beginPath(); g.moveTo(x1, y1);
      g.lineTo(x1 - head * Math.cos(a - 0.5), y1 - head * Math.sin(a - 0.5));
      g.lineTo(x1 - head * Math.cos(a + 0.5), y1 - head * Math.sin(a + 0.5)); g.fill();
      g.fillText(KEY_NAMES[code], x1 + 4 * Math.cos(a) - 4, y1 + 12 * Math.sin(a) + 4);
      T.arrows.push([KEY_NAMES[code], x0, y0, x1, y1]);
    }
  }

  function nextSeq() { T.seq += 1; return T.seq; }

  function sendControl(force) {
    const c = control();
    const text = JSON.stringify(c);
    if (!force && text === lastSent) return;
    const seq = nextSeq();
    if (text !== lastSent) pending.set(seq, performance.now());
    lastSent = text;
    send({ type: "control", seq, ...c });
    const held = c.gripper.hold || c.camera.hold;
    if (held && !keepalive) keepalive = setInterval(() => sendControl(true), KEEPALIVE_MS);
    if (!held && keepalive) { clearInterval(keepalive); keepalive = null; }
  }

  function action(type, extra) {
    const seq = nextSeq();
    pending.set(seq, performance.now());
    send({ type, seq, ...(extra || {}) });
  }

  function releaseAll(notify) {
    keys.clear();
    pad = { ...pad, gripper: false, camera: false };
    if (camHold.timer) clearTimeout(camHold.timer);
    camHold = { down: false, since: 0, usedDir: false, requested: false, timer: null };
    if (notify) sendControl(false);
    drawArrows();
  }

  // C asks for a view only when held alone for REQUEST_HOLD_MS: any other key while it is down
  // (an arrow: the camera is driven by hand from the first frame) or a shorter press asks for nothing.
  function cameraDown() {
    const others = [...keys].some((code) => code !== "KeyC");
    camHold = { down: true, since: performance.now(), usedDir: others, requested: false, timer: null };
    camHold.timer = setTimeout(() => {
      if (camHold.down && !camHold.usedDir && !camHold.requested) { camHold.requested = true; action("request"); }
    }, REQUEST_HOLD_MS);
  }

  function cameraUp() {
    if (camHold.timer) clearTimeout(camHold.timer);
    camHold.down = false;
  }

  function typing(ev) {
    const t = ev.target;
    return t && (t.tagName === "SELECT" || t.tagName === "INPUT" || t.tagName === "TEXTAREA");
  }

  window.addEventListener("keydown", (ev) => {
    if (!T.enabled || typing(ev) || !HANDLED.has(ev.code)) return;
    ev.preventDefault();
    if (ev.repeat) return;
    switch (ev.code) {
      case "Space": return action("toggle");
      case "KeyV": return action("request");
      case "KeyN": return action("next");
      case "Enter": return reset();
      case "Escape": return releaseAll(true);
      case "KeyC": keys.add(ev.code); cameraDown(); return sendControl(false);
      default:
        keys.add(ev.code);
        if (camHold.down) camHold.usedDir = true;
        sendControl(false);
        return drawArrows();
    }
  });

  window.addEventListener("keyup", (ev) => {
    if (!keys.has(ev.code)) return;
    ev.preventDefault();
    keys.delete(ev.code);
    if (ev.code === "KeyC") cameraUp();
    sendControl(false);
    drawArrows();
  });

  window.addEventListener("blur", () => releaseAll(true));
  document.addEventListener("visibilitychange", () => { if (document.hidden) releaseAll(true); });

  function reset() {
    const choice = (id) => ($(id) ? { [id]: $(id).value } : {});
    action("reset", { ...choice("task"), ...choice("mode") });
    canvas.focus();
  }
  for (const [id, ev] of [["reset", "click"], ["task", "change"], ["mode", "change"]]) {
    if ($(id)) $(id).addEventListener(ev, reset);
  }

  // ---- gamepad (standard mapping) -------------------------------------------------------------------
  function axis(v) { return Math.abs(v) < DEADZONE ? 0 : v; }

  function pollPad() {
    const gp = Array.from(navigator.getGamepads ? navigator.getGamepads() : []).find((g) => g && g.connected);
    if (gp && T.enabled) {
      const b = (i) => (gp.buttons[i] ? gp.buttons[i].value > 0.5 || gp.buttons[i].pressed : false);
      const ax = (i) => axis(gp.axes[i] || 0);
      const was = pad.buttons;
      const now = gp.buttons.map((_, i) => b(i));
      const edge = (i) => now[i] && !was[i];
      const dpad = [(b(15) ? 1 : 0) - (b(14) ? 1 : 0), (b(12) ? 1 : 0) - (b(13) ? 1 : 0)];
      const next = {
        gripper: b(6), camera: b(7),
        move: [ax(0), -ax(1), ax(3)], yaw: (b(4) ? 1 : 0) - (b(5) ? 1 : 0),
        dir: [ax(2) + dpad[0], -ax(3) + dpad[1]], buttons: now,
      };
      const pushed = Math.hypot(next.dir[0], next.dir[1]) > 0;
      if (next.camera && !pad.camera) padCam = { down: true, since: performance.now(), usedDir: false, requested: false };
      if (next.camera && pushed) padCam.usedDir = true;
      if (next.camera && !padCam.usedDir && !padCam.requested && performance.now() - padCam.since > REQUEST_HOLD_MS) {
        padCam.requested = true; action("request");
      }
      pad = next;
      if (edge(0)) action("toggle");
      if (edge(2)) action("request");
      if (edge(3)) action("next");
      if (edge(9)) reset();
      sendControl(false);
    }
    requestAnimationFrame(pollPad);
  }
  window.addEventListener("gamepadconnected", (e) => log(`gamepad: ${e.gamepad.id}`));

  window.addEventListener("beforeunload", () => { stopRetry = true; });
  T.connect = connect;
  T.disconnect = () => { stopRetry = true; releaseAll(false); if (ws) ws.close(); ws = null; };
  canvas.focus();
  if (O.autoConnect) connect();
  requestAnimationFrame(pollPad);
})();
