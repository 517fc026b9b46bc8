// nakawari correction UI. Plain JS, no build step, nothing fetched from outside this server.
// The label maps (uint16, one id per pixel, 0 on lines) are fetched once; every state
// update recolours the two canvases from them on the client, and clicks hit-test them.
"use strict";
(() => {
  const $ = (id) => document.getElementById(id);
  const SIDES = ["a", "b"];
  const S = {
    meta: null, state: null, F: { a: null, b: null },
    sel: null,            // {side, id, armed}: armed = the next click on the other side pairs
    view: { a: { s: 1, tx: 0, ty: 0 }, b: { s: 1, tx: 0, ty: 0 } },
    mode: "areas", busy: false, lowOnly: false,
  };
  const hexRgb = (h) => [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16));

  // ---- talking to the server ---------------------------------------------------------
  function status(msg, isError) {
    const el = $("status");
    el.textContent = msg || "";
    el.className = isError ? "error" : "";
    clearTimeout(status.t);
    if (msg) status.t = setTimeout(() => { el.textContent = ""; }, isError ? 8000 : 3500);
  }
  async function getJSON(path) {
    const r = await fetch(path, { cache: "no-store" });
    if (!r.ok) throw new Error(`${path}: HTTP ${r.status}`);
    return r.json();
  }
  async function post(path, body, what) {
    if (S.busy) return null;
    S.busy = true;
    const t0 = performance.now();
    try {
      const r = await fetch(path, {
        method: "POST", headers: { "Content-Type": "application/json" },
        body: JSON.stringify({ ...(body || {}), version: S.state.version }),
      });
      const data = await r.json();
      if (r.status === 409 && /version/.test(data.error || "")) {
        await refresh();
        status("The project changed in another tab: the view was refreshed, please repeat.", true);
        return null;
      }
      if (!r.ok) { status(data.error || `HTTP ${r.status}`, true); return null; }
      setState(data);
      if (what) status(`${what}: updated in ${Math.round(performance.now() - t0)} ms`);
      return data;
    } catch (e) {
      status(`${path}: ${e.message}`, true);
      return null;
    } finally { S.busy = false; }
  }
  async function refresh() { setState(await getJSON("/api/state")); }

  // ---- loading -----------------------------------------------------------------------
  function loadImage(src) {
    return new Promise((ok, fail) => {
      const im = new Image();
      im.onload = () => ok(im);
      im.onerror = () => fail(new Error(`${src}: not loaded`));
      im.src = src;
    });
  }
  async function loadFrame(side) {
    const m = S.meta.frames[side];
    const [buf, im] = await Promise.all([
      fetch(`/api/labels/${side}`, { cache: "no-store" }).then((r) => r.arrayBuffer()),
      loadImage(`/api/image/${side}`),
    ]);
    const w = m.width, h = m.height;
    const off = document.createElement("canvas");
    off.width = w; off.height = h;
    const octx = off.getContext("2d", { willReadFrequently: true });
    octx.drawImage(im, 0, 0);
    const canvas = $(`canvas-${side}`);
    canvas.width = w; canvas.height = h;
    const ctx = canvas.getContext("2d", { willReadFrequently: true });
    // Badges, rings and labels go on an overlay canvas (finer pixels, same transform), so
    // the main canvas holds exactly the tinted frame.
    const over = $(`overlay-${side}`), k = Math.max(1, Math.min(3, Math.floor(2400 / Math.max(w, h))));
    over.width = w * k; over.height = h * k;
    over.style.width = `${w}px`; over.style.height = `${h}px`;
    const octx2 = over.getContext("2d");
    return {
      side, w, h, canvas, ctx, off, over, octx: octx2, k,
      labels: new Uint16Array(buf), base: octx.getImageData(0, 0, w, h).data,
      out: ctx.createImageData(w, h), lut: null,
      regions: S.meta.regions[side], strokes: S.meta.strokes[side],
    };
  }

  // ---- matching as lookup tables -----------------------------------------------------
  function tables() {
    const st = S.state, na = S.meta.frames.a.n_areas, nb = S.meta.frames.b.n_areas;
    const t = { partner: { a: new Int32Array(na + 1), b: new Int32Array(nb + 1) }, pairOfA: new Array(na + 1).fill(null),
      pairOfB: new Array(nb + 1).fill(null), strokePartner: { a: new Map(), b: new Map() } };
    for (const p of st.pairs) {
      if (!t.partner.a[p.a]) { t.partner.a[p.a] = p.b; t.pairOfA[p.a] = p; }
      if (!t.partner.b[p.b]) { t.partner.b[p.b] = p.a; t.pairOfB[p.b] = p; }
    }
    for (const [sa, sb] of st.stroke_pairs) { t.strokePartner.a.set(sa, sb); t.strokePartner.b.set(sb, sa); }
    t.userNo = { a: new Set(st.corrections.unmatched_a), b: new Set(st.corrections.unmatched_b) };
    return t;
  }
  // Colour of a pair = palette entry of its A area, so a pair keeps its colour across edits.
  function pairColour(side, id) {
    const a = side === "a" ? id : S.T.partner.b[id];
    return a ? hexRgb(S.meta.palette.areas[a - 1]) : null;
  }
  function highlighted() {
    const h = { a: new Set(), b: new Set() };
    if (!S.sel) return h;
    h[S.sel.side].add(S.sel.id);
    const other = S.sel.side === "a" ? "b" : "a";
    const p = S.T.partner[S.sel.side][S.sel.id];
    if (p) h[other].add(p);
    return h;
  }

  // ---- drawing -----------------------------------------------------------------------
  // Per area: tint (multiplied with the keyframe pixel), pattern tint, pattern kind
  // (0 plain, 1 hatch = unmatched, 2 stripes = low confidence).
  function areaLut(F, hl) {
    const n = S.meta.frames[F.side].n_areas, bg = S.meta.frames[F.side].background;
    const lut = new Uint8Array((n + 1) * 7);
    const faded = S.sel !== null;
    for (let id = 1; id <= n; id++) {
      const col = pairColour(F.side, id);
      const pair = F.side === "a" ? S.T.pairOfA[id] : S.T.pairOfB[id];
      let tint, alt, kind;
      if (col) {
        const alpha = id === bg ? 0.18 : 0.62;
        tint = col.map((c) => 255 - alpha * (255 - c));
        alt = tint.map((c) => c * 0.55);
        kind = pair && pair.low ? 2 : 0;
      } else {
        tint = [205, 205, 205]; alt = [115, 115, 115]; kind = 1;
      }
      if (faded && !hl[F.side].has(id)) { tint = tint.map((c) => 255 - 0.3 * (255 - c)); alt = alt.map((c) => 255 - 0.3 * (255 - c)); }
      const o = id * 7;
      lut[o] = tint[0]; lut[o + 1] = tint[1]; lut[o + 2] = tint[2];
      lut[o + 3] = alt[0]; lut[o + 4] = alt[1]; lut[o + 5] = alt[2]; lut[o + 6] = kind;
    }
    return lut;
  }
  function paintAreas(F, hl) {
    const lut = areaLut(F, hl), lab = F.labels, base = F.base, out = F.out.data, w = F.w;
    for (let p = 0, y = 0; y < F.h; y++) {
      for (let x = 0; x < w; x++, p++) {
        const q = p * 4, id = lab[p];
        if (id === 0) { out[q] = base[q]; out[q + 1] = base[q + 1]; out[q + 2] = base[q + 2]; out[q + 3] = 255; continue; }
        const o = id * 7, kind = lut[o + 6];
        const on = kind === 1 ? ((x + y) & 7) < 2 : kind === 2 ? ((x - y) & 7) < 2 : false;
        const k = on ? o + 3 : o;
        out[q] = (base[q] * lut[k]) / 255; out[q + 1] = (base[q + 1] * lut[k + 1]) / 255;
        out[q + 2] = (base[q + 2] * lut[k + 2]) / 255; out[q + 3] = 255;
      }
    }
    F.ctx.putImageData(F.out, 0, 0);
    const ctx = overlay(F), r = Math.max(4, Math.min(F.w, F.h) / 110);
    for (const reg of F.regions) {   // low-confidence badges
      const pair = F.side === "a" ? S.T.pairOfA[reg.id] : S.T.pairOfB[reg.id];
      if (pair && pair.low && !reg.is_background) badge(ctx, reg.centroid, r, "#e67e22", "?");
    }
    for (const id of hl[F.side]) ring(F, ctx, id, r);
  }
  function overlay(F) {
    const ctx = F.octx;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.clearRect(0, 0, F.over.width, F.over.height);
    ctx.setTransform(F.k, 0, 0, F.k, 0, 0);
    return ctx;
  }
  function badge(ctx, [row, col], r, fill, text) {
    ctx.beginPath(); ctx.arc(col, row, r, 0, 2 * Math.PI);
    ctx.fillStyle = fill; ctx.fill(); ctx.lineWidth = Math.max(1, r / 5); ctx.strokeStyle = "#fff"; ctx.stroke();
    ctx.fillStyle = "#fff"; ctx.font = `bold ${Math.round(r * 1.4)}px sans-serif`;
    ctx.textAlign = "center"; ctx.textBaseline = "middle"; ctx.fillText(text, col, row + r * 0.05);
  }
  function ring(F, ctx, id, r) {
    const reg = F.regions[id - 1];
    ctx.beginPath(); ctx.arc(reg.centroid[1], reg.centroid[0], r * 1.6, 0, 2 * Math.PI);
    ctx.lineWidth = Math.max(2, r / 2.5); ctx.strokeStyle = "#7a4dff"; ctx.stroke();
    ctx.fillStyle = "#7a4dff"; ctx.font = `bold ${Math.round(r * 1.5)}px sans-serif`;
    ctx.textAlign = "left"; ctx.textBaseline = "bottom";
    ctx.fillText(`${F.side.toUpperCase()} ${id}`, reg.centroid[1] + r * 1.8, reg.centroid[0] - r * 0.6);
  }
  function paintStrokes(F, hl) {
    const ctx = F.ctx;
    ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, F.w, F.h);
    ctx.globalAlpha = 0.18; ctx.drawImage(F.off, 0, 0); ctx.globalAlpha = 1;
    ctx.lineCap = "round"; ctx.lineJoin = "round";
    const partner = S.T.strokePartner[F.side], pal = S.meta.palette.strokes;
    const drawn = [];
    for (const s of F.strokes) {
      const other = partner.get(s.id);
      const aId = F.side === "a" ? (other ? s.id : 0) : (other || 0);
      const hot = hl[F.side].has(s.regions[0]) || hl[F.side].has(s.regions[1]);
      drawn.push([aId ? pal[aId - 1] : "#bbbbbb", Math.max(1, s.width) * (aId ? 1.3 : 0.8) * (hot ? 2.2 : 1), s, !!aId]);
    }
    drawn.sort((x, y) => x[3] - y[3]);   // unmatched first, matched on top
    for (const [colour, width, s] of drawn) {
      const pts = s.points;
      if (pts.length < 2) continue;
      ctx.beginPath(); ctx.moveTo(pts[0][1], pts[0][0]);
      for (let i = 1; i < pts.length; i++) ctx.lineTo(pts[i][1], pts[i][0]);
      ctx.strokeStyle = colour; ctx.lineWidth = width; ctx.stroke();
    }
    const octx = overlay(F), r = Math.max(4, Math.min(F.w, F.h) / 110);
    for (const id of hl[F.side]) ring(F, octx, id, r);
  }
  function paint() {
    const hl = highlighted();
    for (const side of SIDES) {
      const F = S.F[side];
      if (S.mode === "areas") paintAreas(F, hl); else paintStrokes(F, hl);
    }
    for (const side of SIDES) $(`view-${side}`).classList.toggle("armed", !!(S.sel && S.sel.armed && S.sel.side !== side));
    document.body.dataset.painted = String(S.state.version) + ":" + (S.sel ? `${S.sel.side}${S.sel.id}` : "-") + ":" + S.mode;
  }

  // ---- panels ------------------------------------------------------------------------
  function setState(st) {
    S.state = st;
    S.T = tables();
    if (S.sel && S.sel.id > S.meta.frames[S.sel.side].n_areas) S.sel = null;
    S.mode = st.view.mode || "areas";
    $("mode").value = S.mode;
    const low = st.pairs.filter((p) => p.low).length;
    $("ncorr").textContent = st.n_corrections;
    $("npairs").textContent = st.pairs.length;
    $("nlow").textContent = low;
    $("nunmatched").textContent = st.unmatched.a.length + st.unmatched.b.length;
    $("version").textContent = st.version;
    $("undo").disabled = !st.history.undo; $("undo").title = st.history.undo ? `Undo: ${st.history.undo} (Ctrl+Z)` : "Nothing to undo";
    $("redo").disabled = !st.history.redo; $("redo").title = st.history.redo ? `Redo: ${st.history.redo} (Ctrl+Shift+Z)` : "Nothing to redo";
    const ms = $("method");
    if (ms.options.length !== st.methods.length) ms.innerHTML = st.methods.map((m) => `<option>${m}</option>`).join("");
    ms.value = st.method;
    $("warnings").innerHTML = "";
    for (const w of st.warnings) { const d = document.createElement("div"); d.textContent = w; $("warnings").appendChild(d); }
    renderList();
    renderSelection();
    paint();
    document.body.dataset.version = String(st.version);
    if (window.nakawariPreview) window.nakawariPreview.stateChanged(st);
  }
  function renderList() {
    const body = $("matches").tBodies[0];
    const rows = [];
    for (const p of S.state.pairs) {
      if (S.lowOnly && !p.low) continue;
      const col = S.meta.palette.areas[p.a - 1];
      const sel = S.sel && ((S.sel.side === "a" && S.sel.id === p.a) || (S.sel.side === "b" && S.sel.id === p.b));
      rows.push(`<tr data-a="${p.a}" data-b="${p.b}" class="${p.low ? "low" : ""} ${p.user ? "user" : ""} ${sel ? "selected" : ""}">` +
        `<td><span class="swatch" data-col="${col}"></span></td><td>${p.a}</td><td>${p.b}</td>` +
        `<td title="score ${p.score}"><span class="bar" data-w="${Math.round(4 + 40 * p.confidence)}"></span> ${p.confidence.toFixed(2)}</td><td></td></tr>`);
    }
    body.innerHTML = rows.join("");
    // The page's CSP forbids inline style attributes; the CSSOM is fine.
    for (const el of body.querySelectorAll(".swatch")) el.style.background = el.dataset.col;
    for (const el of body.querySelectorAll(".bar")) el.style.width = `${el.dataset.w}px`;
    const chips = [];
    for (const side of SIDES) {
      for (const id of S.state.unmatched[side]) {
        chips.push(`<span class="chip ${S.T.userNo[side].has(id) ? "user" : ""}" data-side="${side}" data-id="${id}">${side.toUpperCase()} ${id}</span>`);
      }
    }
    $("unmatched").innerHTML = chips.join("") || "<em>none</em>";
  }
  function selectedPair() {
    if (!S.sel) return null;
    const p = S.T.partner[S.sel.side][S.sel.id];
    if (!p) return null;
    return S.sel.side === "a" ? [S.sel.id, p] : [p, S.sel.id];
  }
  function renderSelection() {
    const el = $("sel-text");
    const pair = selectedPair();
    if (!S.sel) el.textContent = "Click an area in A, then the matching area in B, to pair them.";
    else if (pair) {
      const info = S.T.pairOfA[pair[0]];
      el.innerHTML = `<b>A ${pair[0]} ↔ B ${pair[1]}</b> · ${info.user ? "your pair" : "automatic"} · confidence ${info.confidence.toFixed(2)}` +
        (info.low ? ' <b class="lowtag">(low)</b>' : "") +
        (S.sel.armed ? `<br>Click the right partner in ${S.sel.side === "a" ? "B" : "A"} to re-pair.` : "");
    } else {
      el.innerHTML = `<b>${S.sel.side.toUpperCase()} ${S.sel.id}</b> · no match` + (S.T.userNo[S.sel.side].has(S.sel.id) ? " (your mark)" : "") +
        (S.sel.armed ? `<br>Click its partner in ${S.sel.side === "a" ? "B" : "A"} to pair them.` : "");
    }
    $("b-nomatch").disabled = !S.sel || (!pair && S.T.userNo[S.sel.side].has(S.sel.id));
    $("b-unpair").disabled = !pair;
    $("b-confirm").disabled = !pair || S.T.pairOfA[pair[0]].user;
    $("b-clear").disabled = !S.sel || !mentions(S.sel.side, S.sel.id);
  }
  function mentions(side, id) {
    const c = S.state.corrections, k = side === "a" ? 0 : 1;
    return c.forced.some((p) => p[k] === id) || c.forbidden.some((p) => p[k] === id) || c[`unmatched_${side}`].includes(id);
  }

  // ---- interaction -------------------------------------------------------------------
  function select(sel) { S.sel = sel; renderList(); renderSelection(); paint(); }
  async function clickArea(side, id) {
    if (!id) { select(null); return; }
    const sel = S.sel;
    if (sel && sel.armed && sel.side !== side) {
      const a = side === "a" ? id : sel.id, b = side === "b" ? id : sel.id;
      if (S.T.partner.a[a] === b) { select({ side: "a", id: a, armed: false }); return; }
      const r = await post("/api/pair", { a, b }, `paired A ${a} with B ${b}`);
      if (r) select({ side: "a", id: a, armed: false });
      return;
    }
    select({ side, id, armed: true });
  }
  function hit(side, clientX, clientY) {
    const F = S.F[side], rect = F.canvas.getBoundingClientRect();
    const x = Math.floor(((clientX - rect.left) / rect.width) * F.w), y = Math.floor(((clientY - rect.top) / rect.height) * F.h);
    if (x < 0 || y < 0 || x >= F.w || y >= F.h) return 0;
    for (let r = 0; r <= 4; r++) {   // on a line pixel: the nearest area within 4 px
      for (let dy = -r; dy <= r; dy++) {
        for (let dx = -r; dx <= r; dx++) {
          if (Math.max(Math.abs(dx), Math.abs(dy)) !== r) continue;
          const xx = x + dx, yy = y + dy;
          if (xx >= 0 && yy >= 0 && xx < F.w && yy < F.h && F.labels[yy * F.w + xx]) return F.labels[yy * F.w + xx];
        }
      }
    }
    return 0;
  }
  function applyView(side) {
    const v = S.view[side], F = S.F[side];
    for (const c of [F.canvas, F.over]) c.style.transform = `translate(${v.tx}px, ${v.ty}px) scale(${v.s})`;
    F.canvas.style.imageRendering = v.s >= 2 ? "pixelated" : "auto";
  }
  function setView(side, v) {
    S.fitted = false;
    const targets = $("link").checked ? SIDES : [side];
    for (const s of targets) { S.view[s] = { ...v }; applyView(s); }
  }
  function fit() {
    for (const side of SIDES) {
      const vp = $(`view-${side}`), F = S.F[side];
      const s = Math.min(vp.clientWidth / F.w, vp.clientHeight / F.h) * 0.98;
      S.view[side] = { s, tx: (vp.clientWidth - F.w * s) / 2, ty: (vp.clientHeight - F.h * s) / 2 };
      applyView(side);
    }
    S.fitted = true;
  }
  function bindViewport(side) {
    const vp = $(`view-${side}`);
    vp.addEventListener("wheel", (e) => {
      e.preventDefault();
      const v = S.view[side], rect = vp.getBoundingClientRect();
      const mx = e.clientX - rect.left, my = e.clientY - rect.top;
      const s = Math.min(40, Math.max(0.05, v.s * Math.exp(-e.deltaY * 0.0015)));
      setView(side, { s, tx: mx - ((mx - v.tx) / v.s) * s, ty: my - ((my - v.ty) / v.s) * s });
    }, { passive: false });
    let drag = null;
    vp.addEventListener("pointerdown", (e) => {
      if (e.button !== 0) return;
      drag = { x: e.clientX, y: e.clientY, v: { ...S.view[side] }, moved: false };
      vp.setPointerCapture(e.pointerId);
    });
    vp.addEventListener("pointermove", (e) => {
      if (!drag) return;
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      if (!drag.moved && Math.hypot(dx, dy) < 4) return;
      drag.moved = true; vp.classList.add("panning");
      setView(side, { s: drag.v.s, tx: drag.v.tx + dx, ty: drag.v.ty + dy });
    });
    vp.addEventListener("pointerup", (e) => {
      if (!drag) return;
      const d = drag; drag = null; vp.classList.remove("panning");
      if (!d.moved) clickArea(side, hit(side, e.clientX, e.clientY));
    });
    vp.addEventListener("pointercancel", () => { drag = null; vp.classList.remove("panning"); });
  }
  const act = {
    noMatch: () => S.sel && post("/api/no_match", { side: S.sel.side, id: S.sel.id }, `no match for ${S.sel.side.toUpperCase()} ${S.sel.id}`),
    unpair: () => { const p = selectedPair(); return p && post("/api/unpair", { a: p[0], b: p[1] }, `unpaired A ${p[0]} and B ${p[1]}`); },
    confirm: () => { const p = selectedPair(); return p && post("/api/pair", { a: p[0], b: p[1] }, `confirmed A ${p[0]} with B ${p[1]}`); },
    clear: () => S.sel && post("/api/clear", { side: S.sel.side, id: S.sel.id }, "back to automatic"),
    undo: () => post("/api/undo", {}, "undone"),
    redo: () => post("/api/redo", {}, "redone"),
  };
  function bindControls() {
    $("undo").onclick = act.undo; $("redo").onclick = act.redo;
    $("reset").onclick = () => { if (confirm("Drop every correction? (Undo brings them back.)")) post("/api/reset", {}, "reset to automatic"); };
    $("b-nomatch").onclick = act.noMatch; $("b-unpair").onclick = act.unpair;
    $("b-confirm").onclick = act.confirm; $("b-clear").onclick = act.clear;
    $("fit").onclick = fit;
    $("mode").onchange = (e) => post("/api/view", { view: { mode: e.target.value } }, `${e.target.value} view`);
    $("method").onchange = (e) => post("/api/method", { method: e.target.value }, `matcher ${e.target.value}`);
    $("lowonly").onchange = (e) => { S.lowOnly = e.target.checked; renderList(); };
    $("matches").tBodies[0].addEventListener("click", (e) => {
      const tr = e.target.closest("tr");
      if (tr) select({ side: "a", id: Number(tr.dataset.a), armed: false });
    });
    $("unmatched").addEventListener("click", (e) => {
      const c = e.target.closest(".chip");
      if (c) select({ side: c.dataset.side, id: Number(c.dataset.id), armed: true });
    });
    document.addEventListener("keydown", (e) => {
      if (e.target.matches("input, select, textarea")) return;
      const k = e.key.toLowerCase();
      if ((e.ctrlKey || e.metaKey) && k === "z") { e.preventDefault(); (e.shiftKey ? act.redo : act.undo)(); }
      else if ((e.ctrlKey || e.metaKey) && k === "y") { e.preventDefault(); act.redo(); }
      else if (e.ctrlKey || e.metaKey || e.altKey) return;
      else if (k === "escape") select(null);
      else if (k === "n") act.noMatch();
      else if (k === "u") act.unpair();
      else if (k === "c") act.confirm();
      else if (k === "a") act.clear();
      else if (k === "f") fit();
    });
    // Refit when a pane changes size, unless the user zoomed or panned since the last fit.
    const ro = new ResizeObserver(() => { if (S.fitted) fit(); });
    for (const side of SIDES) ro.observe($(`view-${side}`));
  }
  async function poll() {
    try {
      const v = await getJSON("/api/version");
      if (!S.busy && S.state && v.version !== S.state.version) await refresh();
    } catch (e) { /* server stopped: keep the page as it is */ }
    setTimeout(poll, 1500);
  }

  // ---- start -------------------------------------------------------------------------
  async function start() {
    S.meta = await getJSON("/api/meta");
    for (const side of SIDES) {
      S.F[side] = await loadFrame(side);
      $(`name-${side}`).textContent = S.meta.frames[side].path.split(/[\\/]/).pop();
      $(`name-${side}`).title = S.meta.frames[side].path;
      bindViewport(side);
    }
    bindControls();
    fit();
    setState(await getJSON("/api/state"));
    if (window.nakawariPreview) window.nakawariPreview.init(S.meta, S.state);
    document.body.dataset.ready = "1";
    setTimeout(poll, 1500);
  }
  // Hooks for the end-to-end test and for scripting the page from the console.
  window.nakawari = {
    S,
    screenPoint(side, row, col) {
      const F = S.F[side], rect = F.canvas.getBoundingClientRect();
      return [rect.left + ((col + 0.5) / F.w) * rect.width, rect.top + ((row + 0.5) / F.h) * rect.height];
    },
    pixel(side, row, col) { return Array.from(S.F[side].ctx.getImageData(col, row, 1, 1).data.slice(0, 3)); },
    post, refresh,
  };
  start().catch((e) => status(`could not start: ${e.message}`, true));
})();
