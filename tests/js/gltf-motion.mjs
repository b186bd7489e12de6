// mograph's Motion layout for glTF/FBX clips loaded by three.js (GLTFLoader, FBXLoader): the same
// joints, ground root, rest offsets, rotations and frame times as the native import
// (core/include/mograph/anim_scene.hpp), so the page and the CLI get the same joint positions
// (within 1e-4 m; gltf-import.test.mjs checks it on the Blender-made files). Written for the page
// half of issue 15: it imports only 'three', so it can move into web/ as it is.
//
//   const m = motionFromClip(gltf.scene, clip, { names: gltfNodeNames(gltf) });
//   const m = motionFromClip(fbxGroup, clip, { unitScale: fbxUnitScaleFactor(bytes) / 100 });
// m = { name, fps, frames, joints: [{ name, parent, offset: [x, y, z], endSite }],
//       rootPosition: Float64Array(frames * 3), rotation: Float64Array(frames * joints * 4) (x, y, z, w),
//       world: Float64Array(frames * joints * 3) (the sampled world positions, metres) }
import * as THREE from 'three';

// three.js sanitizes node names ("mixamorig:Hips" -> "mixamorigHips"); mograph keeps the file's.
// For GLTFLoader results the file's names come from the parser's node associations.
export function gltfNodeNames(gltf) {
  const names = new Map();
  for (const [object, assoc] of gltf.parser.associations) {
    if (assoc && assoc.nodes !== undefined && object.isObject3D) names.set(object, gltf.parser.json.nodes[assoc.nodes].name ?? object.name);
  }
  return names;
}

