// envquad view: the page's code (a classic script; index.html calls envquadViewStart with
// three.js and data.js's object). docs/EXPORTS.md, "view", describes the page.
//
// Frame: three.js world (+Y up); data.js gives every direction in it ("direction_threejs",
// envquad (x, y, z) -> (z, y, -x)). Units: a DirectionalLight with colour x intensity = B_i
// gives irradiance B_i cos on a surface (three.js r155+ physically based lights), the
// LightProbe holds radiance SH that three.js convolves with the cosine itself, so the
// Lambertian surfaces show albedo/pi x irradiance, as envquad's renderer does.
//
// K: the first k lights (heaviest first) cast shadows; every other light i is folded into
// the probe as a windowed delta, c_j += w_band(j) * B_i * Y_j(w_i), so Σ_{i<k} B_i + √(4π) c_0
// is the map's ∫ L dω for every k. Tone mapping: linear at a fixed exposure, the same for
// every k.

globalThis.envquadViewStart = function envquadViewStart(THREE, data) {
  'use strict';
  const lights = data.lights;
  const kMax = data.k_max;
  const params = new URLSearchParams(location.hash.slice(1));
  const clampK = (k) => Math.max(1, Math.min(kMax, Math.round(k)));
  let k = clampK(Number(params.get('k') ?? data.k_default));
  let meshName = params.get('mesh') === 'sphere' ? 'sphere' : 'knot';
  let azimuthDeg = Number(params.get('azimuth') ?? 0) || 0;

  // --- The probe for k shadowed lights ---
  const window3 = data.residual.window;
  const band = (j) => (j === 0 ? 0 : j < 4 ? 1 : 2);
  // The real orthonormal SH, l <= 2, in three.js SphericalHarmonics3's order and signs, with
  // the constants to double precision (three.js's getBasisAt rounds them to 6 digits).
  const Y0 = 0.5 * Math.sqrt(1 / Math.PI), Y1 = Math.sqrt(3 / (4 * Math.PI));
  const Y2XY = Math.sqrt(15 / (4 * Math.PI)), Y2Z = Math.sqrt(5 / (16 * Math.PI)), Y2XX = Math.sqrt(15 / (16 * Math.PI));
  const basisAt = ([x, y, z]) => [Y0, Y1 * y, Y1 * z, Y1 * x, Y2XY * x * y, Y2XY * y * z, Y2Z * (3 * z * z - 1), Y2XY * x * z, Y2XX * (x * x - y * y)];
  function probeSh(kk) {
    const c = data.residual.sh2_threejs_windowed.map((v) => v.slice());
    for (let i = kk; i < lights.length; i++) {
      const basis = basisAt(lights[i].direction_threejs);
      const b = lights[i].weight_rgb;
      for (let j = 0; j < 9; j++) for (let ch = 0; ch < 3; ch++) c[j][ch] += window3[band(j)] * b[ch] * basis[j];
    }
    return c;
  }
  // Σ_{i<k} B_i + √(4π) c_0 (window w_0 = 1): the total the scene holds.
  function totalRgb(kk) {
    const c0 = probeSh(kk)[0];
    const t = c0.map((v) => v * Math.sqrt(4 * Math.PI) / window3[0]);
    for (let i = 0; i < kk; i++) for (let ch = 0; ch < 3; ch++) t[ch] += lights[i].weight_rgb[ch];
    return t;
  }

  // --- Scene ---
  const canvas = document.getElementById('scene');
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setSize(canvas.width, canvas.height, false);
  renderer.shadowMap.enabled = true;
  renderer.shadowMap.type = THREE.PCFShadowMap;
  renderer.toneMapping = THREE.LinearToneMapping;
  renderer.toneMappingExposure = data.display.exposure;
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0.1, 0.1, 0.12);
  const grey = new THREE.Color().setRGB(data.display.albedo, data.display.albedo, data.display.albedo, THREE.LinearSRGBColorSpace);
  const ground = new THREE.Mesh(new THREE.PlaneGeometry(24, 24), new THREE.MeshLambertMaterial({ color: grey }));
  ground.rotation.x = -Math.PI / 2;
  ground.receiveShadow = true;
  scene.add(ground);
  const meshes = {
    knot: new THREE.Mesh(new THREE.TorusKnotGeometry(0.45, 0.16, 256, 32), new THREE.MeshLambertMaterial({ color: grey })),
    sphere: new THREE.Mesh(new THREE.SphereGeometry(0.6, 128, 64), new THREE.MeshLambertMaterial({ color: grey })),
  };
  meshes.knot.position.set(0, 0.95, 0);
  meshes.sphere.position.set(0, 0.6, 0);
  for (const m of Object.values(meshes)) {
    m.castShadow = true;
    m.receiveShadow = true;
    m.geometry.computeBoundingSphere();
    scene.add(m);
  }
  const SHADOW_HALF = 3;
  const directional = lights.slice(0, kMax).map((l, i) => {
    const b = l.weight_rgb;
    const m = Math.max(b[0], b[1], b[2]);
    const light = new THREE.DirectionalLight();
    light.name = 'envquad light ' + (i + 1);
    light.color.setRGB(m > 0 ? b[0] / m : 0, m > 0 ? b[1] / m : 0, m > 0 ? b[2] / m : 0, THREE.LinearSRGBColorSpace);
    light.intensity = m;
    light.position.fromArray(l.direction_threejs).multiplyScalar(10);
    light.castShadow = true;
    light.shadow.mapSize.set(1024, 1024);
    Object.assign(light.shadow.camera, { left: -SHADOW_HALF, right: SHADOW_HALF, top: SHADOW_HALF, bottom: -SHADOW_HALF, near: 0.5, far: 30 });
    light.shadow.camera.updateProjectionMatrix();
    light.shadow.bias = -0.0005;
    light.shadow.normalBias = 0.02;
    scene.add(light);
    scene.add(light.target);
    return light;
  });
  const probe = new THREE.LightProbe();
  scene.add(probe);
  const camera = new THREE.PerspectiveCamera(40, canvas.width / canvas.height, 0.1, 100);

  function apply() {
    for (const [name, m] of Object.entries(meshes)) m.visible = name === meshName;
    directional.forEach((l, i) => { l.visible = i < k; });
    const sh = probeSh(k);
    sh.forEach((v, j) => probe.sh.coefficients[j].set(v[0], v[1], v[2]));
    const a = (azimuthDeg * Math.PI) / 180;
    camera.position.set(4.6 * Math.sin(a), 3.8, 4.6 * Math.cos(a));
    camera.lookAt(0, 0.45, 0);
    camera.updateMatrixWorld();
    renderer.render(scene, camera);
  }

  // --- The map's markers and the table ---
  const svg = document.getElementById('markers');
  const NS = 'http://www.w3.org/2000/svg';
  const W = data.map.image_width, H = data.map.image_height;
  svg.setAttribute('viewBox', `0 0 ${W} ${H}`);
  svg.setAttribute('preserveAspectRatio', 'none');
  const markerScale = W / 1024;
  const markers = lights.map((l, i) => {
    const g = document.createElementNS(NS, 'g');
    const x = l.u * W, y = l.v * H;
    const c = document.createElementNS(NS, 'circle');
    c.setAttribute('cx', x);
    c.setAttribute('cy', y);
    c.setAttribute('r', (4 + 90 * Math.sqrt(l.share)) * markerScale);
    c.setAttribute('fill', 'none');
    c.setAttribute('stroke-width', 2 * markerScale);
    const t = document.createElementNS(NS, 'text');
    t.setAttribute('x', x + (7 + 90 * Math.sqrt(l.share)) * markerScale);
    t.setAttribute('y', y - 4 * markerScale);
    t.textContent = `${i + 1}: ${(100 * l.share).toFixed(1)}%`;
    g.append(c, t);
    if (i >= 64) g.style.display = 'none';
    svg.append(g);
    return { c, t };
  });
  function drawMarkers() {
    markers.forEach(({ c, t }, i) => {
      const shadowed = i < k;
      c.setAttribute('stroke', shadowed ? '#ffd21f' : '#9ad');
      c.setAttribute('stroke-dasharray', shadowed ? '' : `${4 * markerScale} ${3 * markerScale}`);
      t.setAttribute('fill', shadowed ? '#ffd21f' : '#9ad');
      t.style.display = shadowed || i < 16 ? '' : 'none';
    });
  }
  const table = document.getElementById('lights');
  const fmt = (v) => v.map((x) => x.toPrecision(4)).join(', ');
  table.innerHTML = '<tr><th>#</th><th>weight B (RGB, map units × sr)</th><th>share</th><th>direction (three.js)</th></tr>' +
    lights.slice(0, 32).map((l, i) => `<tr><td>${i + 1}</td><td>${fmt(l.weight_rgb)}</td><td>${(100 * l.share).toFixed(2)}%</td><td>${fmt(l.direction_threejs)}</td></tr>`).join('');

  // --- Controls ---
  const kInput = document.getElementById('k'), kOut = document.getElementById('k-out');
  const azInput = document.getElementById('azimuth'), azOut = document.getElementById('azimuth-out');
  const meshSelect = document.getElementById('mesh');
  kInput.max = String(kMax);
  kInput.value = String(k);
  azInput.value = String(azimuthDeg);
  meshSelect.value = meshName;
  const status = document.getElementById('status');
  function refresh() {
    kOut.textContent = `${k} of ${lights.length}`;
    azOut.textContent = `${azimuthDeg}°`;
    drawMarkers();
    apply();
    const t = totalRgb(k), ref = data.total_rgb;
    const err = Math.max(...t.map((v, ch) => Math.abs(v - ref[ch]) / Math.max(Math.abs(ref[ch]), 1e-300)));
    status.textContent = `k = ${k}: Σ shadowed lights + probe = ∫ L dω to ${err.toExponential(1)} (relative, per channel); ` +
      `linear tone mapping, exposure ${data.display.exposure.toPrecision(4)} (fixed for every k); first frame at ${api.firstFrameMs.toFixed(0)} ms.`;
  }
  kInput.addEventListener('input', () => { k = clampK(Number(kInput.value)); refresh(); });
  azInput.addEventListener('input', () => { azimuthDeg = Number(azInput.value); refresh(); });
  meshSelect.addEventListener('change', () => { meshName = meshSelect.value; refresh(); });
  document.getElementById('summary').textContent =
    `${data.map.file} (${data.map.width}×${data.map.height}), ${data.rule}: ${lights.length} light${lights.length === 1 ? '' : 's'}, ` +
    `residual ${data.residual.kind}; three.js r${THREE.REVISION}; ${data.generator}.`;

  // --- For scripts (tests/consumers/test_view.py) ---
  const api = {
    data,
    firstFrameMs: NaN,
    threeImportedMs: globalThis.envquadThreeImportedMs ?? NaN,
    get k() { return k; },
    setK(kk) { k = clampK(kk); kInput.value = String(k); refresh(); },
    setMesh(name) { meshName = name === 'sphere' ? 'sphere' : 'knot'; meshSelect.value = meshName; refresh(); },
    setAzimuth(deg) { azimuthDeg = deg; azInput.value = String(deg); refresh(); },
    probeSh,
    totalRgb,
    meshBounds() {
      const m = meshes[meshName];
      const s = m.geometry.boundingSphere;
      return { center: m.position.clone().add(s.center).toArray(), radius: s.radius };
    },
    // Drawing-buffer pixel (x right, y down) of a world point.
    worldToCanvas(p) {
      const v = new THREE.Vector3().fromArray(p).project(camera);
      return [((v.x + 1) / 2) * canvas.width, ((1 - v.y) / 2) * canvas.height];
    },
    // The drawing buffer as base64 RGBA bytes, top row first.
    readPixels() {
      const gl = renderer.getContext();
      const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
      const px = new Uint8Array(w * h * 4);
      gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
      const flipped = new Uint8Array(px.length);
      for (let y = 0; y < h; y++) flipped.set(px.subarray((h - 1 - y) * w * 4, (h - y) * w * 4), y * w * 4);
      let s = '';
      for (let i = 0; i < flipped.length; i += 0x8000) s += String.fromCharCode.apply(null, flipped.subarray(i, i + 0x8000));
      return { width: w, height: h, rgba_base64: btoa(s) };
    },
  };
  apply();
  renderer.getContext().finish();
  api.firstFrameMs = performance.now();
  refresh();
  document.body.dataset.ready = '1';
  return api;
};
