// The csfa scan viewer. Reads the scan embedded by `csfa view` (JSON in #scan-data: coordinates in mm,
// flat x,y,z arrays; *_probe arrays give the probe index at which each element appears) and draws the
// part, the discovered points coloured by one metric, the probe path and the boundary probes, with a
// slider that replays the probes in order. URL hash options: view=top|bottom|iso|front, panel=0 hides the panel,
// probe=N opens the replay after probe N (0-based).
(function () {
  'use strict';
  const data = JSON.parse(document.getElementById('scan-data').textContent);
  const hash = new URLSearchParams(window.location.hash.slice(1));
  const background = 0x20242b;

  // Points ramp from dark blue to pale green-blue (ColorBrewer YlGnBu reversed, 7 stops; t in [0, 1]):
  // blue like the paper's points, and apart from the grey part, the yellow path and the red boundaries.
  const ramp = [[8, 29, 88], [37, 52, 148], [34, 94, 168], [29, 145, 192], [65, 182, 196], [127, 205, 187],
                [199, 233, 180]];
  function colourAt(t) {
    const x = Math.min(Math.max(t, 0), 1) * (ramp.length - 1);
    const i = Math.min(Math.floor(x), ramp.length - 2), f = x - i;
    return ramp[i].map((c, k) => (c + f * (ramp[i + 1][k] - c)) / 255);
  }

  function floatAttribute(flat) { return new THREE.Float32BufferAttribute(flat, 3); }

  // A part is a zero-thickness shell: what was measured on its other side lies right behind the faces
  // seen, so the depth test alone shows it through them. Given the surface normal at each vertex, the
  // fragments of points and path on surface facing away from the camera are not drawn.
  function cullBackFacing(material, geometry, normals) {
    if (normals.length === 0 || normals.length !== geometry.getAttribute('position').array.length) return;
    geometry.setAttribute('normal', floatAttribute(normals));
    material.onBeforeCompile = (shader) => {
      shader.vertexShader = shader.vertexShader
        .replace('void main() {', 'varying float vFacing;\nvoid main() {')
        .replace('#include <project_vertex>', '#include <project_vertex>\nvFacing = (normalMatrix * normal).z;');
      shader.fragmentShader = shader.fragmentShader
        .replace('void main() {', 'varying float vFacing;\nvoid main() {\nif (vFacing < 0.0) discard;');
    };
  }

  // Index of the last element whose probe index is <= probe (arrays are sorted), plus one.
  function countUpTo(probes, probe) {
    let lo = 0, hi = probes.length;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (probes[mid] <= probe) lo = mid + 1; else hi = mid;
    }
    return lo;
  }

  function bounds() {
    const box = new THREE.Box3();
    for (const flat of [data.points, data.path, data.boundary, data.mesh ? data.mesh.positions : []])
      for (let i = 0; i + 2 < flat.length; i += 3) box.expandByPoint(new THREE.Vector3(flat[i], flat[i + 1], flat[i + 2]));
    if (box.isEmpty()) box.expandByPoint(new THREE.Vector3(0, 0, 0));
    return box;
  }

  const container = document.getElementById('view');
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(window.innerWidth, window.innerHeight);
  renderer.setClearColor(background);
  container.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.add(new THREE.AmbientLight(0xffffff, 0.45));
  const box = bounds();
  const centre = box.getCenter(new THREE.Vector3());
  const radius = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 1e-3);
  const camera = new THREE.OrthographicCamera(-1, 1, 1, -1, radius * 0.01, radius * 20);
  const headLight = new THREE.DirectionalLight(0xffffff, 1.1);
  camera.add(headLight);
  scene.add(camera);

  let meshObject = null;
  if (data.mesh) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', floatAttribute(data.mesh.positions));
    g.setIndex(data.mesh.indices);
    g.computeVertexNormals();
    // Pushed back in depth by about a quarter step (in units of a 24-bit depth buffer over the camera's
    // depth range) so that measured points, which scatter about the surface by the sensor noise, are
    // drawn over it.
    const depthUnit = (radius * 20) / (1 << 24);
    const m = new THREE.MeshLambertMaterial({ color: 0xb8b8b8, side: THREE.DoubleSide, polygonOffset: true,
                                              polygonOffsetFactor: 2,
                                              polygonOffsetUnits: 0.25 * (data.step_mm || radius / 100) / depthUnit });
    meshObject = new THREE.Mesh(g, m);
    scene.add(meshObject);
  }

  const pointGeometry = new THREE.BufferGeometry();
  pointGeometry.setAttribute('position', floatAttribute(data.points));
  const colours = new THREE.BufferAttribute(new Float32Array(data.points.length), 3);
  pointGeometry.setAttribute('color', colours);
  // Colours the points by data.metrics[index] over its range (values outside it are clamped).
  function colourBy(index) {
    const metric = data.metrics[index];
    const [lo, hi] = metric.range;
    metric.values.forEach((v, i) => colours.array.set(colourAt(hi > lo ? (v - lo) / (hi - lo) : 0.5), 3 * i));
    colours.needsUpdate = true;
    document.getElementById('legend-lo').textContent = lo.toPrecision(6);
    document.getElementById('legend-hi').textContent = hi.toPrecision(6);
  }
  const pointMaterial = new THREE.PointsMaterial({ size: 3, vertexColors: true, sizeAttenuation: false });
  const points = new THREE.Points(pointGeometry, pointMaterial);
  scene.add(points);
  cullBackFacing(pointMaterial, pointGeometry, data.point_normals);

  const pathGeometry = new THREE.BufferGeometry();
  pathGeometry.setAttribute('position', floatAttribute(data.path));
  const pathMaterial = new THREE.LineBasicMaterial({ color: 0xffd400, transparent: true, opacity: 0.55 });
  const path = new THREE.Line(pathGeometry, pathMaterial);
  scene.add(path);
  cullBackFacing(pathMaterial, pathGeometry, data.path_normals);

  const boundaryGeometry = new THREE.BufferGeometry();
  boundaryGeometry.setAttribute('position', floatAttribute(data.boundary));
  const boundaryMaterial = new THREE.PointsMaterial({ size: 5, color: 0xff2020, sizeAttenuation: false });
  const boundary = new THREE.Points(boundaryGeometry, boundaryMaterial);
  scene.add(boundary);

  // The part's up is +z for every view (OrbitControls fixes its up axis when it is created); the top view
  // looks down a hair off the axis so that +y is up on screen.
  camera.up.set(0, 0, 1);
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.target.copy(centre);

  // Orthographic frame that fits the bounding box, seen from the named view, with 10 % margin.
  function setView(name) {
    const dirs = { top: [0, -1e-4, 1], bottom: [0, -1e-4, -1], front: [0, -1, 0], iso: [1, -1, 1.2] };
    const d = dirs[name] || dirs.iso;
    const dir = new THREE.Vector3(d[0], d[1], d[2]).normalize();
    camera.position.copy(centre).addScaledVector(dir, radius * 4);
    camera.lookAt(centre);
    camera.updateMatrixWorld();
    const inView = box.clone().applyMatrix4(camera.matrixWorldInverse);
    const size = inView.getSize(new THREE.Vector3());
    const aspect = window.innerWidth / window.innerHeight;
    const half = 0.55 * Math.max(size.y, size.x / aspect, 1e-3);
    Object.assign(camera, { left: -half * aspect, right: half * aspect, top: half, bottom: -half, zoom: 1 });
    camera.updateProjectionMatrix();
    controls.target.copy(centre);
    controls.update();
  }

  // Point sprites one step wide on screen, so that a complete scan reads as a closed surface.
  function updatePointSize() {
    const pixelsPerMm = renderer.domElement.height / ((camera.top - camera.bottom) / camera.zoom);
    const step = data.step_mm || radius / 100;
    pointMaterial.size = Math.min(Math.max(step * Math.sqrt(data.point_stride) * pixelsPerMm, 2), 40);
    boundaryMaterial.size = Math.min(Math.max(1.2 * pointMaterial.size, 4), 48);
  }

  // Drawn every animation frame: headless Chromium's screenshot shows a WebGL canvas only when it was
  // drawn in the frame it captures (rendering on demand gave blank captures).
  function frame() {
    updatePointSize();
    renderer.render(scene, camera);
  }

  const slider = document.getElementById('time');
  const timeLabel = document.getElementById('time-label');
  function showUpTo(probe) {
    pointGeometry.setDrawRange(0, countUpTo(data.point_probe, probe));
    pathGeometry.setDrawRange(0, countUpTo(data.path_probe, probe));
    boundaryGeometry.setDrawRange(0, countUpTo(data.boundary_probe, probe));
    timeLabel.textContent = data.probes_total ? (probe + 1) + ' / ' + data.probes_total : 'none recorded';
  }

  function fillPanel() {
    document.getElementById('title').textContent = data.title;
    const parts = [data.points_total + ' points', data.probes_total + ' probes', data.boundary_total + ' boundary probes'];
    if (data.step_mm) parts.push('d = ' + data.step_mm + ' mm');
    document.getElementById('summary').textContent = parts.join(', ') + (data.mesh_name ? '; part: ' + data.mesh_name : '; no part mesh');
    document.getElementById('decimation').textContent = data.decimation_note;
    const select = document.getElementById('metric');
    data.metrics.forEach((m, i) => select.add(new Option(m.label, String(i))));
    select.addEventListener('change', () => colourBy(Number(select.value)));
    colourBy(0);
    const legend = document.getElementById('legend').getContext('2d');
    for (let x = 0; x < 256; ++x) {
      const c = colourAt(x / 255).map((v) => Math.round(v * 255));
      legend.fillStyle = 'rgb(' + c.join(',') + ')';
      legend.fillRect(x, 0, 1, 1);
    }
    for (const [id, object] of [['show-mesh', meshObject], ['show-points', points], ['show-path', path], ['show-boundary', boundary]]) {
      const box = document.getElementById(id);
      if (!object) { box.disabled = true; box.checked = false; continue; }
      box.addEventListener('change', () => { object.visible = box.checked; });
    }
    if (hash.get('panel') === '0') document.getElementById('panel').style.display = 'none';
  }

  let playing = null;
  function togglePlay() {
    const button = document.getElementById('play');
    if (playing) { clearInterval(playing); playing = null; button.textContent = 'play'; return; }
    if (Number(slider.value) >= Number(slider.max)) slider.value = 0;
    const perTick = Math.max(1, Math.round(data.probes_total / 600));
    button.textContent = 'pause';
    playing = setInterval(() => {
      slider.value = Math.min(Number(slider.value) + perTick, Number(slider.max));
      showUpTo(Number(slider.value));
      if (Number(slider.value) >= Number(slider.max)) togglePlay();
    }, 30);
  }

  fillPanel();
  slider.max = Math.max(data.probes_total - 1, 0);
  const start = Number(hash.get('probe'));
  slider.value = hash.has('probe') && start >= 0 ? Math.min(start, Number(slider.max)) : slider.max;
  slider.addEventListener('input', () => showUpTo(Number(slider.value)));
  document.getElementById('play').addEventListener('click', togglePlay);
  window.addEventListener('resize', () => { renderer.setSize(window.innerWidth, window.innerHeight); setView(currentView); });
  window.addEventListener('keydown', (e) => {
    const views = { t: 'top', b: 'bottom', i: 'iso', f: 'front' };
    if (views[e.key]) { currentView = views[e.key]; setView(currentView); }
  });
  let currentView = hash.get('view') || 'iso';
  setView(currentView);
  showUpTo(Number(slider.value));
  renderer.setAnimationLoop(frame);
})();
