// telecam study page: walks one participant through the plan the station keeps (lab/web/routes.py).
// The station is the source of truth: this page renders its state and sends what the participant
// did; a reload asks again and lands on the same step. The teleoperation view is app.js's,
// embedded through window.telecamOptions. Plain JS, no build step.
"use strict";

(() => {
  const $ = (id) => document.getElementById(id);
  const params = new URLSearchParams(location.search);
  const token = params.get("token");
  const participant = params.get("participant");
  const CLOSE_STEP_GONE = 4410;
  const TAKEN_OVER = 4409;     // sessions.py: another tab of this participant took the video over

  function plural(n, word) { return `${n} ${word}${n === 1 ? "" : "s"}`; }
  // Steps are numbered from 0 everywhere (the page, the server's log, the CSVs, the records' study_step);
  // the index of the current step is also the number of steps done.
  function stepText(index, total) { return `step ${index} · ${index} of ${total} done`; }

  function intro(state) {
    const k = state.trials_per_condition;
    const modes = plural(state.order.length, "camera mode");
    const trials = state.design === "study2"
      ? `the same pick-and-place task ${k === 1 ? "once" : `${k} times`} (the cubes are placed at random)`
      : plural(k, "pick-and-place trial") + (k === 6 ? " (three tasks, each twice)" : "");
    const end = state.design === "study1" ? "a few questions about you, and a ranking of the modes"
      : "a few questions about you";
    return `You will control a robot gripper and a camera with ${modes}, one after the other. In each mode you `
      + `first practise, then do ${trials}. After each mode you answer two short questionnaires`
      + `${state.order.length > 1 ? "; there is a break between modes" : ""}. At the end: ${end}.`;
  }

  // What tests read (window.telecamStudy): the last state, how many renders, errors shown, trial outcomes.
  const S = window.telecamStudy = { state: null, renders: 0, errors: [], outcomes: [], video: null,
    participants: null };
  let video = null;            // the step whose trial the video runs (its index), or null

  window.telecamOptions = {
    autoConnect: false, rememberSession: false, finalCodes: [CLOSE_STEP_GONE], onMessage: onStationMessage,
    onClose: (code) => {
      if (code === CLOSE_STEP_GONE) { stopVideo(); refresh(); }
      if (code === TAKEN_OVER) takenOver();
    },
    url: () => {
      const q = new URLSearchParams({ participant, step: String(video) });
      if (token) q.set("token", token);
      return `${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/study/ws?${q}`;
    },
  };

  // ---- talking to the station ----------------------------------------------------------------
  async function call(path, body, query) {
    const q = new URLSearchParams(query || {});
    if (token) q.set("token", token);
    const init = body === undefined ? {} : { method: "POST", headers: { "content-type": "application/json" },
      body: JSON.stringify(body) };
    const response = await fetch(`/study/api/${path}?${q}`, { credentials: "same-origin", ...init });
    const reply = await response.json();
    if (response.status === 409 && reply.state) { render(reply.state); throw new Error(reply.error); }
    if (response.status === 503 && reply.kept) { awaitSaved(reply.state); throw new Error(reply.error); }
    if (!response.ok) throw new Error(reply.error || `HTTP ${response.status}`);
    return reply;
  }

  async function submit(extra, button) {
    if (button) button.disabled = true;
    try {
      render(await call("submit", { participant, step: S.state.index, ...extra }));
    } catch (e) {
      showError(e.message);
      if (button) button.disabled = false;
    }
  }

  function onStationMessage(m) {
    if (m.type === "trial" && video !== null) S.outcomes.push(m);
    if (m.type === "study" && m.completed === video) {
      stopVideo();
      render(m, m.measures);
    } else if (m.type === "hello" && m.study && m.study.step !== video) {
      stopVideo();
      refresh();
    } else if (m.type === "error") {
      showError(m.message);
    }
  }

  // A write the database refused (a full disk) is kept and retried by the station, and the step
  // completes once it is stored: ask for the state until it has, then show where the participant is.
  let waiting = null;
  function awaitSaved(state) {
    if (waiting !== null || !state) return;
    waiting = setInterval(async () => {
      try {
        const now = await call("state", undefined, { participant });
        if (now.index !== state.index) { clearInterval(waiting); waiting = null; render(now); }
      } catch (e) { /* the station is away for a moment: ask again */ }
    }, 2000);
  }

  async function refresh() {
    try { render(await call("state", undefined, { participant })); } catch (e) { showError(e.message); }
  }

  // ---- the video ---------------------------------------------------------------------------------
  function startVideo(index) {
    const T = window.telecam;
    $("start").hidden = true;
    if (video === index && T.connected) { $("view").focus(); return; }
    if (video !== null) T.disconnect();
    video = S.video = index;
    T.enabled = true;
    T.connect();
    $("view").focus();
  }

  function stopVideo() {
    const T = window.telecam;
    if (video !== null && T) T.disconnect();
    video = S.video = null;
    if (T) T.enabled = false;
    const c = $("connection");
    c.textContent = "no video"; c.className = "pill off";
  }

  function takenOver() {
    stopVideo();
    $("video").hidden = true;
    fill($("page"), el("h2", { text: "Open in another window" }), el("p", { text: `Participant `
      + `${participant}'s study went on in another tab or window, so this one stopped. Close it, or continue `
      + "here (the other one then stops)." }), button("Continue here", () => refresh()));
    $("page").dataset.kind = "taken-over";
  }

  // ---- pages ---------------------------------------------------------------------------------------
  // Children of a node are given as a list in which null, undefined and false stand for "nothing here"
  // (an optional note): present() is the one place that drops them (el() and fill() both use it), so no
  // page prints a literal "null".
  function present(children) { return children.filter((c) => c !== null && c !== undefined && c !== false); }

  function fill(node, ...children) { node.replaceChildren(...present(children)); return node; }

  function el(tag, attrs, ...children) {
    const node = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === "text") node.textContent = v;
      else if (v !== null && v !== undefined && v !== false) node.setAttribute(k, v === true ? "" : v);
    }
    node.append(...present(children));
    return node;
  }

  function showError(text) {
    S.errors.push(text);
    const box = $("error");
    if (box) { box.textContent = text; box.hidden = false; }
  }

  function button(label, onClick, id) {
    const b = el("button", { type: "button", id: id || "next", text: label });
    b.addEventListener("click", () => onClick(b));
    return b;
  }

  function keysTable(rows) {
    return el("table", { class: "keys" }, el("tbody", {}, ...rows.map(([what, keys]) =>
      el("tr", {}, el("td", { text: what }), el("td", {}, el("kbd", { text: keys }))))));
  }

  function render(state, measures) {
    S.state = state;
    S.renders += 1;
    const step = state.step;
    const page = $("page");
    $("who").textContent = `participant ${state.participant} · ${state.design}`;
    $("progress").textContent = state.finished ? "finished" : stepText(state.index, state.total);
    const where = step.condition ? el("p", { class: "where", text: `Camera mode ${step.condition_number} of `
      + `${state.order.length}: ${step.name}` }) : null;
    const body = (PAGES[step.kind] || (() => []))(state, step, measures);
    fill(page, where, ...body, el("p", { id: "error", class: "bad", hidden: true }));
    page.dataset.kind = step.kind;
    page.dataset.index = String(state.index);
    const videoStep = step.kind === "tutorial" || step.kind === "trial";
    $("video").hidden = !videoStep;
    if (!videoStep) stopVideo();
    if (step.kind === "tutorial") startVideo(state.index);
    if (step.kind === "trial") {
      stopVideo();
      const last = measures ? `Trial done: ${measures.success ? "success" : "failure"}. ` : "";
      $("start-text").textContent = `${last}Next: trial ${step.trial} of ${step.trials_in_condition}. `
        + "Press Start when you are ready.";
      $("start").hidden = false;
    }
  }

  const PAGES = {
    intro: (state) => [el("h2", { text: "Welcome" }), el("p", { text: intro(state) }),
      el("p", { text: "The experimenter will explain each part. Press Next to begin." }),
      button("Next", (b) => submit({}, b))],
    tutorial: (state, step) => [el("h2", { text: `Practice: ${step.name}` }),
      el("p", { text: state.page.task_text }), keysTable(state.page.keys), state.page.note ? el("p", { class: "note",
        text: state.page.note }) : null,
      el("p", { text: `Practise for about ${step.minutes || 5} minutes, as long as you need. Nothing is measured.` }),
      button("I am ready", (b) => submit({}, b))],
    trial: (state, step) => [el("h2", { text: `Trial ${step.trial} of ${step.trials_in_condition}` }),
      el("p", { text: state.page.task_text }), keysTable(state.page.keys), state.page.note ? el("p", { class: "note",
        text: state.page.note }) : null,
      el("p", { class: "note", text: "The trial ends with the final action (placing, or a missed grasp)." })],
    questionnaire: (state, step) => questionnaire(state.page.questionnaire),
    break: (state, step) => [el("h2", { text: "Break" }),
      el("p", { text: `You finished ${step.name}. Take a rest; press Next when you want to go on.` }),
      button("Next", (b) => submit({}, b))],
    demographics: (state, step) => demographics(state.page.fields),
    ranking: (state, step) => ranking(state.page.choices),
    done: () => [el("h2", { text: "Thank you!" }), el("p", { text: "The study is complete. Everything is saved." })],
  };

  function questionnaire(q) {
    const form = el("form", { id: "form", class: "likert" });
    for (const item of q.items) {
      const row = el("fieldset", { "data-item": item.key }, el("legend", { text: item.text }));
      const scale = el("div", { class: "scale" }, el("span", { class: "anchor", text: item.low }));
      for (let v = q.min; v <= q.max; v += 1) {
        scale.append(el("label", {}, el("input", { type: "radio", name: item.key, value: String(v) }),
          el("span", { text: String(v) })));
      }
      scale.append(el("span", { class: "anchor", text: item.high }));
      row.append(scale);
      form.append(row);
    }
    const next = button("Next", () => {
      const answers = {};
      for (const item of q.items) answers[item.key] = Number(form.elements[item.key].value);
      submit({ answers }, next);
    });
    const complete = () => q.items.every((item) => form.elements[item.key].value !== "");
    next.disabled = true;
    form.addEventListener("change", () => { next.disabled = !complete(); });
    return [el("h2", { text: q.title }), el("p", { class: "scale-note", text: q.instructions }),
      el("p", { text: "Please answer every statement." }), form, next];
  }

  function demographics(fields) {
    const form = el("form", { id: "form", class: "survey" });
    for (const f of fields) {
      let input;
      if (f.kind === "choice") {
        input = el("select", { name: f.key }, el("option", { value: "", text: "–" }),
          ...f.choices.map((c) => el("option", { value: c, text: c })));
      } else {
        input = el("input", { name: f.key, type: f.kind === "int" ? "number" : "text", min: f.lo, max: f.hi,
          maxlength: f.max_length });
      }
      form.append(el("label", {}, el("span", { text: f.text + (f.required ? " *" : "") }), input));
    }
    const next = button("Next", () => {
      const answers = {};
      for (const f of fields) {
        const v = form.elements[f.key].value.trim();
        answers[f.key] = v === "" ? null : f.kind === "int" && /^-?\d+$/.test(v) ? Number(v) : v;
      }
      submit({ answers }, next);
    });
    return [el("h2", { text: "About you" }), el("p", { text: "* required; the rest is optional." }), form, next];
  }

  function ranking(choices) {
    const form = el("form", { id: "form", class: "survey" });
    choices.forEach((_, i) => form.append(el("label", {}, el("span", { text: `${i + 1}${i === 0 ? " (best)" : ""}` }),
      el("select", { name: `rank${i + 1}` }, el("option", { value: "", text: "–" }),
        ...choices.map((c) => el("option", { value: c.key, text: c.name }))))));
    const next = button("Next", () => {
      const order = choices.map((_, i) => form.elements[`rank${i + 1}`].value);
      if (order.includes("") || new Set(order).size !== order.length) {
        showError("Give each camera mode one place: every place once.");
        return;
      }
      submit({ ranking: order }, next);
    });
    return [el("h2", { text: "Which camera mode did you prefer?" }), el("p", { text: "Rank them, best first." }),
      form, next];
  }

  function askForParticipant() {
    const input = el("input", { id: "participant", name: "participant", placeholder: "e.g. P07", autofocus: true });
    const go = button("Start", () => {
      const q = new URLSearchParams({ participant: input.value.trim() });
      if (token) q.set("token", token);
      location.search = q.toString();
    }, "go");
    const list = el("div", { id: "participants" });
    fill($("page"), el("h2", { text: "New participant" }), el("p", { text: "The experimenter enters the "
      + "participant's ID (letters and a number, e.g. P07). An ID that began before resumes where it stopped." }),
      el("label", {}, el("span", { text: "Participant ID " }), input), go, list);
    call("participants").then((reply) => showParticipants(list, reply), (e) => showError(e.message));
  }

  function showParticipants(box, reply) {
    // The experimenter's overview: who began, in which order, how far they got; a link continues.
    S.participants = reply.participants;
    if (!reply.participants.length) { fill(box, el("p", { text: "No participant yet." })); return; }
    const link = (id) => {
      const q = new URLSearchParams({ participant: id });
      if (token) q.set("token", token);
      return el("a", { href: `/study?${q}`, text: id });
    };
    const rows = reply.participants.map((p) => el("tr", { "data-participant": p.participant },
      el("td", {}, link(p.participant)), el("td", { text: p.order.map((c) => reply.names[c] || c).join(" > ") }),
      el("td", { text: p.finished ? "finished" : `${stepText(p.progress, p.steps)}: ${p.next_kind}` })));
    fill(box, el("h2", { text: `Participants of ${reply.design}` }), el("table", { class: "keys" },
      el("thead", {}, el("tr", {}, ...["ID", "order", "where"].map((h) => el("th", { text: h })))),
      el("tbody", {}, ...rows)));
  }

  async function main() {
    $("start-button").addEventListener("click", () => startVideo(S.state.index));
    if (window.telecam) window.telecam.enabled = false;
    if (!participant) { askForParticipant(); return; }
    try {
      render(await call("begin", { participant }));
    } catch (e) {
      fill($("page"), el("h2", { text: "Cannot start" }), el("p", { id: "error", class: "bad",
        text: e.message }));
      S.errors.push(e.message);
    }
  }

  window.addEventListener("load", main);
})();
