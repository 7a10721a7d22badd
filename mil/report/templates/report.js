/* mil verification report: sortable tables and interactive SVG plots (no libraries). */
(function () {
  "use strict";

  // ---- sortable tables: click a header; numbers sort numerically, "inf" last ----------
  function cellKey(td) {
    var raw = td.getAttribute("data-sort");
    var text = raw !== null ? raw : td.textContent.trim();
    if (text === "inf") return { n: Infinity };
    if (text === "-inf") return { n: -Infinity };
    var n = parseFloat(text);
    return (!isNaN(n) && /^[-+]?[0-9.eE+-]+$/.test(text)) ? { n: n } : { s: text.toLowerCase() };
  }
  function sortTable(table, col, th) {
    var body = table.tBodies[0];
    var rows = Array.prototype.slice.call(body.rows);
    var asc = !th.classList.contains("asc");
    Array.prototype.forEach.call(th.parentNode.children, function (h) {
      h.classList.remove("asc", "desc");
    });
    th.classList.add(asc ? "asc" : "desc");
    rows.sort(function (a, b) {
      var x = cellKey(a.cells[col]), y = cellKey(b.cells[col]);
      var r;
      if (x.n !== undefined && y.n !== undefined) r = x.n - y.n;
      else if (x.n !== undefined) r = -1;
      else if (y.n !== undefined) r = 1;
      else r = x.s < y.s ? -1 : x.s > y.s ? 1 : 0;
      return asc ? r : -r;
    });
    rows.forEach(function (r) { body.appendChild(r); });
  }
  function initSortable() {
    document.querySelectorAll("table.sortable").forEach(function (table) {
      var head = table.tHead && table.tHead.rows[0];
      if (!head) return;
      Array.prototype.forEach.call(head.cells, function (th, i) {
        th.addEventListener("click", function () { sortTable(table, i, th); });
      });
    });
  }

  // ---- plots ---------------------------------------------------------------------------
  var NS = "http://www.w3.org/2000/svg";
  var COLORS = ["#0969da", "#cf222e", "#1a7f37", "#8250df", "#bc4c00", "#57606a", "#0a7e8c"];
  var W = 560, H = 240, ML = 52, MR = 12, MT = 10, MB = 30;

  function el(name, attrs, parent) {
    var e = document.createElementNS(NS, name);
    for (var k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }
  function niceTicks(lo, hi, n) {
    if (!(hi > lo)) { hi = lo + 1; lo = lo - 1; }
    var span = hi - lo, step = Math.pow(10, Math.floor(Math.log10(span / n)));
    var err = span / n / step;
    step *= err >= 7.5 ? 10 : err >= 3.5 ? 5 : err >= 1.5 ? 2 : 1;
    var out = [];
    for (var v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step) out.push(+v.toFixed(10));
    return out;
  }
  function fmt(v) {
    if (v === null || v === undefined || isNaN(v)) return "–";
    var a = Math.abs(v);
    return a >= 100 ? v.toFixed(1) : a >= 10 ? v.toFixed(2) : v.toFixed(3);
  }

  function Plot(container, spec, group) {
    this.c = container; this.spec = spec; this.group = group;
    var title = document.createElement("div");
    title.className = "title";
    title.textContent = spec.title + (spec.unit ? " [" + spec.unit + "]" : "");
    container.appendChild(title);
    this.svg = el("svg", { viewBox: "0 0 " + W + " " + H, preserveAspectRatio: "none",
                           role: "img", "aria-label": spec.title }, container);
    var legend = document.createElement("div");
    legend.className = "legend";
    spec.series.forEach(function (s, i) {
      var span = document.createElement("span");
      var sw = document.createElement("i");
      sw.style.background = s.color || COLORS[i % COLORS.length];
      span.appendChild(sw);
      span.appendChild(document.createTextNode(s.name));
      legend.appendChild(span);
    });
    container.appendChild(legend);
    this.tip = document.createElement("div");
    this.tip.className = "tip";
    container.appendChild(this.tip);
    this.bind();
  }
  Plot.prototype.xRange = function () {
    var t = this.spec.t;
    return this.group.range || [t[0], t[t.length - 1]];
  };
  Plot.prototype.render = function () {
    var svg = this.svg, spec = this.spec, t = spec.t;
    while (svg.firstChild) svg.removeChild(svg.firstChild);
    var xr = this.xRange(), x0 = xr[0], x1 = xr[1];
    var lo = Infinity, hi = -Infinity;
    spec.series.forEach(function (s) {
      for (var i = 0; i < t.length; i++) {
        var y = s.y[i];
        if (y === null || t[i] < x0 || t[i] > x1) continue;
        if (y < lo) lo = y; if (y > hi) hi = y;
      }
    });
    if (spec.clip) { lo = Math.max(lo, spec.clip[0]); hi = Math.min(hi, spec.clip[1]); }
    if (!isFinite(lo)) { lo = 0; hi = 1; }
    var pad = (hi - lo) * 0.06 || 0.5; lo -= pad; hi += pad;
    var sx = function (v) { return ML + (v - x0) / (x1 - x0 || 1) * (W - ML - MR); };
    var sy = function (v) { return MT + (hi - v) / (hi - lo) * (H - MT - MB); };
    this.sx = sx; this.x0 = x0; this.x1 = x1;
    var axes = el("g", { "font-size": "11", fill: "#57606a" }, svg);
    niceTicks(lo, hi, 5).forEach(function (v) {
      el("line", { x1: ML, x2: W - MR, y1: sy(v), y2: sy(v), stroke: "#eaeef2" }, axes);
      var tx = el("text", { x: ML - 5, y: sy(v) + 4, "text-anchor": "end" }, axes);
      tx.textContent = fmt(v).replace(/\.?0+$/, "") || "0";
    });
    niceTicks(x0, x1, 8).forEach(function (v) {
      el("line", { x1: sx(v), x2: sx(v), y1: MT, y2: H - MB, stroke: "#eaeef2" }, axes);
      var tx = el("text", { x: sx(v), y: H - MB + 14, "text-anchor": "middle" }, axes);
      tx.textContent = String(+v.toFixed(6));
    });
    var xl = el("text", { x: W - MR, y: H - 4, "text-anchor": "end" }, axes);
    xl.textContent = "t [s]";
    el("rect", { x: ML, y: MT, width: W - ML - MR, height: H - MT - MB, fill: "none",
                 stroke: "#d0d7de" }, svg);
    (spec.markers || []).forEach(function (m) {
      if (m.x < x0 || m.x > x1) return;
      el("line", { x1: sx(m.x), x2: sx(m.x), y1: MT, y2: H - MB, stroke: "#8c959f",
                   "stroke-dasharray": "4 3" }, svg);
      var tx = el("text", { x: sx(m.x) + 3, y: MT + 11, "font-size": "11", fill: "#57606a" }, svg);
      tx.textContent = m.label;
    });
    (spec.hlines || []).forEach(function (m) {
      if (m.y < lo || m.y > hi) return;
      el("line", { x1: ML, x2: W - MR, y1: sy(m.y), y2: sy(m.y), stroke: "#cf222e",
                   "stroke-dasharray": "2 3" }, svg);
      var tx = el("text", { x: W - MR - 3, y: sy(m.y) - 3, "font-size": "11", fill: "#cf222e",
                            "text-anchor": "end" }, svg);
      tx.textContent = m.label;
    });
    var clipId = "c" + Math.random().toString(36).slice(2);
    var defs = el("defs", {}, svg);
    var cp = el("clipPath", { id: clipId }, defs);
    el("rect", { x: ML, y: MT, width: W - ML - MR, height: H - MT - MB }, cp);
    var lines = el("g", { "clip-path": "url(#" + clipId + ")" }, svg);
    spec.series.forEach(function (s, k) {
      var d = "", pen = false;
      for (var i = 0; i < t.length; i++) {
        var y = s.y[i];
        if (y === null || t[i] < x0 - 1e-9 || t[i] > x1 + 1e-9) { pen = false; continue; }
        var yy = Math.max(-1e4, Math.min(1e4, sy(y)));
        d += (pen ? "L" : "M") + sx(t[i]).toFixed(1) + " " + yy.toFixed(1);
        pen = true;
      }
      el("path", { d: d, fill: "none", stroke: s.color || COLORS[k % COLORS.length],
                   "stroke-width": "1.6", "stroke-dasharray": s.dash || "",
                   "vector-effect": "non-scaling-stroke" }, lines);
    });
    this.cursor = el("line", { y1: MT, y2: H - MB, stroke: "#24292f", "stroke-width": "0.8",
                               visibility: "hidden" }, svg);
    this.sel = el("rect", { y: MT, height: H - MT - MB, fill: "rgba(9,105,218,.15)",
                            visibility: "hidden" }, svg);
  };
  Plot.prototype.tAt = function (evt) {
    var r = this.svg.getBoundingClientRect();
    var px = (evt.clientX - r.left) / r.width * W;
    return this.x0 + (px - ML) / (W - ML - MR) * (this.x1 - this.x0);
  };
  Plot.prototype.hover = function (tv) {
    var t = this.spec.t, best = 0;
    for (var i = 1; i < t.length; i++) if (Math.abs(t[i] - tv) < Math.abs(t[best] - tv)) best = i;
    if (tv === null || t[best] < this.x0 || t[best] > this.x1) {
      this.cursor.setAttribute("visibility", "hidden"); this.tip.style.display = "none"; return;
    }
    var x = this.sx(t[best]);
    this.cursor.setAttribute("x1", x); this.cursor.setAttribute("x2", x);
    this.cursor.setAttribute("visibility", "visible");
    var lines = ["t = " + t[best].toFixed(2) + " s"];
    this.spec.series.forEach(function (s) { lines.push(s.name + ": " + fmt(s.y[best])); });
    this.tip.textContent = "";
    var self = this;
    lines.forEach(function (l, i) {
      if (i) self.tip.appendChild(document.createElement("br"));
      self.tip.appendChild(document.createTextNode(l));
    });
    var r = this.svg.getBoundingClientRect();
    var left = x / W * r.width + 14;
    if (left > r.width - 160) left = x / W * r.width - 170;
    this.tip.style.left = left + "px"; this.tip.style.top = "36px";
    this.tip.style.display = "block";
  };
  Plot.prototype.bind = function () {
    var self = this, start = null;
    this.svg.addEventListener("mousemove", function (e) {
      var tv = self.tAt(e);
      self.group.plots.forEach(function (p) { p.hover(tv); });
      if (start !== null) {
        var a = self.sx(Math.min(start, tv)), b = self.sx(Math.max(start, tv));
        self.sel.setAttribute("x", a); self.sel.setAttribute("width", Math.max(0, b - a));
        self.sel.setAttribute("visibility", "visible");
      }
    });
    this.svg.addEventListener("mouseleave", function () {
      self.group.plots.forEach(function (p) { p.hover(null); });
    });
    this.svg.addEventListener("mousedown", function (e) { start = self.tAt(e); e.preventDefault(); });
    window.addEventListener("mouseup", function (e) {
      if (start === null) return;
      var end = self.tAt(e), a = Math.min(start, end), b = Math.max(start, end);
      start = null;
      self.sel.setAttribute("visibility", "hidden");
      if (b - a > 0.1) { self.group.range = [a, b]; self.group.plots.forEach(function (p) { p.render(); }); }
    });
    this.svg.addEventListener("dblclick", function () {
      self.group.range = null; self.group.plots.forEach(function (p) { p.render(); });
    });
  };

  function initPlots() {
    var node = document.getElementById("mil-plot-data");
    if (!node) return;
    var data = JSON.parse(node.textContent);
    data.groups.forEach(function (g) {
      var host = document.getElementById(g.id);
      if (!host) return;
      var group = { plots: [], range: null };
      g.plots.forEach(function (spec) {
        var div = document.createElement("div");
        div.className = "plot";
        host.appendChild(div);
        var p = new Plot(div, spec, group);
        group.plots.push(p);
        p.render();
      });
    });
  }

  function init() { initSortable(); initPlots(); }
  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", init);
  else init();
})();
