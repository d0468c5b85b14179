// Demonstration plot for the web editor (thesis Fig. 5.4): position, force, torque and
// gripper panels over a shared time axis, with the recognized skills as vertical bands
// shaded by consolidation state while the demonstration streams in.
// Plain ES module on a 2D canvas: no build step, no libraries, no network.

export const STATE_COLOURS = { preliminary: "#f5d76e", symbolic: "#7bc96f", consolidated: "#48c9b0" };
// Darker edges of the same hues: pale fills alone vanish against white and each other.
const STATE_EDGES = { preliminary: "#c9a227", symbolic: "#3f8f35", consolidated: "#1f8f7a" };
const UNKNOWN_FILL = "#cccccc", UNKNOWN_EDGE = "#888888";

const NCH = 11; // x y z fx fy fz tx ty tz width grasp
const XYZ = ["#d62728", "#2a8f3a", "#1f5fbf"]; // red/green/blue = x/y/z, the robotics habit
const PANELS = [
  // scale: stored unit -> shown unit; minSpan (shown units) keeps sensor noise from being
  // blown up to full height before anything happens.
  { title: "position [mm]", ch: [0, 1, 2], names: ["x", "y", "z"], scale: 1000, minSpan: 20, weight: 1 },
  { title: "force [N]", ch: [3, 4, 5], names: ["fx", "fy", "fz"], scale: 1, minSpan: 2, weight: 1 },
  { title: "torque [Nm]", ch: [6, 7, 8], names: ["tx", "ty", "tz"], scale: 1, minSpan: 0.2, weight: 1 },
  { title: "gripper [mm]", ch: [9], names: ["width"], scale: 1000, minSpan: 20, weight: 0.45, gripper: true, short: "grip [mm]" },
];
const GRASP_COLOUR = "#8e44ad";
const M = { left: 66, right: 14, top: 20, bottom: 24, gap: 14 }; // top = skill label strip
const FONT = "11px system-ui, -apple-system, 'Segoe UI', sans-serif";

function niceStep(span, count) {
  const raw = span / Math.max(1, count);
  const p = 10 ** Math.floor(Math.log10(raw));
  const f = raw / p;
  return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * p;
}
function fmt(v, step) {
  const d = Math.min(6, Math.max(0, -Math.floor(Math.log10(step) + 1e-9)));
  const s = v.toFixed(d);
  return /^-0(\.0*)?$/.test(s) ? s.slice(1) : s; // no "-0" tick labels
}
function fmtScore(v) {
  return Math.abs(v) >= 100 ? v.toFixed(0) : Math.abs(v) >= 10 ? v.toFixed(1) : v.toFixed(3);
}

