// The 3D view: the project's mesh with its charts in their guide colours, seams and hard
// seams drawn, seeds, smoothing regions and planes; orbit, zoom and face picking; the
// fold animation (guide.glb) played over the model.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

function softwareGL() {
  try {
    const gl = document.createElement('canvas').getContext('webgl2') || document.createElement('canvas').getContext('webgl');
    const ext = gl && gl.getExtension('WEBGL_debug_renderer_info');
    const name = ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : '';
    gl?.getExtension('WEBGL_lose_context')?.loseContext();
    return /swiftshader|llvmpipe|software/i.test(name);
  } catch {
    return false;
  }
}

export class View3D {
  constructor(canvas) {
    this.canvas = canvas;
    // Multisampling costs most of a frame on software GL (SwiftShader, llvmpipe): off there.
    this.softwareGL = softwareGL();
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: !this.softwareGL, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(0xf7f8fa);
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(35, 1, 0.1, 10000);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.enableDamping = false;
    this.controls.addEventListener('change', () => this.render());
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8f96, 2.2));
    this.sun = new THREE.DirectionalLight(0xffffff, 1.6);
    this.scene.add(this.sun);
    this.scene.add(this.sun.target);
    this.group = new THREE.Group();
    this.scene.add(this.group);
    this.markers = new THREE.Group();
    this.scene.add(this.markers);
    this.raycaster = new THREE.Raycaster();
    this.mesh = null;
    this.positions = null; // Float32Array, per vertex
    this.indices = null;   // Uint32Array, per face corner
    this.radius = 50;
    this.anim = null;
    new ResizeObserver(() => this.resize()).observe(canvas);
    this.resize();
  }

  resize() {
    const w = this.canvas.clientWidth || 1, h = this.canvas.clientHeight || 1;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  render() {
    if (this.anim) this.anim.apply();
    this.renderer.render(this.scene, this.camera);
  }

  /// Draws a new mesh (positions, indices from GET mesh) and frames it.
  setMesh(m, upAxis) {
    this.group.clear();
    this.positions = Float32Array.from(m.positions);
    this.indices = Uint32Array.from(m.indices);
    const nf = this.indices.length / 3;
    // Flat shading with one colour per face: three corners of its own per face.
    const pos = new Float32Array(nf * 9);
    for (let f = 0; f < nf; ++f)
      for (let k = 0; k < 3; ++k) {
        const v = this.indices[3 * f + k];
        pos.set(this.positions.subarray(3 * v, 3 * v + 3), 9 * f + 3 * k);
      }
    const geo = new THREE.BufferGeometry();
    geo.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    geo.setAttribute('color', new THREE.BufferAttribute(new Float32Array(nf * 9), 3));
    geo.computeVertexNormals();
    geo.computeBoundingSphere();
    this.material = new THREE.MeshStandardMaterial({ vertexColors: true, flatShading: true, roughness: 0.85, metalness: 0, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1 });
    this.mesh = new THREE.Mesh(geo, this.material);
    this.group.add(this.mesh);
    this.seamLines = new THREE.LineSegments(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0x20262d, transparent: true, opacity: 0.85 }));
    this.hardLines = new THREE.LineSegments(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0xff2d55, depthTest: true }));
    this.group.add(this.seamLines, this.hardLines);
    const bs = geo.boundingSphere;
    this.centre = bs.center.clone();
    this.radius = bs.radius;
    const up = { '+x': [1, 0, 0], '-x': [-1, 0, 0], '+y': [0, 1, 0], '-y': [0, -1, 0], '+z': [0, 0, 1], '-z': [0, 0, -1] }[upAxis] || [0, 1, 0];
    this.camera.up.set(...up);
    const upV = new THREE.Vector3(...up);
    const side = Math.abs(upV.z) > 0.5 ? new THREE.Vector3(0, -1, 0) : new THREE.Vector3(0, 0, 1);
    this.camera.position.copy(this.centre).addScaledVector(side, this.radius * 3.2).addScaledVector(upV, this.radius * 1.1)
      .add(new THREE.Vector3().crossVectors(upV, side).multiplyScalar(this.radius * 0.9));
    this.camera.near = this.radius / 100;
    this.camera.far = this.radius * 100;
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(this.centre);
    this.controls.update();
    this.sun.position.copy(this.centre).addScaledVector(upV, this.radius * 4).addScaledVector(side, this.radius * 2);
    this.sun.target.position.copy(this.centre);
  }

  /// Recolours the faces by chart and redraws the seams (a charts answer of the API).
  setCharts(c) {
    if (!this.mesh) return;
    const col = this.mesh.geometry.getAttribute('color');
    const palette = c.colours.map((h) => new THREE.Color(h));
    const arr = col.array;
    const cf = c.chart_of_face;
    for (let f = 0; f < cf.length; ++f) {
      const p = palette[cf[f]] || new THREE.Color(0x999999);
      for (let k = 0; k < 3; ++k) arr.set([p.r, p.g, p.b], 9 * f + 3 * k);
    }
    col.needsUpdate = true;
    this.setLines(this.seamLines, c.seam_edges, 1.0015);
    this.setLines(this.hardLines, c.hard_edges, 1.003);
    this.setTubes(c.hard_edges);
  }

  // The user's hard seams as thin red tubes (WebGL lines are one pixel wide).
  setTubes(flat) {
    if (this.tubes) { this.group.remove(this.tubes); this.tubes.dispose(); this.tubes = null; }
    const n = flat.length / 2;
    if (!n) return;
    const geo = new THREE.CylinderGeometry(1, 1, 1, 6, 1, true);
    this.tubes = new THREE.InstancedMesh(geo, new THREE.MeshBasicMaterial({ color: 0xff2d55 }), n);
    const r = this.radius * 0.006;
    const m = new THREE.Matrix4(), q = new THREE.Quaternion(), Y = new THREE.Vector3(0, 1, 0);
    const a = new THREE.Vector3(), b = new THREE.Vector3(), d = new THREE.Vector3(), mid = new THREE.Vector3();
    for (let i = 0; i < n; ++i) {
      a.fromArray(this.positions, 3 * flat[2 * i]);
      b.fromArray(this.positions, 3 * flat[2 * i + 1]);
      d.subVectors(b, a);
      const len = d.length();
      q.setFromUnitVectors(Y, d.normalize());
      mid.addVectors(a, b).multiplyScalar(0.5);
      m.compose(mid, q, new THREE.Vector3(r, len + r, r));
      this.tubes.setMatrixAt(i, m);
    }
    this.tubes.instanceMatrix.needsUpdate = true;
    this.group.add(this.tubes);
  }

  // Vertex pairs as line segments, pushed a hair outwards from the centre (drawn on top).
  setLines(obj, flat, push) {
    const n = flat.length;
    const pos = new Float32Array(n * 3);
    const c = this.centre;
    for (let i = 0; i < n; ++i) {
      const v = flat[i];
      for (let k = 0; k < 3; ++k) pos[3 * i + k] = c.getComponent(k) + (this.positions[3 * v + k] - c.getComponent(k)) * push;
    }
    obj.geometry.dispose();
    obj.geometry = new THREE.BufferGeometry();
    obj.geometry.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  }

  /// Seeds (spheres), smoothing regions (translucent spheres), planes (a grid).
  setConstraints(seg) {
    this.markers.clear();
    const r = this.radius * 0.025;
    const seedGeo = new THREE.SphereGeometry(r, 16, 12);
    const seedMat = new THREE.MeshStandardMaterial({ color: 0xffffff, emissive: 0x222222, roughness: 0.4 });
    const ring = new THREE.MeshBasicMaterial({ color: 0x1d232b });
    (seg.seeds || []).forEach((s, i) => {
      const m = new THREE.Mesh(seedGeo, seedMat);
      m.position.set(...s);
      m.userData = { seed: i };
      const o = new THREE.Mesh(new THREE.SphereGeometry(r * 1.35, 16, 12), ring);
      o.material.side = THREE.BackSide;
      m.add(o);
      this.markers.add(m);
    });
    for (const sm of seg.smoothing || []) {
      const m = new THREE.Mesh(new THREE.SphereGeometry(sm.radius_mm, 16, 12), new THREE.MeshBasicMaterial({ color: 0x4dabf7, transparent: true, opacity: 0.18, depthWrite: false }));
      m.position.set(...sm.centre_mm);
      this.markers.add(m);
    }
    for (const p of seg.planes || []) {
      const n = new THREE.Vector3(...p.normal).normalize();
      const grid = new THREE.GridHelper(this.radius * 3, 12, 0x9aa3ad, 0xd0d5db);
      grid.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), n.clone().negate());
      // Put it just beyond the model along the normal.
      let far = -Infinity;
      for (let i = 0; i < this.positions.length; i += 3) far = Math.max(far, this.positions[i] * n.x + this.positions[i + 1] * n.y + this.positions[i + 2] * n.z);
      const c = this.centre.clone();
      grid.position.copy(c.addScaledVector(n, far - c.dot(n) + this.radius * 0.01));
      this.markers.add(grid);
    }
    this.render();
  }

  /// The face and point under a pointer event, or null.
  pick(ev) {
    if (!this.mesh) return null;
    const rect = this.canvas.getBoundingClientRect();
    const p = new THREE.Vector2(((ev.clientX - rect.left) / rect.width) * 2 - 1, -((ev.clientY - rect.top) / rect.height) * 2 + 1);
    this.raycaster.setFromCamera(p, this.camera);
    const seeds = this.raycaster.intersectObjects(this.markers.children.filter((m) => m.userData.seed !== undefined), false);
    const hit = this.raycaster.intersectObject(this.mesh, false)[0];
    if (seeds.length && (!hit || seeds[0].distance <= hit.distance + this.radius * 0.03)) return { seed: seeds[0].object.userData.seed, point: seeds[0].point };
    if (!hit) return null;
    return { face: hit.faceIndex, point: hit.point.clone() };
  }

  /// The mesh vertex of `face` nearest `point`: [index, [x, y, z]].
  nearestVertex(face, point) {
    let best = -1, bd = Infinity;
    for (let k = 0; k < 3; ++k) {
      const v = this.indices[3 * face + k];
      const dx = this.positions[3 * v] - point.x, dy = this.positions[3 * v + 1] - point.y, dz = this.positions[3 * v + 2] - point.z;
      const d = dx * dx + dy * dy + dz * dz;
      if (d < bd) bd = d, best = v;
    }
    return [best, [this.positions[3 * best], this.positions[3 * best + 1], this.positions[3 * best + 2]]];
  }

  /// A polyline drawn while brushing (points [x, y, z]), or null to remove it.
  setStroke(points, colour) {
    if (this.stroke) { this.scene.remove(this.stroke); this.stroke.geometry.dispose(); this.stroke = null; }
    if (points && points.length >= 2) {
      const c = this.centre;
      const g = new THREE.BufferGeometry().setFromPoints(points.map((p) => new THREE.Vector3(...p).sub(c).multiplyScalar(1.004).add(c)));
      this.stroke = new THREE.Line(g, new THREE.LineBasicMaterial({ color: colour, depthTest: false }));
      this.stroke.renderOrder = 10;
      this.scene.add(this.stroke);
    }
    this.render();
  }

  /// Plays the fold animation from a .glb (ArrayBuffer); steps: the assembly order
  /// [{patch}]; one: a patch id to play alone, or null for all. Calls onTime(t, total).
  async playFold(glb, steps, secondsPerPatch, one, onTime) {
    this.stopFold();
    const gltf = await new GLTFLoader().parseAsync(glb, '');
    const root = gltf.scene;
    let t0 = 0, t1 = secondsPerPatch * Math.max(steps.length, 1);
    if (one !== null && one !== undefined) {
      const k = steps.findIndex((s) => s.patch === one);
      t0 = secondsPerPatch * Math.max(k, 0);
      t1 = t0 + secondsPerPatch;
      root.traverse((o) => { if (o.name && o.name.startsWith('patch ') && o.parent === root) o.visible = o.name === 'patch ' + one; });
    }
    root.traverse((o) => {
      if (o.isMesh) {
        o.material = o.material.clone();
        o.material.side = THREE.DoubleSide;
        o.material.flatShading = true;
      }
    });
    this.scene.add(root);
    this.material.transparent = true;
    this.material.opacity = 0.18;
    this.material.depthWrite = false;
    this.material.needsUpdate = true;
    this.seamLines.visible = this.hardLines.visible = this.markers.visible = false;
    if (this.tubes) this.tubes.visible = false;
    const mixer = new THREE.AnimationMixer(root);
    const action = mixer.clipAction(gltf.animations[0]);
    action.play();
    const start = performance.now();
    const anim = { root, mixer, t0, t1, time: t0, playing: true, scrub: null, apply: () => mixer.setTime(anim.time) };
    this.anim = anim;
    const tick = () => {
      if (this.anim !== anim) return;
      if (anim.playing) {
        anim.time = Math.min(t0 + (performance.now() - start) / 1000, t1);
        if (anim.time >= t1) anim.playing = false;
      }
      onTime?.(anim.time - t0, t1 - t0);
      this.render();
      if (anim.playing) requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
    anim.seek = (f) => { anim.playing = false; anim.time = t0 + f * (t1 - t0); this.render(); };
    return anim;
  }

  stopFold() {
    if (!this.anim) return;
    this.scene.remove(this.anim.root);
    this.anim = null;
    if (this.material) {
      this.material.transparent = false;
      this.material.opacity = 1;
      this.material.depthWrite = true;
      this.material.needsUpdate = true;
      this.seamLines.visible = this.hardLines.visible = this.markers.visible = true;
      if (this.tubes) this.tubes.visible = true;
    }
    this.render();
  }
}
