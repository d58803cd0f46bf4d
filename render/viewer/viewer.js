// uavrhc viewer: builds the scene from UAVRHC_DATA (written by render/viewer_html.cpp) with
// three.js r111. World coordinates are East, North, Up in metres; the page draws in a frame
// centred on the map (D.centre subtracted) so that float32 vertices stay precise.
(function () {
  'use strict';
  const D = UAVRHC_DATA;
  const C = D.centre;
  const api = { ready: false, firstFrameMs: null, error: null, timings: {} };
  const mark = (name) => { api.timings[name] = Math.round(performance.now()); };
  mark('script');
  window.uavrhcViewer = api;

  function fail(text) {
    api.error = text;
    const m = document.getElementById('message');
    m.textContent = text;
    m.style.display = 'block';
    console.error('uavrhc viewer: ' + text);
  }

  function bytes(b64) {
    const bin = atob(b64);
    const out = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; ++i) out[i] = bin.charCodeAt(i);
    return out.buffer;
  }
  const local = (x, y, z) => new THREE.Vector3(x - C[0], y - C[1], z - C[2]);
  const localOf = (p) => local(p[0], p[1], p[2]);
  const colorOf = (c) => new THREE.Color(c[0], c[1], c[2]);
  const hexOf = (c) => '#' + c.map((v) => Math.round(v * 255).toString(16).padStart(2, '0')).join('');

  // ---- Renderer, cameras, controls ------------------------------------------------------
  const canvas = document.getElementById('view');
  // The drawing buffer gets its size before the context exists: resizing it later costs a
  // reallocation (slow under SwiftShader).
  canvas.width = Math.round(window.innerWidth * (window.devicePixelRatio || 1));
  canvas.height = Math.round(window.innerHeight * (window.devicePixelRatio || 1));
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ canvas: canvas, antialias: true });
  } catch (e) {
    fail('WebGL is not available in this browser: ' + e.message);
    return;
  }
  mark('webgl');
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(window.innerWidth, window.innerHeight, false);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(1, 1, 1);

  const fmin = D.frame.min, fmax = D.frame.max;
  const frameBox = new THREE.Box3(localOf(fmin), localOf(fmax));
  const frameCentre = frameBox.getCenter(new THREE.Vector3());
  const frameRadius = Math.max(0.5 * frameBox.getSize(new THREE.Vector3()).length(), 1.0);
  const aspect = () => window.innerWidth / Math.max(1, window.innerHeight);

  const up = new THREE.Vector3(0, 0, 1);
  const perspective = new THREE.PerspectiveCamera(40, aspect(), frameRadius * 0.01, frameRadius * 20);
  perspective.up.copy(up);
  const ortho = new THREE.OrthographicCamera(-1, 1, 1, -1, frameRadius * 0.01, frameRadius * 20);
  ortho.up.copy(up);
  let camera = perspective;
  let viewName = 'iso';
  const controls = new THREE.OrbitControls(perspective, canvas);
  controls.screenSpacePanning = true;
  controls.enableDamping = false;

  let needsRender = true;
  const requestRender = () => { needsRender = true; };
  controls.addEventListener('change', requestRender);

  // Directions each view looks along, as the PNG figures (render/scene_view.cpp).
  const VIEWS = {
    iso: { forward: new THREE.Vector3(0.55, 1.0, -0.78).normalize(), ortho: false },
    top: { forward: new THREE.Vector3(0, 1e-4, -1).normalize(), ortho: true },
    front: { forward: new THREE.Vector3(0, 1, 0), ortho: true },
    side: { forward: new THREE.Vector3(-1, 0, 0), ortho: true },
  };

  function frameCorners() {
    const out = [];
    for (let i = 0; i < 8; ++i) {
      out.push(new THREE.Vector3(i & 1 ? frameBox.max.x : frameBox.min.x,
                                 i & 2 ? frameBox.max.y : frameBox.min.y,
                                 i & 4 ? frameBox.max.z : frameBox.min.z));
    }
    return out;
  }

  function setView(name) {
    const v = VIEWS[name];
    if (!v) throw new Error('unknown view ' + name);
    viewName = name;
    const distance = frameRadius * 3.0;
    const target = frameCentre.clone();
    const eye = target.clone().addScaledVector(v.forward, -distance);
    if (v.ortho) {
      camera = ortho;
      ortho.position.copy(eye);
      ortho.zoom = 1;
      ortho.lookAt(target);
      ortho.updateMatrixWorld(true);
      // Fit the frame box: its extent along the camera's screen axes.
      const inv = new THREE.Matrix4().getInverse(ortho.matrixWorld);
      let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
      for (const c of frameCorners()) {
        const q = c.clone().applyMatrix4(inv);
        x0 = Math.min(x0, q.x); x1 = Math.max(x1, q.x);
        y0 = Math.min(y0, q.y); y1 = Math.max(y1, q.y);
      }
      const half = 1.15 * Math.max(0.5 * (y1 - y0), 0.5 * (x1 - x0) / aspect(), 1.0);
      ortho.userData.half = half;
      updateOrtho();
    } else {
      camera = perspective;
      perspective.aspect = aspect();
      perspective.updateProjectionMatrix();
      // The distance at which the frame's bounding sphere fits the narrower field of view.
      const vHalf = perspective.fov * Math.PI / 360;
      const hHalf = Math.atan(Math.tan(vHalf) * aspect());
      const d = 1.1 * frameRadius / Math.sin(Math.min(vHalf, hHalf));
      perspective.position.copy(target).addScaledVector(v.forward, -d);
    }
    controls.object = camera;
    controls.target.copy(target);
    controls.update();
    requestRender();
  }

  function updateOrtho() {
    const h = ortho.userData.half || 1;
    const a = aspect();
    ortho.left = -h * a; ortho.right = h * a; ortho.top = h; ortho.bottom = -h;
    ortho.updateProjectionMatrix();
  }

  mark('cameras');
  // ---- Lights ------------------------------------------------------------------------
  scene.add(new THREE.AmbientLight(0xffffff, 0.5));
  const sun = new THREE.DirectionalLight(0xffffff, 0.5);
  sun.position.set(0.3, -0.6, 1.0);  // as the PNG figures: from above, a little south-east
  scene.add(sun);

  // ---- Geometry layers ----------------------------------------------------------------
  function meshGeometry(layer) {
    const q = layer.quantum, o = layer.origin;  // per layer: a wide one has a coarser grid
    const ints = new Int32Array(bytes(layer.positions));
    const pos = new Float32Array(ints.length);
    for (let i = 0; i < ints.length; i += 3) {
      pos[i] = (ints[i] + o[0]) * q - C[0];
      pos[i + 1] = (ints[i + 1] + o[1]) * q - C[1];
      pos[i + 2] = (ints[i + 2] + o[2]) * q - C[2];
    }
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    g.setIndex(new THREE.BufferAttribute(new Uint32Array(bytes(layer.indices)), 1));
    g.computeBoundingSphere();
    return g;
  }

  const buildingMaterial = new THREE.MeshPhongMaterial({
    color: colorOf(D.colors.building), specular: 0x000000, shininess: 0, flatShading: true,
    side: THREE.DoubleSide, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
  });
  const edgeMaterial = new THREE.LineBasicMaterial({ color: 0x59606b });
  let buildings = null, buildingEdges = null;
  if (D.buildings) {
    const g = meshGeometry(D.buildings);
    mark('buildings');
    buildings = new THREE.Mesh(g, buildingMaterial);
    buildings.renderOrder = 2;
    scene.add(buildings);
    // Feature edges, computed by the writer: index pairs into the same vertices.
    const eg = new THREE.BufferGeometry();
    eg.setAttribute('position', g.getAttribute('position'));
    eg.setIndex(new THREE.BufferAttribute(new Uint32Array(bytes(D.buildings.edges)), 1));
    buildingEdges = new THREE.LineSegments(eg, edgeMaterial);
    buildingEdges.renderOrder = 2;
    scene.add(buildingEdges);
    mark('edges');
  }
  function setTranslucent(on) {
    buildingMaterial.transparent = on;
    buildingMaterial.opacity = on ? 0.45 : 1.0;
    buildingMaterial.depthWrite = !on;
    buildingMaterial.needsUpdate = true;
    edgeMaterial.transparent = on;
    edgeMaterial.opacity = on ? 0.5 : 1.0;
    edgeMaterial.needsUpdate = true;
    document.getElementById('translucent').checked = on;
    requestRender();
  }

  let terrain = null;
  if (D.terrain) {
    terrain = new THREE.Mesh(meshGeometry(D.terrain), new THREE.MeshPhongMaterial({
      color: new THREE.Color(0.80, 0.76, 0.64), specular: 0x000000, shininess: 0,
      flatShading: true, side: THREE.DoubleSide, polygonOffset: true, polygonOffsetFactor: 2,
      polygonOffsetUnits: 2 }));
    scene.add(terrain);
  }

  let boxes = null;
  if (D.boxes) {
    const b = new Float64Array(bytes(D.boxes.data));
    const pts = [];
    for (let i = 0; i < b.length; i += 7) {
      const lo = [b[i], b[i + 1], b[i + 2]], hi = [b[i + 3], b[i + 4], b[i + 5]];
      boxEdges(lo, hi, pts, b[i + 6]);
    }
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.Float32BufferAttribute(pts, 3));
    boxes = new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: 0xd55e00 }));
    boxes.visible = false;
    scene.add(boxes);
  }

  // A box's 12 edges; `yaw` (radians, default 0) turns its frame about the vertical.
  function boxEdges(lo, hi, out, yaw = 0) {
    const cs = Math.cos(yaw), sn = Math.sin(yaw);
    const c = (i) => {
      const x = i & 1 ? hi[0] : lo[0], y = i & 2 ? hi[1] : lo[1];
      return [cs * x - sn * y, sn * x + cs * y, i & 4 ? hi[2] : lo[2]];
    };
    const pairs = [[0, 1], [2, 3], [4, 5], [6, 7], [0, 2], [1, 3], [4, 6], [5, 7],
                   [0, 4], [1, 5], [2, 6], [3, 7]];
    for (const [a, b] of pairs) {
      const p = c(a), q = c(b);
      out.push(p[0] - C[0], p[1] - C[1], p[2] - C[2], q[0] - C[0], q[1] - C[1], q[2] - C[2]);
    }
  }

  mark('layers');
  // ---- Map box, ground grid, axes ----------------------------------------------------------
  const guides = new THREE.Group();
  scene.add(guides);
  const mapLo = D.map.min, mapHi = D.map.max;
  {
    const pts = [];
    boxEdges(mapLo, mapHi, pts);
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.Float32BufferAttribute(pts, 3));
    guides.add(new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: 0x9099a6 })));
  }
  function niceStep(span) {
    const raw = span / 8;
    const p = Math.pow(10, Math.floor(Math.log10(raw)));
    for (const m of [1, 2, 5, 10]) if (m * p >= raw) return m * p;
    return 10 * p;
  }
  const step = niceStep(Math.max(mapHi[0] - mapLo[0], mapHi[1] - mapLo[1]));
  const zStep = niceStep(Math.max(mapHi[2] - mapLo[2], 1) * 1.6);
  {
    const pts = [], z = mapLo[2];
    const x0 = Math.floor(mapLo[0] / step) * step, x1 = Math.ceil(mapHi[0] / step) * step;
    const y0 = Math.floor(mapLo[1] / step) * step, y1 = Math.ceil(mapHi[1] / step) * step;
    for (let x = x0; x <= x1 + 1e-9; x += step) pts.push(x - C[0], y0 - C[1], z - C[2], x - C[0], y1 - C[1], z - C[2]);
    for (let y = y0; y <= y1 + 1e-9; y += step) pts.push(x0 - C[0], y - C[1], z - C[2], x1 - C[0], y - C[1], z - C[2]);
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.Float32BufferAttribute(pts, 3));
    const grid = new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: 0xdfe2e6 }));
    grid.renderOrder = -1;
    guides.add(grid);
  }
  // Labels are HTML elements placed over the canvas at their anchors' projections (textures
  // drawn from 2-D canvases cost seconds at the first frame under SwiftShader).
  const labelLayer = document.getElementById('labels');
  const labels = [];
  function label(text, p, kind, color) {
    const e = document.createElement('div');
    e.className = 'label ' + kind;
    e.textContent = text;
    if (color) e.style.color = color;
    labelLayer.appendChild(e);
    labels.push({ element: e, anchor: p });
  }
  function placeLabels() {
    labelLayer.style.display = guides.visible ? '' : 'none';
    if (!guides.visible) return;
    const w = canvas.clientWidth, h = canvas.clientHeight;
    const q = new THREE.Vector3();
    camera.updateMatrixWorld();  // render() would update it only after the labels
    for (const l of labels) {
      q.copy(l.anchor).project(camera);
      const shown = q.z > -1 && q.z < 1 && Math.abs(q.x) < 1.2 && Math.abs(q.y) < 1.2;
      l.element.style.display = shown ? '' : 'none';
      if (shown) {
        l.element.style.transform = 'translate(' + ((q.x + 1) / 2 * w).toFixed(1) + 'px, ' +
                                    ((1 - q.y) / 2 * h).toFixed(1) + 'px) translate(-50%, -50%)';
      }
    }
  }
  {
    // Axes along the map's edges, with ticks in metres: East and North from its low corner,
    // Up at its north-west corner (behind the scene in the iso view). East's and North's titles
    // sit at their middles, outside their ticks (at their ends North's met Up's base); Up's at
    // its top.
    const len = [mapHi[0] - mapLo[0], mapHi[1] - mapLo[1], mapHi[2] - mapLo[2]];
    const colors = [0xb03030, 0x308030, 0x3050b0];
    const names = ['East (m)', 'North (m)', 'Up (m)'];
    const size = step * 0.22;
    for (let a = 0; a < 3; ++a) {
      const o = a === 2 ? [mapLo[0], mapHi[1], mapLo[2]] : mapLo;
      const end = o.slice(); end[a] += len[a] * 1.08;
      const g = new THREE.BufferGeometry().setFromPoints([localOf(o), localOf(end)]);
      guides.add(new THREE.Line(g, new THREE.LineBasicMaterial({ color: colors[a] })));
      const l = o.slice();
      if (a === 2) l[a] += len[a] * 1.12;
      else l[a] += len[a] * 0.5;
      if (a === 0) l[1] -= size * 3.4;
      if (a === 1) l[0] -= size * 5.5;
      label(names[a], localOf(l), 'axis', '#' + colors[a].toString(16).padStart(6, '0'));
      const s = a === 2 ? zStep : step;
      for (let v = Math.ceil(o[a] / s) * s; v <= o[a] + len[a] + 1e-9; v += s) {
        const p = o.slice(); p[a] = v;
        if (a === 0) p[1] -= size * 1.2;
        if (a === 1) p[0] -= size * 2.0;
        if (a === 2) { p[0] -= size * 1.5; p[1] += size * 1.5; }
        label(String(Math.round(v * 100) / 100), localOf(p), 'tick');
      }
    }
  }

  mark('guides');
  // ---- Start, goal, paths, markers -------------------------------------------------------
  const tubeRadius = Math.max(0.12, frameRadius / 220);
  const startMesh = new THREE.Mesh(new THREE.SphereBufferGeometry(tubeRadius * 3.2, 20, 14),
                                   new THREE.MeshPhongMaterial({ color: colorOf(D.colors.start), specular: 0 }));
  startMesh.position.copy(localOf(D.start));
  scene.add(startMesh);
  const goalMesh = new THREE.Mesh(new THREE.OctahedronBufferGeometry(tubeRadius * 4.0),
                                  new THREE.MeshPhongMaterial({ color: colorOf(D.colors.goal), specular: 0 }));
  goalMesh.position.copy(localOf(D.goal));
  scene.add(goalMesh);

  // One path: its samples (t, p, v, a) exactly as trajectory.csv, and the flown parabola.
  function makePath(P, index) {
    const f = new Float64Array(bytes(P.data));
    const n = P.samples;
    const s = [];
    for (let i = 0; i < n; ++i) {
      const r = 10 * i;
      s.push({ t: f[r], p: [f[r + 1], f[r + 2], f[r + 3]], v: [f[r + 4], f[r + 5], f[r + 6]],
               a: [f[r + 7], f[r + 8], f[r + 9]] });
    }
    return { index: index, label: P.label, color: P.color, dt: P.dt, firstK: P.first_k,
             samples: s, t0: s[0].t, t1: s[n - 1].t, visible: true };
  }

  // State of a path at time t: the parabola p_k + v_k tau + a_k tau^2 / 2 of its step k.
  function stateAt(path, t) {
    const s = path.samples, n = s.length;
    if (n === 1 || t <= path.t0) return { k: 0, tau: 0, p: s[0].p.slice(), v: s[0].v.slice() };
    if (t >= path.t1) return { k: n - 1, tau: 0, p: s[n - 1].p.slice(), v: s[n - 1].v.slice() };
    let k = Math.floor((t - path.t0) / path.dt);
    k = Math.max(0, Math.min(n - 2, k));
    while (k > 0 && s[k].t > t) --k;
    while (k < n - 2 && s[k + 1].t <= t) ++k;
    const tau = t - s[k].t, q = s[k];
    const p = [0, 1, 2].map((i) => q.p[i] + q.v[i] * tau + 0.5 * q.a[i] * tau * tau);
    const v = [0, 1, 2].map((i) => q.v[i] + q.a[i] * tau);
    return { k: k, tau: tau, p: p, v: v };
  }

  // A tube along points (parallel-transported frames, no twist).
  function tubeGeometry(points, radius, sides, dots, dotRadius) {
    const pts = [];
    for (const p of points) if (!pts.length || p.distanceTo(pts[pts.length - 1]) > 1e-6) pts.push(p);
    if (pts.length < 2) pts.push(pts[0].clone().add(new THREE.Vector3(1e-3, 0, 0)));
    const tangents = pts.map((p, i) => {
      const a = pts[Math.max(0, i - 1)], b = pts[Math.min(pts.length - 1, i + 1)];
      return b.clone().sub(a).normalize();
    });
    let normal = new THREE.Vector3(0, 0, 1);
    if (Math.abs(normal.dot(tangents[0])) > 0.9) normal.set(1, 0, 0);
    normal.sub(tangents[0].clone().multiplyScalar(normal.dot(tangents[0]))).normalize();
    const pos = [], idx = [];
    for (let i = 0; i < pts.length; ++i) {
      if (i > 0) {
        const q = new THREE.Quaternion().setFromUnitVectors(tangents[i - 1], tangents[i]);
        normal.applyQuaternion(q);
        normal.sub(tangents[i].clone().multiplyScalar(normal.dot(tangents[i]))).normalize();
      }
      const binormal = tangents[i].clone().cross(normal);
      for (let j = 0; j < sides; ++j) {
        const ang = 2 * Math.PI * j / sides;
        const d = normal.clone().multiplyScalar(Math.cos(ang)).addScaledVector(binormal, Math.sin(ang));
        pos.push(pts[i].x + radius * d.x, pts[i].y + radius * d.y, pts[i].z + radius * d.z);
      }
    }
    for (let i = 0; i + 1 < pts.length; ++i) {
      for (let j = 0; j < sides; ++j) {
        const a = i * sides + j, b = i * sides + (j + 1) % sides;
        idx.push(a, a + sides, b, b, a + sides, b + sides);
      }
    }
    // Dots: octahedra subdivided once (a coarse sphere) at each sample.
    const unitDot = new THREE.OctahedronBufferGeometry(1, 1).getAttribute('position').array;  // non-indexed
    for (const c of dots) {
      const base = pos.length / 3;
      for (let i = 0; i < unitDot.length; i += 3) {
        pos.push(c.x + dotRadius * unitDot[i], c.y + dotRadius * unitDot[i + 1], c.z + dotRadius * unitDot[i + 2]);
        idx.push(base + i / 3);
      }
    }
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.Float32BufferAttribute(pos, 3));
    g.setIndex(idx);
    g.computeBoundingSphere();
    return g;
  }

  const SUBDIVISIONS = 8;
  const paths = D.paths.map(makePath);
  let tEnd = 0;
  for (const path of paths) {
    tEnd = Math.max(tEnd, path.t1);
    const pts = [];
    const s = path.samples;
    for (let k = 0; k + 1 < s.length; ++k) {
      for (let j = 0; j < SUBDIVISIONS; ++j) {
        const st = stateAt(path, s[k].t + (s[k + 1].t - s[k].t) * j / SUBDIVISIONS);
        pts.push(localOf(st.p));
      }
    }
    pts.push(localOf(s[s.length - 1].p));
    const material = new THREE.MeshBasicMaterial({ color: colorOf(path.color) });
    // The tube and a dot per sample (as the PNGs draw them) in one geometry: one draw call.
    path.tube = new THREE.Mesh(tubeGeometry(pts, tubeRadius, 8, s.map((q) => localOf(q.p)), tubeRadius * 1.6), material);
    path.tube.renderOrder = 1;
    scene.add(path.tube);
    path.marker = new THREE.Mesh(new THREE.SphereBufferGeometry(tubeRadius * 3.0, 24, 16),
                                 new THREE.MeshPhongMaterial({ color: colorOf(path.color), specular: 0x333333, shininess: 30 }));
    path.marker.renderOrder = 3;
    scene.add(path.marker);
  }

  mark('geometry');
  // ---- Panels ------------------------------------------------------------------------
  document.getElementById('title').textContent = D.title;
  const info = [];
  info.push(D.building_count + ' buildings');
  if (D.buildings) info.push(D.buildings.triangles + ' triangles');
  if (D.terrain) info.push('terrain ' + D.terrain.triangles + ' triangles');
  if (D.boxes) info.push(D.boxes.count + ' boxes');
  info.push('grid ' + step + ' m');
  document.getElementById('info').textContent = info.join(', ');

  const legend = document.getElementById('legend');
  const follow = document.getElementById('follow');
  for (const path of paths) {
    const e = document.createElement('div');
    e.className = 'entry';
    e.title = 'click to show / hide';
    e.dataset.path = String(path.index);
    const sw = document.createElement('span');
    sw.className = 'swatch';
    sw.style.background = hexOf(path.color);
    e.appendChild(sw);
    e.appendChild(document.createTextNode(path.label));
    const r = document.createElement('div');
    r.className = 'readout';
    e.appendChild(r);
    path.readout = r;
    path.entry = e;
    e.addEventListener('click', () => setPathVisible(path.index, !path.visible));
    legend.appendChild(e);
    const o = document.createElement('option');
    o.value = String(path.index);
    o.textContent = path.label;
    follow.appendChild(o);
  }
  for (const [name, color] of [['Start', D.colors.start], ['Goal', D.colors.goal]]) {
    const e = document.createElement('div');
    e.className = 'entry fixed';
    const d = document.createElement('span');
    d.className = 'dot';
    d.style.background = hexOf(color);
    e.appendChild(d);
    e.appendChild(document.createTextNode(name));
    legend.appendChild(e);
  }

  function setPathVisible(i, on) {
    const path = paths[i];
    path.visible = on;
    path.tube.visible = path.marker.visible = on;
    path.entry.classList.toggle('off', !on);
    requestRender();
  }

  // ---- Time ------------------------------------------------------------------------
  const slider = document.getElementById('time');
  const clock = document.getElementById('clock');
  const playButton = document.getElementById('play');
  const speedSelect = document.getElementById('speed');
  slider.max = String(tEnd);
  slider.step = String(Math.max(tEnd / 2000, 0.001));
  let time = 0, playing = false, following = -1;

  function setTime(t) {
    time = Math.max(0, Math.min(tEnd, t));
    let moved = null;
    for (const path of paths) {
      const st = stateAt(path, time);
      const before = path.marker.position.clone();
      path.marker.position.set(st.p[0] - C[0], st.p[1] - C[1], st.p[2] - C[2]);
      path.state = st;
      const speed = Math.hypot(st.v[0], st.v[1], st.v[2]);
      const done = time >= path.t1 ? ' (arrived)' : '';
      path.readout.textContent = 'step ' + (st.k + path.firstK) + ', ' + speed.toFixed(2) + ' m/s' + done;
      if (path.index === following) moved = path.marker.position.clone().sub(before);
    }
    if (moved) {
      camera.position.add(moved);
      controls.target.add(moved);
      controls.update();
    }
    slider.value = String(time);
    clock.textContent = 't = ' + time.toFixed(2) + ' s / ' + tEnd.toFixed(2) + ' s';
    requestRender();
  }

  function setPlaying(on) {
    playing = on;
    if (on && time >= tEnd) setTime(0);
    playButton.textContent = on ? 'Pause' : 'Play';
    last = null;
  }

  function setFollow(i) {
    following = i;
    follow.value = String(i);
    if (i >= 0) {
      const p = paths[i].marker.position.clone().sub(controls.target);
      camera.position.add(p);
      controls.target.add(p);
      controls.update();
    }
    requestRender();
  }

  slider.addEventListener('input', () => setTime(parseFloat(slider.value)));
  playButton.addEventListener('click', () => setPlaying(!playing));
  follow.addEventListener('change', () => setFollow(parseInt(follow.value, 10)));
  document.querySelectorAll('button[data-view]').forEach((b) =>
    b.addEventListener('click', () => setView(b.dataset.view)));
  document.getElementById('translucent').addEventListener('change', (e) => setTranslucent(e.target.checked));
  const boxesBox = document.getElementById('boxes');
  const terrainBox = document.getElementById('terrain');
  boxesBox.disabled = !boxes;
  terrainBox.disabled = !terrain;
  terrainBox.checked = !!terrain;
  boxesBox.addEventListener('change', () => { if (boxes) boxes.visible = boxesBox.checked; requestRender(); });
  terrainBox.addEventListener('change', () => { if (terrain) terrain.visible = terrainBox.checked; requestRender(); });
  document.getElementById('grid').addEventListener('change', (e) => { guides.visible = e.target.checked; requestRender(); });
  window.addEventListener('keydown', (e) => {
    if (e.key === ' ' && e.target === document.body) { setPlaying(!playing); e.preventDefault(); }
  });
  window.addEventListener('resize', () => {
    renderer.setSize(window.innerWidth, window.innerHeight, false);
    perspective.aspect = aspect();
    perspective.updateProjectionMatrix();
    updateOrtho();
    requestRender();
  });

  function draw() {
    placeLabels();
    renderer.render(scene, camera);
  }

  let last = null;
  function frame(now) {
    if (playing) {
      if (last !== null) {
        const next = time + (now - last) / 1000 * parseFloat(speedSelect.value);
        setTime(next);
        if (next >= tEnd) setPlaying(false);
      }
      last = now;
    }
    if (needsRender) {
      needsRender = false;
      draw();
    }
    requestAnimationFrame(frame);
  }

  // ---- Start ----------------------------------------------------------------------------
  setTranslucent(!!D.translucent);
  setView('iso');
  setTime(0);
  mark('setup');
  renderer.compile(scene, camera);
  mark('compile');
  draw();
  renderer.getContext().finish();
  mark('frame');
  needsRender = false;
  api.firstFrameMs = performance.now();
  requestAnimationFrame(frame);

  // ---- The page's interface, for scripts and tests ------------------------------------------
  const world = (v) => [v.x + C[0], v.y + C[1], v.z + C[2]];
  Object.assign(api, {
    paths: paths.length,
    endTime: tEnd,
    setTime: (t) => { setTime(t); return time; },
    time: () => time,
    // A marker's position in world coordinates (East, North, Up; m).
    markerPosition: (i) => world(paths[i].marker.position),
    markerStep: (i) => paths[i].state.k + paths[i].firstK,
    pathVisible: (i) => paths[i].visible,
    setPathVisible: (i, on) => setPathVisible(i, !!on),
    setView: (name) => setView(name),
    view: () => viewName,
    setTranslucent: (on) => setTranslucent(!!on),
    setFollow: (i) => setFollow(i),
    setPlaying: (on) => setPlaying(!!on),
    playing: () => playing,
    // Renders now (a screenshot then shows the current state).
    render: () => { draw(); renderer.getContext().finish(); needsRender = false; },
    // What a test needs to project a world point to the canvas on its own.
    camera: () => {
      camera.updateMatrixWorld(true);
      const r = canvas.getBoundingClientRect();
      const c = {
        type: camera.isOrthographicCamera ? 'orthographic' : 'perspective',
        position: world(camera.position), target: world(controls.target),
        up: [camera.up.x, camera.up.y, camera.up.z], near: camera.near, far: camera.far,
        zoom: camera.zoom, canvas: [r.left, r.top, r.width, r.height],
      };
      if (camera.isOrthographicCamera) Object.assign(c, { left: camera.left, right: camera.right, top: camera.top, bottom: camera.bottom });
      else Object.assign(c, { fov: camera.fov, aspect: camera.aspect });
      return c;
    },
    // Client rectangles of the panels over the canvas (pixels there do not show the scene).
    panels: () => Array.from(document.querySelectorAll('.panel')).filter((e) => e.offsetParent !== null || getComputedStyle(e).display !== 'none')
      .map((e) => { const r = e.getBoundingClientRect(); return [r.left, r.top, r.right, r.bottom]; }),
    legendEntry: (i) => { const r = paths[i].entry.getBoundingClientRect(); return [r.left, r.top, r.right, r.bottom]; },
  });
  api.ready = true;
  document.body.dataset.ready = '1';
})();