export class DemoPlot {
  constructor(canvas, { sampleRate = 50 } = {}) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.sampleRate = sampleRate;
    this._selectCbs = [];
    this._raf = 0; this._hover = null; this._layout = null;
    // A canvas sized only by its attributes would grow with every dpr-scaled resize; pin
    // its CSS size once so the backing store can be scaled independently.
    const r = canvas.getBoundingClientRect();
    if (!canvas.style.width && Math.round(r.width) === canvas.width) canvas.style.width = `${r.width}px`;
    if (!canvas.style.height && Math.round(r.height) === canvas.height) canvas.style.height = `${r.height}px`;
    this._tip = this._makeTooltip();
    this._listeners = {
      mousemove: (e) => this._setHover(this._skillAt(e), e),
      mouseleave: () => this._setHover(null, null),
      click: (e) => this._click(e),
    };
    for (const [type, f] of Object.entries(this._listeners)) canvas.addEventListener(type, f);
    this.clear();
    this.resize();
  }

  // ---- data -----------------------------------------------------------------------
  clear() {
    this._resetData();
    this.skills = [];
    this.selected = null;
    this._setHover(null, null);
    this._schedule();
  }

  _resetData() {
    this.n = 0;
    this.cols = Array.from({ length: NCH }, () => new Float32Array(1024)); // column store
    this.xCap = 0; // time-axis extent in samples; grows in steps while streaming
    this.ext = PANELS.map(() => ({ lo: Infinity, hi: -Infinity, range: null }));
  }

  setSamples(rows) {
    this._resetData();
    this._push(rows);
    this.xCap = this.n; // a complete demonstration fills the width exactly
    this._schedule();
  }

  appendSamples(rows) {
    this._push(rows);
    // Grow the time axis 25 % ahead of the data (at least 10 s) so streaming does not
    // rescale the whole plot on every chunk.
    if (this.n > this.xCap) this.xCap = Math.max(Math.ceil(this.n * 1.25), 10 * this.sampleRate);
    this._schedule();
  }

  _push(rows) {
    if (!rows || !rows.length) return;
    const need = this.n + rows.length;
    if (need > this.cols[0].length) {
      let cap = this.cols[0].length;
      while (cap < need) cap *= 2; // amortised O(1) appends for long streams
      this.cols = this.cols.map((a) => { const b = new Float32Array(cap); b.set(a.subarray(0, this.n)); return b; });
    }
    for (let r = 0; r < rows.length; r++) {
      const row = rows[r], i = this.n + r;
      for (let c = 0; c < NCH; c++) {
        const v = row[c];
        this.cols[c][i] = v === null || v === undefined ? NaN : +v; // missing sensor -> gap
      }
    }
    // Only the new rows are scanned for the y-extents: appends stay O(chunk).
    PANELS.forEach((p, k) => {
      const e = this.ext[k];
      for (const c of p.ch) {
        const a = this.cols[c];
        for (let i = this.n; i < need; i++) {
          const v = a[i] * p.scale;
          if (v < e.lo) e.lo = v;
          if (v > e.hi) e.hi = v;
        }
      }
      this._growRange(p, e);
    });
    this.n = need;
  }

  // Grow-only y-range with padding, snapped to tick steps: once a value was shown the
  // axis never shrinks, so streaming curves do not jitter.
  _growRange(p, e) {
    if (!(e.lo <= e.hi)) return;
    const r = e.range;
    if (r && e.lo >= r.lo && e.hi <= r.hi) return;
    let a = r ? Math.min(r.lo, e.lo) : e.lo, b = r ? Math.max(r.hi, e.hi) : e.hi;
    if (p.gripper) { a = Math.min(a, 0); a -= 0.12 * (b - a); } // from zero; room for the grasp bar
    if (b - a < p.minSpan) { const m = (a + b) / 2; a = m - p.minSpan / 2; b = m + p.minSpan / 2; }
    // Tight 5 % padding on a first fit; 15 % headroom on a side the stream pushed
    // outwards, so a rising force does not re-range on every chunk.
    const span = b - a;
    a -= (r && e.lo < r.lo ? 0.15 : 0.05) * span;
    b += (r && e.hi > r.hi ? 0.15 : 0.05) * span;
    const step = niceStep(b - a, 20); // fine snap: little dead space
    e.range = { lo: Math.floor(a / step) * step, hi: Math.ceil(b / step) * step };
  }

  setSkills(skills) {
    this.skills = (skills || []).slice();
    this._skillsChanged();
  }

  updateSkills(first, skills) {
    this.skills = this.skills.slice(0, Math.max(0, first)).concat(skills || []);
    this._skillsChanged();
  }

  _skillsChanged() {
    if (this.selected !== null && this.selected >= this.skills.length) this.selected = null;
    const h = this._hover;
    this._hover = null;
    if (h) this._setHover(h.index < this.skills.length ? h.index : null, h.event); // refresh tooltip text
    this._schedule();
  }

  select(index) {
    this.selected = index === null || index === undefined || index < 0 || index >= this.skills.length ? null : index;
    this._schedule();
  }

  onSelect(callback) { this._selectCbs.push(callback); }

  resize() {
    const r = this.canvas.getBoundingClientRect();
    this.dpr = window.devicePixelRatio || 1;
    this.cssW = Math.max(0, Math.floor(r.width));
    this.cssH = Math.max(0, Math.floor(r.height));
    const w = Math.round(this.cssW * this.dpr), h = Math.round(this.cssH * this.dpr);
    if (this.canvas.width !== w) this.canvas.width = w;
    if (this.canvas.height !== h) this.canvas.height = h;
    this._draw(); // synchronously: setting width cleared the canvas
  }

  destroy() {
    for (const [type, f] of Object.entries(this._listeners)) this.canvas.removeEventListener(type, f);
    if (this._raf) cancelAnimationFrame(this._raf);
    this._tip.remove();
  }

  // ---- drawing ----------------------------------------------------------------------
  // Every change only schedules; at most one full redraw per frame however many chunks
  // or skill updates arrive in between.
  _schedule() {
    if (!this._raf) this._raf = requestAnimationFrame(() => { this._raf = 0; this._draw(); });
  }

  _span() {
    let end = 0;
    for (const s of this.skills) end = Math.max(end, s.end);
    return Math.max(this.xCap, this.n, end) || 10 * this.sampleRate; // empty: a 10 s frame
  }

  _computeLayout() {
    const x0 = M.left, x1 = Math.max(M.left + 10, this.cssW - M.right);
    const y0 = M.top, y1 = Math.max(y0 + 40, this.cssH - M.bottom);
    const wsum = PANELS.reduce((s, p) => s + p.weight, 0);
    const avail = y1 - y0 - M.gap * (PANELS.length - 1);
    let y = y0;
    const panels = PANELS.map((p) => {
      const h = (avail * p.weight) / wsum, box = { y0: y, y1: y + h };
      y += h + M.gap;
      return box;
    });
    return { x0, x1, y0, y1, panels, span: this._span() };
  }

  _draw() {
    const ctx = this.ctx, W = this.cssW, H = this.cssH;
    if (!W || !H) return;
    ctx.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
    ctx.fillStyle = "#fff";
    ctx.fillRect(0, 0, W, H);
    ctx.font = FONT;
    const L = (this._layout = this._computeLayout());
    const X = (i) => L.x0 + (i / L.span) * (L.x1 - L.x0);

    // Time grid first (behind everything), shared by all panels.
    const secs = L.span / this.sampleRate;
    const tStep = niceStep(secs, Math.max(2, (L.x1 - L.x0) / 90));
    const ticks = [];
    for (let t = 0; t <= secs + 1e-9; t += tStep) ticks.push(t);
    ctx.strokeStyle = "#ececec"; ctx.lineWidth = 1;
    ctx.beginPath();
    for (const b of L.panels) for (const t of ticks) {
      const x = Math.round(X(t * this.sampleRate)) + 0.5;
      ctx.moveTo(x, b.y0); ctx.lineTo(x, b.y1);
    }
    ctx.stroke();

    this._drawBands(ctx, L, X, false);
    PANELS.forEach((p, k) => this._drawPanel(ctx, L, p, L.panels[k], this.ext[k].range));
    this._drawBands(ctx, L, X, true);

    // Time axis below the last strip.
    ctx.fillStyle = "#333"; ctx.textAlign = "center"; ctx.textBaseline = "top";
    for (const t of ticks) {
      const s = fmt(t, tStep), hw = ctx.measureText(s).width / 2; // keep the last label inside
      ctx.fillText(s, Math.min(X(t * this.sampleRate), W - 2 - hw), L.y1 + 5);
    }
    ctx.textAlign = "right";
    ctx.fillText("t [s]", L.x0 - 14, L.y1 + 5);
  }

  // Pass 1 (under the curves): translucent fills. Pass 2 (over them): edges, outlines,
  // and the label strip, so labels and the selection are never hidden by data.
  _drawBands(ctx, L, X, over) {
    const top = L.y0 - M.top + 2, bottom = L.y1;
    this.skills.forEach((s, i) => {
      const xa = Math.max(L.x0, X(s.start)), xb = Math.min(L.x1, X(s.end));
      if (!(xb > xa)) return;
      const fill = STATE_COLOURS[s.state] || UNKNOWN_FILL, edge = STATE_EDGES[s.state] || UNKNOWN_EDGE;
      const hovered = this._hover && this._hover.index === i;
      if (!over) {
        ctx.globalAlpha = hovered ? 0.55 : 0.33;
        ctx.fillStyle = fill;
        ctx.fillRect(xa, L.y0, xb - xa, bottom - L.y0);
        ctx.globalAlpha = 1;
        return;
      }
      ctx.fillStyle = fill; // opaque header cell carries the label
      ctx.fillRect(xa, top, xb - xa, L.y0 - top);
      ctx.strokeStyle = edge; ctx.lineWidth = 1;
      ctx.setLineDash(s.state === "preliminary" ? [4, 3] : []); // still a guess: dashed
      ctx.strokeRect(Math.round(xa) + 0.5, top + 0.5, Math.max(0, Math.round(xb - xa) - 1), bottom - top - 1);
      ctx.setLineDash([]);
      this._bandLabel(ctx, s.label ?? "", xa, xb, (top + L.y0) / 2);
    });
    const sel = this.selected !== null ? this.skills[this.selected] : null;
    if (over && sel) {
      const xa = Math.max(L.x0, X(sel.start)), xb = Math.min(L.x1, X(sel.end));
      if (xb > xa) {
        ctx.strokeStyle = "#1b1b1b"; ctx.lineWidth = 2.5;
        ctx.strokeRect(xa + 1.25, top + 1.25, Math.max(0, xb - xa - 2.5), bottom - top - 2.5);
      }
    }
  }

  // Label centred in the header cell; shortened with an ellipsis, or left out when even
  // three characters do not fit (narrow bands stay readable through the tooltip).
  _bandLabel(ctx, label, xa, xb, yc) {
    const room = xb - xa - 6;
    let text = String(label);
    if (ctx.measureText(text).width > room) {
      let k = text.length - 1;
      while (k >= 3 && ctx.measureText(text.slice(0, k) + "…").width > room) k--;
      if (k < 3) return;
      text = text.slice(0, k) + "…";
    }
    ctx.fillStyle = "#1d2b26"; ctx.textAlign = "center"; ctx.textBaseline = "middle";
    ctx.fillText(text, (xa + xb) / 2, yc + 0.5);
  }

  _drawPanel(ctx, L, p, b, range) {
    const lo = range ? range.lo : p.gripper ? 0 : -p.minSpan / 2, hi = range ? range.hi : p.gripper ? 100 : p.minSpan / 2;
    const Y = (v) => b.y1 - ((v - lo) / (hi - lo)) * (b.y1 - b.y0);
    // y ticks and grid
    const step = niceStep(hi - lo, Math.max(2, Math.min(6, (b.y1 - b.y0) / 28)));
    ctx.textAlign = "right"; ctx.textBaseline = "middle";
    ctx.lineWidth = 1;
    for (let v = Math.ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step) {
      const y = Math.round(Y(v)) + 0.5;
      ctx.strokeStyle = Math.abs(v) < step * 1e-6 ? "#c8c8c8" : "#ececec"; // zero line stands out
      ctx.beginPath(); ctx.moveTo(L.x0, y); ctx.lineTo(L.x1, y); ctx.stroke();
      ctx.fillStyle = "#444";
      ctx.fillText(fmt(v, step), L.x0 - 5, y);
    }
    // rotated axis title
    ctx.save();
    ctx.translate(13, (b.y0 + b.y1) / 2); ctx.rotate(-Math.PI / 2);
    ctx.textAlign = "center"; ctx.fillStyle = "#222";
    ctx.fillText(ctx.measureText(p.title).width < b.y1 - b.y0 + 8 ? p.title : p.short, 0, 0);
    ctx.restore();

    ctx.save();
    ctx.beginPath(); ctx.rect(L.x0, b.y0, L.x1 - L.x0, b.y1 - b.y0); ctx.clip();
    if (p.gripper) this._drawGrasp(ctx, L, b);
    ctx.lineWidth = 1.25; ctx.lineJoin = "round";
    p.ch.forEach((c, j) => {
      ctx.strokeStyle = p.gripper ? "#333" : XYZ[j];
      this._series(ctx, L, this.cols[c], p.scale, Y);
    });
    ctx.restore();

    ctx.strokeStyle = "#9a9a9a"; ctx.lineWidth = 1;
    ctx.strokeRect(L.x0 + 0.5, Math.round(b.y0) + 0.5, L.x1 - L.x0 - 1, Math.round(b.y1 - b.y0) - 1);
    const entries = p.ch.map((c, j) => [p.names[j], p.gripper ? "#333" : XYZ[j], false]);
    if (p.gripper) entries.push(["grasp", GRASP_COLOUR, true]);
    this._legend(ctx, L.x1 - 6, b.y0 + 5, entries);
  }

  // One polyline per channel. With more samples than device-pixel columns each column
  // draws first -> min -> max -> last of its samples: O(n) work, O(width) path segments,
  // and spikes (contacts!) are never lost as they would be with plain subsampling.
  _series(ctx, L, a, scale, Y) {
    const n = this.n;
    if (!n) return;
    const w = L.x1 - L.x0, dpr = this.dpr, spp = L.span / (w * dpr);
    ctx.beginPath();
    let pen = false;
    if (spp <= 2) {
      for (let i = 0; i < n; i++) {
        const v = a[i];
        if (v !== v) { pen = false; continue; } // NaN: gap in the curve
        const x = L.x0 + (i / L.span) * w, y = Y(v * scale);
        if (pen) ctx.lineTo(x, y); else { ctx.moveTo(x, y); pen = true; }
      }
    } else {
      const nc = Math.ceil(n / spp);
      for (let c = 0; c < nc; c++) {
        const i0 = Math.floor(c * spp), i1 = Math.min(n, Math.floor((c + 1) * spp));
        let mn = Infinity, mx = -Infinity, first = NaN, last = NaN;
        for (let i = i0; i < i1; i++) {
          const v = a[i];
          if (v !== v) continue;
          if (first !== first) first = v;
          last = v;
          if (v < mn) mn = v;
          if (v > mx) mx = v;
        }
        if (first !== first) { pen = false; continue; }
        const x = L.x0 + (c + 0.5) / dpr;
        if (pen) ctx.lineTo(x, Y(first * scale)); else { ctx.moveTo(x, Y(first * scale)); pen = true; }
        ctx.lineTo(x, Y(mn * scale)); ctx.lineTo(x, Y(mx * scale)); ctx.lineTo(x, Y(last * scale));
      }
    }
    ctx.stroke();
  }

  // Grasp status as a bar along the bottom of the gripper strip: runs of grasp >= 0.5.
  _drawGrasp(ctx, L, b) {
    const g = this.cols[10], n = this.n, w = L.x1 - L.x0;
    ctx.fillStyle = GRASP_COLOUR;
    let s = -1;
    for (let i = 0; i <= n; i++) {
      const on = i < n && g[i] >= 0.5;
      if (on && s < 0) s = i;
      else if (!on && s >= 0) {
        const xa = L.x0 + (s / L.span) * w, xb = L.x0 + (i / L.span) * w;
        ctx.fillRect(xa, b.y1 - 7, Math.max(1, xb - xa), 6);
        s = -1;
      }
    }
  }

  _legend(ctx, xr, y, entries) {
    ctx.textAlign = "left"; ctx.textBaseline = "middle";
    const widths = entries.map(([t]) => ctx.measureText(t).width + 26);
    const total = widths.reduce((s, v) => s + v, 0) + 4;
    let x = xr - total;
    ctx.fillStyle = "rgba(255,255,255,0.85)";
    ctx.fillRect(x, y, total, 16);
    entries.forEach(([t, col, box], k) => {
      const yc = y + 8;
      ctx.fillStyle = col; ctx.strokeStyle = col; ctx.lineWidth = 2;
      if (box) ctx.fillRect(x + 6, yc - 3, 14, 6);
      else { ctx.beginPath(); ctx.moveTo(x + 6, yc); ctx.lineTo(x + 20, yc); ctx.stroke(); }
      ctx.fillStyle = "#222";
      ctx.fillText(t, x + 23, yc);
      x += widths[k];
    });
  }

  // ---- interaction ----------------------------------------------------------------
  _skillAt(e) {
    const L = this._layout;
    if (!L) return null;
    const r = this.canvas.getBoundingClientRect();
    const x = e.clientX - r.left, y = e.clientY - r.top;
    if (x < L.x0 || x > L.x1 || y < L.y0 - M.top || y > L.y1) return null;
    const i = ((x - L.x0) / (L.x1 - L.x0)) * L.span;
    for (let k = this.skills.length - 1; k >= 0; k--) { // last drawn is on top
      const s = this.skills[k];
      if (i >= s.start && i < s.end) return k;
    }
    return null;
  }

  _click(e) {
    const k = this._skillAt(e);
    if (k === null) return;
    this.select(k);
    for (const cb of this._selectCbs) cb(k, this.skills[k]);
  }

  _setHover(index, e) {
    const prev = this._hover ? this._hover.index : null;
    this._hover = index === null ? null : { index, event: e };
    this.canvas.style.cursor = index === null ? "" : "pointer";
    if (index === null) { this._tip.style.display = "none"; if (prev !== null) this._schedule(); return; }
    if (prev !== index) { this._fillTooltip(this.skills[index], index); this._schedule(); }
    this._tip.style.display = "block";
    // Fixed positioning next to the pointer, flipped at the window edges.
    const t = this._tip, pad = 14;
    let x = e.clientX + pad, y = e.clientY + pad;
    if (x + t.offsetWidth > window.innerWidth - 4) x = e.clientX - pad - t.offsetWidth;
    if (y + t.offsetHeight > window.innerHeight - 4) y = e.clientY - pad - t.offsetHeight;
    t.style.left = `${Math.max(4, x)}px`; t.style.top = `${Math.max(4, y)}px`;
  }

  _makeTooltip() {
    const t = document.createElement("div");
    Object.assign(t.style, {
      position: "fixed", display: "none", pointerEvents: "none", zIndex: 1000,
      background: "rgba(255,255,255,0.97)", border: "1px solid #bbb", borderRadius: "4px",
      boxShadow: "0 2px 8px rgba(0,0,0,0.18)", padding: "6px 8px", font: FONT, color: "#222",
      minWidth: "170px", lineHeight: "1.35",
    });
    document.body.appendChild(t);
    return t;
  }

  // Built from DOM nodes with textContent: labels come from the server/user, never HTML.
  _fillTooltip(s, index) {
    const t = this._tip, el = (tag, css, text) => {
      const d = document.createElement(tag);
      if (css) d.style.cssText = css;
      if (text !== undefined) d.textContent = text;
      return d;
    };
    t.replaceChildren();
    const head = el("div", "display:flex;align-items:center;gap:6px;font-weight:600;font-size:12px");
    head.append(el("span", `display:inline-block;width:10px;height:10px;border-radius:2px;background:${STATE_COLOURS[s.state] || UNKNOWN_FILL};border:1px solid ${STATE_EDGES[s.state] || UNKNOWN_EDGE}`),
      el("span", "", `${s.label ?? "?"}`));
    t.append(head);
    const sr = this.sampleRate, t0 = s.start / sr, t1 = s.end / sr;
    t.append(el("div", "color:#555", `${s.state ?? "unknown"}${s.edited ? " · edited" : ""}`));
    t.append(el("div", "color:#555", `samples ${s.start}–${s.end} · ${t0.toFixed(2)}–${t1.toFixed(2)} s (${(t1 - t0).toFixed(2)} s)`));
    const ranked = Object.entries(s.scores || {}).filter(([, v]) => Number.isFinite(v)).sort((a, b) => b[1] - a[1]).slice(0, 4);
    if (!ranked.length) return;
    const tab = el("table", "border-collapse:collapse;margin-top:4px;width:100%");
    // Bars relative to the shown range: decision scores need not lie in [0, 1].
    const hi = ranked[0][1], lo = Math.min(0, ranked[ranked.length - 1][1]), span = hi - lo || 1;
    for (const [name, v] of ranked) {
      const tr = el("tr", name === s.label ? "font-weight:600" : "");
      const bar = el("td", "width:60px;padding:1px 4px");
      bar.append(el("div", `height:6px;background:#7f8c8d;width:${Math.max(2, ((v - lo) / span) * 56)}px`));
      tr.append(el("td", "padding:1px 4px 1px 0", name), bar, el("td", "text-align:right;font-variant-numeric:tabular-nums", fmtScore(v)));
      tab.append(tr);
    }
    t.append(tab);
  }
}
