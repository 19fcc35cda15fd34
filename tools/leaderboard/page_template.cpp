#include "tools/leaderboard/page_template.h"

namespace alvinn::tools::leaderboard {

const char* const kPageHead = R"PAGE(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>alvinn leaderboard</title>
<style>
body { font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 1200px; color: #222;
  padding: 0 1em; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { font-size: 1.2em; margin-top: 1.8em; border-bottom: 1px solid #ddd; }
.meta { color: #555; font-size: 0.9em; }
table { border-collapse: collapse; font-size: 0.88em; margin: 0.6em 0; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.55em; text-align: right; }
th { background: #f0f3f7; cursor: pointer; user-select: none; vertical-align: bottom; }
#ranking th { max-width: 6.5em; }  /* headings wrap: the table fits a 1280-px window */
th.sorted-asc::after { content: " \25B2"; } th.sorted-desc::after { content: " \25BC"; }
td.name, th.name { text-align: left; }
tr:nth-child(even) td { background: #fafafa; }
.rejected { background: #fde8e8; border: 2px solid #c0392b; padding: 0.6em 1em; }
.rejected li { margin: 0.3em 0; }
code { font-size: 0.9em; }
svg text { font-size: 11px; fill: #222; }
.legend span { display: inline-block; margin-right: 1em; font-size: 0.85em; }
.legend i { display: inline-block; width: 0.9em; height: 0.9em; margin-right: 0.3em;
  vertical-align: middle; }
.ci { font-size: 80%; color: #666; white-space: nowrap; }
#ranking td:first-child { white-space: nowrap; }
</style>
</head>
<body>
<h1 id="title">alvinn leaderboard</h1>
<div class="meta" id="suite-meta"></div>
<div id="rejected-box"></div>
<h2>Ranking</h2>
<p class="meta">Click a column heading to sort; the rank column restores the official order.
Under each figure its 95 % confidence interval (bootstrap over episodes); a rank such as
&ldquo;2&ndash;3&rdquo; means the entry cannot be told apart from those ranks at that level
(paired bootstrap of the Driving Score difference, docs/SCORING.md).</p>
<table id="ranking"><thead></thead><tbody></tbody></table>
<ul class="meta" id="neighbours"></ul>
<h2>Driving Score</h2>
<div id="chart-total"></div>
<h2>Per scenario</h2>
<div class="legend" id="legend"></div>
<div id="chart-scenarios"></div>
<table id="per-scenario"><thead></thead><tbody></tbody></table>
<h2>Per condition (Driving Score)</h2>
<table id="per-condition"><thead></thead><tbody></tbody></table>
<h2>Entries</h2>
<table id="entries"><thead></thead><tbody></tbody></table>
<p class="meta" id="footer"></p>
<script id="leaderboard-data" type="application/json">)PAGE";

const char* const kPageTail = R"PAGE(</script>
<script>
"use strict";
window.addEventListener("error", function (ev) {
  document.body.setAttribute("data-error", String(ev.message));
});
(function () {
  var data = JSON.parse(document.getElementById("leaderboard-data").textContent);
  var SVG = "http://www.w3.org/2000/svg";
  var palette = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
                 "#7f7f7f", "#bcbd22", "#17becf"];
  function el(tag, text, cls) {
    var e = document.createElement(tag);
    if (text !== undefined && text !== null) e.textContent = String(text);
    if (cls) e.className = cls;
    return e;
  }
  function svg(tag, attrs, text) {
    var e = document.createElementNS(SVG, tag);
    for (var k in attrs) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = String(text);
    return e;
  }
  function fixed(v, d) { return (typeof v === "number") ? v.toFixed(d) : String(v); }

  document.getElementById("title").textContent = "alvinn leaderboard \u2014 " + data.suite.full_name;
  var meta = document.getElementById("suite-meta");
  meta.appendChild(el("div", data.suite.description));
  meta.appendChild(el("div", "Suite hash " + data.suite.hash + "; " + data.suite.episodes +
    " episodes per entry. Driving Score = " + data.suite.scoring.formula +
    ", averaged over episodes. Ties: 4 decimals, then interventions/km, " +
    "collisions, name."));
  if (data.bootstrap) {
    meta.appendChild(el("div", "Board method " + data.bootstrap.method + ": 95 % intervals by " +
      "percentile bootstrap over episodes (" + data.bootstrap.resamples + " resamples, seed " +
      data.bootstrap.seed + "); rank ranges by the paired bootstrap of the Driving Score " +
      "difference over the shared episodes."));
  }

  if (data.rejected.length > 0) {
    var box = el("div", null, "rejected");
    box.id = "rejected";
    box.appendChild(el("strong", data.rejected.length + " results file(s) REJECTED (not ranked):"));
    var ul = el("ul");
    data.rejected.forEach(function (r) {
      var li = el("li");
      li.appendChild(el("code", r.file));
      li.appendChild(document.createTextNode((r.name ? " (" + r.name + ")" : "") + ": " +
                                             r.problems.join("; ")));
      ul.appendChild(li);
    });
    box.appendChild(ul);
    document.getElementById("rejected-box").appendChild(box);
  }

  // Ranking table, sortable by any column.
  // ci: the key of the figure's 95 % interval in e.intervals (shown under the value).
  var cols = [
    {key: "rank", label: "#", get: function (e) { return e.rank; }, fmt: 0,
     show: function (e) { return e.rank_text; }},
    {key: "name", label: "Entry", get: function (e) { return e.name; }, text: true},
    {key: "ds", label: "Driving Score", get: function (e) { return e.total.driving_score; }, fmt: 4, ci: "driving_score"},
    {key: "rc", label: "Route completion", get: function (e) { return e.total.route_completion; }, fmt: 4, ci: "route_completion"},
    {key: "pen", label: "Penalty", get: function (e) { return e.total.penalty; }, fmt: 4, ci: "penalty"},
    {key: "ipk", label: "Interventions/km", get: function (e) { return e.total.interventions_per_km; }, fmt: 2, ci: "interventions_per_km"},
    {key: "aut", label: "Autonomy %", get: function (e) { return e.total.autonomy_pct; }, fmt: 2, ci: "autonomy_pct"},
    {key: "fim", label: "First intervention [m]", get: function (e) { return e.total.first_intervention_m; }, fmt: 0, ci: "first_intervention_m"},
    {key: "col", label: "Collisions", get: function (e) { return e.total.collisions; }, fmt: 0},
    {key: "dep", label: "Lane departures", get: function (e) { return e.total.lane_departures; }, fmt: 0},
    {key: "off", label: "Mean |offset| [m]", get: function (e) { return e.total.mean_abs_offset_m; }, fmt: 3},
    {key: "km", label: "km", get: function (e) { return e.total.km; }, fmt: 2},
    {key: "fail", label: "Failed episodes", get: function (e) { return e.total.failed_episodes; }, fmt: 0}
  ];
  var ranking = document.getElementById("ranking");
  var headRow = el("tr");
  var sortState = {key: "rank", dir: 1};
  cols.forEach(function (c) {
    var th = el("th", c.label, c.text ? "name" : "");
    th.setAttribute("data-key", c.key);
    th.addEventListener("click", function () {
      sortState.dir = (sortState.key === c.key) ? -sortState.dir : (c.key === "rank" || c.text ? 1 : -1);
      sortState.key = c.key;
      renderRanking();
    });
    headRow.appendChild(th);
  });
  ranking.tHead.appendChild(headRow);
  function renderRanking() {
    var col = cols.filter(function (c) { return c.key === sortState.key; })[0];
    var rows = data.entries.slice();
    rows.sort(function (a, b) {
      var x = col.get(a), y = col.get(b);
      var d = col.text ? String(x).localeCompare(String(y)) : (x - y);
      return d !== 0 ? d * sortState.dir : a.rank - b.rank;
    });
    var body = ranking.tBodies[0];
    while (body.firstChild) body.removeChild(body.firstChild);
    rows.forEach(function (e) {
      var tr = el("tr");
      tr.setAttribute("data-rank", e.rank);
      tr.setAttribute("data-name", e.name);
      cols.forEach(function (c) {
        var text = c.show ? c.show(e) : (c.text ? c.get(e) : fixed(c.get(e), c.fmt));
        var td = el("td", text, c.text ? "name" : "");
        var iv = c.ci && e.intervals ? e.intervals[c.ci] : null;
        if (iv) {
          td.appendChild(el("br"));
          td.appendChild(el("span", "[" + fixed(iv.low, c.fmt) + ", " + fixed(iv.high, c.fmt) + "]", "ci"));
        }
        tr.appendChild(td);
      });
      body.appendChild(tr);
    });
    Array.prototype.forEach.call(headRow.children, function (th) {
      th.className = (th.getAttribute("data-key") === "name" ? "name " : "") +
        (th.getAttribute("data-key") === sortState.key ? (sortState.dir > 0 ? "sorted-asc" : "sorted-desc") : "");
    });
  }
  renderRanking();
  // Each neighbour pair's Driving Score difference (paired bootstrap): told apart or not.
  (data.neighbours || []).forEach(function (n) {
    document.getElementById("neighbours").appendChild(el("li",
      n.a + " \u2212 " + n.b + ": Driving Score " + (n.difference >= 0 ? "+" : "") +
      fixed(n.difference, 4) + " [" + fixed(n.low, 4) + ", " + fixed(n.high, 4) + "] \u2014 " +
      (n.apart ? "told apart" : "cannot be told apart"), n.apart ? "" : "tied"));
  });

  // Horizontal bar chart of the total Driving Score.
  (function () {
    var n = data.entries.length, rowH = 24, left = 170, width = 520;
    var s = svg("svg", {width: left + width + 70, height: n * rowH + 30, role: "img",
                        "aria-label": "Driving Score per entry"});
    for (var t = 0; t <= 4; ++t) {
      var x = left + width * t / 4;
      s.appendChild(svg("line", {x1: x, x2: x, y1: 0, y2: n * rowH, stroke: "#ddd"}));
      s.appendChild(svg("text", {x: x, y: n * rowH + 16, "text-anchor": "middle"}, (t / 4).toFixed(2)));
    }
    data.entries.forEach(function (e, i) {
      var y = i * rowH + 4, w = Math.max(0, Math.min(1, e.total.driving_score)) * width;
      s.appendChild(svg("text", {x: left - 8, y: y + 13, "text-anchor": "end"}, e.rank + ". " + e.name));
      s.appendChild(svg("rect", {x: left, y: y, width: w, height: rowH - 8, fill: palette[i % palette.length]}));
      s.appendChild(svg("text", {x: left + w + 5, y: y + 13}, fixed(e.total.driving_score, 4)));
    });
    document.getElementById("chart-total").appendChild(s);
  })();

  // Grouped bars: Driving Score per scenario and entry, and the same numbers as a table.
  (function () {
    var tracks = data.tracks, n = data.entries.length;
    var legend = document.getElementById("legend");
    data.entries.forEach(function (e, i) {
      var span = el("span");
      var sw = el("i");
      sw.style.background = palette[i % palette.length];
      span.appendChild(sw);
      span.appendChild(document.createTextNode(e.name));
      legend.appendChild(span);
    });
    var barW = 14, groupGap = 30, h = 200, top = 10, left = 40;
    var groupW = Math.max(1, n) * barW + groupGap;
    var s = svg("svg", {width: left + tracks.length * groupW + 20, height: h + top + 40, role: "img",
                        "aria-label": "Driving Score per scenario"});
    for (var t = 0; t <= 4; ++t) {
      var y = top + h - h * t / 4;
      s.appendChild(svg("line", {x1: left, x2: left + tracks.length * groupW, y1: y, y2: y, stroke: "#ddd"}));
      s.appendChild(svg("text", {x: left - 5, y: y + 4, "text-anchor": "end"}, (t / 4).toFixed(2)));
    }
    tracks.forEach(function (track, g) {
      var x0 = left + g * groupW + groupGap / 2;
      data.entries.forEach(function (e, i) {
        var v = Math.max(0, Math.min(1, e.scenarios[g].driving_score));
        var r = svg("rect", {x: x0 + i * barW, y: top + h - v * h, width: barW - 2, height: v * h,
                             fill: palette[i % palette.length]});
        r.appendChild(svg("title", {}, e.name + " on " + track + ": " + fixed(v, 4)));
        s.appendChild(r);
      });
      s.appendChild(svg("text", {x: x0 + n * barW / 2, y: top + h + 16, "text-anchor": "middle"}, track));
    });
    document.getElementById("chart-scenarios").appendChild(s);

    var table = document.getElementById("per-scenario");
    var hr = el("tr");
    hr.appendChild(el("th", "#"));
    hr.appendChild(el("th", "Entry", "name"));
    tracks.forEach(function (t) { hr.appendChild(el("th", t + " DS")); hr.appendChild(el("th", t + " int/km")); });
    table.tHead.appendChild(hr);
    data.entries.forEach(function (e) {
      var tr = el("tr");
      tr.appendChild(el("td", e.rank));
      tr.appendChild(el("td", e.name, "name"));
      e.scenarios.forEach(function (g) {
        tr.appendChild(el("td", fixed(g.driving_score, 3)));
        tr.appendChild(el("td", fixed(g.interventions_per_km, 2)));
      });
      table.tBodies[0].appendChild(tr);
    });
  })();

  // Conditions as rows, entries as columns.
  (function () {
    var table = document.getElementById("per-condition");
    var hr = el("tr");
    hr.appendChild(el("th", "Condition", "name"));
    hr.appendChild(el("th", "Episodes"));
    data.entries.forEach(function (e) { hr.appendChild(el("th", e.name)); });
    table.tHead.appendChild(hr);
    data.suite.conditions.forEach(function (c, ci) {
      var tr = el("tr");
      tr.appendChild(el("td", c.id, "name"));
      tr.appendChild(el("td", c.episodes));
      data.entries.forEach(function (e) { tr.appendChild(el("td", fixed(e.conditions[ci].driving_score, 3))); });
      table.tBodies[0].appendChild(tr);
    });
  })();

  (function () {
    var table = document.getElementById("entries");
    var hr = el("tr");
    ["Entry", "Policy", "Model file", "Model hash", "Results file", "Program", "Created (UTC)"].forEach(
      function (h) { hr.appendChild(el("th", h, "name")); });
    table.tHead.appendChild(hr);
    data.entries.forEach(function (e) {
      var tr = el("tr");
      [e.name, e.policy, e.model_file || "\u2014", e.model_hash || "\u2014", e.file, e.program_version,
       e.created_utc].forEach(function (v) { tr.appendChild(el("td", v, "name")); });
      table.tBodies[0].appendChild(tr);
    });
  })();

  document.getElementById("footer").textContent = "Generated by " + data.generated_by +
    " (alvinn leaderboard). Self-contained: this page loads nothing from the network.";
  // Where the ranking table ends against the page's column (read by the page test: the table
  // must fit the page, not scroll off it).
  document.body.setAttribute("data-ranking-right",
    String(Math.ceil(ranking.getBoundingClientRect().right)));
  document.body.setAttribute("data-body-right",
    String(Math.ceil(document.body.getBoundingClientRect().right)));
  document.body.setAttribute("data-ready", "ok");
})();
</script>
</body>
</html>
)PAGE";

}  // namespace alvinn::tools::leaderboard