// FBX GlobalSettings UnitScaleFactor (centimetres per file unit; 1 when absent): FBXLoader keeps
// file units, mograph gives metres = value * UnitScaleFactor / 100.
export function fbxUnitScaleFactor(bytes) {
  const b = new Uint8Array(bytes);
  const key = new TextEncoder().encode('UnitScaleFactor');
  outer: for (let i = 0; i + key.length < b.length; i++) {
    for (let k = 0; k < key.length; k++) if (b[i + k] !== key[k]) continue outer;
    const text = new TextDecoder('latin1').decode(b.subarray(i, i + 120));
    const ascii = text.match(/^UnitScaleFactor",\s*"double",\s*"Number",\s*"[^"]*",\s*([-+\d.eE]+)/);
    if (ascii) return Number(ascii[1]);
    let at = i + key.length;  // binary: S "double", S "Number", S "", then D <float64>
    const dv = new DataView(b.buffer, b.byteOffset, b.byteLength);
    for (let s = 0; s < 3 && b[at] === 0x53; s++) at += 5 + dv.getUint32(at + 1, true);
    if (b[at] === 0x44) return dv.getFloat64(at + 1, true);
  }
  return 1;
}

const EPS_MOVE = 1e-6;

function trackNodes(root, clip) {
  const byName = new Map();
  root.traverse((o) => { if (!byName.has(o.name)) byName.set(o.name, o); });
  const keyed = new Set(), moves = new Set();
  let start = Infinity, end = -Infinity, step = Infinity;
  for (const track of clip.tracks) {
    const { nodeName, propertyName } = THREE.PropertyBinding.parseTrackName(track.name);
    const node = byName.get(nodeName);
    if (!node || !['position', 'quaternion', 'scale'].includes(propertyName)) continue;
    keyed.add(node);
    const t = track.times, v = track.values, w = v.length / t.length;
    start = Math.min(start, t[0]);
    end = Math.max(end, t[t.length - 1]);
    for (let k = 1; k < t.length; k++) step = Math.min(step, t[k] - t[k - 1]);
    for (let k = 1; k < t.length && !moves.has(node); k++)
      for (let i = 0; i < w; i++) if (Math.abs(v[i] - v[k * w + i]) > EPS_MOVE * (1 + Math.abs(v[i]))) { moves.add(node); break; }
  }
  return { keyed, moves, start, end, step };
}

// Ground root: the lowest common ancestor of the skin joints (else of the keyed nodes), then down
// through still nodes with one branch toward them. Joints: it and its descendants without meshes.
function chooseJoints(root, keyed, moves) {
  const skin = new Set();
  root.traverse((o) => { if (o.isSkinnedMesh) for (const b of o.skeleton.bones) skin.add(b); });
  const mark = skin.size ? skin : keyed;
  const marked = [...mark];
  const chain = (o) => { const c = []; for (; o; o = o.parent) c.unshift(o); return c; };
  let lca = chain(marked[0]);
  for (const o of marked.slice(1)) {
    const c = chain(o);
    let n = 0;
    while (n < lca.length && n < c.length && lca[n] === c[n]) n++;
    lca = lca.slice(0, n);
  }
  let top = lca[lca.length - 1];
  const holds = (o) => { let hit = false; o.traverse((x) => { if (mark.has(x)) hit = true; }); return hit; };
  for (;;) {
    if (moves.has(top) || skin.has(top)) break;
    const branches = top.children.filter((c) => !c.isMesh && holds(c));
    if (branches.length !== 1) break;
    top = branches[0];
  }
  const joints = [];
  const visit = (o) => { joints.push(o); for (const c of o.children) if (!c.isMesh) visit(c); };
  visit(top);
  return joints;
}

function worldPose(joints, unitScale, pos, rot) {
  const m = new THREE.Matrix4(), s = new THREE.Vector3(), p = new THREE.Vector3();
  joints.forEach((o, j) => {
    m.copy(o.matrixWorld);
    m.decompose(p, rot[j], s);  // rotation without the scale
    pos[j].copy(p).multiplyScalar(unitScale);
  });
}

export function motionFromClip(root, clip, { fps = 0, unitScale = 1, names = null } = {}) {
  const { keyed, moves, start, end, step } = trackNodes(root, clip);
  if (!keyed.size) throw new Error(`clip '${clip.name}' animates no node of the scene`);
  const joints = chooseJoints(root, keyed, moves);
  if (!(fps > 0)) {
    fps = step < Infinity ? Math.min(1 / step, 1000) : 30;
    if (Math.abs(fps - Math.round(fps)) < 0.01) fps = Math.round(fps);
  }
  const frames = Math.floor((end - start) * fps + 0.01) + 1;
  const J = joints.length;
  const index = new Map(joints.map((o, j) => [o, j]));
  const pos = joints.map(() => new THREE.Vector3()), rot = joints.map(() => new THREE.Quaternion());
  root.updateMatrixWorld(true);  // the rest pose: node transforms as loaded
  worldPose(joints, unitScale, pos, rot);
  const restRotInv = rot.map((q) => q.clone().invert());
  const out = {
    name: clip.name, fps, frames,
    joints: joints.map((o, j) => {
      const parent = j === 0 ? -1 : index.get(o.parent);
      const offset = parent < 0 ? [0, 0, 0] : pos[j].clone().sub(pos[parent]).toArray();
      return { name: names?.get(o) ?? o.name, parent, offset, endSite: o.children.length === 0 && !keyed.has(o) };
    }),
    rootPosition: new Float64Array(frames * 3), rotation: new Float64Array(frames * J * 4), world: new Float64Array(frames * J * 3),
  };
  const mixer = new THREE.AnimationMixer(root);
  const action = mixer.clipAction(clip);
  action.setLoop(THREE.LoopOnce, 1);
  action.clampWhenFinished = true;
  action.play();
  const W = joints.map(() => new THREE.Quaternion()), local = new THREE.Quaternion(), inv = new THREE.Quaternion();
  for (let f = 0; f < frames; f++) {
    mixer.setTime(start + f / fps);
    root.updateMatrixWorld(true);
    worldPose(joints, unitScale, pos, rot);
    for (let j = 0; j < J; j++) {
      W[j].multiplyQuaternions(rot[j], restRotInv[j]);  // world rotation from the rest pose
      const p = out.joints[j].parent;
      if (p < 0) local.copy(W[j]);
      else local.multiplyQuaternions(inv.copy(W[p]).invert(), W[j]);
      out.rotation.set([local.x, local.y, local.z, local.w], (f * J + j) * 4);
      out.world.set(pos[j].toArray(), (f * J + j) * 3);
    }
    out.rootPosition.set(pos[0].toArray(), f * 3);
  }
  action.stop();
  mixer.uncacheRoot(root);
  return out;
}

// World positions from the layout itself (root position, offsets, local rotations): what the
// page hands to mograph must reproduce `world`.
export function forwardKinematics(m, f) {
  const J = m.joints.length, pos = [], rot = [];
  for (let j = 0; j < J; j++) {
    const q = new THREE.Quaternion().fromArray(m.rotation, (f * J + j) * 4);
    const p = m.joints[j].parent;
    if (p < 0) { pos.push(new THREE.Vector3().fromArray(m.rootPosition, f * 3)); rot.push(q); continue; }
    pos.push(new THREE.Vector3(...m.joints[j].offset).applyQuaternion(rot[p]).add(pos[p]));
    rot.push(rot[p].clone().multiply(q));
  }
  return pos;
}
