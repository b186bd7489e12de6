// The character in the 3D view (issue 15): a shaded capsule per bone casting a soft shadow on the
// floor, instead of the stick figure (which stays as the "line skeleton" toggle), and the feet's
// ground contacts marked on the floor, so foot sliding (a classic artefact of motion-graph
// transitions) shows as a smear of marks instead of one footprint per step.
// attachCharacter(view, {...}) wraps view.setClip / view.showFrame, so View3D needs no change.
import * as THREE from 'three';

const UP = new THREE.Vector3(0, 1, 0);
const MARK_STEP = 0.01;  // metres between a planted foot's discs: under a disc's radius (2.8 cm), so a slide stays one streak

// Bone radius (metres) from the parent joint's name: the usual BVH / Mixamo / CMU names.
const RADII = [
  [/thumb|index|middle|mid\d|ring|pinky|finger/i, 0.011],
  [/head/i, 0.092],
  [/neck/i, 0.045],
  [/hand|wrist/i, 0.03],
  [/fore.?arm|elbow|radius/i, 0.036],
  [/shoulder|clavicle|collar/i, 0.046],
  [/arm|humerus|shldr/i, 0.044],
  [/toe/i, 0.028],
  [/foot|ankle/i, 0.04],
  [/up.?leg|thigh|femur/i, 0.064],
  [/leg|shin|calf|knee|tibia/i, 0.05],
  [/hips?|pelvis|root|buttock/i, 0.075],
  [/spine|back|chest|torso|abdomen|thorax/i, 0.085],
];

function boneRadius(parentName, childName, length) {
  // A spine joint that leads to a shoulder is the clavicle, not the chest.
  if (/spine|chest|back|neck/i.test(parentName) && /shoulder|clavicle|collar|arm/i.test(childName)) return 0.045;
  for (const [re, r] of RADII) if (re.test(parentName)) return r;
  return THREE.MathUtils.clamp(0.2 * length, 0.015, 0.05);
}

const FOOT = /foot|toe|ankle/i;
const isLeft = (n) => /left/i.test(n) || /^[lL][A-Z_]|[_.][lL]$/.test(n);

// Feet: joints named foot/toe/ankle, else the two lowest leaves (a skeleton without those names).
function findFeet(c) {
  const J = c.joints, names = c.names ?? [];
  let feet = [...Array(J).keys()].filter((j) => FOOT.test(names[j] ?? ''));
  if (!feet.length) {
    const leaf = [...Array(J).keys()].filter((j) => ![...c.parents].includes(j));
    const meanY = (j) => { let s = 0; for (let f = 0; f < c.frames; f++) s += c.xyz[(f * J + j) * 3 + 1]; return s / c.frames; };
    feet = leaf.sort((a, b) => meanY(a) - meanY(b)).slice(0, 2);
  }
  return feet;
}

// Ground contacts per foot: within 3 cm of that joint's usual lowest height (the 5th percentile
// of the clip, so a stray first frame, e.g. a T-pose, does not set it) and moving under 0.5 m/s
// horizontally (a foot rolling onto or off the ground is faster). slide: the horizontal distance a foot
// travels while planted, summed per plant; a clean clip plants without sliding.
export function footContacts(c) {
  const J = c.joints, feet = findFeet(c), p = c.xyz, F = c.frames, fps = c.fps || 30;
  const contact = feet.map(() => new Uint8Array(F));
  let plants = 0, slide = 0, worst = 0;
  feet.forEach((j, k) => {
    const heights = Float64Array.from({ length: F }, (_, f) => p[(f * J + j) * 3 + 1]).sort();
    const low = heights[Math.floor(0.05 * (F - 1))];
    for (let f = 0; f < F; f++) {
      const a = Math.max(0, f - 1), b = Math.min(F - 1, f + 1);
      const dx = p[(b * J + j) * 3] - p[(a * J + j) * 3], dz = p[(b * J + j) * 3 + 2] - p[(a * J + j) * 3 + 2];
      const speed = b > a ? (Math.hypot(dx, dz) * fps) / (b - a) : 0;
      contact[k][f] = p[(f * J + j) * 3 + 1] < low + 0.03 && speed < 0.5 ? 1 : 0;
    }
    for (let f = 0; f < F; f++) {
      if (!contact[k][f] || (f > 0 && contact[k][f - 1])) continue;
      let run = 0, g = f;
      for (; g + 1 < F && contact[k][g + 1]; g++)
        run += Math.hypot(p[((g + 1) * J + j) * 3] - p[(g * J + j) * 3], p[((g + 1) * J + j) * 3 + 2] - p[(g * J + j) * 3 + 2]);
      plants++;
      slide += run;
      worst = Math.max(worst, run);
    }
  });
  return { feet, contact, plants, meanSlide: plants ? slide / plants : 0, worstSlide: worst };
}

