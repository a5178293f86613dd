// rpk viewer: builds a three.js scene from the page's embedded JSON (clouds, meshes, trajectories,
// boxes), with orbit controls (ours: spherical coordinates about a target, z up), a point size slider,
// a colour-by selector and per-layer visibility. Renders on demand; window.rpkViewer is the test hook.
(function () {
  'use strict';
  const data = JSON.parse(document.getElementById('rpk-data').textContent);
  const canvas = document.getElementById('view');
  // Colours in the page are display (sRGB) bytes, as in rpk's PNG renders: pass them through unchanged.
  THREE.ColorManagement.enabled = false;
  const renderer = new THREE.WebGLRenderer({ canvas: canvas, antialias: false, preserveDrawingBuffer: true });
  renderer.outputColorSpace = THREE.LinearSRGBColorSpace;
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setClearColor(0xffffff, 1);
  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 1000);
  camera.up.set(0, 0, 1);
  // Lighting that needs no direction bookkeeping: ambient plus a sky (+z) / ground hemisphere.
  // three's Lambert BRDF divides by pi, so intensities are given in multiples of pi.
  scene.add(new THREE.AmbientLight(0xffffff, 0.4 * Math.PI));
  const sky = new THREE.HemisphereLight(0xffffff, 0x606060, 0.6 * Math.PI);
  sky.position.set(0, 0, 1);
  scene.add(sky);
  scene.add(camera);

  function decode(b64, Type) {
    const bin = atob(b64);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
    return new Type(bytes.buffer);
  }

  const layers = [];  // { name, kind, object, modes?: {mode: Float32Array colours} }
  const bounds = new THREE.Box3();
  let pointSize = data.point_size || 2;

  for (const c of data.clouds) {
    const geom = new THREE.BufferGeometry();
    geom.setAttribute('position', new THREE.BufferAttribute(decode(c.positions, Float32Array), 3));
    const modes = {};
    for (const m of c.colors) {
      const u8 = decode(m.rgb, Uint8Array);
      const f = new Float32Array(u8.length);
      for (let i = 0; i < u8.length; ++i) f[i] = u8[i] / 255;
      modes[m.mode] = f;
    }
    const first = Object.keys(modes)[0];
    geom.setAttribute('color', new THREE.BufferAttribute(modes[first], 3));
    geom.computeBoundingBox();
    if (c.shown > 0) bounds.union(geom.boundingBox);
    const mat = new THREE.PointsMaterial({ size: pointSize, sizeAttenuation: false, vertexColors: true });
    const obj = new THREE.Points(geom, mat);
    scene.add(obj);
    layers.push({ name: c.name, kind: 'cloud', object: obj, modes: modes, shown: c.shown, total: c.total, swatch: c.swatch });
  }
  for (const m of data.meshes) {
    const geom = new THREE.BufferGeometry();
    geom.setAttribute('position', new THREE.BufferAttribute(decode(m.positions, Float32Array), 3));
    geom.setIndex(new THREE.BufferAttribute(decode(m.indices, Uint32Array), 1));
    const opts = { side: THREE.DoubleSide };
    if (m.colors) {
      const u8 = decode(m.colors, Uint8Array);
      const f = new Float32Array(u8.length);
      for (let i = 0; i < u8.length; ++i) f[i] = u8[i] / 255;
      geom.setAttribute('color', new THREE.BufferAttribute(f, 3));
      opts.vertexColors = true;
    } else {
      opts.color = new THREE.Color(m.swatch);
    }
    geom.computeVertexNormals();
    geom.computeBoundingBox();
    bounds.union(geom.boundingBox);
    const obj = new THREE.Mesh(geom, new THREE.MeshLambertMaterial(opts));
    scene.add(obj);
    layers.push({ name: m.name, kind: 'mesh', object: obj, shown: m.shown, total: m.total, swatch: m.swatch });
  }
  for (const t of data.trajectories) {
    const geom = new THREE.BufferGeometry();
    geom.setAttribute('position', new THREE.BufferAttribute(decode(t.positions, Float32Array), 3));
    geom.computeBoundingBox();
    bounds.union(geom.boundingBox);
    const obj = new THREE.Line(geom, new THREE.LineBasicMaterial({ color: new THREE.Color(t.swatch) }));
    scene.add(obj);
    layers.push({ name: t.name, kind: 'trajectory', object: obj, shown: t.shown, total: t.total, swatch: t.swatch });
  }
  for (const b of data.boxes) {
    const group = new THREE.Group();
    for (const box of b.boxes) {
      const edges = new THREE.EdgesGeometry(new THREE.BoxGeometry(box.size[0], box.size[1], box.size[2]));
      const lines = new THREE.LineSegments(edges, new THREE.LineBasicMaterial({ color: new THREE.Color(box.color) }));
      lines.position.set(box.center[0], box.center[1], box.center[2]);
      lines.rotation.set(0, 0, box.yaw);
      group.add(lines);
      const half = new THREE.Vector3(box.size[0], box.size[1], box.size[2]).multiplyScalar(0.5 * Math.SQRT2);
      const c = new THREE.Vector3(box.center[0], box.center[1], box.center[2]);
      bounds.union(new THREE.Box3(c.clone().sub(half), c.clone().add(half)));
    }
    scene.add(group);
    layers.push({ name: b.name, kind: 'boxes', object: group, shown: b.boxes.length, total: b.boxes.length, swatch: b.swatch });
  }
  if (bounds.isEmpty()) bounds.set(new THREE.Vector3(-1, -1, -1), new THREE.Vector3(1, 1, 1));

  // Orbit controls: the camera sits at target + r * (cos(el) cos(az), cos(el) sin(az), sin(el)).
  const target = bounds.getCenter(new THREE.Vector3());
  const radius = Math.max(bounds.getSize(new THREE.Vector3()).length() / 2, 1e-3);
  const orbit = { azimuth: -Math.PI / 4, elevation: Math.PI / 5, distance: radius / Math.sin(THREE.MathUtils.degToRad(22.5)) * 1.1 };
  function placeCamera() {
    const ce = Math.cos(orbit.elevation);
    camera.position.set(target.x + orbit.distance * ce * Math.cos(orbit.azimuth),
                        target.y + orbit.distance * ce * Math.sin(orbit.azimuth),
                        target.z + orbit.distance * Math.sin(orbit.elevation));
    camera.near = Math.max(orbit.distance / 1000, 1e-4);
    camera.far = orbit.distance + radius * 10;
    camera.lookAt(target);
    camera.updateProjectionMatrix();
  }
  let drag = null;
  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('pointerdown', (e) => {
    drag = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey };
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener('pointerup', () => { drag = null; });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX;
    drag.y = e.clientY;
    if (drag.pan) {
      const scale = 2 * orbit.distance * Math.tan(THREE.MathUtils.degToRad(camera.fov / 2)) / canvas.clientHeight;
      const right = new THREE.Vector3().setFromMatrixColumn(camera.matrixWorld, 0);
      const up = new THREE.Vector3().setFromMatrixColumn(camera.matrixWorld, 1);
      target.addScaledVector(right, -dx * scale).addScaledVector(up, dy * scale);
    } else {
      orbit.azimuth -= dx * 0.008;
      orbit.elevation = Math.min(Math.max(orbit.elevation + dy * 0.008, -1.55), 1.55);
    }
    render();
  });
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    orbit.distance *= Math.exp(e.deltaY * 0.001);
    render();
  }, { passive: false });

  // Panel: point size, colour-by (the modes any cloud offers), layer checkboxes, counts.
  const sizeInput = document.getElementById('point-size');
  const sizeValue = document.getElementById('point-size-value');
  sizeInput.value = pointSize;
  sizeValue.textContent = pointSize;
  sizeInput.addEventListener('input', () => {
    pointSize = parseFloat(sizeInput.value);
    sizeValue.textContent = pointSize;
    for (const l of layers) if (l.kind === 'cloud') l.object.material.size = pointSize;
    render();
  });
  const select = document.getElementById('color-by');
  const modeNames = [];
  for (const l of layers) if (l.modes) for (const m of Object.keys(l.modes)) if (!modeNames.includes(m)) modeNames.push(m);
  for (const m of modeNames) {
    const opt = document.createElement('option');
    opt.value = m;
    opt.textContent = m;
    select.appendChild(opt);
  }
  function setColorMode(mode) {
    for (const l of layers) {
      if (!l.modes || !l.modes[mode]) continue;
      l.object.geometry.setAttribute('color', new THREE.BufferAttribute(l.modes[mode], 3));
    }
    select.value = mode;
    render();
  }
  select.addEventListener('change', () => setColorMode(select.value));
  const layerDiv = document.getElementById('layers');
  for (const l of layers) {
    const label = document.createElement('label');
    const box = document.createElement('input');
    box.type = 'checkbox';
    box.checked = true;
    box.className = 'layer-toggle';
    box.dataset.layer = l.name;
    box.addEventListener('change', () => { l.object.visible = box.checked; render(); });
    const sw = document.createElement('span');
    sw.className = 'swatch';
    sw.style.background = l.swatch;
    label.appendChild(box);
    label.appendChild(sw);
    label.appendChild(document.createTextNode(l.name + ' (' + l.kind + ')'));
    layerDiv.appendChild(label);
  }
  const counts = [];
  for (const l of layers) {
    if (l.kind === 'cloud') counts.push(l.name + ': ' + l.shown.toLocaleString('en') + ' of ' + l.total.toLocaleString('en') + ' points shown');
    if (l.kind === 'mesh') counts.push(l.name + ': ' + l.shown.toLocaleString('en') + ' of ' + l.total.toLocaleString('en') + ' triangles');
  }
  document.getElementById('counts').textContent = counts.join('\n');

  function resize() {
    renderer.setSize(window.innerWidth, window.innerHeight, false);
    camera.aspect = window.innerWidth / Math.max(window.innerHeight, 1);
  }
  function render() {
    placeCamera();
    renderer.render(scene, camera);
  }
  window.addEventListener('resize', () => { resize(); render(); });
  resize();
  if (data.default_mode) setColorMode(data.default_mode);
  render();

  window.rpkViewer = {
    ready: true,
    layers: layers.map((l) => ({ name: l.name, kind: l.kind, shown: l.shown, total: l.total })),
    colorModes: modeNames,
    setLayerVisible: function (name, visible) {
      for (const box of document.querySelectorAll('.layer-toggle'))
        if (box.dataset.layer === name && box.checked !== visible) box.click();
    },
    setColorMode: setColorMode,
    render: render,
  };
})();
