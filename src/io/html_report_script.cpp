// The style sheet and the script of report.html (html_report.cpp inlines them). The script reads
// the JSON of <script id="cadapt-data">, draws the charts with dygraphs and the replay with
// three.js, and writes what it drew into <pre id="cadapt-status"> (the browser test reads it).
// Every text from the data goes through textContent, never innerHTML.

#include "io/html_report_internal.hpp"

namespace cadapt::detail {

const char* const kReportCss = R"CSS(
body { font: 14px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 0 auto;
       max-width: 1280px; padding: 0 16px 32px; color: #1d1d1f; background: #fff; }
h1 { font-size: 22px; margin: 18px 0 4px; }
h2 { font-size: 18px; margin: 28px 0 8px; border-bottom: 1px solid #ddd; padding-bottom: 4px; }
h3 { font-size: 15px; margin: 16px 0 6px; }
.note { margin: 2px 0; color: #444; }
.warning { background: #fff4e5; border: 1px solid #f0b429; padding: 8px 12px; border-radius: 4px; }
.help { color: #555; font-size: 13px; }
nav#toc { margin: 8px 0; font-size: 13px; }
.tablewrap { overflow-x: auto; }
table { border-collapse: collapse; font-size: 13px; font-variant-numeric: tabular-nums; }
th, td { border-bottom: 1px solid #e5e5e5; padding: 3px 10px; text-align: right; white-space: nowrap; }
th { background: #f5f5f7; position: sticky; top: 0; }
td:first-child, th:first-child { text-align: left; }
td.text { text-align: left; white-space: normal; min-width: 120px; max-width: 720px;
          font-size: 12px; overflow-wrap: anywhere; }
details > summary { cursor: pointer; list-style: revert; }
details > summary h3 { display: inline; }
pre { background: #f7f7f9; padding: 10px; overflow: auto; max-height: 480px; font-size: 12px; }
#selectors { position: sticky; top: 0; background: #fff; z-index: 5; padding: 6px 0;
             border-bottom: 1px solid #eee; display: flex; flex-wrap: wrap; gap: 4px 18px; }
#selectors .group { display: flex; flex-wrap: wrap; align-items: center; gap: 2px 10px; }
#selectors label { white-space: nowrap; cursor: pointer; }
#selectors .swatch { display: inline-block; width: 10px; height: 10px; margin-right: 3px;
                     border-radius: 2px; vertical-align: middle; }
#selectors button, .scene-controls button { font-size: 12px; }
.chart { margin: 14px 0 4px; }
.chart h3 { margin: 0 0 2px; }
.chart .plot { width: 100%; height: 260px; }
.chart .legend { font-size: 12px; min-height: 18px; color: #333; }
.chart .legend span { margin-right: 8px; }
#scene-host { position: relative; }
#scene-host canvas { width: 100%; height: 460px; display: block; background: #fafbfc;
                     border: 1px solid #e5e5e5; border-radius: 4px; cursor: grab; }
.scene-controls { display: flex; align-items: center; gap: 10px; margin: 6px 0; flex-wrap: wrap; }
.scene-controls input[type=range] { flex: 1; min-width: 200px; }
.scene-legend { font-size: 12px; color: #444; }
.scene-legend i { display: inline-block; width: 10px; height: 10px; border-radius: 5px;
                  margin: 0 3px 0 10px; vertical-align: middle; }
figure { margin: 12px 0; } figure img { max-width: 100%; }
footer { margin-top: 32px; color: #888; font-size: 12px; }
)CSS";

const char* const kReportScript = R"JS(
(function () {
  'use strict';
  var errors = window.cadaptErrors || [];
  var status = { state: 'running', charts: 0, series: 0, points: 0, scene: 'none', errors: errors };
  function writeStatus() {
    // A self-contained page loads nothing: every resource entry is a fault.
    status.resources = performance.getEntriesByType('resource').map(function (r) { return r.name; });
    document.getElementById('cadapt-status').textContent = JSON.stringify(status);
  }
  var D = JSON.parse(document.getElementById('cadapt-data').textContent);
  var PALETTE = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b', '#e377c2',
                 '#7f7f7f', '#bcbd22', '#17becf', '#393b79', '#637939'];
  function el(tag, cls, text) {
    var e = document.createElement(tag);
    if (cls) e.className = cls;
    if (text !== undefined && text !== null) e.textContent = text;
    return e;
  }
  var state = {
    joints: D.joint_names.map(function () { return true; }),
    param: 0,
    runs: D.run_names.map(function () { return true; }),
    time: null
  };
  var graphs = [];
  var scene = null;

  // ---- charts ------------------------------------------------------------------------------
  function visible(s) {
    if (s.joint && !state.joints[s.joint - 1]) return false;
    if (s.parameter && s.parameter - 1 !== state.param) return false;
    if (s.run && !state.runs[D.run_names.indexOf(s.run)]) return false;
    return true;
  }
  function colour(s, k) {
    if (s.run) return PALETTE[D.run_names.indexOf(s.run) % PALETTE.length];
    if (s.joint) return PALETTE[(s.joint - 1) % PALETTE.length];
    return PALETTE[k % PALETTE.length];
  }
  function lowerBound(a, x) {
    var lo = 0, hi = a.length;
    while (lo < hi) { var m = (lo + hi) >> 1; if (a[m] < x) lo = m + 1; else hi = m; }
    return lo;
  }
  // The visible series of a chart as dygraphs rows on the union of their time stamps: a value a
  // series does not have at a time is null (connected over), a NaN of its own is a gap.
  // Text for dygraphs' axis labels, which it writes as HTML.
  function esc(s) {
    return String(s).replace(/&/g, '&amp;').replace(/</g, '&lt;').replace(/>/g, '&gt;')
        .replace(/"/g, '&quot;');
  }
  function table(chart) {
    var shown = [];
    chart.series.forEach(function (s, k) { if (visible(s)) shown.push([s, k]); });
    var times = [];
    shown.forEach(function (p) { for (var j = 0; j < p[0].t.length; ++j) times.push(p[0].t[j]); });
    times.sort(function (a, b) { return a - b; });
    var uniq = [];
    for (var i = 0; i < times.length; ++i) if (i === 0 || times[i] !== times[i - 1]) uniq.push(times[i]);
    var rows = uniq.map(function (t) {
      var r = new Array(shown.length + 1); r[0] = t;
      for (var k = 1; k <= shown.length; ++k) r[k] = null;
      return r;
    });
    var labels = ['t'], opts = {}, colours = [], used = {};
    shown.forEach(function (p, k) {
      var s = p[0];
      var name = s.name;
      while (used[name]) name += ' ';
      used[name] = true;
      labels.push(name);
      colours.push(colour(s, p[1]));
      opts[name] = s.dashed ? { strokePattern: [6, 3], strokeWidth: 1.6 } : { strokeWidth: 1.1 };
      for (var j = 0; j < s.t.length; ++j) {
        var y = s.y[j];
        rows[lowerBound(uniq, s.t[j])][k + 1] = (y === null ? NaN : y);
      }
    });
    status.points += uniq.length * shown.length;
    // A log axis over 5 decades below the largest value: zeros and near-zeros would stretch it.
    var top = 0;
    shown.forEach(function (p) { p[0].y.forEach(function (y) { if (y !== null && y > top) top = y; }); });
    var logRange = top > 0 ? [top * 1e-5, top * 2] : null;
    return { rows: rows, labels: labels, series: opts, colors: colours, count: shown.length, logRange: logRange };
  }
  var syncing = false;
  function syncFrom(me) {
    if (syncing) return;
    syncing = true;
    var range = me.xAxisRange();
    graphs.forEach(function (g) { if (g.dygraph !== me && g.dygraph) g.dygraph.updateOptions({ dateWindow: range }); });
    syncing = false;
  }
  function drawCursor(ctx, area, g) {
    if (state.time === null) return;
    var x = g.toDomXCoord(state.time);
    if (x < area.x || x > area.x + area.w) return;
    ctx.save();
    ctx.strokeStyle = 'rgba(0,0,0,0.45)';
    ctx.lineWidth = 1;
    ctx.beginPath(); ctx.moveTo(x, area.y); ctx.lineTo(x, area.y + area.h); ctx.stroke();
    ctx.restore();
  }
  function buildChart(chart, host) {
    var box = el('div', 'chart');
    box.appendChild(el('h3', null, chart.title));
    var plot = el('div', 'plot');
    var legend = el('div', 'legend');
    box.appendChild(plot);
    box.appendChild(legend);
    host.appendChild(box);
    var entry = { chart: chart, box: box, plot: plot, legend: legend, dygraph: null };
    graphs.push(entry);
    draw(entry);
  }
  function draw(entry) {
    var t = table(entry.chart);
    entry.box.style.display = t.count ? '' : 'none';
    if (!t.count) return;
    var linked = entry.chart.linked;
    var options = {
      labels: t.labels, series: t.series, colors: t.colors, ylabel: esc(entry.chart.ylabel),
      xlabel: esc(entry.chart.xlabel), labelsDiv: entry.legend, legend: 'always',
      labelsSeparateLines: false, connectSeparatedPoints: true, logscale: entry.chart.logy,
      animatedZooms: false, axisLabelFontSize: 11, xLabelHeight: 14, yLabelWidth: 14,
      digitsAfterDecimal: 4,
      axes: { y: { axisLabelFormatter: tick, valueFormatter: value, axisLabelWidth: 58 } },
      drawCallback: function (me, initial) { if (!initial && linked) syncFrom(me); },
      underlayCallback: linked ? drawCursor : null,
      clickCallback: function (e, x) { if (linked) setTime(x, true); }
    };
    if (entry.chart.points) {
      options.drawPoints = true; options.strokeWidth = 0; options.pointSize = 3;
      for (var k in t.series) { t.series[k].strokeWidth = 0; t.series[k].strokePattern = null; }
    }
    if (entry.chart.logy) options.valueRange = t.logRange;
    var first = null;
    graphs.forEach(function (g) { if (!first && g.dygraph && g.chart.linked) first = g; });
    var range = linked && first ? first.dygraph.xAxisRange() : null;
    if (entry.dygraph) {
      options.file = t.rows;
      syncing = true;
      entry.dygraph.updateOptions(options);
      syncing = false;
    } else {
      if (range && first !== entry) options.dateWindow = range;
      entry.dygraph = new Dygraph(entry.plot, t.rows, options);
      status.charts += 1;
    }
    status.series += t.count;
  }
  // Axis ticks and legend values: short, exponents where they need them.
  function tick(v) {
    var a = Math.abs(v);
    if (v === 0) return '0';
    if (a >= 1e5 || a < 1e-3) return v.toExponential(0).replace('e', 'e');
    return String(Number(v.toPrecision(4)));
  }
  function value(v) {
    if (v === null || v === undefined || isNaN(v)) return '-';
    var a = Math.abs(v);
    return a !== 0 && (a >= 1e5 || a < 1e-3) ? v.toExponential(3) : String(Number(v.toPrecision(5)));
  }
  function redrawAll() { graphs.forEach(function (g) { draw(g); }); }
  var cursorPending = false;
  function redrawCursors() {
    if (cursorPending) return;
    cursorPending = true;
    setTimeout(function () {
      cursorPending = false;
      syncing = true;
      graphs.forEach(function (g) { if (g.dygraph && g.box.style.display !== 'none') g.dygraph.updateOptions({}); });
      syncing = false;
    }, 200);
  }

  function selectors(host) {
    if (D.joint_names.length) {
      var g = el('div', 'group');
      g.appendChild(el('strong', null, 'Joints:'));
      D.joint_names.forEach(function (name, i) {
        var l = el('label');
        var c = el('input'); c.type = 'checkbox'; c.checked = true;
        c.addEventListener('change', function () { state.joints[i] = c.checked; redrawAll(); });
        var sw = el('span', 'swatch'); sw.style.background = PALETTE[i % PALETTE.length];
        l.appendChild(c); l.appendChild(sw); l.appendChild(document.createTextNode((i + 1) + ' ' + name));
        g.appendChild(l);
      });
      var all = el('button', null, 'all'), none = el('button', null, 'none');
      function setAll(v) {
        state.joints = state.joints.map(function () { return v; });
        g.querySelectorAll('input').forEach(function (c) { c.checked = v; });
        redrawAll();
      }
      all.addEventListener('click', function () { setAll(true); });
      none.addEventListener('click', function () { setAll(false); });
      g.appendChild(all); g.appendChild(none);
      host.appendChild(g);
    }
    if (D.run_names.length) {
      var r = el('div', 'group');
      r.appendChild(el('strong', null, 'Runs:'));
      D.run_names.forEach(function (name, i) {
        var l = el('label');
        var c = el('input'); c.type = 'checkbox'; c.checked = true;
        c.addEventListener('change', function () { state.runs[i] = c.checked; redrawAll(); });
        var sw = el('span', 'swatch'); sw.style.background = PALETTE[i % PALETTE.length];
        l.appendChild(c); l.appendChild(sw); l.appendChild(document.createTextNode(name));
        r.appendChild(l);
      });
      host.appendChild(r);
    }
    if (D.parameter_names.length) {
      var p = el('div', 'group');
      p.appendChild(el('strong', null, 'Parameter:'));
      var sel = el('select');
      D.parameter_names.forEach(function (name, k) {
        var o = el('option', null, name); o.value = String(k); sel.appendChild(o);
      });
      sel.addEventListener('change', function () { state.param = Number(sel.value); redrawAll(); });
      p.appendChild(sel);
      host.appendChild(p);
    }
  }

  // ---- 3-D replay --------------------------------------------------------------------------
  function Replay(S, host) {
    var n = S.joints, m = n + 2, frames = S.t.length;
    var canvas = document.createElement('canvas');
    host.appendChild(canvas);
    var renderer;
    try {
      renderer = new THREE.WebGLRenderer({ canvas: canvas, antialias: true, preserveDrawingBuffer: true });
    } catch (e) {
      host.appendChild(el('p', 'warning', 'The 3-D replay needs WebGL, which this browser does not offer.'));
      status.scene = 'nowebgl';
      return null;
    }
    var W = host.clientWidth || 800, H = 460;
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(W, H, false);
    renderer.setClearColor(0xfafbfc, 1);
    var sc = new THREE.Scene();
    var camera = new THREE.PerspectiveCamera(40, W / H, 0.005, 200);
    camera.up.set(0, 0, 1);
    sc.add(new THREE.AmbientLight(0xffffff, 0.55));
    var sun = new THREE.DirectionalLight(0xffffff, 0.75); sun.position.set(2, -3, 4); sc.add(sun);
    // Extent of the motion: the camera's target and distance, the links' radius.
    var lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    function extend(a) {
      for (var i = 0; i + 2 < a.length; i += 3) for (var c = 0; c < 3; ++c) {
        lo[c] = Math.min(lo[c], a[i + c]); hi[c] = Math.max(hi[c], a[i + c]);
      }
    }
    extend(S.actual); extend(S.desired);
    var size = Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 0.2);
    var target = new THREE.Vector3((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2);
    var radius = size * 0.025;
    var grid = new THREE.GridHelper(2 * size, 20, 0xbbbbbb, 0xe3e3e3);
    grid.rotation.x = Math.PI / 2;
    grid.position.set(target.x, target.y, Math.min(lo[2], 0));
    sc.add(grid);
    sc.add(new THREE.AxesHelper(size * 0.25));
    var unitY = new THREE.Vector3(0, 1, 0);
    function links(colour, ghost) {
      // The ghost: a wider translucent wireframe around the arm, so it does not tint it.
      var mat = ghost
        ? new THREE.MeshBasicMaterial({ color: colour, wireframe: true, transparent: true, opacity: 0.45 })
        : new THREE.MeshPhongMaterial({ color: colour });
      var r = ghost ? radius * 1.6 : radius;
      var geo = new THREE.CylinderGeometry(r, r, 1, ghost ? 10 : 20, 1, ghost);
      var out = [];
      for (var i = 0; i < m - 1; ++i) { var c = new THREE.Mesh(geo, mat); sc.add(c); out.push(c); }
      return out;
    }
    var actualLinks = links(0x4e79a7, false);
    var ghostLinks = S.desired.length ? links(0xe15759, true) : [];
    var sphere = new THREE.SphereGeometry(radius * 1.55, 20, 14);
    var joints = [];
    for (var j = 0; j < n; ++j) {
      var s = new THREE.Mesh(sphere, new THREE.MeshPhongMaterial({ color: 0x59a14f }));
      sc.add(s); joints.push(s);
    }
    var base = new THREE.Mesh(new THREE.BoxGeometry(radius * 6, radius * 6, radius * 2),
                              new THREE.MeshPhongMaterial({ color: 0x555555 }));
    sc.add(base);
    var a = new THREE.Vector3(), b = new THREE.Vector3(), d = new THREE.Vector3();
    function place(mesh, P, k, i) {
      var o = (k * m + i) * 3;
      a.set(P[o], P[o + 1], P[o + 2]); b.set(P[o + 3], P[o + 4], P[o + 5]);
      d.subVectors(b, a);
      var len = d.length();
      mesh.visible = len > 1e-6;
      if (!mesh.visible) return;
      mesh.position.addVectors(a, b).multiplyScalar(0.5);
      mesh.scale.set(1, len, 1);
      mesh.quaternion.setFromUnitVectors(unitY, d.divideScalar(len));
    }
    // Colour of joint j at frame k: green, orange within 15 % of its range of a limit, red
    // within 5 %, grey without limits.
    function margin(k, j) {
      var l = S.lower[j], u = S.upper[j];
      if (l === null || u === null || !(u > l)) return null;
      var q = S.q[k * n + j];
      return Math.min(q - l, u - q) / (u - l);
    }
    var info = el('span', 'scene-legend');
    function show(k) {
      for (var i = 0; i < m - 1; ++i) {
        place(actualLinks[i], S.actual, k, i);
        if (ghostLinks.length) place(ghostLinks[i], S.desired, k, i);
      }
      var worst = null, wj = -1;
      for (var j = 0; j < n; ++j) {
        var o = (k * m + j + 1) * 3;
        joints[j].position.set(S.actual[o], S.actual[o + 1], S.actual[o + 2]);
        var g = margin(k, j);
        joints[j].material.color.setHex(g === null ? 0x9a9a9a : g < 0.05 ? 0xd62728 : g < 0.15 ? 0xff9f1c : 0x59a14f);
        if (g !== null && (worst === null || g < worst)) { worst = g; wj = j; }
      }
      base.position.set(S.actual[0], S.actual[1], S.actual[2]);
      info.textContent = 't = ' + S.t[k].toFixed(2) + ' s' + (worst === null ? '' :
        '; closest to a limit: joint ' + (wj + 1) + ' ' + S.joint_names[wj] + ' (' + (100 * worst).toFixed(0) + ' % of its range)');
    }
    // Orbit: drag to turn, wheel to zoom.
    var az = -Math.PI / 2 + 0.6, el_ = 0.35, dist = size * 1.8;
    function aim() {
      camera.position.set(target.x + dist * Math.cos(el_) * Math.cos(az),
                          target.y + dist * Math.cos(el_) * Math.sin(az),
                          target.z + dist * Math.sin(el_));
      camera.lookAt(target);
    }
    var drag = null;
    canvas.addEventListener('mousedown', function (e) { drag = [e.clientX, e.clientY]; });
    window.addEventListener('mouseup', function () { drag = null; });
    window.addEventListener('mousemove', function (e) {
      if (!drag) return;
      az -= (e.clientX - drag[0]) * 0.01;
      el_ = Math.max(-1.5, Math.min(1.5, el_ + (e.clientY - drag[1]) * 0.01));
      drag = [e.clientX, e.clientY];
      aim(); render();
    });
    canvas.addEventListener('wheel', function (e) {
      e.preventDefault();
      dist *= Math.exp(0.001 * e.deltaY);
      aim(); render();
    }, { passive: false });
    function render() { renderer.render(sc, camera); }
    // Controls: play, the time slider, the speed.
    var bar = el('div', 'scene-controls');
    var play = el('button', null, '▶ play');
    var slider = el('input'); slider.type = 'range'; slider.min = 0; slider.max = frames - 1; slider.value = 0;
    var speed = el('select');
    [0.25, 0.5, 1, 2, 4, 8].forEach(function (v) { var o = el('option', null, v + '×'); o.value = v; if (v === 1) o.selected = true; speed.appendChild(o); });
    bar.appendChild(play); bar.appendChild(slider); bar.appendChild(speed); bar.appendChild(info);
    host.appendChild(bar);
    var legend = el('div', 'scene-legend');
    legend.appendChild(document.createTextNode(S.desired.length
      ? 'Blue: the arm as it moved; red wireframe: the desired motion (ghost). Joints:'
      : 'Blue: the desired motion (nothing was run to draw it). Joints:'));
    [['#59a14f', 'clear of its limits'], ['#ff9f1c', 'within 15 % of its range of a limit'], ['#d62728', 'within 5 %'], ['#9a9a9a', 'no limits']].forEach(function (p) {
      var i = el('i'); i.style.background = p[0]; legend.appendChild(i); legend.appendChild(document.createTextNode(p[1]));
    });
    legend.appendChild(document.createTextNode('. Drag to turn, scroll to zoom.'));
    host.appendChild(legend);
    var frame = 0, playing = false, last = null;
    function go(k, fromChart) {
      frame = Math.max(0, Math.min(frames - 1, k));
      slider.value = frame;
      show(frame); render();
      if (!fromChart) { state.time = S.t[frame]; redrawCursors(); }
    }
    function frameAt(t) { return Math.min(frames - 1, lowerBound(S.t, t)); }
    slider.addEventListener('input', function () { go(Number(slider.value)); });
    play.addEventListener('click', function () {
      playing = !playing;
      play.textContent = playing ? '❚❚ pause' : '▶ play';
      if (playing) { if (frame >= frames - 1) go(0); last = null; requestAnimationFrame(tick); }
    });
    var clock = 0;
    function tick(now) {
      if (!playing) return;
      if (last !== null) {
        clock = S.t[frame] + (now - last) / 1000 * Number(speed.value);
        var k = frameAt(clock);
        if (k >= frames - 1) { go(frames - 1); playing = false; play.textContent = '▶ play'; return; }
        if (k !== frame) go(k);
      }
      last = now;
      requestAnimationFrame(tick);
    }
    // #t=12.5 in the address: start the replay there.
    var h = /[#&]t=([0-9.]+)/.exec(window.location.hash);
    aim(); go(h ? frameAt(Number(h[1])) : 0);
    // Whether the arm was drawn: the pixels that change when it is hidden (grid and axes stay).
    var gl = renderer.getContext();
    function pixels() {
      var px = new Uint8Array(4 * canvas.width * canvas.height);
      gl.readPixels(0, 0, canvas.width, canvas.height, gl.RGBA, gl.UNSIGNED_BYTE, px);
      return px;
    }
    var withArm = pixels();
    var arm = actualLinks.concat(ghostLinks, joints, [base]);
    var shown = arm.map(function (o) { return o.visible; });
    arm.forEach(function (o) { o.visible = false; });
    render();
    var without = pixels();
    arm.forEach(function (o, i) { o.visible = shown[i]; });
    render();
    var differ = 0;
    for (var p = 0; p < withArm.length; p += 4) {
      if (Math.abs(withArm[p] - without[p]) + Math.abs(withArm[p + 1] - without[p + 1]) + Math.abs(withArm[p + 2] - without[p + 2]) > 24) ++differ;
    }
    status.scene = differ > 200 ? 'nonblank' : 'blank';
    status.scene_pixels = differ;
    return { seek: function (t) { go(frameAt(t), true); } };
  }

  function setTime(t, fromChart) {
    state.time = t;
    if (scene) scene.seek(t);
    redrawCursors();
  }

  try {
    if (D.scene && window.THREE) {
      scene = Replay(D.scene, document.getElementById('scene-host'));
    }
    if (D.charts.length && window.Dygraph) {
      selectors(document.getElementById('selectors'));
      var host = document.getElementById('charts');
      D.charts.forEach(function (c) { buildChart(c, host); });
    }
    status.state = 'ok';
  } catch (e) {
    errors.push(String(e && e.stack || e));
    status.state = 'error';
  }
  writeStatus();
  window.addEventListener('error', writeStatus);
})();
)JS";

}  // namespace cadapt::detail