// A soft dark disc (radial gradient): the contact shadow under the character, which the sun's
// shadow map sharpens where the limbs are.
function blobTexture() {
  const c = document.createElement('canvas');
  c.width = c.height = 64;
  const g = c.getContext('2d'), r = g.createRadialGradient(32, 32, 0, 32, 32, 32);
  r.addColorStop(0, 'rgba(20,28,40,0.9)');
  r.addColorStop(0.45, 'rgba(20,28,40,0.45)');
  r.addColorStop(1, 'rgba(20,28,40,0)');
  g.fillStyle = r;
  g.fillRect(0, 0, 64, 64);
  return new THREE.CanvasTexture(c);
}

export class Character {
  constructor(view) {
    this.view = view;
    this.group = new THREE.Group();
    view.scene.add(this.group);
    this.material = new THREE.MeshStandardMaterial({ color: '#6f8fb3', roughness: 0.55, metalness: 0.05 });
    this.torso = new THREE.MeshStandardMaterial({ color: '#3f5f86', roughness: 0.6, metalness: 0.05 });
    this.head = new THREE.MeshStandardMaterial({ color: '#d9b38c', roughness: 0.7 });
    this.lines = false;
    this.clip = null;
    this.#shadows();
    const disc = new THREE.CircleGeometry(0.028, 16).rotateX(-Math.PI / 2);
    this.marks = new THREE.InstancedMesh(disc, new THREE.MeshBasicMaterial({ color: '#ffffff', transparent: true, opacity: 0.8, depthWrite: false }), 1);
    this.marks.count = 0;
    this.marks.renderOrder = 1;
    view.scene.add(this.marks);
    this.blob = new THREE.Mesh(new THREE.PlaneGeometry(1.1, 1.1).rotateX(-Math.PI / 2),
      new THREE.MeshBasicMaterial({ map: blobTexture(), transparent: true, depthWrite: false, opacity: 0.45 }));
    this.blob.position.y = 0.002;
    view.scene.add(this.blob);
    const ring = new THREE.RingGeometry(0.05, 0.07, 24).rotateX(-Math.PI / 2);
    this.rings = new THREE.InstancedMesh(ring, new THREE.MeshBasicMaterial({ color: '#d9480f', depthWrite: false }), 8);
    this.rings.count = 0;
    view.scene.add(this.rings);
  }

