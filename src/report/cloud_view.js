// The run page's 3D view over three.js (inlined before this script). The cloud comes from the
// page's own data blocks: #view3d-meta (JSON) and #view3d-points (base64: positions as uint16
// steps from the box's corner, then rgb, then one class byte per point). Drawn on demand, not
// in an animation loop, so a still page costs nothing. window.metricsfmView exposes what the
// tests (and a curious user's console) need: project, pick, click, drawnPixels, the last distance.
(function () {
  'use strict';
  var statusLine = document.getElementById('view3d-status');
  var readout = document.getElementById('view3d-readout');
  function fail(message) {
    statusLine.textContent = 'No 3D view: ' + message;
    statusLine.className = 'bad';
  }
  if (typeof THREE === 'undefined' || !THREE.OrbitControls) return fail('three.js did not load');
  var meta = JSON.parse(document.getElementById('view3d-meta').textContent);
  var n = meta.points;
  var raw = atob(document.getElementById('view3d-points').textContent.trim());
  var bytes = new Uint8Array(raw.length);
  for (var b = 0; b < raw.length; ++b) bytes[b] = raw.charCodeAt(b);
  raw = null;
  if (bytes.length !== 10 * n) return fail('the cloud data block is ' + bytes.length + ' bytes, not ' + 10 * n);

  var pos = new Float32Array(3 * n);
  for (var i = 0; i < 3 * n; ++i) pos[i] = meta.origin[i % 3] + meta.step * (bytes[2 * i] | (bytes[2 * i + 1] << 8));
  var palette = meta.classes.map(function (c) { return new THREE.Color(c.color); });
  var photoColours = new Float32Array(3 * n), classColours = new Float32Array(3 * n);
  for (i = 0; i < n; ++i) {
    var c = palette[bytes[9 * n + i]] || palette[0];
    for (var k = 0; k < 3; ++k) photoColours[3 * i + k] = bytes[6 * n + 3 * i + k] / 255;
    classColours[3 * i] = c.r; classColours[3 * i + 1] = c.g; classColours[3 * i + 2] = c.b;
  }
  bytes = null;

  var canvas = document.getElementById('view3d-canvas');
  var renderer;
  try {
    // preserveDrawingBuffer: the picture can be read back (drawnPixels) after it was shown.
    renderer = new THREE.WebGLRenderer({ canvas: canvas, antialias: false, preserveDrawingBuffer: true });
  } catch (e) {
    return fail('this browser gives the page no WebGL (' + e.message + ')');
  }
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(canvas.clientWidth, canvas.clientHeight, false);
  var scene = new THREE.Scene();
  scene.background = new THREE.Color(0xffffff);

  var geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  var colourAttribute = new THREE.BufferAttribute(meta.has_colors ? photoColours : classColours, 3);
  geometry.setAttribute('color', colourAttribute);
  var vertexColours = THREE.VertexColors !== undefined ? THREE.VertexColors : true;
  var cloud = new THREE.Points(geometry, new THREE.PointsMaterial({ size: 2, sizeAttenuation: false, vertexColors: vertexColours }));
  scene.add(cloud);

  // The floor grid: 1 m squares on z = 0, lines on whole metres of the metric frame.
  var lo = new THREE.Vector3().fromArray(meta.min), hi = new THREE.Vector3().fromArray(meta.max);
  var centre = lo.clone().add(hi).multiplyScalar(0.5);
  var gridSize = 2 * Math.ceil(Math.max(hi.x - lo.x, hi.y - lo.y) / 2 + 1);
  var grid = new THREE.GridHelper(gridSize, gridSize, 0x7f7f7f, 0xd0d0d0);
  grid.rotation.x = Math.PI / 2;
  grid.position.set(Math.round(centre.x), Math.round(centre.y), 0);
  scene.add(grid);

  var camera = new THREE.PerspectiveCamera(50, canvas.clientWidth / canvas.clientHeight, 0.01, 1000);
  camera.up.set(0, 0, 1);
  var diagonal = Math.max(1, hi.distanceTo(lo));
  camera.position.set(centre.x - 0.45 * diagonal, centre.y - 0.75 * diagonal, centre.z + 0.7 * diagonal);
  var controls = new THREE.OrbitControls(camera, canvas);
  controls.target.copy(centre);
  controls.update();

  // The two picked points, drawn large, and the segment between them.
  var pickedPositions = new Float32Array(6);
  var pickedGeometry = new THREE.BufferGeometry();
  pickedGeometry.setAttribute('position', new THREE.BufferAttribute(pickedPositions, 3));
  pickedGeometry.setDrawRange(0, 0);
  var pickedMarkers = new THREE.Points(pickedGeometry, new THREE.PointsMaterial({ size: 9, sizeAttenuation: false, color: 0x111111, depthTest: false }));
  var pickedLine = new THREE.Line(pickedGeometry, new THREE.LineBasicMaterial({ color: 0x111111, depthTest: false }));
  scene.add(pickedMarkers, pickedLine);

  function render() { renderer.render(scene, camera); }
  controls.addEventListener('change', render);
  window.addEventListener('resize', function () {
    renderer.setSize(canvas.clientWidth, canvas.clientHeight, false);
    camera.aspect = canvas.clientWidth / canvas.clientHeight;
    camera.updateProjectionMatrix();
    render();
  });

  // The point drawn nearest the viewer within `radius` pixels of a page position, or -1.
  function pick(clientX, clientY, radius) {
    var rect = canvas.getBoundingClientRect();
    var x = clientX - rect.left, y = clientY - rect.top, r2 = (radius || 6) * (radius || 6);
    camera.updateMatrixWorld();
    var m = new THREE.Matrix4().multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse).elements;
    var best = -1, bestDepth = Infinity;
    for (var j = 0; j < n; ++j) {
      var px = pos[3 * j], py = pos[3 * j + 1], pz = pos[3 * j + 2];
      var w = m[3] * px + m[7] * py + m[11] * pz + m[15];
      if (w <= camera.near) continue;
      var dx = ((m[0] * px + m[4] * py + m[8] * pz + m[12]) / w + 1) * 0.5 * rect.width - x;
      if (dx * dx > r2) continue;
      var dy = (1 - (m[1] * px + m[5] * py + m[9] * pz + m[13]) / w) * 0.5 * rect.height - y;
      if (dx * dx + dy * dy > r2 || w >= bestDepth) continue;
      best = j;
      bestDepth = w;
    }
    return best;
  }

  var picked = [];
  var view = { points: n, distance: null, halfwidth95: null };
  function point(j) { return new THREE.Vector3(pos[3 * j], pos[3 * j + 1], pos[3 * j + 2]); }
  function fmt(v, digits) { return v.toFixed(digits); }
  function showPicked() {
    for (var q = 0; q < picked.length; ++q) point(picked[q]).toArray(pickedPositions, 3 * q);
    pickedGeometry.attributes.position.needsUpdate = true;
    pickedGeometry.setDrawRange(0, picked.length);
    if (picked.length < 2) {
      view.distance = view.halfwidth95 = null;
      readout.textContent = picked.length ? 'First point at (' + point(picked[0]).toArray().map(function (v) { return fmt(v, 2); }).join(', ') +
        ') m; click the second.' : 'Click two points to read their distance.';
    } else {
      // 95 %: the scale's relative sigma applies to the whole distance; each end adds one point's noise.
      var d = point(picked[0]).distanceTo(point(picked[1]));
      var sd = Math.sqrt(Math.pow(d * meta.scale_rel_sigma, 2) + 2 * Math.pow(meta.point_sigma_m, 2));
      view.distance = d;
      view.halfwidth95 = 1.96 * sd;
      readout.innerHTML = 'Distance <b id="view3d-distance">' + fmt(d, 3) + ' m &plusmn; ' + fmt(1.96 * sd, 3) + ' m' +
        '</b> (95 %); height difference ' + fmt(Math.abs(pos[3 * picked[0] + 2] - pos[3 * picked[1] + 2]), 3) + ' m.';
    }
    render();
  }
  function click(clientX, clientY) {
    var j = pick(clientX, clientY);
    if (j < 0) return -1;
    if (picked.length === 2) picked = [];
    picked.push(j);
    showPicked();
    return j;
  }
  var downAt = null;
  canvas.addEventListener('pointerdown', function (e) { downAt = [e.clientX, e.clientY]; });
  canvas.addEventListener('pointerup', function (e) {
    // A drag orbits; only a press released where it began measures.
    if (downAt && Math.abs(e.clientX - downAt[0]) + Math.abs(e.clientY - downAt[1]) <= 4) click(e.clientX, e.clientY);
    downAt = null;
  });
  document.getElementById('view3d-clear').addEventListener('click', function () { picked = []; showPicked(); });
  document.getElementById('view3d-grid').addEventListener('change', function (e) { grid.visible = e.target.checked; render(); });
  var byClass = !meta.has_colors;
  var colourButton = document.getElementById('view3d-colour');
  function setColouring(classes) {
    byClass = classes;
    colourAttribute.array = classes ? classColours : photoColours;
    colourAttribute.needsUpdate = true;
    colourButton.textContent = classes ? 'colour by photo' : 'colour by class';
    render();
  }
  colourButton.addEventListener('click', function () { setColouring(!byClass); });
  if (!meta.has_colors) colourButton.disabled = true;

  view.project = function (x, y, z) {
    var v = new THREE.Vector3(x, y, z).project(camera), rect = canvas.getBoundingClientRect();
    return [rect.left + (v.x + 1) / 2 * rect.width, rect.top + (1 - v.y) / 2 * rect.height];
  };
  view.pick = pick;
  view.click = click;
  view.point = function (j) { return point(j).toArray(); };
  view.setColouring = setColouring;
  // Pixels of the canvas the cloud covers (grid and markers hidden): proof that it was drawn.
  view.drawnPixels = function () {
    var gridWas = grid.visible;
    grid.visible = pickedMarkers.visible = pickedLine.visible = false;
    render();
    var gl = renderer.getContext(), w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    var px = new Uint8Array(4 * w * h);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    var count = 0;
    for (var p = 0; p < px.length; p += 4) if (px[p] < 245 || px[p + 1] < 245 || px[p + 2] < 245) ++count;
    grid.visible = gridWas;
    pickedMarkers.visible = pickedLine.visible = true;
    render();
    return count;
  };
  render();
  view.ready = true;
  window.metricsfmView = view;
})();
