// 3D view: the skeleton (bones + joints) or markers on a checker floor, the root trajectory as a
// line, an arrow for the target direction, OrbitControls and an optional follow camera.
// Public surface: setClip(clip), showFrame(f), setOverlay(clip | null), setFollow(on),
// setTrail(on), invalidate(), render(), camera, arrow, framesDrawn, webglVersion.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/OrbitControls.js';
import { SkeletonOverlay } from './skeleton-overlay.js';

function checkerTexture() {
  const n = 8, px = 16;
  const c = document.createElement('canvas');
  c.width = c.height = n * px;
  const g = c.getContext('2d');
  for (let i = 0; i < n; i++)
    for (let j = 0; j < n; j++) {
      g.fillStyle = (i + j) % 2 ? '#d7dce3' : '#eef1f5';
      g.fillRect(i * px, j * px, px, px);
    }
  const t = new THREE.CanvasTexture(c);
  t.wrapS = t.wrapT = THREE.RepeatWrapping;
  t.magFilter = THREE.NearestFilter;
  t.colorSpace = THREE.SRGBColorSpace;
  return t;
}

export class View3D {
  constructor(canvas) {
    this.canvas = canvas;
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color('#f7f8fa');
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.05, 500);
    this.camera.position.set(3.5, 2.4, 5.5);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.target.set(0, 0.9, 0);
    this.controls.enableDamping = true;
    this.follow = true;
    this.framesDrawn = 0;
    this.needsDraw = true;  // render() draws only after a change (see there)

    this.scene.add(new THREE.HemisphereLight('#ffffff', '#8a93a0', 2.2));
    const sun = new THREE.DirectionalLight('#ffffff', 1.4);
    sun.position.set(4, 8, 3);
    this.scene.add(sun);

    const tex = checkerTexture();
    tex.repeat.set(40, 40);  // 80 m floor; one texture = 2 m, so a checker square is 25 cm
    const floor = new THREE.Mesh(new THREE.PlaneGeometry(80, 80), new THREE.MeshLambertMaterial({ map: tex }));
    floor.rotation.x = -Math.PI / 2;
    this.scene.add(floor);
    const axes = new THREE.AxesHelper(0.6);  // x red, y green, z blue at the origin
    axes.position.y = 0.002;
    this.scene.add(axes);