  // The view's sun casts the character's shadow on the floor; its shadow box follows the root.
  #shadows() {
    const v = this.view;
    v.renderer.shadowMap.enabled = true;
    v.renderer.shadowMap.type = THREE.PCFShadowMap;
    this.sun = v.scene.children.find((o) => o.isDirectionalLight);
    if (this.sun) {
      this.sunOffset = this.sun.position.clone();
      this.sun.castShadow = true;
      this.sun.shadow.mapSize.set(1024, 1024);
      Object.assign(this.sun.shadow.camera, { left: -2.5, right: 2.5, top: 2.5, bottom: -2.5, near: 1, far: 25 });
      this.sun.shadow.camera.updateProjectionMatrix();
      this.sun.shadow.radius = 5;
      this.sun.shadow.bias = -0.0004;
      v.scene.add(this.sun.target);
    }
    const floor = v.scene.children.find((o) => o.isMesh && o.geometry?.type === 'PlaneGeometry');
    if (floor) floor.receiveShadow = true;
  }

  setClip(c) {
    this.clip = c;
    for (const m of this.group.children) m.geometry.dispose();
    this.group.clear();
    this.bones = [];
    const J = c.joints, p = c.xyz, names = c.names ?? [];
    if (!c.markers) for (let j = 0; j < J; j++) {
      const q = c.parents[j];
      if (q < 0) continue;
      const len = Math.hypot(p[j * 3] - p[q * 3], p[j * 3 + 1] - p[q * 3 + 1], p[j * 3 + 2] - p[q * 3 + 2]);
      // A joint on top of its parent (Mixamo end sites, CMU hip joints), or eyes and jaw inside the head.
      if (len < 0.01 || /eye|jaw|nose|tongue/i.test(names[j] ?? '')) continue;
      const r = Math.min(boneRadius(names[q] ?? '', names[j] ?? '', len), /head/i.test(names[q]) ? 0.1 : 0.6 * len + 0.01);
      const geo = new THREE.CapsuleGeometry(r, len, 6, 14).translate(0, len / 2, 0);
      const mat = /head/i.test(names[q]) ? this.head : /spine|chest|back|hips?|pelvis|torso|abdomen|thorax|neck/i.test(names[q]) && !/shoulder|clavicle|collar|arm|up.?leg|hipjoint/i.test(names[j]) ? this.torso : this.material;
      const mesh = new THREE.Mesh(geo, mat);
      mesh.castShadow = true;
      mesh.matrixAutoUpdate = false;
      this.group.add(mesh);
      this.bones.push({ mesh, parent: q, child: j, len });
    }
    this.#heads(c);
    this.#footMarks(c);
    this.#visibility();
  }

  // A head joint that leads to no bone (only eyes, or an end site on top of it) gets a sphere
  // above it, along its neck.
  #heads(c) {
    const names = c.names ?? [];
    for (let j = 0; j < c.joints; j++) {
      const q = c.parents[j];
      if (q < 0 || !/head/i.test(names[j] ?? '') || /end|top/i.test(names[j]) || this.bones.some((b) => b.parent === j)) continue;
      const mesh = new THREE.Mesh(new THREE.SphereGeometry(0.095, 20, 14).scale(0.92, 1.1, 1).translate(0, 0.085, 0), this.head);
      mesh.castShadow = true;
      mesh.matrixAutoUpdate = false;
      this.group.add(mesh);
      this.bones.push({ mesh, parent: q, child: j, len: 0, head: true });
    }
  }

  // A disc where a planted foot stood, and another each time it has moved MARK_STEP from the
  // last one: a clean plant is one footprint, a sliding foot draws a streak. (A disc per planted
  // frame was 2163 blended discs on the walker, 165 now: in software rendering they cost a
  // third of each frame.)
  #footMarks(c) {
    this.contacts = c.markers ? null : footContacts(c);
    this.marks.count = 0;
    if (!this.contacts) return;
    const { feet, contact } = this.contacts, J = c.joints, n = feet.length * c.frames;
    if (this.marks.instanceMatrix.count < n) {
      const old = this.marks;
      this.marks = new THREE.InstancedMesh(old.geometry, old.material, n);
      this.marks.renderOrder = 1;
      this.view.scene.remove(old);
      old.dispose();
      this.view.scene.add(this.marks);
    }
    const m = new THREE.Matrix4(), col = new THREE.Color();
    let i = 0;
    feet.forEach((j, k) => {
      col.set(isLeft(c.names?.[j] ?? '') ? '#e8590c' : '#1c7ed6');
      let lastX = Infinity, lastZ = Infinity;
      for (let f = 0; f < c.frames; f++) {
        if (!contact[k][f]) continue;
        const x = c.xyz[(f * J + j) * 3], z = c.xyz[(f * J + j) * 3 + 2];
        if (Math.hypot(x - lastX, z - lastZ) < MARK_STEP) continue;
        lastX = x;
        lastZ = z;
        m.makeTranslation(x, 0.003 + 0.0001 * k, z);
        this.marks.setMatrixAt(i, m);
        this.marks.setColorAt(i++, col);
      }
    });
    this.marks.count = i;
    this.marks.instanceMatrix.needsUpdate = true;
    if (this.marks.instanceColor) this.marks.instanceColor.needsUpdate = true;
    this.marks.computeBoundingSphere();
  }

  showFrame(f) {
    const c = this.clip;
    if (!c || !c.frames) return;
    f = Math.max(0, Math.min(c.frames - 1, Math.floor(f)));
    const J = c.joints, p = c.xyz, base = f * J * 3;
    const a = new THREE.Vector3(), d = new THREE.Vector3(), q = new THREE.Quaternion(), s = new THREE.Vector3();
    for (const b of this.bones) {
      a.fromArray(p, base + b.parent * 3);
      d.fromArray(p, base + b.child * 3).sub(a);
      const len = d.length();
      q.setFromUnitVectors(UP, len > 1e-9 ? d.divideScalar(len) : UP);
      if (b.head) b.mesh.matrix.compose(a.fromArray(p, base + b.child * 3), q, s.set(1, 1, 1));
      else b.mesh.matrix.compose(a, q, s.set(1, len / b.len, 1));
    }
    this.rings.count = 0;
    if (this.contacts) this.contacts.feet.forEach((j, k) => {
      if (!this.contacts.contact[k][f] || this.rings.count >= 8) return;
      this.rings.setMatrixAt(this.rings.count++, new THREE.Matrix4().makeTranslation(p[base + j * 3], 0.004, p[base + j * 3 + 2]));
    });
    this.rings.instanceMatrix.needsUpdate = true;
    this.rings.computeBoundingSphere();
    this.blob.position.set(p[base], 0.002, p[base + 2]);
    if (this.sun) {  // the shadow box stays on the character
      this.sun.target.position.set(p[base], 0, p[base + 2]);
      this.sun.position.copy(this.sun.target.position).add(this.sunOffset);
    }
  }

  setLines(on) { this.lines = on; this.#visibility(); this.view.invalidate?.(); }

  // Character: capsules, no stick figure. Line skeleton: the view's lines and joints as before.
  // Markers (C3D) have no bones: the view's spheres stay.
  #visibility() {
    const v = this.view, character = !this.lines && this.bones?.length > 0;
    this.group.visible = this.blob.visible = character;
    this.marks.visible = this.rings.visible = !!this.contacts;
    v.bones.visible = !character;
    if (v.boneMeshes) v.boneMeshes.visible = !character;
    if (v.joints) v.joints.visible = !character;
  }
}

// Wraps the view so every clip it shows is also the character's, and the toggle switches looks.
export function attachCharacter(view, { lineToggle, note, status }) {
  const character = new Character(view);
  const setClip = view.setClip.bind(view), showFrame = view.showFrame.bind(view);
  view.showFrame = (f) => { showFrame(f); if (character.clip === view.clip) character.showFrame(f); };
  view.setClip = (c) => {
    setClip(c);
    character.setClip(c);
    character.showFrame(view.frame ?? 0);
    const k = character.contacts;
    if (status) status.footContacts = k ? { feet: k.feet.map((j) => c.names?.[j] ?? j), plants: k.plants, meanSlide: k.meanSlide, worstSlide: k.worstSlide } : null;
    if (note) note.textContent = k && k.plants ? `foot contacts: ${k.plants} plants · slide ${(100 * k.meanSlide).toFixed(1)} cm per plant (worst ${(100 * k.worstSlide).toFixed(1)} cm)` : '';
  };
  if (lineToggle) {
    lineToggle.onchange = () => character.setLines(lineToggle.checked);
    character.setLines(lineToggle.checked);
  }
  return character;
}
