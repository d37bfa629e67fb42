// The report's animation, plot cursors and readouts. Every marker's element
// carries its true position (data-x, data-y, data-z, as simulated); the picture
// is its projection on the screen.
"use strict";
(function () {
  const data = JSON.parse(document.getElementById("data").textContent);
  const drawing = data.drawing;
  const frames = data.frames;
  const rows = data.rows;
  const nm = drawing.markers.length;
  const stage = document.getElementById("stage");
  const slider = document.getElementById("time");
  const clock = document.getElementById("clock");
  const play = document.getElementById("play");
  const speed = document.getElementById("speed");
  const SVG = "http://www.w3.org/2000/svg";
  const W = 640, H = 420, PAD = 30;

  // the view: planar models in their plane; spatial ones turned by dragging
  let azimuth = 0.6, elevation = 0.35;
  function project(p) {
    if (drawing.planar) return [p[0], p[1]];
    const ca = Math.cos(azimuth), sa = Math.sin(azimuth);
    const ce = Math.cos(elevation), se = Math.sin(elevation);
    const x = ca * p[0] - sa * p[1];
    const y = sa * p[0] + ca * p[1];
    return [x, ce * p[2] - se * y];
  }
  function marker(f, i) {
    const k = 3 * i;
    return [frames[f][k], frames[f][k + 1], frames[f][k + 2]];
  }
  // one scale for the whole run, so the picture does not breathe
  let scale = 1, cx0 = 0, cy0 = 0;
  function fit() {
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    for (let f = 0; f < frames.length; f++) {
      for (let i = 0; i < nm; i++) {
        const q = project(marker(f, i));
        if (!isFinite(q[0]) || !isFinite(q[1])) continue;
        x0 = Math.min(x0, q[0]); x1 = Math.max(x1, q[0]);
        y0 = Math.min(y0, q[1]); y1 = Math.max(y1, q[1]);
      }
    }
    for (const s of drawing.shapes) {
      if (s.kind === "wheel") { x0 -= s.radius; x1 += s.radius; y0 -= s.radius; y1 += s.radius; }
    }
    if (!isFinite(x0)) { x0 = -1; x1 = 1; y0 = -1; y1 = 1; }
    let span = Math.max(x1 - x0, y1 - y0, 1e-9);
    reach = 0.25 * span;
    if (!drawing.planar) {
      // room for the axes at the origin
      for (let k = 0; k < 4; k++) {
        const tip = [0, 0, 0];
        if (k < 3) tip[k] = reach;
        const q = project(tip);
        x0 = Math.min(x0, q[0]); x1 = Math.max(x1, q[0]);
        y0 = Math.min(y0, q[1]); y1 = Math.max(y1, q[1]);
      }
      span = Math.max(x1 - x0, y1 - y0, 1e-9);
    }
    scale = Math.min((W - 2 * PAD) / Math.max(x1 - x0, span * 0.2), (H - 2 * PAD) / Math.max(y1 - y0, span * 0.2));
    cx0 = (x0 + x1) / 2; cy0 = (y0 + y1) / 2;
  }
  function screen(p) {
    const q = project(p);
    return [W / 2 + (q[0] - cx0) * scale, H / 2 - (q[1] - cy0) * scale];
  }
  function el(tag, cls) {
    const e = document.createElementNS(SVG, tag);
    if (cls) e.setAttribute("class", cls);
    stage.appendChild(e);
    return e;
  }
  // in space, the ground's axes at the origin show how the view is turned
  const triad = drawing.planar ? [] : ["x", "y", "z"].map(function (name) {
    const line = el("line", "axis3d");
    line.setAttribute("stroke", "#999");
    const label = el("text", "axis3d");
    label.setAttribute("fill", "#777");
    label.setAttribute("font-size", "12");
    label.textContent = name;
    return [line, label];
  });
  let reach = 1;
  function drawTriad() {
    const o = screen([0, 0, 0]);
    triad.forEach(function (pair, k) {
      const tip = [0, 0, 0];
      tip[k] = reach;
      const s = screen(tip);
      pair[0].setAttribute("x1", o[0]); pair[0].setAttribute("y1", o[1]);
      pair[0].setAttribute("x2", s[0]); pair[0].setAttribute("y2", s[1]);
      pair[1].setAttribute("x", s[0] + 3); pair[1].setAttribute("y", s[1] - 3);
    });
  }
  // shapes first, markers on top
  const shapeEls = drawing.shapes.map(function (s) {
    const tag = { link: "line", surface: "line", spring: "polyline", damper: "path", pin: "circle", slider: "rect", ground: "path", wheel: "g" }[s.kind];
    const e = el(tag, s.kind);
    if (s.kind === "wheel") {
      e.appendChild(document.createElementNS(SVG, "circle"));
      e.appendChild(document.createElementNS(SVG, "line"));
    }
    return e;
  });
  const markerEls = drawing.markers.map(function (m, i) {
    const e = el("circle", m.kind);
    e.setAttribute("data-marker", String(i));
    e.setAttribute("data-name", m.name);
    e.setAttribute("data-kind", m.kind);
    e.setAttribute("r", m.kind === "particle" ? 8 : m.kind === "body" ? 4 : 2.5);
    if (m.kind === "anchor" || m.kind === "joint") e.setAttribute("r", 0);
    const title = document.createElementNS(SVG, "title");
    title.textContent = m.name;
    e.appendChild(title);
    return e;
  });
  function coil(a, b) {
    const dx = b[0] - a[0], dy = b[1] - a[1];
    const len = Math.hypot(dx, dy) || 1;
    const nx = -dy / len, ny = dx / len;
    const pts = [a];
    const turns = 12;
    for (let k = 1; k < 2 * turns; k++) {
      const s = 0.1 + 0.8 * k / (2 * turns);
      const side = (k % 2 ? 1 : -1) * 7;
      pts.push([a[0] + s * dx + side * nx, a[1] + s * dy + side * ny]);
    }
    pts.push(b);
    return pts.map(function (p) { return p[0].toFixed(2) + "," + p[1].toFixed(2); }).join(" ");
  }
  function dashpot(a, b) {
    const dx = b[0] - a[0], dy = b[1] - a[1];
    const len = Math.hypot(dx, dy) || 1;
    const ux = dx / len, uy = dy / len, nx = -uy, ny = ux;
    const m = [a[0] + 0.45 * dx, a[1] + 0.45 * dy];
    const c = [a[0] + 0.55 * dx, a[1] + 0.55 * dy];
    const w = 8;
    const P = function (p) { return p[0].toFixed(2) + " " + p[1].toFixed(2); };
    return "M" + P(a) + "L" + P(m) +
      "M" + P([m[0] + w * nx, m[1] + w * ny]) + "L" + P([m[0] - w * nx, m[1] - w * ny]) +
      "M" + P([c[0] + 1.4 * w * nx - 12 * ux, c[1] + 1.4 * w * ny - 12 * uy]) + "L" + P([c[0] + 1.4 * w * nx, c[1] + 1.4 * w * ny]) +
      "L" + P([c[0] - 1.4 * w * nx, c[1] - 1.4 * w * ny]) + "L" + P([c[0] - 1.4 * w * nx - 12 * ux, c[1] - 1.4 * w * ny - 12 * uy]) +
      "M" + P(c) + "L" + P(b);
  }
  let current = 0;
  function show(f) {
    if (!frames.length) return;
    f = Math.max(0, Math.min(frames.length - 1, f | 0));
    current = f;
    const at = [];
    for (let i = 0; i < nm; i++) {
      const p = marker(f, i);
      const s = screen(p);
      at.push(s);
      const e = markerEls[i];
      e.setAttribute("data-x", String(p[0]));
      e.setAttribute("data-y", String(p[1]));
      e.setAttribute("data-z", String(p[2]));
      e.setAttribute("cx", s[0].toFixed(3));
      e.setAttribute("cy", s[1].toFixed(3));
    }
    drawing.shapes.forEach(function (s, k) {
      const e = shapeEls[k], a = at[s.a];
      switch (s.kind) {
        case "link":
        case "surface": {
          const b = at[s.b];
          e.setAttribute("x1", a[0]); e.setAttribute("y1", a[1]);
          e.setAttribute("x2", b[0]); e.setAttribute("y2", b[1]);
          break;
        }
        case "spring": e.setAttribute("points", coil(a, at[s.b])); break;
        case "damper": e.setAttribute("d", dashpot(a, at[s.b])); break;
        case "pin": e.setAttribute("cx", a[0]); e.setAttribute("cy", a[1]); e.setAttribute("r", 4); break;
        case "slider":
          e.setAttribute("x", a[0] - 9); e.setAttribute("y", a[1] - 6);
          e.setAttribute("width", 18); e.setAttribute("height", 12); break;
        case "ground": {
          let d = "M" + (a[0] - 14) + " " + (a[1] + 6) + "H" + (a[0] + 14);
          for (let h = -12; h <= 12; h += 6) d += "M" + (a[0] + h) + " " + (a[1] + 6) + "l-5 7";
          e.setAttribute("d", d);
          break;
        }
        case "wheel": {
          const r = s.radius * scale;
          const circle = e.childNodes[0], spoke = e.childNodes[1];
          circle.setAttribute("cx", a[0]); circle.setAttribute("cy", a[1]); circle.setAttribute("r", r);
          spoke.setAttribute("x1", a[0]); spoke.setAttribute("y1", a[1]);
          spoke.setAttribute("x2", a[0]); spoke.setAttribute("y2", a[1] - r);
          break;
        }
      }
    });
    if (triad.length) drawTriad();
    const t = rows[f][0];
    clock.textContent = "t = " + t.toFixed(3) + " s";
    slider.value = String(f);
    cursors(f);
  }
  // plots: a cursor at the animation's time; values under the pointer
  const plots = Array.prototype.slice.call(document.querySelectorAll("svg.plot"));
  const columnIndex = {};
  data.columns.forEach(function (c, i) { columnIndex[c] = i; });
  function xOf(svg, t) {
    const t0 = +svg.dataset.t0, t1 = +svg.dataset.t1;
    return +svg.dataset.left + (t - t0) / (t1 - t0) * +svg.dataset.width;
  }
  function cursors(f) {
    const t = rows[f][0];
    plots.forEach(function (svg) {
      const c = svg.querySelector(".cursor");
      const x = xOf(svg, t).toFixed(2);
      c.setAttribute("x1", x); c.setAttribute("x2", x);
    });
  }
  function nearest(t) {
    let lo = 0, hi = rows.length - 1;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (rows[mid][0] < t) lo = mid; else hi = mid;
    }
    return Math.abs(rows[lo][0] - t) <= Math.abs(rows[hi][0] - t) ? lo : hi;
  }
  plots.forEach(function (svg) {
    const readout = svg.parentNode.querySelector(".readout");
    // a legend name may carry its unit: `X (m)` is the column `X`
    const names = svg.dataset.columns.split(",").map(function (n) { return n.replace(/ \(.*\)$/, ""); });
    svg.addEventListener("mousemove", function (ev) {
      const box = svg.getBoundingClientRect();
      const x = (ev.clientX - box.left) / box.width * svg.viewBox.baseVal.width;
      const t0 = +svg.dataset.t0, t1 = +svg.dataset.t1;
      const t = t0 + (x - +svg.dataset.left) / +svg.dataset.width * (t1 - t0);
      const f = nearest(t);
      const parts = ["t = " + rows[f][0].toPrecision(6)];
      names.forEach(function (n) {
        if (n in columnIndex) parts.push(n + " = " + rows[f][columnIndex[n]].toPrecision(6));
      });
      readout.textContent = parts.join("   ");
    });
    svg.addEventListener("click", function (ev) {
      const box = svg.getBoundingClientRect();
      const x = (ev.clientX - box.left) / box.width * svg.viewBox.baseVal.width;
      const t0 = +svg.dataset.t0, t1 = +svg.dataset.t1;
      show(nearest(t0 + (x - +svg.dataset.left) / +svg.dataset.width * (t1 - t0)));
    });
  });
  // controls
  let playing = false, last = 0, clockTime = 0;
  function tick(now) {
    if (!playing) return;
    const dt = (now - last) / 1000;
    last = now;
    clockTime += dt * +speed.value;
    let f = current;
    while (f + 1 < rows.length && rows[f + 1][0] <= clockTime) f++;
    show(f);
    if (f + 1 >= rows.length) { playing = false; play.textContent = "Play"; return; }
    requestAnimationFrame(tick);
  }
  play.addEventListener("click", function () {
    playing = !playing;
    play.textContent = playing ? "Pause" : "Play";
    if (playing) {
      if (current + 1 >= rows.length) show(0);
      clockTime = rows[current][0];
      last = performance.now();
      requestAnimationFrame(tick);
    }
  });
  slider.addEventListener("input", function () { show(+slider.value); });
  if (!drawing.planar) {
    let dragging = null;
    stage.addEventListener("pointerdown", function (ev) { dragging = [ev.clientX, ev.clientY, azimuth, elevation]; stage.setPointerCapture(ev.pointerId); });
    stage.addEventListener("pointermove", function (ev) {
      if (!dragging) return;
      azimuth = dragging[2] + (ev.clientX - dragging[0]) * 0.01;
      elevation = Math.max(-1.5, Math.min(1.5, dragging[3] + (ev.clientY - dragging[1]) * 0.01));
      fit();
      show(current);
    });
    stage.addEventListener("pointerup", function () { dragging = null; });
  }
  fit();
  show(0);
})();