    this.bones = new THREE.LineSegments(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: '#1f2933' }));
    this.scene.add(this.bones);
    this.boneMeshes = null;  // thick bones (cylinders) for visibility
    this.joints = null;
    this.trail = new THREE.Line(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: '#e8590c' }));
    this.trail.position.y = 0.004;
    this.scene.add(this.trail);
    this.arrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.9, '#2563eb', 0.25, 0.14);
    this.arrow.visible = false;
    this.scene.add(this.arrow);

    this.overlay = new SkeletonOverlay(this.scene);
    this.clip = null;
    this.lastRoot = null;
    this.resize();
    new ResizeObserver(() => this.resize()).observe(canvas);
  }

  get webglVersion() { return this.renderer.capabilities.isWebGL2 ? 2 : 1; }

  resize() {
    const w = this.canvas.clientWidth || 640, h = this.canvas.clientHeight || 480;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.needsDraw = true;
  }

  // clip: {joints, frames, fps, parents: Int32Array, xyz: Float32Array, trajectory?, target?}
  setClip(clip) {
    this.clip = clip;
    const J = clip.joints;
    const pairs = [];
    if (!clip.markers) for (let j = 0; j < J; j++) if (clip.parents[j] >= 0) pairs.push(clip.parents[j], j);
    this.pairs = pairs;
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(pairs.length * 3), 3));
    this.bones.geometry.dispose();
    this.bones.geometry = g;

    if (this.joints) { this.scene.remove(this.joints); this.joints.geometry.dispose(); }
    const markersOnly = pairs.length === 0;
    const sphere = new THREE.SphereGeometry(markersOnly ? 0.022 : 0.028, 12, 8);
    this.joints = new THREE.InstancedMesh(sphere, new THREE.MeshLambertMaterial({ color: markersOnly ? '#0e9f6e' : '#2563eb' }), J);
    this.scene.add(this.joints);

    if (this.boneMeshes) { this.scene.remove(this.boneMeshes); this.boneMeshes.geometry.dispose(); }
    const cyl = new THREE.CylinderGeometry(0.018, 0.018, 1, 8, 1);
    cyl.translate(0, 0.5, 0);
    this.boneMeshes = new THREE.InstancedMesh(cyl, new THREE.MeshLambertMaterial({ color: '#3b4754' }), Math.max(1, pairs.length / 2));
    this.boneMeshes.count = pairs.length / 2;
    this.scene.add(this.boneMeshes);

    // Trajectory: given (rollout) or the root's ground path.
    let traj = clip.trajectory;
    if (!traj) {
      traj = new Float32Array(clip.frames * 3);
      for (let f = 0; f < clip.frames; f++) {
        traj[f * 3] = clip.xyz[f * J * 3];
        traj[f * 3 + 2] = clip.xyz[f * J * 3 + 2];
      }
    }
    const tg = new THREE.BufferGeometry();
    tg.setAttribute('position', new THREE.BufferAttribute(new Float32Array(traj), 3));
    this.trail.geometry.dispose();
    this.trail.geometry = tg;
    this.lastRoot = null;
    this.showFrame(0);
  }

  showFrame(f) {
    const c = this.clip;
    if (!c || c.frames === 0) return;
    f = Math.max(0, Math.min(c.frames - 1, Math.floor(f)));
    this.frame = f;
    const J = c.joints, base = f * J * 3, p = c.xyz;
    const pos = this.bones.geometry.attributes.position.array;
    const m = new THREE.Matrix4(), a = new THREE.Vector3(), b = new THREE.Vector3(), d = new THREE.Vector3();
    const q = new THREE.Quaternion(), up = new THREE.Vector3(0, 1, 0), s = new THREE.Vector3();
    for (let i = 0; i < this.pairs.length; i++) {
      const j = this.pairs[i];
      pos[i * 3] = p[base + j * 3]; pos[i * 3 + 1] = p[base + j * 3 + 1]; pos[i * 3 + 2] = p[base + j * 3 + 2];
    }
    for (let k = 0; k < this.pairs.length / 2; k++) {
      const pa = this.pairs[2 * k], ch = this.pairs[2 * k + 1];
      a.set(p[base + pa * 3], p[base + pa * 3 + 1], p[base + pa * 3 + 2]);
      b.set(p[base + ch * 3], p[base + ch * 3 + 1], p[base + ch * 3 + 2]);
      d.subVectors(b, a);
      const len = d.length();
      q.setFromUnitVectors(up, len > 1e-9 ? d.divideScalar(len) : up);
      m.compose(a, q, s.set(1, len, 1));
      this.boneMeshes.setMatrixAt(k, m);
    }
    this.boneMeshes.instanceMatrix.needsUpdate = true;
    this.bones.geometry.attributes.position.needsUpdate = true;
    this.bones.geometry.computeBoundingSphere();
    for (let j = 0; j < J; j++) {
      m.makeTranslation(p[base + j * 3], p[base + j * 3 + 1], p[base + j * 3 + 2]);
      this.joints.setMatrixAt(j, m);
    }
    this.joints.instanceMatrix.needsUpdate = true;
    this.joints.computeBoundingSphere();
    this.overlay.show(f);

    const root = new THREE.Vector3(p[base], p[base + 1], p[base + 2]);
    if (c.target) {
      this.arrow.visible = true;
      this.arrow.position.set(root.x, 0.02, root.z);
      this.arrow.setDirection(new THREE.Vector3(c.target[f * 2], 0, c.target[f * 2 + 1]).normalize());
    } else this.arrow.visible = false;
    if (this.follow) {
      // Move camera and target together by the root's ground motion: orbiting still works.
      if (this.lastRoot) {
        const dx = root.x - this.lastRoot.x, dz = root.z - this.lastRoot.z;
        this.camera.position.x += dx; this.camera.position.z += dz;
        this.controls.target.x += dx; this.controls.target.z += dz;
      } else {
        const off = this.camera.position.clone().sub(this.controls.target);
        this.controls.target.set(root.x, 0.9, root.z);
        this.camera.position.copy(this.controls.target).add(off);
      }
    }
    this.lastRoot = root;
    this.needsDraw = true;
  }

  // A second skeleton over the first for the same frame index (hidden past its last frame);
  // setClip() keeps it, null removes it.
  setOverlay(clip) { this.overlay.set(clip); if (this.clip) this.showFrame(this.frame ?? 0); }

  setFollow(on) { this.follow = on; this.lastRoot = null; if (this.clip) this.showFrame(this.frame ?? 0); }
  setTrail(on) { this.trail.visible = on; this.needsDraw = true; }
  setTarget(angle) {  // live steering: arrow at the root, angle from +x toward +z
    this.steerAngle = angle;
    this.needsDraw = true;
  }
  // Whoever changes the scene from outside (the steering arrow, the character's looks) says so.
  invalidate() { this.needsDraw = true; }

  // Draws only when something changed: a new frame shown, the camera moving (the controls'
  // damping included), invalidate(). Each draw repaints the page, costly where WebGL runs in
  // software (headless Chromium: SwiftShader); drawing every animation frame kept the GPU
  // process busy on a paused page. Returns whether it drew.
  render() {
    const moved = this.controls.update();
    if (!moved && !this.needsDraw) return false;
    this.needsDraw = false;
    this.renderer.render(this.scene, this.camera);
    this.framesDrawn++;
    return true;
  }
}
