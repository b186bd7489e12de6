// A second skeleton drawn over the 3D view's own, thin and in another colour: the transition
// preview shows clip b's window (aligned by Eq.1) over clip a's. It plays the same frame index as
// the main clip and hides past its own last frame.
import * as THREE from 'three';

export class SkeletonOverlay {
  constructor(scene, color = '#e8590c') {
    this.scene = scene;
    this.color = color;
    this.clip = null;
    this.bones = new THREE.LineSegments(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color, linewidth: 2 }));
    this.points = new THREE.Points(new THREE.BufferGeometry(), new THREE.PointsMaterial({ color, size: 0.06 }));
    this.bones.visible = this.points.visible = false;
    scene.add(this.bones, this.points);
  }

  // clip: {joints, frames, parents, xyz} (viewer frames) or null to remove it.
  set(clip) {
    this.clip = clip && clip.frames > 0 ? clip : null;
    if (!this.clip) { this.bones.visible = this.points.visible = false; return; }
    const pairs = [];
    if (!clip.markers) for (let j = 0; j < clip.joints; j++) if (clip.parents[j] >= 0) pairs.push(clip.parents[j], j);
    this.pairs = pairs;
    this.bones.geometry.dispose();
    this.bones.geometry = new THREE.BufferGeometry();
    this.bones.geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(pairs.length * 3), 3));
    this.points.geometry.dispose();
    this.points.geometry = new THREE.BufferGeometry();
    this.points.geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(clip.joints * 3), 3));
  }

  get visible() { return this.bones.visible; }

  show(f) {
    const c = this.clip;
    const on = !!c && f >= 0 && f < c.frames;
    this.bones.visible = this.points.visible = on;
    if (!on) return;
    const base = Math.floor(f) * c.joints * 3, p = c.xyz;
    const bones = this.bones.geometry.attributes.position.array;
    this.pairs.forEach((j, i) => { for (let k = 0; k < 3; k++) bones[i * 3 + k] = p[base + j * 3 + k]; });
    const pts = this.points.geometry.attributes.position.array;
    for (let i = 0; i < c.joints * 3; i++) pts[i] = p[base + i];
    this.bones.geometry.attributes.position.needsUpdate = true;
    this.points.geometry.attributes.position.needsUpdate = true;
    this.bones.geometry.computeBoundingSphere();
    this.points.geometry.computeBoundingSphere();
  }
}
