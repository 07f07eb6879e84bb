// fvg report viewer: builds the interactive 3D views of a report.html from the scenes inlined in
// it (fvg::Scene3D::ToJson, in JSON script elements of class fvg-scene whose data-viewer names the
// view), with three.js (Debian's libjs-three, r111) inlined before it as classic scripts that
// define the global THREE and THREE.OrbitControls.
//
// For checks (tests/reports): after each frame a view's element carries data-rendered (frames
// drawn), data-triangles / data-points / data-lines (primitives in the last frame) and data-rect
// (the canvas in page pixels: x,y,width,height); on failure data-error holds the reason, and the
// page's <html> element counts every uncaught error in data-fvg-errors.
(function () {
  'use strict';
  const root = document.documentElement;
  root.dataset.fvgErrors = '0';
  const errors = [];
  const noteError = (message) => {
    errors.push(String(message));
    root.dataset.fvgErrors = String(errors.length);
    root.dataset.fvgErrorMessages = errors.join(' | ');
  };
  window.addEventListener('error', (e) => noteError(e.message || e));
  window.addEventListener('unhandledrejection', (e) => noteError(e.reason || e));

  const views = Array.from(document.querySelectorAll('.fvg-viewer'));
  if (views.length === 0) return;

  const fail = (view, message) => {
    view.dataset.error = String(message);
    const box = view.querySelector('.fvg-viewer-message') || view;
    box.textContent = '3D view unavailable: ' + message;
    noteError(message);
  };

  // r111 names: vertex colours are a mode constant, sphere meshes want the buffer geometry.
  function loadThree() {
    const THREE = window.THREE;
    if (!THREE || !THREE.WebGLRenderer) throw new Error('three.js is not in the page');
    if (!THREE.OrbitControls) throw new Error('three.js OrbitControls is not in the page');
    return { THREE, OrbitControls: THREE.OrbitControls };
  }

  function decodeBytes(b64) {
    const s = atob(b64);
    const bytes = new Uint8Array(s.length);
    for (let i = 0; i < s.length; ++i) bytes[i] = s.charCodeAt(i);
    return bytes;
  }

  function positions(layer) {
    const q = new Uint16Array(decodeBytes(layer.p).buffer);
    const [ox, oy, oz, sx, sy, sz] = layer.q;
    const out = new Float32Array(q.length);
    for (let i = 0; i < q.length; i += 3) {
      out[i] = ox + q[i] * sx;
      out[i + 1] = oy + q[i + 1] * sy;
      out[i + 2] = oz + q[i + 2] * sz;
    }
    return out;
  }

  function indices(layer) {
    const bytes = decodeBytes(layer.i);
    return layer.i32 ? new Uint32Array(bytes.buffer) : new Uint16Array(bytes.buffer);
  }

  function colors(layer) {
    const rgb = decodeBytes(layer.c);
    const out = new Float32Array(rgb.length);
    for (let i = 0; i < rgb.length; ++i) out[i] = rgb[i] / 255;
    return out;
  }

  function labelSprite(THREE, label, color, height) {
    const canvas = document.createElement('canvas');
    const ctx = canvas.getContext('2d');
    const font = '600 40px sans-serif';
    ctx.font = font;
    canvas.width = Math.ceil(ctx.measureText(label).width) + 16;
    canvas.height = 56;
    ctx.font = font;
    ctx.lineWidth = 8;
    ctx.strokeStyle = 'rgba(255,255,255,0.9)';
    ctx.fillStyle = color;
    ctx.strokeText(label, 8, 42);
    ctx.fillText(label, 8, 42);
    const texture = new THREE.CanvasTexture(canvas);
    // No mipmaps: WebGL 1 would need (and three.js would resize to) power-of-two sizes.
    texture.minFilter = THREE.LinearFilter;
    texture.generateMipmaps = false;
    const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: texture, depthTest: false }));
    sprite.scale.set((height * canvas.width) / canvas.height, height, 1);
    sprite.renderOrder = 10;
    return sprite;
  }

  const vertexColorMode = (THREE, layer) =>
    (layer.c ? (THREE.VertexColors !== undefined ? THREE.VertexColors : true) : (THREE.NoColors !== undefined ? THREE.NoColors : false));

  // One layer of a scene as a three.js object (a group for markers and arrows).
  function buildLayer(THREE, layer, sceneRadius) {
    const color = new THREE.Color(layer.color);
    const transparent = layer.opacity < 1;
    if (layer.kind === 'mesh') {
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.BufferAttribute(positions(layer), 3));
      geometry.setIndex(new THREE.BufferAttribute(indices(layer), 1));
      if (layer.c) geometry.setAttribute('color', new THREE.BufferAttribute(colors(layer), 3));
      geometry.computeVertexNormals();
      const material = new THREE.MeshPhongMaterial({
        color: layer.c ? 0xffffff : color, vertexColors: vertexColorMode(THREE, layer), side: THREE.DoubleSide,
        flatShading: !!layer.flat, shininess: 12, transparent, opacity: layer.opacity,
        depthWrite: !transparent,
      });
      return new THREE.Mesh(geometry, material);
    }
    if (layer.kind === 'points') {
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.BufferAttribute(positions(layer), 3));
      if (layer.c) geometry.setAttribute('color', new THREE.BufferAttribute(colors(layer), 3));
      const material = new THREE.PointsMaterial({
        color: layer.c ? 0xffffff : color, vertexColors: vertexColorMode(THREE, layer), size: layer.size, sizeAttenuation: true,
        transparent, opacity: layer.opacity,
      });
      return new THREE.Points(geometry, material);
    }
    if (layer.kind === 'lines') {
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.BufferAttribute(positions(layer), 3));
      geometry.setIndex(new THREE.BufferAttribute(indices(layer), 1));
      return new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({ color, transparent, opacity: layer.opacity }));
    }
    if (layer.kind === 'markers') {
      const group = new THREE.Group();
      const sphere = new (THREE.SphereBufferGeometry || THREE.SphereGeometry)(layer.radius, 20, 14);
      const material = new THREE.MeshPhongMaterial({ color, shininess: 30 });
      layer.centers.forEach((c, k) => {
        const mesh = new THREE.Mesh(sphere, material);
        mesh.position.set(c[0], c[1], c[2]);
        group.add(mesh);
        if (layer.labels && layer.labels[k]) {
          const sprite = labelSprite(THREE, layer.labels[k], layer.color, sceneRadius * 0.09);
          sprite.position.set(c[0], c[1], c[2] + layer.radius * 2.5);
          group.add(sprite);
        }
      });
      return group;
    }
    if (layer.kind === 'arrows') {
      const group = new THREE.Group();
      layer.origins.forEach((o, k) => {
        const d = layer.directions[k];
        group.add(new THREE.ArrowHelper(new THREE.Vector3(d[0], d[1], d[2]), new THREE.Vector3(o[0], o[1], o[2]),
                                        layer.length, color, layer.length * 0.25, layer.length * 0.12));
      });
      return group;
    }
    throw new Error('unknown layer kind ' + layer.kind);
  }

  function colorBar(spec) {
    const bar = document.createElement('div');
    bar.className = 'fvg-viewer-colorbar';
    const fmt = (v) => (Math.abs(v) >= 100 ? v.toFixed(0) : Math.abs(v) >= 1 ? v.toFixed(2) : v.toPrecision(3));
    bar.innerHTML = '<span class="fvg-cb-title"></span><span class="fvg-cb-min"></span>' +
                    '<span class="fvg-cb-ramp"></span><span class="fvg-cb-max"></span>';
    bar.querySelector('.fvg-cb-title').textContent = spec.title;
    bar.querySelector('.fvg-cb-min').textContent = fmt(spec.min) + ' ' + spec.unit;
    bar.querySelector('.fvg-cb-max').textContent = fmt(spec.max) + ' ' + spec.unit;
    bar.querySelector('.fvg-cb-ramp').style.background = 'linear-gradient(to right,' + spec.stops.join(',') + ')';
    return bar;
  }

  function buildView(lib, view) {
    const { THREE, OrbitControls } = lib;
    const scenes = Array.from(document.querySelectorAll('script.fvg-scene[data-viewer="' + view.id + '"]'))
      .map((el) => JSON.parse(el.textContent));
    if (scenes.length === 0) throw new Error('no scene for ' + view.id);
    view.textContent = '';
    const bar = document.createElement('div');
    bar.className = 'fvg-viewer-bar';
    const main = document.createElement('div');
    main.className = 'fvg-viewer-main';
    const holder = document.createElement('div');
    holder.className = 'fvg-viewer-canvas';
    const panel = document.createElement('div');
    panel.className = 'fvg-viewer-layers';
    const legend = document.createElement('div');
    main.append(holder, panel);
    view.append(bar, main, legend);

    const renderer = new THREE.WebGLRenderer({ antialias: true });
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setClearColor(0xffffff, 1);
    holder.appendChild(renderer.domElement);
    const camera = new THREE.PerspectiveCamera(35, 1, 0.001, 100);
    camera.up.set(0, 0, 1);
    const controls = new OrbitControls(camera, renderer.domElement);
    const scene = new THREE.Scene();
    scene.add(new THREE.AmbientLight(0xffffff, 0.45));
    const headlight = new THREE.DirectionalLight(0xffffff, 0.7);
    headlight.position.set(0.3, 0.5, 1);
    camera.add(headlight);
    scene.add(camera);
    let content = null;
    let frames = 0;
    let home = null;

    const render = () => {
      renderer.render(scene, camera);
      frames += 1;
      const info = renderer.info.render;
      view.dataset.rendered = String(frames);
      view.dataset.triangles = String(info.triangles);
      view.dataset.points = String(info.points);
      view.dataset.lines = String(info.lines);
      const r = renderer.domElement.getBoundingClientRect();
      view.dataset.rect = [r.left + window.scrollX, r.top + window.scrollY, r.width, r.height].map(Math.round).join(',');
    };
    const resize = () => {
      const width = Math.max(200, holder.clientWidth);
      const height = Math.max(200, holder.clientHeight);
      renderer.setSize(width, height, true);
      camera.aspect = width / height;
      camera.updateProjectionMatrix();
      render();
    };

    const show = (index) => {
      if (content) {
        scene.remove(content);
        content.traverse((o) => { if (o.geometry) o.geometry.dispose(); if (o.material) o.material.dispose(); });
      }
      const spec = scenes[index];
      content = new THREE.Group();
      panel.textContent = '';
      legend.textContent = '';
      // Size of the whole scene first (label sizes follow it).
      const box = new THREE.Box3();
      const built = spec.layers.map((layer) => (layer.kind === 'markers' ? null : buildLayer(THREE, layer, 1)));
      built.forEach((object) => { if (object) box.expandByObject(object); });
      spec.layers.forEach((layer) => {
        if (layer.kind === 'markers') layer.centers.forEach((c) => box.expandByPoint(new THREE.Vector3(c[0], c[1], c[2])));
      });
      const sphere = box.isEmpty() ? new THREE.Sphere(new THREE.Vector3(), 0.1) : box.getBoundingSphere(new THREE.Sphere());
      const radius = Math.max(sphere.radius, 1e-4);
      spec.layers.forEach((layer, k) => {
        const object = built[k] || buildLayer(THREE, layer, radius);
        object.visible = layer.visible;
        content.add(object);
        const row = document.createElement('label');
        const box = document.createElement('input');
        box.type = 'checkbox';
        box.checked = layer.visible;
        box.addEventListener('change', () => { object.visible = box.checked; render(); });
        const swatch = document.createElement('span');
        swatch.className = 'fvg-swatch';
        swatch.style.background = layer.c ? 'linear-gradient(to right,#440154,#21918c,#fde725)' : layer.color;
        const name = document.createElement('span');
        name.textContent = layer.name + (layer.faces_full > layer.faces ? ' (' + layer.faces + ' of ' + layer.faces_full + ' faces)' : '');
        row.append(box, swatch, name);
        panel.appendChild(row);
      });
      scene.add(content);
      if (spec.colorbar) legend.appendChild(colorBar(spec.colorbar));
      // Seen from azimuth -60 deg, elevation 25 deg (as the static figures), the scene filling the view.
      const distance = radius / Math.sin((camera.fov * Math.PI) / 360) * 1.1;
      const az = (-60 * Math.PI) / 180, el = (25 * Math.PI) / 180;
      home = {
        target: sphere.center.clone(),
        position: sphere.center.clone().add(new THREE.Vector3(Math.cos(el) * Math.cos(az), Math.cos(el) * Math.sin(az), Math.sin(el)).multiplyScalar(distance)),
      };
      camera.near = distance / 100;
      camera.far = distance * 100;
      camera.position.copy(home.position);
      controls.target.copy(home.target);
      controls.update();
      camera.updateProjectionMatrix();
      render();
    };

    if (scenes.length > 1) {
      const select = document.createElement('select');
      scenes.forEach((s, k) => {
        const option = document.createElement('option');
        option.value = String(k);
        option.textContent = s.name || 'scene ' + (k + 1);
        select.appendChild(option);
      });
      select.addEventListener('change', () => show(Number(select.value)));
      bar.appendChild(select);
    }
    const reset = document.createElement('button');
    reset.type = 'button';
    reset.textContent = 'reset view';
    reset.addEventListener('click', () => {
      camera.position.copy(home.position);
      controls.target.copy(home.target);
      controls.update();
      render();
    });
    const hint = document.createElement('span');
    hint.className = 'fvg-viewer-hint';
    hint.textContent = 'drag: rotate, right-drag: pan, wheel: zoom';
    bar.append(reset, hint);
    controls.addEventListener('change', render);
    show(0);
    resize();
    if (window.ResizeObserver) new ResizeObserver(resize).observe(holder);
  }

  const webgl = (() => {
    try {
      const c = document.createElement('canvas');
      return !!(c.getContext('webgl2') || c.getContext('webgl'));
    } catch (e) {
      return false;
    }
  })();
  if (!webgl) {
    views.forEach((v) => fail(v, 'this browser has no WebGL (the figures show the same geometry)'));
    return;
  }
  let lib;
  try {
    lib = loadThree();
  } catch (e) {
    views.forEach((v) => fail(v, e && e.message ? e.message : e));
    return;
  }
  views.forEach((v) => { try { buildView(lib, v); } catch (e) { fail(v, e && e.message ? e.message : e); } });
})();
