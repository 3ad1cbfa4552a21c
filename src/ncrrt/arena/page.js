// ncrrt arena: the page's own code. Reads the embedded database (gzip + base64 JSON),
// builds Vega-Lite specifications from the controls and draws them with Vega.
(function () {
  "use strict";
  const Z95 = 1.959963984540054;
  const A = (window.arena = { redraws: 0, views: {}, stats: {}, ready: null, drawMs: {} });
  const $ = (id) => document.getElementById(id);
  const TABS = [
    ["performance", "Performance"],
    ["success", "Success & time to success"],
    ["tests", "Tests vs baseline"],
    ["progress", "Progress"],
    ["regression", "Across versions"],
    ["runs", "Runs on the map"],
    ["setup", "Setup"],
  ];
  let D = null; // the database
  const S = {}; // the state of the controls

  function fail(msg) {
    console.error(msg);
    const p = document.createElement("p");
    p.textContent = String(msg);
    $("errors").appendChild(p);
  }

  // ---------------------------------------------------------------- statistics
  function wilson(k, n) {
    if (!n) return [NaN, NaN];
    const z2 = Z95 * Z95, p = k / n;
    const c = (p + z2 / (2 * n)) / (1 + z2 / n);
    const h = (Z95 * Math.sqrt((p * (1 - p)) / n + z2 / (4 * n * n))) / (1 + z2 / n);
    // k = 0 or k = n: the bound is 0 or 1 exactly (rounding leaves 1e-17)
    return [k === 0 ? 0 : Math.max(0, c - h), k === n ? 1 : Math.min(1, c + h)];
  }
  const logFact = [0];
  function lf(n) {
    for (let i = logFact.length; i <= n; i++) logFact.push(logFact[i - 1] + Math.log(i));
    return logFact[n];
  }
  // two-sided Fisher exact test of [[a, b], [c, d]]: the tables with the same margins no
  // more likely than the one seen (scipy's rule, relative tolerance 1e-7)
  function fisher(a, b, c, d) {
    const r1 = a + b, r2 = c + d, c1 = a + c, n = r1 + r2;
    const lp = (x) => lf(r1) + lf(r2) + lf(c1) + lf(n - c1) - lf(n) - lf(x) - lf(r1 - x) - lf(c1 - x) - lf(r2 - c1 + x);
    const lo = Math.max(0, c1 - r2), hi = Math.min(r1, c1);
    const obs = lp(a);
    let p = 0;
    for (let x = lo; x <= hi; x++) {
      const l = lp(x);
      if (l <= obs + 1e-7) p += Math.exp(l);
    }
    return Math.min(1, p);
  }
  function erfc(x) {
    // Numerical Recipes' erfcc: fractional error below 1.2e-7
    const z = Math.abs(x), t = 1 / (1 + 0.5 * z);
    const r = t * Math.exp(-z * z - 1.26551223 + t * (1.00002368 + t * (0.37409196 + t * (0.09678418 +
      t * (-0.18628806 + t * (0.27886807 + t * (-1.13520398 + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277)))))))));
    return x >= 0 ? r : 2 - r;
  }
  // Mann-Whitney U test (normal approximation, tie and continuity corrections, two-sided)
  // and Cliff's delta, P(X > Y) - P(X < Y)
  function mannWhitney(x, y) {
    const n1 = x.length, n2 = y.length, n = n1 + n2;
    if (!n1 || !n2) return { p: NaN, delta: NaN, u: NaN };
    const all = x.map((v) => [v, 0]).concat(y.map((v) => [v, 1])).sort((p, q) => p[0] - q[0]);
    let r1 = 0, ties = 0;
    for (let i = 0; i < n; ) {
      let j = i;
      while (j + 1 < n && all[j + 1][0] === all[i][0]) j++;
      const rank = (i + j + 2) / 2, t = j - i + 1;
      ties += t * t * t - t;
      for (let k = i; k <= j; k++) if (all[k][1] === 0) r1 += rank;
      i = j + 1;
    }
    const u = r1 - (n1 * (n1 + 1)) / 2, mu = (n1 * n2) / 2;
    const sd = Math.sqrt(((n1 * n2) / 12) * (n + 1 - ties / (n * (n - 1))));
    const delta = (2 * u) / (n1 * n2) - 1;
    if (!(sd > 0)) return { p: 1, delta, u };
    const z = (Math.abs(u - mu) - 0.5) / sd;
    return { p: Math.min(1, erfc(Math.max(z, 0) / Math.SQRT2)), delta, u };
  }
  // odds ratio of [[a, b], [c, d]], 0.5 added to every cell when one is 0 (Haldane)
  function oddsRatio(a, b, c, d) {
    const h = a * b * c * d === 0 ? 0.5 : 0;
    return ((a + h) * (d + h)) / ((b + h) * (c + h));
  }
  function holm(ps) {
    const idx = ps.map((p, i) => [p, i]).filter((t) => isFinite(t[0])).sort((a, b) => a[0] - b[0]);
    const out = ps.map(() => NaN);
    let run = 0;
    idx.forEach(([p, i], r) => {
      run = Math.max(run, Math.min(1, (idx.length - r) * p));
      out[i] = run;
    });
    return out;
  }
  // Kaplan-Meier: fraction of runs solved by time t (events: solved runs at their time;
  // censored: the others at theirs), with Greenwood's 95% band
  function kaplanMeier(times, events) {
    const order = times.map((t, i) => i).sort((a, b) => times[a] - times[b]);
    let atRisk = times.length, s = 1, g = 0;
    const steps = [{ t: 0, F: 0, lo: 0, hi: 0 }], censored = [];
    for (let i = 0; i < order.length; ) {
      const t = times[order[i]];
      let d = 0, c = 0, j = i;
      while (j < order.length && times[order[j]] === t) {
        if (events[order[j]]) d++;
        else c++;
        j++;
      }
      if (d) {
        s *= 1 - d / atRisk;
        if (atRisk > d) g += d / (atRisk * (atRisk - d));
        const half = Z95 * s * Math.sqrt(g);
        steps.push({ t, F: 1 - s, lo: Math.max(0, 1 - s - half), hi: Math.min(1, 1 - s + half) });
      }
      if (c) censored.push({ t, F: 1 - s });
      atRisk -= d + c;
      i = j;
    }
    const median = steps.find((p) => p.F >= 0.5);
    return { steps, censored, median: median ? median.t : NaN };
  }
  function quantile(sorted, q) {
    if (!sorted.length) return NaN;
    const h = (sorted.length - 1) * q, i = Math.floor(h);
    return i + 1 < sorted.length ? sorted[i] + (h - i) * (sorted[i + 1] - sorted[i]) : sorted[i];
  }
  A.stats = { wilson, fisher, oddsRatio, mannWhitney, kaplanMeier, holm, quantile };

  // ---------------------------------------------------------------- data
  async function decode() {
    const b64 = $("arena-data").textContent.trim();
    const bin = atob(b64);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
    return JSON.parse(await new Response(stream).text());
  }
  function versionKey(v) {
    return String(v || "").split(/(\d+)/).map((p) => (/^\d+$/.test(p) ? p.padStart(12, "0") : p)).join("");
  }
  function prepare(d) {
    d.exp = new Map(d.experiments.map((e) => [e.id, e]));
    d.cfg = new Map(d.planners.map((p) => [p.id, p]));
    d.col = new Map(d.columns.map((c) => [c.name, c]));
    d.n = d.runs.id.length;
    d.rowsOf = new Map(); // experiment id -> row indices
    d.runs.experimentid.forEach((e, i) => {
      if (!d.rowsOf.has(e)) d.rowsOf.set(e, []);
      d.rowsOf.get(e).push(i);
    });
    d.rowById = new Map(d.runs.id.map((id, i) => [id, i]));
    // a planner is its name: within one experiment every name has one configuration
    d.pn = d.runs.plannerid.map((c) => d.cfg.get(c).name);
    d.names = [];
    for (const p of d.planners) if (!d.names.includes(p.name)) d.names.push(p.name);
    d.problems = [];
    for (const e of d.experiments) if (!d.problems.includes(e.scenario)) d.problems.push(e.scenario);
    return d;
  }
  const label = (key) => (D.scenarios[key] && D.scenarios[key].label) || key;
  function problemExperiments() {
    return D.experiments.filter((e) => e.scenario === S.problem);
  }
  function selectedExperiments() {
    return problemExperiments().filter(
      (e) => (S.bench === "*" || e.bench === S.bench) && (S.version === "*" || e.version === S.version)
    );
  }
  function selectedRows() {
    const out = [];
    for (const e of selectedExperiments())
      for (const i of D.rowsOf.get(e.id) || []) if (S.planners.has(D.pn[i])) out.push(i);
    return out;
  }
  const faceted = () => S.bench === "*" && new Set(selectedExperiments().map((e) => e.bench)).size > 1;
  const benchOf = (i) => D.exp.get(D.runs.experimentid[i]).bench;
  function plannerOrder() {
    return D.names.filter((n) => S.planners.has(n));
  }
  function enumText(col, v) {
    if (v === null || v === undefined) return "missing";
    const c = D.col.get(col);
    if (c && c.kind === "bool") return v ? "true" : "false";
    const e = D.enums[col];
    return e && e[String(v)] !== undefined ? e[String(v)] : String(v);
  }
  const fmt = (x, d = 3) => (x === null || x === undefined || !isFinite(x) ? "-" : Number(x).toPrecision(d));
  const pfmt = (p) => (!isFinite(p) ? "-" : p < 1e-4 ? p.toExponential(1) : p.toPrecision(2));

  // ---------------------------------------------------------------- drawing
  async function draw(id, spec) {
    const el = $(id);
    if (A.views[id]) {
      A.views[id].finalize();
      delete A.views[id];
    }
    el.innerHTML = "";
    if (!spec) return;
    spec = facetWrap(spec);
    delete spec.plannersOnX;
    spec.$schema = "https://vega.github.io/schema/vega-lite/v6.json"; // a name, never fetched
    spec.config = Object.assign({ font: "system-ui, sans-serif" }, spec.config || {});
    const t = performance.now();
    const compiled = vegaLite.compile(spec).spec;
    const view = new vega.View(vega.parse(compiled), { renderer: "svg", container: el, hover: true });
    A.views[id] = view;
    await view.runAsync();
    A.drawMs[id] = performance.now() - t;
  }
  function table(el, head, rows) {
    const t = document.createElement("table");
    const tr = document.createElement("tr");
    for (const h of head) {
      const th = document.createElement("th");
      th.textContent = h;
      tr.appendChild(th);
    }
    t.appendChild(tr);
    for (const r of rows) {
      const row = document.createElement("tr");
      for (const c of r) {
        const td = document.createElement("td");
        td.textContent = c;
        row.appendChild(td);
      }
      t.appendChild(row);
    }
    el.innerHTML = "";
    el.appendChild(t);
    return t;
  }
  // one panel per bench (Planner Arena's experiment parameters) when the choice is "all"
  function facetWrap(spec) {
    if (!faceted()) return spec;
    const inner = Object.assign({}, spec);
    const outer = { facet: { column: { field: "bench", type: "nominal", title: "bench" } }, spec: inner };
    // planners on x: each panel shows its own (benches may run different planners)
    if (inner.plannersOnX) outer.resolve = { scale: { x: "independent" } };
    delete inner.plannersOnX;
    for (const k of ["data", "datasets", "transform"]) {
      if (k in inner) {
        outer[k] = inner[k];
        delete inner[k];
      }
    }
    return outer;
  }

  // ---------------------------------------------------------------- performance
  async function drawPerformance() {
    const attr = S.attribute, col = D.col.get(attr), rows = selectedRows();
    const note = [];
    if (col.kind === "enum" || col.kind === "bool") {
      const values = rows.map((i) => ({ planner: D.pn[i], bench: benchOf(i), value: enumText(attr, D.runs[attr][i]) }));
      note.push(`${attr}: counts of each value per planner (stacked).`);
      await draw("plot-box", {
        data: { values },
        plannersOnX: true,
        mark: "bar",
        width: Math.max(220, 40 * S.planners.size),
        height: 260,
        encoding: Object.assign({
          x: { field: "planner", type: "nominal", sort: plannerOrder(), axis: { labelAngle: -30 } },
          y: { aggregate: "count", type: "quantitative", title: "runs" },
          color: { field: "value", type: "nominal", title: attr },
          tooltip: [{ field: "planner" }, { field: "value" }, { aggregate: "count", title: "runs" }],
        }),
      });
      await draw("plot-ecdf", null);
    } else {
      const pair = pairOf(attr);
      const keys = pair && S.simplified ? [[attr, "raw"], [pair, "simplified"]] : [[attr, null]];
      let values = [], dropped = 0;
      for (const i of rows)
        for (const [c, key] of keys) {
          const v = D.runs[c][i];
          if (v === null || v === undefined) continue;
          if (S.log && !(v > 0)) {
            dropped++;
            continue;
          }
          values.push({ planner: D.pn[i], bench: benchOf(i), value: v, key: key || attr });
        }
      if (dropped) note.push(`log scale: ${dropped} values at or below 0 are not drawn.`);
      if (pair && S.simplified) note.push(`${attr} beside ${pair} (after simplification).`);
      else if (pair) note.push(`Tick "raw and simplified side by side" to see ${pair} beside it.`);
      const two = keys.length > 1;
      const y = { field: "value", type: "quantitative", title: two ? attr.replace(/^simplified_/, "") : attr, scale: { type: S.log ? "log" : "linear", zero: false } };
      // box statistics computed here (quartiles; whiskers to the furthest value within
      // 1.5 IQR; the values past them are the outliers), so a box costs the plot nothing
      const boxes = new Map();
      for (const v of values) {
        const k = `${v.bench}\u0000${v.planner}\u0000${v.key}`;
        if (!boxes.has(k)) boxes.set(k, { bench: v.bench, planner: v.planner, key: v.key, v: [] });
        boxes.get(k).v.push(v.value);
      }
      const stats = [], outliers = [];
      for (const b of boxes.values()) {
        const x = b.v.sort((p, q) => p - q);
        const q1 = quantile(x, 0.25), q3 = quantile(x, 0.75), med = quantile(x, 0.5);
        const lo = q1 - 1.5 * (q3 - q1), hi = q3 + 1.5 * (q3 - q1);
        const inside = x.filter((u) => u >= lo && u <= hi);
        stats.push({ bench: b.bench, planner: b.planner, key: b.key, q1, q3, median: med, lo: inside[0], hi: inside[inside.length - 1], n: x.length });
        if (S.outliers) for (const u of x) if (u < lo || u > hi) outliers.push({ bench: b.bench, planner: b.planner, key: b.key, value: u });
      }
      const X = { field: "planner", type: "nominal", sort: plannerOrder(), axis: { labelAngle: -30 } };
      const color = two ? { field: "key", type: "nominal", title: null, sort: ["raw", "simplified"] } : { field: "planner", type: "nominal", sort: plannerOrder(), legend: null };
      const off = two ? { xOffset: { field: "key", type: "nominal", sort: ["raw", "simplified"] } } : {};
      const enc = (e) => Object.assign({ x: X }, off, e);
      const rows2 = stats.map((r) => Object.assign({ kind: "box" }, r)).concat(outliers.map((r) => Object.assign({ kind: "out" }, r)));
      const isBox = [{ filter: "datum.kind === 'box'" }];
      await draw("plot-box", {
        data: { values: rows2 },
        plannersOnX: true,
        width: Math.max(220, (two ? 60 : 40) * S.planners.size),
        height: 300,
        layer: [
          { transform: isBox, mark: { type: "rule" }, encoding: enc({ y: Object.assign({}, y, { field: "lo" }), y2: { field: "hi" } }) },
          { transform: isBox, mark: { type: "bar", size: two ? 12 : 18 }, encoding: enc({ y: { field: "q1", type: "quantitative" }, y2: { field: "q3" }, color,
            tooltip: [{ field: "planner" }, { field: "key", title: "values" }, { field: "n", title: "runs" }, { field: "median" }, { field: "q1", title: "25%" }, { field: "q3", title: "75%" }] }) },
          { transform: isBox, mark: { type: "tick", color: "#222", size: two ? 12 : 18 }, encoding: enc({ y: { field: "median", type: "quantitative" } }) },
          { transform: [{ filter: "datum.kind === 'out'" }], mark: { type: "point", size: 12 }, encoding: enc({ y: { field: "value", type: "quantitative" }, color }) },
        ],
      });
      A.boxes = stats;
      // the empirical CDF, one step line per planner (and per raw / simplified)
      const groups = new Map();
      for (const v of values) {
        const k = `${v.bench}\u0000${v.planner}\u0000${v.key}`;
        if (!groups.has(k)) groups.set(k, []);
        groups.get(k).push(v);
      }
      const ecdf = [];
      const STEPS = 400; // a larger group is drawn through 400 of its steps, evenly spaced
      for (const g of groups.values()) {
        g.sort((a, b) => a.value - b.value);
        const every = Math.max(1, Math.ceil(g.length / STEPS));
        g.forEach((v, j) => {
          if (j % every === 0 || j === g.length - 1)
            ecdf.push({ planner: v.planner, bench: v.bench, key: v.key, value: v.value, p: (j + 1) / g.length });
        });
      }
      await draw("plot-ecdf", {
        data: { values: ecdf },
        mark: { type: "line", interpolate: "step-after" },
        width: 420,
        height: 240,
        encoding: Object.assign({
          x: { field: "value", type: "quantitative", title: y.title, scale: { type: S.log ? "log" : "linear", zero: false } },
          y: { field: "p", type: "quantitative", title: "cumulative probability", scale: { domain: [0, 1] } },
          color: { field: "planner", type: "nominal", sort: plannerOrder() },
          detail: { field: "key" },
          tooltip: [{ field: "planner" }, { field: "value" }, { field: "p", format: ".2f" }],
        }, two ? { strokeDash: { field: "key", type: "nominal", title: null } } : {}),
      });
    }
    $("perf-note").textContent = note.join(" ");
    // missing values of the attribute (and its simplified pair) per planner
    const pair = pairOf(attr);
    const cols = pair ? [attr, pair] : [attr];
    const per = new Map();
    for (const i of rows) {
      const k = `${D.pn[i]}${faceted() ? " / " + benchOf(i) : ""}`;
      if (!per.has(k)) per.set(k, [0, ...cols.map(() => 0)]);
      const c = per.get(k);
      c[0]++;
      cols.forEach((name, j) => {
        const v = D.runs[name][i];
        if (v === null || v === undefined) c[j + 1]++;
      });
    }
    table($("missing"), ["planner", "runs", ...cols.map((c) => `missing ${c}`)],
      [...per].map(([k, c]) => [k, String(c[0]), ...c.slice(1).map((m) => `${m} (${((100 * m) / c[0]).toFixed(0)}%)`)]));
  }
  function pairOf(attr) {
    for (const c of D.columns) {
      if (c.name === "simplified_" + attr) return D.col.has(c.name) ? c.name : null;
    }
    return null;
  }

  // ---------------------------------------------------------------- success, time
  function groupsOf(rows) {
    const g = new Map();
    for (const i of rows) {
      const k = `${benchOf(i)}\u0000${D.pn[i]}`;
      if (!g.has(k)) g.set(k, { bench: benchOf(i), cfg: D.pn[i], rows: [] });
      g.get(k).rows.push(i);
    }
    return [...g.values()].sort((a, b) => (a.bench < b.bench ? -1 : a.bench > b.bench ? 1 : D.names.indexOf(a.cfg) - D.names.indexOf(b.cfg)));
  }
  const solvedOf = (i) => D.runs.solved && D.runs.solved[i] === 1;
  async function drawSuccess() {
    const gs = groupsOf(selectedRows());
    const w = [], km = [], cens = [], trows = [];
    for (const g of gs) {
      const k = g.rows.filter(solvedOf).length, n = g.rows.length;
      const [lo, hi] = wilson(k, n);
      const planner = g.cfg;
      w.push({ planner, bench: g.bench, rate: k / n, lo, hi, k, n });
      const times = g.rows.map((i) => D.runs.time[i]), ev = g.rows.map(solvedOf);
      const r = kaplanMeier(times, ev);
      for (const s of r.steps) km.push(Object.assign({ planner, bench: g.bench }, s));
      const last = r.steps[r.steps.length - 1];
      km.push({ planner, bench: g.bench, t: Math.max(...times), F: last.F, lo: last.lo, hi: last.hi });
      for (const c of r.censored) cens.push(Object.assign({ planner, bench: g.bench }, c));
      trows.push([planner, g.bench, String(n), `${k}`, `${(k / n).toFixed(3)} [${lo.toFixed(3)}, ${hi.toFixed(3)}]`,
        isFinite(r.median) ? `${fmt(r.median * 1e3)} ms` : "not reached", String(n - k)]);
    }
    await draw("plot-wilson", {
      data: { values: w },
      plannersOnX: true,
      width: Math.max(220, 40 * S.planners.size),
      height: 220,
      encoding: { x: { field: "planner", type: "nominal", sort: plannerOrder(), axis: { labelAngle: -30 } } },
      layer: [
        { mark: { type: "rule" }, encoding: { y: { field: "lo", type: "quantitative", title: "success rate (95% Wilson)", scale: { domain: [0, 1] } }, y2: { field: "hi" } } },
        { mark: { type: "point", filled: true, size: 60 }, encoding: { y: { field: "rate", type: "quantitative" }, color: { field: "planner", type: "nominal", sort: plannerOrder(), legend: null },
          tooltip: [{ field: "planner" }, { field: "k", title: "solved" }, { field: "n", title: "runs" }, { field: "lo", format: ".3f" }, { field: "hi", format: ".3f" }] } },
      ],
    });
    const color = { field: "planner", type: "nominal", sort: plannerOrder() };
    const x = { field: "t", type: "quantitative", title: "time (s)", scale: { type: S.log ? "symlog" : "linear" } };
    await draw("plot-km", {
      width: 460,
      height: 260,
            data: { values: km.map((r) => Object.assign({ kind: "km" }, r)).concat(cens.map((r) => Object.assign({ kind: "censored" }, r))) },
      layer: [
        { transform: [{ filter: "datum.kind === 'km'" }], mark: { type: "area", interpolate: "step-after", opacity: 0.15 }, encoding: { x, y: { field: "lo", type: "quantitative" }, y2: { field: "hi" }, color } },
        { transform: [{ filter: "datum.kind === 'km'" }], mark: { type: "line", interpolate: "step-after" }, encoding: { x, y: { field: "F", type: "quantitative", title: "fraction solved by t (Kaplan-Meier)", scale: { domain: [0, 1] } }, color } },
        { transform: [{ filter: "datum.kind === 'censored'" }], mark: { type: "point", shape: "stroke", size: 40, angle: 90 }, encoding: { x, y: { field: "F", type: "quantitative" }, color, tooltip: [{ field: "planner" }, { field: "t", title: "censored at (s)" }] } },
      ],
    });
    table($("km-table"), ["planner", "bench", "runs", "solved", "success [95% Wilson]", "median time to success (KM)", "censored"], trows);
  }

  // ---------------------------------------------------------------- tests
  function drawTests() {
    const rows = selectedRows();
    const base = S.baseline;
    const numeric = ["enum", "bool"].includes(D.col.get(S.attribute).kind) ? "time" : S.attribute;
    $("tests-note").textContent =
      `Each planner against the baseline ${base || "(none)"}, on the same experiment. ` +
      `Success and short route: Fisher's exact test (two-sided), risk difference and odds ratio (0.5 added to every cell when one is 0). ` +
      `${numeric}: Mann-Whitney U test (normal approximation, tie and continuity corrections, two-sided) and Cliff's delta = P(planner > baseline) - P(planner < baseline). ` +
      `p-values as computed, Holm's adjustment over the planners of one column in brackets. Short route: solved runs whose path took the scenario's short route, of the solved runs with a route classification.`;
    const gs = groupsOf(rows);
    const out = [];
    const ps = { s: [], r: [], m: [] };
    const hasRoute = D.runs.route && rows.some((i) => D.runs.route[i] === 1 || D.runs.route[i] === 2);
    for (const g of gs) {
      if (g.cfg === base) continue;
      const b = gs.find((h) => h.bench === g.bench && h.cfg === base);
      if (!b) continue;
      const cnt = (rs) => [rs.filter(solvedOf).length, rs.length];
      const [k1, n1] = cnt(g.rows), [k0, n0] = cnt(b.rows);
      const ps1 = fisher(k1, n1 - k1, k0, n0 - k0);
      const route = (rs) => {
        const cl = rs.filter((i) => solvedOf(i) && (D.runs.route[i] === 1 || D.runs.route[i] === 2));
        return [cl.filter((i) => D.runs.route[i] === 1).length, cl.length];
      };
      let rcell = ["-", "-"], pr = NaN;
      if (hasRoute) {
        const [s1, m1] = route(g.rows), [s0, m0] = route(b.rows);
        pr = m1 && m0 ? fisher(s1, m1 - s1, s0, m0 - s0) : NaN;
        rcell = [`${s1}/${m1} vs ${s0}/${m0}` + (m1 && m0 ? `, diff ${(s1 / m1 - s0 / m0).toFixed(2)}` : ""), pr];
      }
      const vals = (rs) => rs.map((i) => D.runs[numeric][i]).filter((v) => v !== null && v !== undefined && isFinite(v));
      const x = vals(g.rows), y = vals(b.rows);
      const mw = mannWhitney(x, y);
      const med = (v) => quantile(v.slice().sort((p, q) => p - q), 0.5);
      const orr = oddsRatio(k1, n1 - k1, k0, n0 - k0);
      ps.s.push(ps1);
      ps.r.push(pr);
      ps.m.push(mw.p);
      out.push({ cells: [g.cfg, g.bench, `${k1}/${n1} vs ${k0}/${n0}`, (k1 / n1 - k0 / n0).toFixed(3), fmt(orr), ps1, rcell[0], rcell[1],
        `${fmt(med(x))} vs ${fmt(med(y))} (n ${x.length}, ${y.length})`, fmt(mw.delta, 2), mw.p] });
    }
    const hs = holm(ps.s), hr = holm(ps.r), hm = holm(ps.m);
    const show = (p, h) => (isFinite(p) ? `${pfmt(p)} [${pfmt(h)}]` : "-");
    table($("tests"), ["planner", "bench", "success (solved/runs) vs baseline", "risk difference", "odds ratio", "success: Fisher p [Holm]",
      "short route vs baseline", "short route: Fisher p [Holm]", `${numeric} median vs baseline`, "Cliff's delta", "Mann-Whitney p [Holm]"],
      out.map((o, j) => {
        const c = o.cells.slice();
        c[5] = show(c[5], hs[j]);
        c[7] = show(c[7], hr[j]);
        c[10] = show(c[10], hm[j]);
        return c;
      }));
    if (!out.length) $("tests").textContent = "No planner to compare: choose a baseline and at least one other planner with runs here.";
  }

  // ---------------------------------------------------------------- progress
  async function drawProgress() {
    const attr = $("progress-attr").value;
    const exps = new Set(selectedExperiments().map((e) => e.id));
    const values = [];
    for (const p of D.progress) {
      if (!exps.has(p.experiment) || !S.planners.has(D.cfg.get(p.planner).name)) continue;
      const a = p[attr];
      p.time.forEach((t, j) => {
        if (a.mean[j] === null) return;
        values.push({ planner: D.cfg.get(p.planner).name, bench: D.exp.get(p.experiment).bench, t, mean: a.mean[j], lo: a.lo[j], hi: a.hi[j], n: a.n[j], runs: p.runs });
      });
    }
    if (!values.length) {
      $("progress-note").textContent = "No progress for this selection: only anytime planners (rrt-star, ncrrt-star) store their best cost over time (the progress table).";
      await draw("plot-progress", null);
      await draw("plot-progress-n", null);
      return;
    }
    $("progress-note").textContent = `${attr === "best_cost" ? "best cost" : "iterations"} over time: the mean over the runs that have a value by then, with its 95% band (mean +- 1.96 standard errors); below, how many runs that is.`;
    const color = { field: "planner", type: "nominal", sort: plannerOrder() };
    const x = { field: "t", type: "quantitative", title: "time (s)" };
    await draw("plot-progress", {
      data: { values },
      width: 480,
      height: 260,
            layer: [
        { mark: { type: "area", opacity: 0.2 }, encoding: { x, y: { field: "lo", type: "quantitative" }, y2: { field: "hi" }, color } },
        { mark: "line", encoding: { x, y: { field: "mean", type: "quantitative", title: attr, scale: { zero: false } }, color, tooltip: [{ field: "planner" }, { field: "t" }, { field: "mean" }, { field: "n" }] } },
      ],
    });
    await draw("plot-progress-n", {
      data: { values },
      mark: { type: "line", interpolate: "step-after" },
      width: 480,
      height: 120,
      encoding: Object.assign({ x, y: { field: "n", type: "quantitative", title: "runs with a value" }, color }),
    });
  }

  // ---------------------------------------------------------------- versions
  async function drawRegression() {
    const attr = ["enum", "bool"].includes(D.col.get(S.attribute).kind) ? "time" : S.attribute;
    const exps = problemExperiments().filter((e) => S.bench === "*" || e.bench === S.bench);
    const by = new Map();
    for (const e of exps)
      for (const i of D.rowsOf.get(e.id) || []) {
        const c = D.pn[i];
        if (!S.planners.has(c)) continue;
        const v = D.runs[attr][i];
        if (v === null || v === undefined) continue;
        const k = `${e.version}\u0000${c}`;
        if (!by.has(k)) by.set(k, { version: e.version, planner: c, v: [] });
        by.get(k).v.push(v);
      }
    const values = [...by.values()].map((g) => {
      const s = g.v.sort((a, b) => a - b);
      return { version: g.version, planner: g.planner, median: quantile(s, 0.5), q1: quantile(s, 0.25), q3: quantile(s, 0.75), n: s.length };
    });
    const versions = [...new Set(exps.map((e) => e.version))].sort((a, b) => (versionKey(a) < versionKey(b) ? -1 : 1));
    $("regression-note").textContent = `${attr} by version (median, bars from the 25% to the 75% quantile) over every bench of this problem` +
      (S.bench === "*" ? "" : ` named ${S.bench}`) + `. This database holds ${versions.length} version${versions.length === 1 ? "" : "s"}: ${versions.join(", ")}.`;
    const x = { field: "version", type: "ordinal", sort: versions };
    const color = { field: "planner", type: "nominal", sort: plannerOrder() };
    await draw("plot-regression", {
      data: { values },
      width: Math.max(200, 90 * versions.length),
      height: 260,
      layer: [
        { mark: "rule", encoding: { x, y: { field: "q1", type: "quantitative", title: attr, scale: { type: S.log ? "log" : "linear", zero: false } }, y2: { field: "q3" }, color } },
        { mark: { type: "line", point: true }, encoding: { x, y: { field: "median", type: "quantitative" }, color, tooltip: [{ field: "planner" }, { field: "version" }, { field: "median" }, { field: "n" }] } },
      ],
    });
  }

  // ---------------------------------------------------------------- runs and the map
  function drawRuns() {
    const rows = selectedRows();
    const most = 500;
    const cols = ["id", "planner", "bench", "trial", "status", "solved", "time", "solution_length", "route", "shown"];
    const body = rows.slice(0, most).map((i) => [
      String(D.runs.id[i]), D.pn[i], benchOf(i), String(D.runs.trial ? D.runs.trial[i] : "-"),
      enumText("status", D.runs.status ? D.runs.status[i] : null), D.runs.solved ? String(D.runs.solved[i]) : "-",
      fmt(D.runs.time[i]), fmt(D.runs.solution_length ? D.runs.solution_length[i] : null, 4),
      D.runs.route ? enumText("route", D.runs.route[i]) : "-",
      (D.paths[String(D.runs.id[i])] ? "path" : "") + (D.pictures[String(D.runs.id[i])] ? " tree" : ""),
    ]);
    const t = table($("runs"), cols, body);
    [...t.querySelectorAll("tr")].slice(1).forEach((tr, j) => {
      tr.className = "run";
      tr.addEventListener("click", () => {
        t.querySelectorAll("tr.sel").forEach((x) => (x.className = "run"));
        tr.className = "run sel";
        showRun(D.runs.id[rows[j]]);
      });
    });
    if (rows.length > most) {
      const p = document.createElement("p");
      p.textContent = `The first ${most} of ${rows.length} runs; narrow the planners to see others.`;
      $("runs").appendChild(p);
    }
  }
  function showRun(id) {
    S.run = id;
    const i = D.rowById.get(id), e = D.exp.get(D.runs.experimentid[i]);
    const sc = D.scenarios[e.scenario] || {};
    const view = $("run-view");
    view.innerHTML = "";
    const h = document.createElement("h3");
    h.textContent = `run ${id}: ${D.pn[i]} on ${label(e.scenario)} (bench ${e.bench})`;
    view.appendChild(h);
    const path = D.paths[String(id)];
    const NS = "http://www.w3.org/2000/svg";
    if (sc.lo && sc.hi) {
      const W = sc.hi[0] - sc.lo[0], H = sc.hi[1] - sc.lo[1];
      const svg = document.createElementNS(NS, "svg");
      svg.setAttribute("id", "run-map");
      svg.setAttribute("viewBox", `0 0 ${W} ${H}`);
      svg.setAttribute("width", 420);
      svg.setAttribute("height", Math.round((420 * H) / W));
      svg.style.border = "1px solid #999";
      const X = (p) => p[0] - sc.lo[0], Y = (p) => (sc.y_up || !sc.png ? sc.hi[1] - p[1] : p[1] - sc.lo[1]);
      if (sc.png) {
        const img = document.createElementNS(NS, "image");
        img.setAttribute("href", "data:image/png;base64," + sc.png);
        img.setAttribute("width", W);
        img.setAttribute("height", H);
        img.setAttribute("preserveAspectRatio", "none");
        img.style.imageRendering = "pixelated";
        svg.appendChild(img);
      }
      const sw = Math.max(W, H) / 200;
      for (const c of sc.png ? sc.channels || [] : []) { // an arm's channels are in its workspace
        const r = document.createElementNS(NS, "rect");
        const y0 = Math.min(Y([0, c[1]]), Y([0, c[3]]));
        r.setAttribute("x", X([c[0]]));
        r.setAttribute("y", y0);
        r.setAttribute("width", c[2] - c[0]);
        r.setAttribute("height", Math.abs(c[3] - c[1]));
        r.setAttribute("fill", "none");
        r.setAttribute("stroke", "#d33");
        r.setAttribute("stroke-width", sw);
        svg.appendChild(r);
      }
      if (path && path.length) {
        const pl = document.createElementNS(NS, "polyline");
        pl.setAttribute("points", path.map((p) => `${X(p)},${Y(p)}`).join(" "));
        pl.setAttribute("fill", "none");
        pl.setAttribute("stroke", "#e0301e");
        pl.setAttribute("stroke-width", 2 * sw);
        svg.appendChild(pl);
      }
      const ends = path && path.length ? [path[0], path[path.length - 1]] : sc.start ? [sc.start, sc.goal] : [];
      ends.forEach((p, j) => {
        const c = document.createElementNS(NS, "circle");
        c.setAttribute("cx", X(p));
        c.setAttribute("cy", Y(p));
        c.setAttribute("r", 4 * sw);
        c.setAttribute("fill", j ? "orange" : "#1f77b4");
        svg.appendChild(c);
      });
      view.appendChild(svg);
      const cap = document.createElement("p");
      cap.className = "note";
      cap.textContent = path ? `stored path, ${path.length} points${sc.png ? "" : " (its first two coordinates)"}` : "no stored path for this run (unsolved, or past the page's path budget)";
      view.appendChild(cap);
    } else if (sc.note) {
      const p = document.createElement("p");
      p.textContent = `The scenario could not be loaded when the page was made: ${sc.note}`;
      view.appendChild(p);
    }
    const pic = D.pictures[String(id)];
    if (pic) {
      const img = document.createElement("img");
      img.id = "run-picture";
      img.src = "data:image/png;base64," + pic;
      img.alt = `tree and path of run ${id}, replayed`;
      view.appendChild(img);
    }
    const show = (c, v) => (c.kind === "enum" || c.kind === "bool" ? enumText(c.name, v) : v === null || v === undefined ? "-" : c.kind === "int" ? String(v) : fmt(v, 4));
    const vals = D.columns.map((c) => [c.name, show(c, D.runs[c.name][i])]);
    const box = document.createElement("div");
    view.appendChild(box);
    table(box, ["column", "value"], vals);
  }

  // ---------------------------------------------------------------- setup
  function drawSetup() {
    const el = $("setup");
    el.innerHTML = "";
    const add = (tag, text) => {
      const x = document.createElement(tag);
      x.textContent = text;
      el.appendChild(x);
      return x;
    };
    add("h3", `Database ${D.database}: ${D.experiments.length} experiments, ${D.planners.length} planner configurations, ${D.n} runs (page made ${D.made} by ncrrt ${D.ncrrt})`);
    const fields = ["id", "name", "bench", "version", "date", "hostname", "cpuinfo", "runcount", "timelimit", "memorylimit", "totaltime", "seed"];
    table(el.appendChild(document.createElement("div")), fields, D.experiments.map((e) => fields.map((f) => (e[f] === null || e[f] === undefined ? "-" : String(e[f])))));
    for (const e of selectedExperiments()) {
      add("h4", `Setup of experiment ${e.name}`);
      add("pre", JSON.stringify(e.setup, null, 1));
    }
    add("h3", "Planner configurations");
    table(el.appendChild(document.createElement("div")), ["id", "label", "settings"], D.planners.map((p) => [String(p.id), p.label, (p.settings || "").split(";").map((s) => s.trim()).filter(Boolean).join("; ")]));
    if (D.empty_columns.length) add("p", `Columns of runs without any value in this database (not offered as attributes): ${D.empty_columns.join(", ")}.`);
    add("p", "Attributes offered: every other numeric column of runs; seed, path and the ids identify a run rather than measure it.");
  }

  // ---------------------------------------------------------------- controls
  function options(sel, items, value) {
    sel.innerHTML = "";
    for (const [v, text] of items) {
      const o = document.createElement("option");
      o.value = v;
      o.textContent = text;
      sel.appendChild(o);
    }
    if (value !== undefined && items.some((t) => String(t[0]) === String(value))) sel.value = value;
  }
  function fillProblem() {
    const exps = problemExperiments();
    const benches = [...new Set(exps.map((e) => e.bench))];
    options($("bench"), [...(benches.length > 1 ? [["*", "all (as facets)"]] : []), ...benches.map((b) => [b, b])], S.bench);
    S.bench = $("bench").value;
    const versions = [...new Set(exps.map((e) => e.version))].sort((a, b) => (versionKey(a) < versionKey(b) ? -1 : 1));
    options($("version"), [...(versions.length > 1 ? [["*", "all"]] : []), ...versions.map((v) => [v, v])], versions[versions.length - 1]);
    S.version = $("version").value;
    const cfgs = new Set();
    for (const e of exps) for (const i of D.rowsOf.get(e.id) || []) cfgs.add(D.pn[i]);
    const box = $("planners");
    box.innerHTML = "";
    S.planners = new Set();
    for (const name of D.names) {
      if (!cfgs.has(name)) continue;
      const p = { id: name, label: name };
      const l = document.createElement("label");
      const c = document.createElement("input");
      c.type = "checkbox";
      c.checked = true;
      c.value = name;
      c.dataset.planner = name;
      c.addEventListener("change", () => {
        if (c.checked) S.planners.add(p.id);
        else S.planners.delete(p.id);
        redraw();
      });
      S.planners.add(p.id);
      l.appendChild(c);
      l.appendChild(document.createTextNode(" " + p.label));
      box.appendChild(l);
    }
    const base = D.names.filter((n) => cfgs.has(n));
    const pick = base.find((n) => n === "ncrrt") || base.find((n) => n === "rrt-basic") || base[0];
    options($("baseline"), base.map((n) => [n, n]), S.baseline !== null && cfgs.has(S.baseline) ? S.baseline : pick);
    S.baseline = $("baseline").value;
  }
  let pending = Promise.resolve();
  function redraw() {
    pending = pending.then(async () => {
      try {
        const tab = S.tab;
        if (tab === "performance") await drawPerformance();
        else if (tab === "success") await drawSuccess();
        else if (tab === "tests") drawTests();
        else if (tab === "progress") await drawProgress();
        else if (tab === "regression") await drawRegression();
        else if (tab === "runs") drawRuns();
        else if (tab === "setup") drawSetup();
        A.redraws++;
        document.body.dataset.redraws = String(A.redraws);
      } catch (err) {
        fail(err && err.stack ? err.stack : err);
      }
    });
    return pending;
  }
  function showTab(name) {
    S.tab = name;
    for (const [t] of TABS) {
      $("tab-" + t).className = t === name ? "tab on" : "tab";
      $("tabbtn-" + t).className = t === name ? "on" : "";
    }
    return redraw();
  }
  A.showTab = showTab;
  A.redraw = redraw;
  A.state = S;

  async function start() {
    const t0 = performance.now();
    const raw = await decode();
    const t1 = performance.now();
    D = A.data = prepare(raw);
    A.timing = { decode: t1 - t0, prepare: performance.now() - t1 };
    $("db-info").textContent = `${D.database}: ${D.n} runs, ${D.experiments.length} experiments, ${D.planners.length} planner configurations`;
    for (const [t, text] of TABS) {
      const b = document.createElement("button");
      b.id = "tabbtn-" + t;
      b.type = "button";
      b.textContent = text;
      b.addEventListener("click", () => showTab(t));
      $("tabs").appendChild(b);
    }
    options($("problem"), D.problems.map((k) => [k, label(k)]));
    S.problem = D.problems[0];
    S.bench = undefined;
    S.baseline = null;
    fillProblem();
    const first = D.columns.find((c) => c.name === "time") || D.columns[0];
    options($("attribute"), D.columns.map((c) => [c.name, `${c.name} (${c.kind})`]), first.name);
    S.attribute = $("attribute").value;
    S.log = $("logscale").checked;
    S.outliers = $("outliers").checked;
    S.simplified = $("simplified").checked;
    $("problem").addEventListener("change", () => {
      S.problem = $("problem").value;
      S.bench = undefined;
      fillProblem();
      redraw();
    });
    $("bench").addEventListener("change", () => { S.bench = $("bench").value; redraw(); });
    $("version").addEventListener("change", () => { S.version = $("version").value; redraw(); });
    $("attribute").addEventListener("change", () => { S.attribute = $("attribute").value; redraw(); });
    $("baseline").addEventListener("change", () => { S.baseline = $("baseline").value; redraw(); });
    $("progress-attr").addEventListener("change", () => redraw());
    for (const k of ["logscale", "outliers", "simplified"])
      $(k).addEventListener("change", () => {
        S.log = $("logscale").checked;
        S.outliers = $("outliers").checked;
        S.simplified = $("simplified").checked;
        redraw();
      });
    const all = (on) => {
      $("planners").querySelectorAll("input").forEach((c) => {
        c.checked = on;
        if (on) S.planners.add(c.value);
        else S.planners.delete(c.value);
      });
      redraw();
    };
    $("all-planners").addEventListener("click", () => all(true));
    $("no-planners").addEventListener("click", () => all(false));
    const t2 = performance.now();
    await showTab("performance");
    A.timing.draw = performance.now() - t2;
    A.openedMs = performance.now();
    document.body.dataset.ready = "1";
  }
  A.ready = start().catch((err) => fail(err && err.stack ? err.stack : err));
})();
