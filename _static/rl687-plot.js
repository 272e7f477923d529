/* rl687's interactive figures and its explorer: plain SVG, no library, nothing fetched.
 *
 * A curve figure of the report puts its numbers in the page (rl687/report/interactive.py):
 * this script draws them again inside the figure, above its caption, and hides the PNG on
 * screen (print shows the PNG: _static/rl687.css). Hovering a curve, or moving along it
 * with the arrow keys, names its setting and gives the episode's mean and 95% interval;
 * a legend entry is a button that hides or shows its curve.
 *
 * The explorer (rl687/report/pages/explorer.py) holds every run's returns of every
 * setting the report ran. For the settings the reader picks, it computes what the
 * static figures plot (rl687.report.figures.curve_series): each run's mean over its last
 * w episodes, their mean over the m runs with the interval mean ± t(0.975, m-1) s/√m
 * clipped to the returns the environment can give, cut at the first episode on which
 * a run diverged, where an ✗ marks it.
 */
(function () {
  "use strict";

  // matplotlib's default colours, as the PNG figures use them
  var COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"];
  var SVG = "http://www.w3.org/2000/svg";
  var W = 640, H = 360, M = {left: 64, right: 16, top: 14, bottom: 46};
  var HINT = "Hover a curve, or focus the figure and use the arrow keys, " +
             "for an episode's mean and 95% interval.";

  function el(name, attrs, parent) {
    var node = document.createElementNS(SVG, name);
    for (var k in attrs) node.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(node);
    return node;
  }

  function html(name, attrs, parent, text) {
    var node = document.createElement(name);
    for (var k in attrs) node.setAttribute(k, attrs[k]);
    if (text !== undefined) node.textContent = text;
    if (parent) parent.appendChild(node);
    return node;
  }

  function ok(v) { return v !== null && v !== undefined && isFinite(v); }

  // A number as the readout writes it: two decimals.
  function fmt(v) { return ok(v) ? v.toFixed(2) : "–"; }

  // Round steps of 1, 2 or 5 times a power of ten, about `count` of them over [lo, hi].
  function ticks(lo, hi, count) {
    if (!(hi > lo)) { hi = lo + 1; lo = lo - 1; }
    var raw = (hi - lo) / count, mag = Math.pow(10, Math.floor(Math.log10(raw)));
    var step = [1, 2, 5, 10].map(function (f) { return f * mag; })
      .find(function (s) { return s >= raw; });
    var out = [];
    for (var t = Math.ceil(lo / step) * step; t <= hi + step * 1e-9; t += step) {
      out.push(Math.abs(t) < step * 1e-9 ? 0 : t);
    }
    return out;
  }

  function tickText(t) {
    var a = Math.abs(t);
    if (a >= 1e5) return t.toExponential(1).replace("e+", "e");
    return String(Math.round(t * 1e6) / 1e6);
  }

  /* A chart of curves: spec = {title, xlabel, ylabel, swap, series: [{name, note, runs,
   * start, mean, low, high, first}]}. Episode i of a series is start + i. With swap the
   * mean is on the x axis and the episode on the y axis (the learning curve). */
  function Chart(root, spec) {
    this.root = root;
    this.spec = spec;
    this.hidden = {};
    this.focus = null;  // [series index, point index] of the readout
    root.classList.add("rl687-chart");
    root.innerHTML = "";
    this.legend = html("div", {"class": "rl687-legend", role: "group",
                               "aria-label": "settings: a button hides or shows a curve"}, root);
    var box = html("div", {"class": "rl687-plot"}, root);
    this.svg = el("svg", {viewBox: "0 0 " + W + " " + H, role: "img", tabindex: "0",
                          "aria-label": spec.title + ": arrow keys move along a curve"}, box);
    this.tip = html("div", {"class": "rl687-tip", hidden: ""}, box);
    this.readout = html("p", {"class": "rl687-readout", "aria-live": "polite"}, root, HINT);
    var self = this;
    this.svg.addEventListener("mousemove", function (e) { self.hover(e); });
    this.svg.addEventListener("mouseleave", function () { self.show(null); });
    this.svg.addEventListener("keydown", function (e) { self.key(e); });
    root.rl687 = this;
    this.draw();
  }

  Chart.prototype.visible = function () {
    var self = this;
    return this.spec.series.map(function (s, i) { return i; })
      .filter(function (i) { return !self.hidden[i]; });
  };

  // The point i of series s in data coordinates: [x, y].
  Chart.prototype.point = function (s, i, which) {
    var v = s[which || "mean"][i], e = s.start + i;
    return this.spec.swap ? [v, e] : [e, v];
  };

  Chart.prototype.draw = function () {
    var spec = this.spec, self = this, svg = this.svg;
    while (svg.firstChild) svg.removeChild(svg.firstChild);
    this.tip.hidden = true;  // a redraw moves the points: the readout is shown again, or not
    var xs = [], ys = [];
    this.visible().forEach(function (k) {
      var s = spec.series[k];
      for (var i = 0; i < s.mean.length; i++) {
        ["mean", "low", "high"].forEach(function (w) {
          var p = self.point(s, i, w);
          if (ok(p[0]) && ok(p[1])) { xs.push(p[0]); ys.push(p[1]); }
        });
      }
      if (s.first !== null && !spec.swap) xs.push(s.first);
    });
    if (!xs.length) { xs = [0, 1]; ys = [0, 1]; }
    var x0 = Math.min.apply(null, xs), x1 = Math.max.apply(null, xs);
    var y0 = Math.min.apply(null, ys), y1 = Math.max.apply(null, ys);
    var pad = (y1 - y0) * 0.04 || 1;
    y0 -= pad; y1 += pad;
    var px = function (x) { return M.left + (x - x0) / ((x1 - x0) || 1) * (W - M.left - M.right); };
    var py = function (y) { return H - M.bottom - (y - y0) / ((y1 - y0) || 1) * (H - M.top - M.bottom); };
    this.px = px; this.py = py;
    this.ix = function (X) { return x0 + (X - M.left) / (W - M.left - M.right) * ((x1 - x0) || 1); };
    // axes, grid and ticks
    var g = el("g", {"class": "rl687-axes"}, svg);
    ticks(x0, x1, 6).forEach(function (t) {
      el("line", {x1: px(t), x2: px(t), y1: M.top, y2: H - M.bottom, "class": "rl687-grid"}, g);
      el("text", {x: px(t), y: H - M.bottom + 16, "text-anchor": "middle"}, g).textContent = tickText(t);
    });
    ticks(y0, y1, 5).forEach(function (t) {
      el("line", {x1: M.left, x2: W - M.right, y1: py(t), y2: py(t), "class": "rl687-grid"}, g);
      el("text", {x: M.left - 6, y: py(t) + 4, "text-anchor": "end"}, g).textContent = tickText(t);
    });
    el("rect", {x: M.left, y: M.top, width: W - M.left - M.right, height: H - M.top - M.bottom,
                "class": "rl687-frame"}, g);
    el("text", {x: (M.left + W - M.right) / 2, y: H - 8, "text-anchor": "middle"}, g)
      .textContent = spec.xlabel;
    el("text", {x: 14, y: (M.top + H - M.bottom) / 2, "text-anchor": "middle",
                transform: "rotate(-90 14 " + (M.top + H - M.bottom) / 2 + ")"}, g)
      .textContent = spec.ylabel;
    // bands, then lines, then the marks of divergence
    var layer = el("g", {"clip-path": "none"}, svg);
    spec.series.forEach(function (s, k) {
      if (self.hidden[k]) return;
      var color = COLORS[k % 10], band = "", line = "", upper = [], lower = [];
      var flush = function () {
        if (upper.length) band += "M" + upper.join("L") + "L" + lower.reverse().join("L") + "Z";
        upper = []; lower = [];
      };
      for (var i = 0; i < s.mean.length; i++) {
        var lo = self.point(s, i, "low"), hi = self.point(s, i, "high");
        if (ok(lo[0]) && ok(lo[1]) && ok(hi[0]) && ok(hi[1])) {
          lower.push(px(lo[0]).toFixed(1) + "," + py(lo[1]).toFixed(1));
          upper.push(px(hi[0]).toFixed(1) + "," + py(hi[1]).toFixed(1));
        } else flush();
        var p = self.point(s, i);
        if (ok(p[0]) && ok(p[1])) {
          line += (line && ok(s.mean[i - 1]) ? "L" : "M") + px(p[0]).toFixed(1) + "," + py(p[1]).toFixed(1);
        }
      }
      flush();
      if (band) el("path", {d: band, fill: color, "fill-opacity": 0.2, stroke: "none"}, layer);
      if (line) {
        el("path", {d: line, fill: "none", stroke: color, "stroke-width": 1.5,
                    "class": "rl687-line", "data-setting": s.name}, layer);
      }
      if (s.first !== null) {
        var n = s.mean.length, last = n ? self.point(s, n - 1) : null, X, Y;
        if (spec.swap) { X = last ? px(last[0]) : M.left; Y = last ? py(last[1]) : H - M.bottom; }
        else { X = px(s.first); Y = last && ok(last[1]) ? py(last[1]) : H - M.bottom - 8; }
        var mark = el("text", {x: X, y: Y + 5, "text-anchor": "middle", fill: color,
                               "class": "rl687-diverged"}, layer);
        mark.textContent = "✗";
        el("title", {}, mark).textContent = s.name + ": first diverged at episode " + s.first;
      }
    });
    this.marker = el("circle", {r: 4, "class": "rl687-marker", visibility: "hidden"}, svg);
    this.drawLegend();
  };

  Chart.prototype.drawLegend = function () {
    var self = this, spec = this.spec;
    this.legend.innerHTML = "";
    var runs = spec.series.map(function (s) { return s.runs; });
    var same = runs.every(function (r) { return r === runs[0]; });
    html("span", {"class": "rl687-legend-title"}, this.legend,
         same && runs.length ? "mean of " + runs[0] + " runs, 95% interval:" : "mean, 95% interval:");
    spec.series.forEach(function (s, k) {
      var b = html("button", {type: "button", "class": "rl687-key",
                              "aria-pressed": self.hidden[k] ? "false" : "true"}, self.legend);
      var sw = html("span", {"class": "rl687-swatch"}, b);
      sw.style.background = COLORS[k % 10];
      html("span", {}, b, s.name + (same ? "" : " (" + s.runs + " runs)") +
           (s.note ? " " + s.note : ""));
      b.addEventListener("click", function () {
        self.hidden[k] = !self.hidden[k];
        if (self.focus && self.hidden[self.focus[0]]) self.focus = null;
        self.draw();
        self.show(self.focus);
      });
    });
  };

  // The point nearest the pointer, among the visible curves: [series, index] or null.
  Chart.prototype.nearest = function (X, Y) {
    var best = null, dist = Infinity, self = this;
    this.visible().forEach(function (k) {
      var s = self.spec.series[k];
      for (var i = 0; i < s.mean.length; i++) {
        var p = self.point(s, i);
        if (!ok(p[0]) || !ok(p[1])) continue;
        var dx = self.px(p[0]) - X, dy = self.py(p[1]) - Y, d = dx * dx + dy * dy;
        if (d < dist) { dist = d; best = [k, i]; }
      }
    });
    return best;
  };

  Chart.prototype.hover = function (e) {
    var r = this.svg.getBoundingClientRect();
    var X = (e.clientX - r.left) / r.width * W, Y = (e.clientY - r.top) / r.height * H;
    this.show(this.nearest(X, Y));
  };

  Chart.prototype.key = function (e) {
    var vis = this.visible();
    if (!vis.length) return;
    var f = this.focus || [vis[0], 0], s = this.spec.series[f[0]];
    if (e.key === "ArrowRight") f = [f[0], Math.min(f[1] + 1, s.mean.length - 1)];
    else if (e.key === "ArrowLeft") f = [f[0], Math.max(f[1] - 1, 0)];
    else if (e.key === "ArrowUp" || e.key === "ArrowDown") {
      var j = (vis.indexOf(f[0]) + (e.key === "ArrowUp" ? 1 : vis.length - 1)) % vis.length;
      f = [vis[j], Math.min(f[1], this.spec.series[vis[j]].mean.length - 1)];
    } else if (e.key === "Home") f = [f[0], 0];
    else if (e.key === "End") f = [f[0], s.mean.length - 1];
    else return;
    e.preventDefault();
    this.show(f[1] >= 0 ? f : null);
  };

  // What the readout says of point i of series k.
  Chart.prototype.text = function (k, i) {
    var s = this.spec.series[k];
    return s.name + ", episode " + (s.start + i) + ": mean " + fmt(s.mean[i]) +
      ", 95% interval [" + fmt(s.low[i]) + ", " + fmt(s.high[i]) + "], " + s.runs + " runs";
  };

  Chart.prototype.show = function (f) {
    this.focus = f;
    if (!f) {
      this.marker.setAttribute("visibility", "hidden");
      this.tip.hidden = true;
      return;
    }
    var s = this.spec.series[f[0]], p = this.point(s, f[1]);
    var X = this.px(p[0]), Y = this.py(p[1]), text = this.text(f[0], f[1]);
    this.marker.setAttribute("cx", X);
    this.marker.setAttribute("cy", Y);
    this.marker.setAttribute("stroke", COLORS[f[0] % 10]);
    this.marker.setAttribute("visibility", "visible");
    this.readout.textContent = text;
    this.tip.textContent = text;
    this.tip.hidden = false;
    // beside the point, on the side with room
    this.tip.style.left = (X / W * 100) + "%";
    this.tip.style.top = (Y / H * 100) + "%";
    // left of the point on the right half, below it near the top (clear of the legend)
    this.tip.style.transform = "translate(" + (X > W * 0.4 ? "calc(-100% - 12px)" : "12px") +
      ", " + (Y < H * 0.35 ? "12px" : "calc(-100% - 8px)") + ")";
  };

  // -- the figures of the pages ---------------------------------------------------------

  // The data of a <script data-encoding="gzip+base64">: JSON, gzip, base64 (interactive.py).
  function unpack(holder) {
    var bytes = Uint8Array.from(atob(holder.textContent.trim()), function (c) {
      return c.charCodeAt(0);
    });
    var stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
    return new Response(stream).json();
  }

  function figures() {
    document.querySelectorAll(".rl687-chart-data").forEach(function (holder) {
      var figure = document.getElementById(holder.getAttribute("data-figure"));
      var data = holder.querySelector("script");
      if (!figure || !data) return;
      unpack(data).then(function (spec) { figureChart(figure, spec); });
    });
  }

  function figureChart(figure, spec) {
    var live = html("div", {"class": "rl687-live"});
    var caption = figure.querySelector("figcaption");
    if (caption) caption.parentNode.insertBefore(live, caption);
    else figure.appendChild(live);
    figure.classList.add("rl687-interactive");
    figure.querySelectorAll("img").forEach(function (img) { img.classList.add("rl687-static"); });
    new Chart(live, spec);
  }

  // -- the explorer -----------------------------------------------------------------------

  // What the static figures plot of one setting, for the window w (curve_series).
  function curve(setting, w, t, bounds) {
    var runs = setting.returns, m = runs.length;
    var n = Math.min.apply(null, runs.map(function (r) { return r.length; }));
    var smoothed = runs.map(function (r) {
      var out = new Array(n), c = new Array(n), sum = 0;
      for (var e = 0; e < n; e++) {
        sum += r[e];
        c[e] = sum;
        // the raw return for w = 1, as the figures take it (no running sum)
        out[e] = w === 1 ? r[e] : (c[e] - (e >= w ? c[e - w] : 0)) / Math.min(e + 1, w);
      }
      return out;
    });
    var mean = [], low = [], high = [], q = t[m - 1];
    for (var e = 0; e < n; e++) {
      var s = 0;
      for (var j = 0; j < m; j++) s += smoothed[j][e];
      var mu = s / m, v = 0;
      for (j = 0; j < m; j++) v += (smoothed[j][e] - mu) * (smoothed[j][e] - mu);
      var half = m >= 2 ? q * Math.sqrt(v / (m - 1)) / Math.sqrt(m) : NaN;
      mean.push(mu);
      low.push(Math.min(Math.max(mu - half, bounds[0]), bounds[1]));
      high.push(Math.min(Math.max(mu + half, bounds[0]), bounds[1]));
    }
    var firsts = setting.diverged.filter(function (d) { return d !== null; });
    return {name: setting.name, note: setting.note, runs: m, start: 1, mean: mean,
            low: low, high: high,
            first: firsts.length ? Math.min.apply(null, firsts) : null};
  }

  function csv(series) {
    var lines = ["setting,episode,mean,lower,upper,runs"];
    series.forEach(function (s) {
      var name = '"' + s.name.replace(/"/g, '""') + '"';
      for (var i = 0; i < s.mean.length; i++) {
        lines.push([name, s.start + i, s.mean[i], s.low[i], s.high[i], s.runs].join(","));
      }
    });
    return lines.join("\n") + "\n";
  }

  function Explorer(root, data) {
    this.root = root;
    this.data = data;
    this.pinned = [];  // indices of the settings kept on the axes
    this.smooth = Number(root.getAttribute("data-smooth")) || 1;
    root.innerHTML = "";
    var self = this;
    var form = html("form", {"class": "rl687-controls", "aria-label": "choose a setting"}, root);
    form.addEventListener("submit", function (e) { e.preventDefault(); });
    this.form = form;
    this.env = this.select(form, "environment", "rl687-env");
    this.algo = this.select(form, "algorithm", "rl687-algo");
    this.params = html("span", {"class": "rl687-params"}, form);
    this.window = this.select(form, "smoothing: each run's mean over its last", "rl687-smooth");
    data.smoothing.forEach(function (w) {
      html("option", {value: w}, self.window, w === 1 ? "1 episode (raw)" : w + " episodes");
    });
    this.window.value = String(this.smooth);
    var keep = html("button", {type: "button", id: "rl687-keep"}, form,
                    "Keep this setting on the figure");
    this.status = html("p", {"class": "rl687-status", "aria-live": "polite"}, root);
    this.list = html("ul", {"class": "rl687-kept", "aria-label": "settings on the figure"}, root);
    this.chart = html("div", {id: "rl687-explorer-chart"}, root);
    this.download = html("a", {"class": "rl687-csv", download: "rl687-explorer.csv"}, root,
                         "The plotted data as CSV");
    var envs = {};
    data.settings.forEach(function (s) { envs[s.env] = true; });
    Object.keys(envs).forEach(function (e) {
      html("option", {value: e}, self.env, data.envs[e].name);
    });
    this.env.addEventListener("change", function () { self.fillAlgos(); self.pick(null); });
    this.algo.addEventListener("change", function () { self.fillParams(); self.pick(null); });
    this.window.addEventListener("change", function () {
      self.smooth = Number(self.window.value);
      self.draw();
    });
    keep.addEventListener("click", function () {
      if (self.current !== null && self.pinned.indexOf(self.current) < 0) {
        self.pinned.push(self.current);
        self.draw();
      }
    });
    this.fillAlgos();
    this.pick(null);
  }

  Explorer.prototype.select = function (parent, label, id) {
    var wrap = html("label", {"for": id}, parent);
    html("span", {}, wrap, label + " ");
    return html("select", {id: id}, wrap);
  };

  Explorer.prototype.settingsHere = function () {
    var env = this.env.value, algo = this.algo.value;
    return this.data.settings.map(function (s, i) { return i; }).filter(function (i) {
      var s = this.data.settings[i];
      return s.env === env && s.algo === algo;
    }, this);
  };

  Explorer.prototype.fillAlgos = function () {
    var self = this, env = this.env.value, seen = {};
    this.algo.innerHTML = "";
    this.data.settings.forEach(function (s) {
      if (s.env === env && !seen[s.algo]) {
        seen[s.algo] = true;
        html("option", {value: s.algo}, self.algo, self.data.algos[s.algo].title);
      }
    });
    this.fillParams();
  };

  // A select per swept parameter, with every value the report ran of it here.
  Explorer.prototype.fillParams = function () {
    var self = this, algo = this.data.algos[this.algo.value], here = this.settingsHere();
    this.params.innerHTML = "";
    this.selects = {};
    algo.params.forEach(function (p) {
      var values = [];
      here.forEach(function (i) {
        var v = self.data.settings[i].values[p.field];
        if (values.indexOf(v) < 0) values.push(v);
      });
      values.sort(function (a, b) { return a - b; });
      var sel = self.select(self.params, p.symbol, "rl687-param-" + p.field);
      values.forEach(function (v) { html("option", {value: String(v)}, sel, String(v)); });
      sel.addEventListener("change", function () { self.pick(p.field); });
      self.selects[p.field] = sel;
    });
    // the page's settings come base first: start from it
    if (here.length) {
      var base = this.data.settings[here[0]].values;
      Object.keys(this.selects).forEach(function (f) { self.selects[f].value = String(base[f]); });
    }
  };

  /* The setting the selects name. The report sweeps one parameter at a time around a
   * base setting, so not every combination was run: after `changed` is set, the
   * setting with that value that agrees with most of the other selects is picked,
   * and the selects show it. */
  Explorer.prototype.pick = function (changed) {
    var self = this, here = this.settingsHere(), fields = Object.keys(this.selects);
    var want = {};
    fields.forEach(function (f) { want[f] = Number(self.selects[f].value); });
    var best = null, score = -1;
    here.forEach(function (i) {
      var v = self.data.settings[i].values;
      if (changed && v[changed] !== want[changed]) return;
      var sc = fields.filter(function (f) { return v[f] === want[f]; }).length;
      if (sc > score) { score = sc; best = i; }
    });
    this.current = best;
    if (best !== null) {
      var v = this.data.settings[best].values;
      fields.forEach(function (f) { self.selects[f].value = String(v[f]); });
      if (changed && score < fields.length) {
        this.status.textContent = "The report ran " + this.data.settings[best].name +
          " (one parameter at a time around the base setting).";
      } else this.status.textContent = "";
    }
    this.draw();
  };

  Explorer.prototype.draw = function () {
    var self = this, data = this.data, shown = this.pinned.slice();
    if (this.current !== null && shown.indexOf(this.current) < 0) shown.push(this.current);
    var series = shown.map(function (i) {
      var s = data.settings[i];
      var c = curve(s, self.smooth, data.t, data.envs[s.env].bounds);
      if (shown.some(function (j) { return data.settings[j].env !== s.env || data.settings[j].algo !== s.algo; })) {
        c.name = data.algos[s.algo].title + " on " + data.envs[s.env].name + ", " + c.name;
      }
      return c;
    });
    this.series = series;
    this.shown = shown;
    this.list.innerHTML = "";
    this.pinned.forEach(function (i, k) {
      var li = html("li", {}, self.list, series[k].name + " (" + series[k].runs + " runs) ");
      var b = html("button", {type: "button", "class": "rl687-remove"}, li, "Remove");
      b.setAttribute("aria-label", "Remove " + series[k].name);
      b.addEventListener("click", function () {
        self.pinned.splice(self.pinned.indexOf(i), 1);
        self.draw();
      });
    });
    var w = this.smooth;
    var spec = {title: "Return per episode of the chosen settings", xlabel: "episode",
                ylabel: w === 1 ? "return" : "return, mean of the last " + w + " episodes",
                swap: false, series: series};
    if (this.view) {
      // other curves: nothing hidden, and the readout starts again
      this.view.spec = spec;
      this.view.hidden = {};
      this.view.focus = null;
      this.view.readout.textContent = HINT;
      this.view.draw();
    } else this.view = new Chart(this.chart, spec);
    if (this.url) URL.revokeObjectURL(this.url);
    this.url = URL.createObjectURL(new Blob([csv(series)], {type: "text/csv"}));
    this.download.href = this.url;
  };

  function explorer() {
    var root = document.getElementById("rl687-explorer");
    var holder = document.getElementById("rl687-explorer-data");
    if (!root || !holder) return;
    unpack(holder).then(function (data) {
      root.rl687 = new Explorer(root, data);
      root.setAttribute("data-ready", "true");
    });
  }

  function start() { figures(); explorer(); }
  window.RL687 = {Chart: Chart, curve: curve};
  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start);
  else start();
})();
