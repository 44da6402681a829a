// telecam station: the live panel of the model's mind (plain JS, no build step).
// Each `scores` message (station/outbound.py: ScoreMap, sent after a view request's prediction and
// again when N flies to another alternative) is drawn, the newest request's only: every
// feasible candidate's score as a heat map on the sphere about the target seen from above (the
// server placed the points with explain's equal-area projection), the current view (white circle),
// the chosen view (red star: where the camera flies) and the alternatives (numbered diamonds).
// app.js hands it the messages: window.telecamPanel.update(m). Tests read window.telecamPanel.
(function () {
  "use strict";
  const P = window.telecamPanel = { draws: 0, last: null, update };
  const SIZE = 300;            // canvas pixels (square)
  let canvas = null, note = null;

  function mount() {
    const aside = document.querySelector("aside");
    if (!aside) return false;
    const card = document.createElement("section");
    card.className = "card";
    card.id = "panel";
    card.innerHTML = '<h2>The model\'s mind <small>(every candidate\'s score at the last request)</small></h2>' +
      `<canvas id="panel-map" width="${SIZE}" height="${SIZE}" aria-label="scores of every candidate view"></canvas>` +
      '<p class="note" id="panel-note">no request yet</p>';
    const first = aside.querySelector("section");
    aside.insertBefore(card, first ? first.nextSibling : null);
    canvas = card.querySelector("canvas");
    note = card.querySelector("#panel-note");
    return true;
  }

  function colour(palette, s) {  // explain's score colours: linear between 0, 0.5 and 1
    const v = Math.max(0, Math.min(1, s));
    const [a, b, t] = v < 0.5 ? [palette[0], palette[1], 2 * v] : [palette[1], palette[2], 2 * v - 1];
    return `rgb(${a.map((c, i) => Math.round(c + (b[i] - c) * t)).join(",")})`;
  }

  function update(map) {
    if ((P.last && map.request < P.last.request) || (!canvas && !mount())) return;
    P.last = map;
    const ctx = canvas.getContext("2d");
    const xs = [...map.x, map.current[0], ...map.views.map((v) => v[0])];
    const ys = [...map.y, map.current[1], ...map.views.map((v) => v[1])];
    const lo = Math.min(...xs, ...ys) - 0.15, hi = Math.max(...xs, ...ys) + 0.15;
    const scale = SIZE / (hi - lo);
    const px = (x) => (x - lo) * scale, py = (y) => SIZE - (y - lo) * scale;  // +y up
    ctx.fillStyle = "#101216";
    ctx.fillRect(0, 0, SIZE, SIZE);
    const top = Math.max(0.05, ...map.score);  // the colours span this request's scores, as explain's figure
    const dot = Math.max(2, 0.045 * scale);
    for (let i = 0; i < map.x.length; i++) {
      ctx.fillStyle = colour(map.palette, map.score[i] / top);
      ctx.fillRect(px(map.x[i]) - dot / 2, py(map.y[i]) - dot / 2, dot, dot);
    }
    ctx.strokeStyle = "rgba(255,255,255,.25)";
    ctx.fillStyle = "rgba(255,255,255,.55)";
    ctx.font = "10px system-ui";
    for (const [deg, r] of map.rings) {
      ctx.beginPath();
      ctx.arc(px(0), py(0), r * scale, 0, 2 * Math.PI);
      ctx.stroke();
      ctx.fillText(`θ ${deg}°`, px(0) + r * scale * 0.71 + 2, py(0) - r * scale * 0.71);
    }
    map.views.forEach(([x, y], k) => {
      if (k === map.index) return;
      marker(ctx, px(x), py(y), "diamond", "orange");
      ctx.fillStyle = "#fff";
      ctx.fillText(String(k + 1), px(x) + 6, py(y) - 5);
    });
    marker(ctx, px(map.current[0]), py(map.current[1]), "circle", "#fff");
    const chosen = map.views[map.index];
    if (chosen) marker(ctx, px(chosen[0]), py(chosen[1]), "star", "red");
    const best = map.score.length ? Math.max(...map.score) : 0;
    note.textContent = `${map.x.length} candidates · best ${best.toFixed(2)} · view ${map.index + 1} of ` +
      `${map.views.length} · ○ current ★ chosen ◆ alternatives · ${map.ms.toFixed(1)} ms`;
    P.draws += 1;
  }

  function marker(ctx, x, y, shape, fill) {
    ctx.beginPath();
    if (shape === "circle") ctx.arc(x, y, 6, 0, 2 * Math.PI);
    if (shape === "diamond") { ctx.moveTo(x, y - 6); ctx.lineTo(x + 6, y); ctx.lineTo(x, y + 6); ctx.lineTo(x - 6, y); }
    if (shape === "star") {
      for (let i = 0; i < 10; i++) {
        const r = i % 2 ? 4 : 10, a = -Math.PI / 2 + i * Math.PI / 5;
        ctx.lineTo(x + r * Math.cos(a), y + r * Math.sin(a));
      }
    }
    ctx.closePath();
    ctx.fillStyle = fill;
    ctx.fill();
    ctx.strokeStyle = "#000";
    ctx.stroke();
  }
})();
