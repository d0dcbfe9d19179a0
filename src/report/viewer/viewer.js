"use strict";
// centrode's mechanism viewer: draws the embedded sweep (see src/report/view.rs) as SVG.
// World coordinates are the problem's; the view maps them to the screen with y up.
(function () {
  const V = JSON.parse(document.getElementById("view-data").textContent);
  const NS = "http://www.w3.org/2000/svg";
  const svg = document.getElementById("svg");
  const groups = {};
  for (const id of ["paths", "centrodes", "targets", "links", "joints", "labels"]) {
    groups[id] = document.getElementById(id);
  }
  const n = V.phi_deg.length;
  const unit = V.units ? " " + V.units : "";
  let frame = 0;
  let playing = false;
  let position = 0; // fractional frame while playing
  let last = null;
  const view = { cx: 0, cy: 0, scale: 1 };

  // ---- geometry ----
  const px = (x, p) => [x[2 * p], x[2 * p + 1]];
  const cmul = (a, b) => [a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0]];
  const cdiv = (a, b) => {
    const d = b[0] * b[0] + b[1] * b[1];
    return [(a[0] * b[0] + a[1] * b[1]) / d, (a[1] * b[0] - a[0] * b[1]) / d];
  };
  // A point given in body b's initial frame, carried to the ground at frame k.
  function carry(b, k, p) {
    const body = V.bodies[b];
    if (body.ground) return p;
    const [f0, f1] = body.base;
    const x = V.x[k];
    const a0 = px(V.x0, f0), a1 = px(V.x0, f1), c0 = px(x, f0), c1 = px(x, f1);
    const r = cdiv([c1[0] - c0[0], c1[1] - c0[1]], [a1[0] - a0[0], a1[1] - a0[1]]);
    const q = cmul(r, [p[0] - a0[0], p[1] - a0[1]]);
    return [c0[0] + q[0], c0[1] + q[1]];
  }
  function screen(p) {
    const w = svg.clientWidth || 800, h = svg.clientHeight || 600;
    return [(p[0] - view.cx) * view.scale + w / 2, -(p[1] - view.cy) * view.scale + h / 2];
  }
  function world(s) {
    const w = svg.clientWidth || 800, h = svg.clientHeight || 600;
    return [(s[0] - w / 2) / view.scale + view.cx, -(s[1] - h / 2) / view.scale + view.cy];
  }

  // The extent of the mechanism over the sweep and of the targets (centres are left out: a
  // far centre would shrink the mechanism to a speck; they are clipped instead).
  const box = { x0: Infinity, y0: Infinity, x1: -Infinity, y1: -Infinity };
  const grow = (p) => {
    if (!isFinite(p[0]) || !isFinite(p[1])) return;
    box.x0 = Math.min(box.x0, p[0]); box.x1 = Math.max(box.x1, p[0]);
    box.y0 = Math.min(box.y0, p[1]); box.y1 = Math.max(box.y1, p[1]);
  };
  for (const x of V.x) for (let p = 0; p < V.points.length; p++) grow(px(x, p));
  for (const t of V.targets) for (const p of t.points) grow(p);
  if (!isFinite(box.x0)) { box.x0 = -1; box.y0 = -1; box.x1 = 1; box.y1 = 1; }
  const size = Math.max(box.x1 - box.x0, box.y1 - box.y0, 1e-9);
  const mid = [(box.x0 + box.x1) / 2, (box.y0 + box.y1) / 2];
  // Centres farther than this from the middle are not drawn (and flagged in the readout).
  const far = 3 * size;
  const near = (p) => p && Math.hypot(p[0] - mid[0], p[1] - mid[1]) <= far;

  function fit() {
    const w = svg.clientWidth || 800, h = svg.clientHeight || 600;
    view.cx = mid[0]; view.cy = mid[1];
    view.scale = 0.85 * Math.min(w / Math.max(box.x1 - box.x0, size * 0.05), h / Math.max(box.y1 - box.y0, size * 0.05));
    drawStatic(); drawFrame();
  }

  // ---- SVG helpers ----
  function el(tag, attrs, parent) {
    const e = document.createElementNS(NS, tag);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }
  const fmtPts = (pts) => pts.map((p) => { const s = screen(p); return s[0].toFixed(2) + "," + s[1].toFixed(2); }).join(" ");
  // Polylines broken where a point is missing or far.
  function runs(points) {
    const out = []; let cur = [];
    for (const p of points) {
      if (near(p)) cur.push(p); else { if (cur.length > 1) out.push(cur); cur = []; }
    }
    if (cur.length > 1) out.push(cur);
    return out;
  }
  function polylines(group, cls, points, colour) {
    for (const r of runs(points)) {
      const e = el("polyline", { class: cls, points: fmtPts(r) }, group);
      if (colour) e.style.stroke = colour;
    }
  }
  // One hue per centre: its fixed centrode solid, its moving centrode dashed.
  const PALETTE = ["#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22"];
  const hue = (i) => PALETTE[i % PALETTE.length];
  const clear = (g) => { while (g.firstChild) g.removeChild(g.firstChild); };

  // ---- what is drawn ----
  const joints = new Set();
  V.points.forEach((_, p) => {
    const holders = V.bodies.filter((b) => b.points.includes(p)).length;
    if (holders > 1) joints.add(p);
  });
  const moving = V.points.map((pt, p) => p).filter((p) => !V.points[p].fixed);
  // Fixed points a moving body turns about (or that slide): pivots; the others are points of
  // the ground (a guide's ends).
  const pivots = new Set();
  V.points.forEach((pt, p) => {
    if (V.bodies.some((b) => !b.ground && b.points.includes(p)) || V.slides.some((s) => s.point === p) || (V.actuator && V.actuator.includes(p))) pivots.add(p);
  });
  // The actuator's cylinder length: 60 % of its shortest assembled length (drawFrame).
  const cylinder = V.actuator
    ? Math.min(...V.x.filter((x, k) => V.assembled[k]).map((x) => Math.hypot(x[2 * V.actuator[1]] - x[2 * V.actuator[0]], x[2 * V.actuator[1] + 1] - x[2 * V.actuator[0] + 1])))
    : 0;
  // Points that are no joint trace coupler curves; joints trace arcs.
  const curves = moving.filter((p) => !joints.has(p));

  function drawStatic() {
    clear(groups.paths);
    for (const p of moving) {
      // Assembled frames only: a closest configuration is no motion.
      polylines(groups.paths, curves.includes(p) ? "curve" : "path", V.x.map((x, k) => (V.assembled[k] ? px(x, p) : null)));
    }
  }

  function ground(p, g) {
    const s = screen(p), r = 7;
    el("path", { class: "pivot", d: `M${s[0]},${s[1]} l${-r},${1.6 * r} h${2 * r} z` }, g);
    for (let i = -1; i <= 1; i++) {
      el("line", { class: "hatch", x1: s[0] + i * r - 3, y1: s[1] + 1.6 * r + 5, x2: s[0] + i * r + 3, y2: s[1] + 1.6 * r }, g);
    }
  }

  function drawFrame() {
    const x = V.x[frame];
    const ok = V.assembled[frame];
    for (const g of ["centrodes", "targets", "links", "joints", "labels"]) clear(groups[g]);
    groups.links.setAttribute("class", ok ? "" : "closest");
    groups.joints.setAttribute("class", ok ? "" : "closest");
    // Guides under the bodies: a slot along the line of the guide points, over them and the
    // sliding point with a margin.
    V.slides.forEach((sl) => {
      const a = px(x, sl.on[0]), b = px(x, sl.on[1]), p = px(x, sl.point);
      const d = [b[0] - a[0], b[1] - a[1]], n2 = d[0] * d[0] + d[1] * d[1];
      const t = ((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / n2;
      const pad = 0.04 * size / Math.sqrt(n2);
      const ends = [Math.min(0, t) - pad, Math.max(1, t) + pad].map((s) => [a[0] + s * d[0], a[1] + s * d[1]]);
      el("polyline", { class: "slot", points: fmtPts(ends) }, groups.links);
      el("polyline", { class: "slot-inner", points: fmtPts(ends) }, groups.links);
    });
    // A linear actuator: its rod from the moving end into a cylinder mounted at the other,
    // the cylinder as long as 60 % of the actuator's shortest assembled length.
    if (V.actuator) {
      const [f, r] = V.actuator;
      const a = px(x, f), b = px(x, r);
      const d = [b[0] - a[0], b[1] - a[1]], len = Math.hypot(d[0], d[1]);
      if (len > 0) {
        const c = 0.6 * cylinder / len;
        el("polyline", { class: "rod", points: fmtPts([a, b]), "data-actuator": "rod" }, groups.links);
        el("polyline", { class: "cylinder", points: fmtPts([a, [a[0] + c * d[0], a[1] + c * d[1]]]), "data-actuator": "cylinder" }, groups.links);
      }
    }
    // Bodies: a bar for two points, a plate for more; the ground as pivot symbols only.
    V.bodies.forEach((b) => {
      if (b.ground) return;
      const pts = b.points.map((p) => px(x, p));
      const outline = pts.length === 2 ? pts : hull(pts);
      // Points on one line have a two-point hull: a bar.
      if (outline.length === 2) el("polyline", { class: "link", points: fmtPts(outline), "data-body": b.name }, groups.links);
      else el("polygon", { class: "plate", points: fmtPts(outline), "data-body": b.name }, groups.links);
    });
    // Centrodes: the fixed one traced up to this input, the moving one carried by its body.
    V.centres.forEach((c, i) => {
      if (!ok) return;
      const upto = [];
      for (let k = 0; k <= frame; k++) upto.push(c.fixed[k] ? carry(c.relative_to, frame, c.fixed[k]) : null);
      polylines(groups.centrodes, "fixed-centrode", upto, hue(i));
      polylines(groups.centrodes, "moving-centrode", c.moving.map((m) => (m ? carry(c.body, frame, m) : null)), hue(i));
      const here = c.fixed[frame] && carry(c.relative_to, frame, c.fixed[frame]);
      if (near(here)) {
        const s = screen(here);
        const e = el("circle", { class: "centre", cx: s[0], cy: s[1], r: 5, "data-centre": c.name }, groups.centrodes);
        e.style.fill = hue(i);
      }
    });
    // Targets with lines to the achieved points.
    V.targets.forEach((t) => {
      t.points.forEach((p, i) => {
        const tp = t.frame === null ? p : carry(t.frame, frame, p);
        const s = screen(tp);
        const a = t.achieved[i];
        if (a) {
          const ap = t.frame === null ? a : carry(t.frame, frame, a);
          const sa = screen(ap);
          el("line", { class: "miss", x1: s[0], y1: s[1], x2: sa[0], y2: sa[1] }, groups.targets);
          el("circle", { class: "achieved", cx: sa[0], cy: sa[1], r: 4 }, groups.targets);
        }
        el("circle", { class: "target", cx: s[0], cy: s[1], r: 3.5 }, groups.targets);
      });
    });
    // Points and labels (offset from the marker, up and right).
    V.points.forEach((pt, p) => {
      const s = screen(px(x, p));
      if (pt.fixed && !pivots.has(p)) el("circle", { class: "ground-point", cx: s[0], cy: s[1], r: 3 }, groups.joints);
      else if (pt.fixed) ground(px(x, p), groups.joints);
      else el("circle", { class: "joint", cx: s[0], cy: s[1], r: 4.5, "data-point": pt.name }, groups.joints);
      const t = el("text", { class: "label", x: s[0] + 8, y: s[1] - 8 }, groups.labels);
      t.textContent = pt.name;
    });
    document.getElementById("slider").value = frame;
    readout();
  }

  // Convex hull (monotone chain) of a plate's points, so a plate is drawn as one outline.
  function hull(pts) {
    const p = pts.slice().sort((a, b) => a[0] - b[0] || a[1] - b[1]);
    if (p.length < 3) return p;
    const cross = (o, a, b) => (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    const lower = [], upper = [];
    for (const q of p) { while (lower.length >= 2 && cross(lower[lower.length - 2], lower[lower.length - 1], q) <= 0) lower.pop(); lower.push(q); }
    for (let i = p.length - 1; i >= 0; i--) { const q = p[i]; while (upper.length >= 2 && cross(upper[upper.length - 2], upper[upper.length - 1], q) <= 0) upper.pop(); upper.push(q); }
    const h = lower.slice(0, -1).concat(upper.slice(0, -1));
    return h.length >= 2 ? h : p;
  }

  const num = (v) => (Math.abs(v) < 1e-12 ? "0" : Number(v.toPrecision(6)).toString());
  function readout() {
    const x = V.x[frame];
    const ok = V.assembled[frame];
    const unit = V.input_unit ? ` ${esc(V.input_unit)}` : "";
    let h = `<table><tr><td>input ${V.input_unit === "deg" ? "phi" : "s"}</td><td class="num">${num(V.phi_deg[frame])}${unit}</td></tr>`;
    if (V.file_input) {
      const f = V.file_input;
      h += `<tr><td>${esc(f.name)}</td><td class="num">${num(f.a * V.phi_deg[frame] + f.b)} ${esc(f.unit)}</td></tr>`;
    }
    h += `<tr><td>frame</td><td class="num">${frame + 1} of ${n}</td></tr>`;
    h += ok ? `<tr><td>assembled</td><td class="num">yes</td></tr>`
      : V.other_mode && V.other_mode[frame]
        ? `<tr><td colspan="2" class="bad">off the branch: it assembles here in another assembly mode (a dyad flipped), not followed</td></tr>`
        : `<tr><td colspan="2" class="bad">not assembled: closest configuration shown</td></tr>`;
    h += `<tr><td>residual &frac12;|&Phi;|&sup2;</td><td class="num">${V.residual[frame].toExponential(3)}</td></tr></table>`;
    h += `<h2>positions${unit ? " (" + V.units + ")" : ""}</h2><table>`;
    for (const p of moving) {
      const q = px(x, p);
      h += `<tr><td>${esc(V.points[p].name)}</td><td class="num">${num(q[0])}</td><td class="num">${num(q[1])}</td></tr>`;
    }
    h += "</table>";
    if (V.centres.length) {
      h += `<h2>instant centres${unit ? " (" + V.units + ")" : ""}</h2><table>`;
      V.centres.forEach((c) => {
        let v;
        if (!ok) v = "not assembled";
        else if (c.at_infinity[frame]) v = `at infinity, direction (${num(c.at_infinity[frame][0])}, ${num(c.at_infinity[frame][1])})`;
        else if (!c.fixed[frame]) v = "undefined";
        else {
          const g = carry(c.relative_to, frame, c.fixed[frame]);
          v = `${num(g[0])}, ${num(g[1])}` + (near(g) ? "" : " (far: not drawn)");
        }
        h += `<tr><td>${esc(c.name)}</td><td class="num">${v}</td></tr>`;
      });
      h += "</table>";
    }
    document.getElementById("readout").innerHTML = h;
  }
  const esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" }[c]));

  function legend() {
    const items = [["link", "line", "link (body)"], ["joint", "circle", "moving joint"], ["pivot", "pivot", "fixed pivot (ground)"]];
    if (V.points.some((pt, p) => pt.fixed && !pivots.has(p))) items.push(["ground-point", "circle", "point of the ground"]);
    if (V.slides.length) items.push(["slot", "line", "guide (a pin slides in it)"]);
    if (V.actuator) items.push(["cylinder", "line", "linear actuator (cylinder and rod; the input is its extension)"]);
    if (moving.some((p) => !curves.includes(p))) items.push(["path", "line", "path of a joint"]);
    if (curves.length) items.push(["curve", "line", "coupler curve (path of a tracer point)"]);
    V.centres.forEach((c, i) => {
      items.push(["fixed-centrode", "line", `fixed centrode of ${esc(c.name)} (up to this input)`, hue(i)]);
      items.push(["moving-centrode", "line", `moving centrode of ${esc(c.name)} (carried by ${esc(V.bodies[c.body].name)})`, hue(i)]);
    });
    if (V.centres.length) items.push(["centre", "circle", "instant centre (this input)"]);
    if (V.targets.length) {
      items.push(["target", "circle", "target point"]);
      if (V.targets.some((t) => t.achieved.some((a) => a))) items.push(["achieved", "circle", "achieved point (line: the error)"]);
    }
    if (V.assembled.some((a) => !a)) items.push(["closest", "line", "not assembled: closest configuration"]);
    let h = "<h2>legend</h2>";
    for (const [cls, shape, text, colour] of items) {
      let icon;
      const style = colour ? ` style="stroke:${colour}"` : "";
      if (shape === "line") icon = cls === "closest" ? `<line x1="2" y1="6" x2="28" y2="6" class="link" style="stroke:#b00020;stroke-dasharray:6 4"/>` : `<line x1="2" y1="6" x2="28" y2="6" class="${cls}"${style}/>`;
      else if (shape === "circle") icon = `<circle cx="15" cy="6" r="4" class="${cls}"/>`;
      else icon = `<path d="M15,1 l-5,9 h10 z" class="pivot"/>`;
      h += `<div><svg viewBox="0 0 30 12">${icon}</svg><span>${text}</span></div>`;
    }
    document.getElementById("legend").innerHTML = h;
  }

  function ticks() {
    const t = document.getElementById("ticks");
    t.setAttribute("viewBox", `0 0 ${Math.max(n, 1)} 1`);
    V.assembled.forEach((a, k) => { if (!a) el("rect", { x: k, y: 0, width: 1, height: 1, fill: "#b00020" }, t); });
  }

  // ---- interaction ----
  function setFrame(k) {
    frame = Math.max(0, Math.min(n - 1, Math.round(k)));
    position = frame;
    drawFrame();
  }
  function step(now) {
    if (!playing) return;
    if (last !== null) {
      const speed = Number(document.getElementById("speed").value);
      position += ((now - last) / 1000) * 30 * speed;
      if (position >= n) position -= n;
      const k = Math.floor(position);
      if (k !== frame) { frame = k; drawFrame(); }
    }
    last = now;
    requestAnimationFrame(step);
  }
  function play(on) {
    playing = on;
    document.getElementById("play").textContent = on ? "Pause" : "Play";
    last = null;
    if (on) requestAnimationFrame(step);
  }
  document.getElementById("play").addEventListener("click", () => play(!playing));
  document.getElementById("fit").addEventListener("click", fit);
  const slider = document.getElementById("slider");
  slider.max = String(n - 1);
  slider.addEventListener("input", () => { play(false); setFrame(Number(slider.value)); });
  svg.addEventListener("wheel", (e) => {
    e.preventDefault();
    const r = svg.getBoundingClientRect();
    const at = world([e.clientX - r.left, e.clientY - r.top]);
    const f = Math.exp(-e.deltaY * 0.0015);
    view.scale *= f;
    view.cx = at[0] - (at[0] - view.cx) / f;
    view.cy = at[1] - (at[1] - view.cy) / f;
    drawStatic(); drawFrame();
  }, { passive: false });
  let drag = null;
  svg.addEventListener("pointerdown", (e) => { drag = [e.clientX, e.clientY, view.cx, view.cy]; svg.classList.add("dragging"); svg.setPointerCapture(e.pointerId); });
  svg.addEventListener("pointermove", (e) => {
    if (!drag) return;
    view.cx = drag[2] - (e.clientX - drag[0]) / view.scale;
    view.cy = drag[3] + (e.clientY - drag[1]) / view.scale;
    drawStatic(); drawFrame();
  });
  const stop = () => { drag = null; svg.classList.remove("dragging"); };
  svg.addEventListener("pointerup", stop);
  svg.addEventListener("pointercancel", stop);
  svg.addEventListener("dblclick", fit);
  window.addEventListener("resize", fit);

  document.getElementById("title").textContent = V.title || "centrode";
  const fileInput = (k) => num(V.file_input.a * V.phi_deg[k] + V.file_input.b);
  const range = `from ${num(V.phi_deg[0])} to ${num(V.phi_deg[n - 1])}${V.input_unit ? " " + V.input_unit : ""}` +
    (V.file_input ? ` (${esc(V.file_input.name)} ${fileInput(0)} to ${fileInput(n - 1)} ${esc(V.file_input.unit)})` : "");
  document.getElementById("subtitle").textContent =
    (V.inputs > n
      ? `${V.inputs} inputs ${range}, ${V.inputs_assembled} assembled; ${n} of them shown`
      : `${n} inputs ${range}, ${V.assembled.filter((a) => a).length} assembled`) +
    (V.units ? `; lengths in ${V.units}` : "");
  legend();
  ticks();
  const start = V.phi_deg.findIndex((d) => Math.abs(d) < 1e-9);
  frame = start >= 0 ? start : 0;
  fit();

  // For tests and scripting: the current frame, and where a drawn element is in the world.
  window.centrodeViewer = {
    frames: n,
    frame: () => frame,
    setFrame,
    play,
    playing: () => playing,
    phiDeg: (k) => V.phi_deg[k],
    fileInput: (k) => (V.file_input ? V.file_input.a * V.phi_deg[k] + V.file_input.b : null),
    worldOf: (elem) => world([Number(elem.getAttribute("cx")), Number(elem.getAttribute("cy"))]),
    worldOfPoints: (elem) => elem.getAttribute("points").trim().split(/\s+/).map((p) => world(p.split(",").map(Number))),
  };
})();
