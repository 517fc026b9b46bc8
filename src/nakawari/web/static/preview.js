// nakawari correction UI: the inbetween preview (key A, inbetweens, key B) and the exports.
// The server renders the frames with nakawari.inbetween (POST /api/preview); this file
// plays them, flips through them, draws the onion skin and asks for exports.
"use strict";
(() => {
  const $ = (id) => document.getElementById(id);
  const P = { meta: null, solve: null, token: null, times: [], images: [], index: 0, timer: null,
    tinted: new Map(), pending: null, exported: null, lastView: "" };

  function options() {
    const spacing = $("pv-spacing").value.trim();
    const o = { ease: $("pv-ease").value, interp: $("pv-interp").value, unmatched: $("pv-unmatched").value };
    if (spacing) o.spacing = spacing; else o.count = Number($("pv-count").value) || 3;
    return o;
  }
  function say(msg, isError) { $("pv-info").textContent = msg; $("pv-info").className = isError ? "error" : ""; }

  async function post(path, body) {
    const r = await fetch(path, { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) });
    const data = await r.json();
    if (!r.ok) throw new Error(data.error || `HTTP ${r.status}`);
    return data;
  }
  function load(src) {
    return new Promise((ok, fail) => { const im = new Image(); im.onload = () => ok(im); im.onerror = () => fail(new Error(src)); im.src = src; });
  }

  // ---- computing ---------------------------------------------------------------------
  function schedule(delay) {
    clearTimeout(P.pending);
    P.pending = setTimeout(update, delay === undefined ? 250 : delay);
  }
  async function update() {
    const opts = options();
    const t0 = performance.now();
    say("rendering…");
    try {
      const res = await post("/api/preview", opts);
      if (res.token !== P.token) {
        const images = await Promise.all(res.frames.map(load));
        P.token = res.token; P.images = images; P.times = res.times; P.tinted.clear();
        P.index = Math.min(P.index, images.length - 1);
      }
      P.solve = res.solve;
      $("pv-slider").max = String(P.images.length - 1);
      say(`${P.images.length - 2} inbetween(s), ready in ${Math.round(performance.now() - t0)} ms`);
      show(P.index);
      document.body.dataset.preview = P.token;
      saveView();
    } catch (e) { say(e.message, true); }
  }
  function saveView() {   // count, spacing, ... go to ui_state.json with the project
    const v = { count: Number($("pv-count").value) || 3, spacing: $("pv-spacing").value.trim(), ease: $("pv-ease").value,
      interp: $("pv-interp").value, unmatched: $("pv-unmatched").value, onion: $("pv-onion").checked,
      fps: Math.max(1, Math.min(60, Number($("pv-fps").value) || 8)) };
    const key = JSON.stringify(v);
    if (key === P.lastView) return;
    P.lastView = key;
    window.nakawari.post("/api/view", { view: v });
  }

  // ---- drawing -----------------------------------------------------------------------
  // Onion skin: the previous drawing in red, the next in blue, multiplied under the current one.
  function tinted(k, rgb) {
    const key = `${k}:${rgb}`;
    if (P.tinted.has(key)) return P.tinted.get(key);
    const im = P.images[k], c = document.createElement("canvas");
    c.width = im.naturalWidth; c.height = im.naturalHeight;
    const ctx = c.getContext("2d");
    ctx.drawImage(im, 0, 0);
    const d = ctx.getImageData(0, 0, c.width, c.height), px = d.data;
    for (let i = 0; i < px.length; i += 4) {
      const ink = 1 - (px[i] + px[i + 1] + px[i + 2]) / 765;   // 0 on paper, 1 on black
      for (let ch = 0; ch < 3; ch++) px[i + ch] = 255 - ink * 0.55 * (255 - rgb[ch]);
    }
    ctx.putImageData(d, 0, 0);
    P.tinted.set(key, c);
    return c;
  }
  function show(k) {
    if (!P.images.length) return;
    P.index = Math.max(0, Math.min(P.images.length - 1, k));
    const im = P.images[P.index], c = $("pv-canvas"), ctx = c.getContext("2d");
    if (c.width !== im.naturalWidth) { c.width = im.naturalWidth; c.height = im.naturalHeight; }
    ctx.globalCompositeOperation = "source-over";
    ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, c.width, c.height);
    if ($("pv-onion").checked) {
      ctx.globalCompositeOperation = "multiply";
      if (P.index > 0) ctx.drawImage(tinted(P.index - 1, [230, 40, 40]), 0, 0);
      if (P.index < P.images.length - 1) ctx.drawImage(tinted(P.index + 1, [40, 90, 230]), 0, 0);
    }
    ctx.drawImage(im, 0, 0);
    ctx.globalCompositeOperation = "source-over";
    const last = P.images.length - 1;
    const name = P.index === 0 ? "key A" : P.index === last ? "key B" : `inbetween ${P.index} of ${last - 1}`;
    $("pv-frame").textContent = `${name} · t = ${P.times[P.index].toFixed(3)}`;
    $("pv-slider").value = String(P.index);
    document.body.dataset.previewFrame = String(P.index);
  }
  function play(on) {
    clearInterval(P.timer); P.timer = null;
    $("pv-play").textContent = on ? "Pause" : "Play";
    if (!on) return;
    const fps = Math.max(1, Math.min(60, Number($("pv-fps").value) || 8));
    P.timer = setInterval(() => show((P.index + 1) % P.images.length), 1000 / fps);
  }

  // ---- exports -----------------------------------------------------------------------
  const KINDS = {
    png: (n) => /^inbetween_\d+\.png$/.test(n),
    svg: (n) => n.endsWith(".svg"),
    gif: (n) => n === "animation.gif",
    mp4: (n) => n === "animation.mp4",
  };
  async function exportAs(kind) {
    const opts = options(), key = JSON.stringify([P.solve, opts]);
    const el = $("pv-exported");
    try {
      if (!P.exported || P.exported.key !== key) {
        el.textContent = "writing the inbetweens into the project folder…";
        const res = await post("/api/export", opts);
        P.exported = { key, files: res.files };
      }
      const links = P.exported.files.filter(KINDS[kind]);
      el.innerHTML = `Wrote ${P.exported.files.length} files into the project folder. ${kind.toUpperCase()}: `;
      for (const n of links) {
        const a = document.createElement("a");
        a.href = `/files/${n}`; a.textContent = n; a.target = "_blank"; a.rel = "noopener";
        el.appendChild(a); el.appendChild(document.createTextNode(" "));
      }
      document.body.dataset.exported = kind;
    } catch (e) { el.textContent = `export failed: ${e.message}`; }
  }

  // ---- wiring ------------------------------------------------------------------------
  function fill(id, names, value) {
    $(id).innerHTML = names.map((n) => `<option>${n}</option>`).join("");
    $(id).value = value;
  }
  function init(meta, state) {
    P.meta = meta.inbetween;
    if (!P.meta.same_size) { $("preview-body").textContent = "The inbetween preview needs keyframes of the same size."; return; }
    const v = state.view;
    fill("pv-ease", P.meta.eases, v.ease); fill("pv-interp", P.meta.interps, v.interp); fill("pv-unmatched", P.meta.unmatched, v.unmatched);
    $("pv-count").max = String(P.meta.max);
    $("pv-count").value = String(v.count); $("pv-spacing").value = v.spacing; $("pv-onion").checked = v.onion; $("pv-fps").value = String(v.fps);
    $("pv-ease").disabled = !!v.spacing;
    for (const id of ["pv-count", "pv-spacing", "pv-ease", "pv-interp", "pv-unmatched"]) {
      $(id).addEventListener(id === "pv-spacing" || id === "pv-count" ? "input" : "change", () => {
        $("pv-ease").disabled = !!$("pv-spacing").value.trim();
        schedule(400);
      });
    }
    $("pv-onion").onchange = () => { show(P.index); saveView(); };
    $("pv-fps").onchange = () => { if (P.timer) play(true); saveView(); };
    $("pv-prev").onclick = () => { play(false); show(P.index - 1); };
    $("pv-next").onclick = () => { play(false); show(P.index + 1); };
    $("pv-play").onclick = () => play(!P.timer);
    $("pv-slider").oninput = (e) => { play(false); show(Number(e.target.value)); };
    for (const b of document.querySelectorAll("#pv-export button")) b.onclick = () => exportAs(b.dataset.kind);
    document.addEventListener("keydown", (e) => {
      if (e.target.matches("input, select, textarea") || e.ctrlKey || e.metaKey || e.altKey) return;
      if (e.key === ",") { play(false); show(P.index - 1); }
      else if (e.key === ".") { play(false); show(P.index + 1); }
      else if (e.key === " ") { e.preventDefault(); play(!P.timer); }
    });
    P.solve = state.solve;
    schedule(0);
  }
  window.nakawariPreview = {
    P, init, show, exportAs,
    stateChanged(st) { if (P.meta && P.meta.same_size && P.solve !== null && st.solve !== P.solve) { P.solve = st.solve; schedule(150); } },
  };
})();
