// zpb map page: draws the JSON object of <script id="zpb-data"> with Leaflet (embedded above).
// Written by src/output/web.rs; the data's fields are documented there. When done it sets
// document.body.dataset.ready to the counts of what it drew (read back by tests/browser.rs) and
// window.zpbMap to {map, counts, colourLandingsBy}.
(function () {
  "use strict";
  var D = JSON.parse(document.getElementById("zpb-data").textContent);
  var counts = { tracks: 0, track_lines: 0, markers: 0, airspace: 0, ellipses: 0, landings: 0, sweep: 0, land: 0 };
  var map = L.map("map", { zoomSnap: 0.25, preferCanvas: false, maxZoom: 19 });
  var container = map.getContainer();
  // The offline layer's own pane, above the tiles (200) and below the data (overlay pane, 400).
  map.createPane("zpb-base").style.zIndex = 300;
  // The nominal landing above every other data layer (landings, ellipses), below popups (700).
  map.createPane("zpb-top").style.zIndex = 480;

  // Viridis, 8 steps (matplotlib's colormap, sampled evenly).
  var RAMP = ["#440154", "#46327e", "#365c8d", "#277f8e", "#1fa187", "#4ac16d", "#a0da39", "#fde725"];

  function el(tag, cls, text) {
    var e = document.createElement(tag);
    if (cls) e.className = cls;
    if (text !== undefined) e.textContent = text;
    return e;
  }
  // A popup from a title and lines of text (set as text, never as HTML).
  function popup(title, lines) {
    var d = el("div", "zpb-popup");
    d.appendChild(el("b", "", title));
    lines.forEach(function (l) { d.appendChild(el("div", "", l)); });
    return d;
  }
  // Class edges 0, step, 2 step, … covering [0, max] (max > 0) in at most `n` classes, step a round number.
  function classes(max, n) {
    var raw = Math.max(max, 1e-9) / n, p = Math.pow(10, Math.floor(Math.log10(raw))), step = 10 * p;
    [1, 2, 2.5, 5, 10].some(function (m) { if (m * p >= raw) { step = m * p; return true; } return false; });
    var k = Math.max(1, Math.ceil(max / step - 1e-9));
    return { step: step, count: k };
  }
  function classOf(v, c) { return Math.min(c.count - 1, Math.max(0, Math.floor(v / c.step))); }
  function rampColour(i, n) { return RAMP[n <= 1 ? 0 : Math.round(i * (RAMP.length - 1) / (n - 1))]; }
  function fmt(v, digits) { return (Math.round(v * Math.pow(10, digits)) / Math.pow(10, digits)).toString(); }

  var bounds = L.latLngBounds([]);
  var overlays = {};
  // Data layers are added once the view is set (Leaflet's vector renderer needs a view first).
  var shown = [];
  var legend = L.control({ position: "bottomright" });
  var legendParts = [];
  legend.onAdd = function () {
    var d = el("div", "zpb-legend");
    legendParts.forEach(function (p) { d.appendChild(p()); });
    return d;
  };
  function swatchRow(colour, text, round) {
    var r = el("div", "zpb-row");
    var s = el("span", round ? "zpb-dot" : "zpb-swatch");
    s.style.background = colour;
    r.appendChild(s);
    r.appendChild(el("span", "", text));
    return r;
  }

  // Base layers: OpenStreetMap tiles when online, the offline layer (land polygons, graticule) otherwise.
  var offline = L.layerGroup();
  (D.land || []).forEach(function (ring) {
    L.polygon(ring, { pane: "zpb-base", className: "zpb-land-poly", color: "#8a7f66", weight: 1, fillColor: "#efe6cc", fillOpacity: 1, interactive: false }).addTo(offline);
    counts.land += 1;
  });
  var tiles = L.tileLayer("https://tile.openstreetmap.org/{z}/{x}/{y}.png", {
    maxZoom: 19,
    attribution: '&copy; <a href="https://www.openstreetmap.org/copyright">OpenStreetMap</a> contributors'
  });
  var tilesLoaded = 0, switched = false;
  tiles.on("tileload", function () { tilesLoaded += 1; });
  tiles.on("tileerror", function () {
    if (tilesLoaded === 0 && !switched) {
      switched = true;
      map.removeLayer(tiles);
      offline.addTo(map);
      note.textContent = "map tiles unavailable: offline layer shown";
    }
  });
  map.on("baselayerchange layeradd layerremove", function () {
    container.classList.toggle("zpb-offline", map.hasLayer(offline));
    container.classList.toggle("zpb-land", map.hasLayer(offline) && counts.land > 0);
  });

  // Tracks, coloured by altitude: one polyline per run of points in the same altitude class.
  var tracks = D.tracks || [];
  var maxAlt = 0;
  tracks.forEach(function (t) { t.points.forEach(function (p) { maxAlt = Math.max(maxAlt, p[2]); }); });
  var altClasses = classes(Math.max(maxAlt / 1000, 1), 8);
  function altColour(m) { return rampColour(classOf(m / 1000, altClasses), altClasses.count); }
  tracks.forEach(function (t, ti) {
    var g = L.featureGroup();
    var style = { className: "zpb-data", weight: 4, opacity: 0.9, dashArray: ti === 0 ? null : "8 6" };
    var run = [], cls = -1;
    function flush() {
      if (run.length > 1) {
        L.polyline(run.map(function (p) { return [p[0], p[1]]; }), Object.assign({ color: altColour(run[1][2]) }, style))
          .bindPopup(trackPopup(t, run))
          .addTo(g);
        counts.track_lines += 1;
      }
    }
    t.points.forEach(function (p, i) {
      var c = classOf(p[2] / 1000, altClasses);
      if (c !== cls && run.length > 0) { run.push(p); flush(); run = [p]; } else { run.push(p); }
      cls = c;
      if (i === t.points.length - 1) flush();
    });
    [t.launch, t.end].forEach(function (m, k) {
      var top = D.nominal_on_top && ti === 0;
      L.circleMarker([m.lat, m.lon], { className: "zpb-data" + (top && k === 1 ? " zpb-nominal" : ""), pane: top ? "zpb-top" : "overlayPane", radius: top && k === 1 ? 9 : 7, color: top && k === 1 ? "#ffffff" : "#000", weight: top && k === 1 ? 3 : 2, fillColor: k === 0 ? "#ffffff" : "#000000", fillOpacity: 1 })
        .bindPopup(popup(m.title, m.lines))
        .addTo(g);
      counts.markers += 1;
    });
    shown.push(g);
    overlays[t.label + " track"] = g;
    bounds.extend(g.getBounds());
    counts.tracks += 1;
  });
  function trackPopup(t, run) {
    var a = run[0], b = run[run.length - 1];
    return popup(t.label + " track", [
      "T+" + fmt(a[3] / 3600, 2) + " h to T+" + fmt(b[3] / 3600, 2) + " h",
      "altitude " + fmt(a[2], 0) + " m to " + fmt(b[2], 0) + " m"
    ]);
  }
  if (tracks.length > 0 || D.sweep_launch) {
    legendParts.push(function () {
      var d = el("div", "zpb-part");
      d.appendChild(swatchRow("#ffffff", "launch", true));
      if (tracks.length > 0) d.appendChild(swatchRow("#000000", D.nominal_on_top ? "nominal landing (on top)" : "landing / end of flight", true));
      if (D.landing_classes) {
        var r = swatchRow("#ffffff", "a cluster's mean landing point, its 1σ and 2σ ellipses", true);
        r.firstChild.style.border = "2px solid #444";
        d.appendChild(r);
      }
      return d;
    });
  }
  if (tracks.length > 0) {
    legendParts.push(function () {
      var d = el("div", "zpb-part");
      d.appendChild(el("div", "zpb-head", "altitude (km)" + (tracks.length > 1 ? "; dashed: " + tracks.slice(1).map(function (t) { return t.label; }).join(", ") : "")));
      for (var i = altClasses.count - 1; i >= 0; i -= 1) {
        d.appendChild(swatchRow(rampColour(i, altClasses.count), fmt(i * altClasses.step, 1) + "–" + fmt((i + 1) * altClasses.step, 1)));
      }
      return d;
    });
  }

  if (D.airspace) {
    var a = L.polygon(D.airspace, { className: "zpb-data", color: "#555", weight: 2, dashArray: "4 4", fill: false });
    a.bindPopup(popup("airspace", D.airspace_lines || []));
    shown.push(a);
    overlays.airspace = a;
    bounds.extend(a.getBounds());
    counts.airspace = 1;
  }

  // One footprint per outcome cluster, in the cluster's colour (never one ellipse over two clusters).
  (D.landing_classes || []).forEach(function (c) {
    if (!c.footprint) return;
    var f = L.featureGroup();
    c.footprint.ellipses.forEach(function (e, i) {
      L.polygon(e.ring, { className: "zpb-data", color: c.colour, weight: i === 0 ? 2 : 3, dashArray: i === 0 ? "5 4" : null, fillColor: c.colour, fillOpacity: 0.06 }).bindPopup(popup(e.title, e.lines)).addTo(f);
      counts.ellipses += 1;
    });
    L.circleMarker(c.footprint.mean, { className: "zpb-data", radius: 6, color: c.colour, weight: 3, fillColor: "#ffffff", fillOpacity: 1 })
      .bindPopup(popup(c.label + ": mean landing point", c.footprint.lines)).addTo(f);
    counts.markers += 1;
    shown.push(f);
    overlays["footprint: " + c.label] = f;
    bounds.extend(f.getBounds());
  });

  // Monte Carlo landings, coloured by outcome, by landing speed or (an ensemble) by member (the
  // control switches; an ensemble's landings start coloured by member).
  var landings = D.landings || [];
  var members = D.landing_members || [];
  var landingMarkers = [], landingMode = members.length > 0 ? "member" : "outcome";
  var outcomeColour = {}, memberColour = {};
  (D.landing_classes || []).forEach(function (c) { outcomeColour[c.key] = c.colour; });
  members.forEach(function (c) { memberColour[c.member] = c.colour; });
  var maxSpeed = 0;
  landings.forEach(function (x) { if (x.speed !== null) maxSpeed = Math.max(maxSpeed, x.speed); });
  var speedClasses = classes(Math.max(maxSpeed, 1), 8);
  function landingColour(x) {
    if (landingMode === "outcome") return outcomeColour[x.cluster] || "#777";
    if (landingMode === "member") return memberColour[x.member] || "#777";
    return x.speed === null ? "#777" : rampColour(classOf(x.speed, speedClasses), speedClasses.count);
  }
  if (landings.length > 0) {
    var lg = L.featureGroup();
    landings.forEach(function (x) {
      var m = L.circleMarker([x.lat, x.lon], { className: "zpb-data", radius: 4, weight: x.water ? 2 : 1, color: x.water ? "#1d5fa8" : "#222", fillOpacity: 0.85, fillColor: landingColour(x) });
      m.bindPopup(popup(x.lines[0], x.lines.slice(1)));
      m.zpb = x;
      m.addTo(lg);
      landingMarkers.push(m);
      counts.landings += 1;
    });
    shown.push(lg);
    overlays["landings"] = lg;
    bounds.extend(lg.getBounds());
    var toggle = L.control({ position: "topleft" });
    toggle.onAdd = function () {
      var d = el("div", "zpb-legend zpb-toggle");
      d.appendChild(el("div", "zpb-head", "colour landings by"));
      var modes = [["outcome", "outcome"], ["speed", "landing speed"]];
      if (members.length > 0) modes.unshift(["member", "ensemble member"]);
      modes.forEach(function (o) {
        var lab = el("label", "zpb-row");
        var r = el("input");
        r.type = "radio";
        r.name = "zpb-colour";
        r.value = o[0];
        r.id = "zpb-colour-" + o[0];
        r.checked = o[0] === landingMode;
        r.addEventListener("change", function () { colourLandingsBy(o[0]); });
        lab.appendChild(r);
        lab.appendChild(el("span", "", " " + o[1]));
        d.appendChild(lab);
      });
      L.DomEvent.disableClickPropagation(d);
      return d;
    };
    toggle.addTo(map);
    legendParts.push(function () {
      var d = el("div", "zpb-part");
      if (landingMode === "outcome") {
        d.appendChild(el("div", "zpb-head", "landings by outcome cluster"));
        (D.landing_classes || []).forEach(function (c) { if (c.runs > 0) d.appendChild(swatchRow(c.colour, c.label, true)); });
        var w = swatchRow("#ffffff", "blue ring: landed in water", true);
        w.firstChild.style.border = "2px solid #1d5fa8";
        d.appendChild(w);
      } else if (landingMode === "member") {
        d.appendChild(el("div", "zpb-head", "landings by ensemble member"));
        members.forEach(function (c) { if (c.runs > 0) d.appendChild(swatchRow(c.colour, c.label, true)); });
      } else {
        d.appendChild(el("div", "zpb-head", "landing speed (m/s)"));
        for (var i = speedClasses.count - 1; i >= 0; i -= 1) {
          d.appendChild(swatchRow(rampColour(i, speedClasses.count), fmt(i * speedClasses.step, 2) + "–" + fmt((i + 1) * speedClasses.step, 2), true));
        }
      }
      (D.risk_lines || []).forEach(function (l) { d.appendChild(el("div", "zpb-risk", l)); });
      return d;
    });
  }
  function colourLandingsBy(mode) {
    landingMode = mode;
    landingMarkers.forEach(function (m) { m.setStyle({ fillColor: landingColour(m.zpb) }); });
    var r = document.getElementById("zpb-colour-" + mode);
    if (r) r.checked = true;
    legend.remove();
    legend.addTo(map);
  }

  // Sweep landings: one marker per place (a count where several cases landed together), coloured
  // by go/no-go or by case as the data says.
  var sweep = D.sweep || [];
  if (sweep.length > 0 || D.sweep_launch) {
    var sg = L.featureGroup();
    sweep.forEach(function (x) {
      var nogo = x.go === false;
      L.circleMarker([x.lat, x.lon], { className: "zpb-data" + (nogo ? " zpb-nogo" : ""), radius: x.count > 1 ? 10 : 7, weight: nogo ? 3 : 1, color: nogo ? "#000" : "#222", fillOpacity: 0.9, fillColor: x.colour })
        .bindPopup(popup(x.label, x.lines))
        .bindTooltip(x.label)
        .addTo(sg);
      if (x.count > 1) {
        L.marker([x.lat, x.lon], { interactive: false, keyboard: false, icon: L.divIcon({ className: "zpb-count", html: "", iconSize: [20, 20] }) })
          .on("add", function (e) { e.target.getElement().textContent = String(x.count); })
          .addTo(sg);
      }
      counts.sweep += 1;
    });
    if (D.sweep_launch) {
      L.circleMarker(D.sweep_launch, { className: "zpb-data", radius: 7, color: "#000", weight: 2, fillColor: "#ffffff", fillOpacity: 1 })
        .bindPopup(popup("launch", D.sweep_launch_lines || [])).addTo(sg);
      counts.markers += 1;
    }
    shown.push(sg);
    overlays["landings"] = sg;
    bounds.extend(sg.getBounds());
    legendParts.push(function () {
      var d = el("div", "zpb-part");
      var lg = D.sweep_legend || { heading: D.sweep_heading || "landings", rows: [] };
      d.appendChild(el("div", "zpb-head", lg.heading));
      lg.rows.forEach(function (r) { d.appendChild(swatchRow(r.colour, r.label, r.mark !== "line")); });
      if (lg.scale) {
        var bar = el("div", "zpb-bar");
        bar.style.background = "linear-gradient(to right, " + lg.scale.stops.join(", ") + ")";
        d.appendChild(bar);
        var ends = el("div", "zpb-bar-ends");
        ends.appendChild(el("span", "", lg.scale.from));
        ends.appendChild(el("span", "", lg.scale.to));
        d.appendChild(ends);
      }
      if (sweep.some(function (x) { return x.count > 1; })) d.appendChild(el("div", "", "number: cases landed at one point"));
      (D.sweep_unlanded || []).forEach(function (l) { d.appendChild(el("div", "zpb-risk", "not landed: " + l)); });
      return d;
    });
  }

  if (bounds.isValid() && !bounds.getNorthEast().equals(bounds.getSouthWest())) {
    map.fitBounds(bounds.pad(0.08), { maxZoom: 14 });
  } else if (bounds.isValid()) {
    map.setView(bounds.getCenter(), 12); // one point (a balloon that never lifted off)
  } else {
    map.setView([0, 0], 2);
  }
  shown.forEach(function (l) { l.addTo(map); });

  // Graticule on the offline layer, every round number of degrees (at most 8 steps across the view).
  (function () {
    var v = map.getBounds(), span = Math.max(v.getNorth() - v.getSouth(), v.getEast() - v.getWest());
    var step = [0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 30].find(function (s) { return span / s <= 8; }) || 30;
    var b = v.pad(1);
    var style = { pane: "zpb-base", className: "zpb-grid-line", color: "#9aa", weight: 1, opacity: 0.6, interactive: false };
    // Labels (HTML, no image) at the left and bottom edges of the first view.
    function label(at, text, cls) {
      L.marker(at, { pane: "zpb-base", interactive: false, keyboard: false,
        icon: L.divIcon({ className: "zpb-grid-label " + cls, html: "", iconSize: null }) })
        .on("add", function (e) { e.target.getElement().textContent = text; })
        .addTo(offline);
    }
    var digits = step < 1 ? 1 : 0;
    for (var la = Math.ceil(b.getSouth() / step) * step; la <= b.getNorth(); la += step) {
      L.polyline([[la, b.getWest()], [la, b.getEast()]], style).addTo(offline);
      if (la > v.getSouth() && la < v.getNorth()) label([la, v.getWest()], Math.abs(la).toFixed(digits) + "°" + (la < 0 ? "S" : "N"), "zpb-lat");
    }
    for (var lo = Math.ceil(b.getWest() / step) * step; lo <= b.getEast(); lo += step) {
      L.polyline([[b.getSouth(), lo], [b.getNorth(), lo]], style).addTo(offline);
      var wrapped = ((lo + 540) % 360) - 180;
      if (lo > v.getWest() && lo < v.getEast()) label([v.getSouth(), lo], Math.abs(wrapped).toFixed(digits) + "°" + (wrapped < 0 ? "W" : "E"), "zpb-lon");
    }
    legendParts.push(function () { return el("div", "zpb-part zpb-grid", "offline grid: every " + step + "°"); });
  })();

  var baseLayers = { "OpenStreetMap": tiles };
  baseLayers[counts.land > 0 ? "coastline (offline)" : "grid (offline)"] = offline;
  (navigator.onLine ? tiles : offline).addTo(map);
  var title = L.control({ position: "topright" });
  var note = el("div", "zpb-note", navigator.onLine ? "" : "offline: tiles not loaded");
  title.onAdd = function () {
    var d = el("div", "zpb-legend zpb-title");
    d.appendChild(el("b", "", D.title));
    d.appendChild(note);
    return d;
  };
  title.addTo(map);
  L.control.layers(baseLayers, overlays, { collapsed: false }).addTo(map);
  L.control.scale({ metric: true, imperial: false }).addTo(map);
  if (legendParts.length > 0) legend.addTo(map);
  container.classList.toggle("zpb-offline", map.hasLayer(offline));
  container.classList.toggle("zpb-land", map.hasLayer(offline) && counts.land > 0);

  window.zpbMap = { map: map, counts: counts, colourLandingsBy: colourLandingsBy };
  document.body.dataset.ready = JSON.stringify(counts);
})();
