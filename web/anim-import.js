// glTF/GLB and FBX in the page (issue 15): three.js's own GLTFLoader and FBXLoader read the file,
// anim-motion.js samples every clip at the graph's frame rate into mograph's Motion layout (the
// same joints, root and rotations as the native import), and the worker's Session takes them as
// motions (loadMotions). Before trusting three.js, a glTF/GLB is read by the WASM core's own
// reader (tinygltf, checkFile), whose errors name the file and the field; three.js's own errors on
// damaged files are a TypeError deep inside the loader. An FBX (no FBX reader in the WASM core)
// gets a header check here and three.js's error otherwise.
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { FBXLoader } from 'three/addons/loaders/FBXLoader.js';
import { motionFromClip, clipKeys, gltfNodeNames, fbxUnitScaleFactor } from './anim-motion.js';

export const isAnimFile = (name) => /\.(glb|gltf|fbx)$/i.test(name);

const FBX_BINARY = 'Kaydara FBX Binary  \0';

// Header checks that three.js does not make clearly: the message names the file and the byte.
function checkFbxHeader(name, bytes) {
  const b = new Uint8Array(bytes);
  const head = new TextDecoder('latin1').decode(b.subarray(0, 23));
  if (head.startsWith(FBX_BINARY)) {
    if (b.length < 27) throw new Error(`${name}: truncated FBX: ${b.length} bytes, the binary header alone is 27`);
    const dv = new DataView(b.buffer, b.byteOffset, b.byteLength);
    const version = dv.getUint32(23, true);
    if (version < 7000) throw new Error(`${name}: FBX version ${version} (byte 23); FBXLoader reads 7000 and newer (FBX 2011+)`);
    checkFbxRecords(name, b.length, dv, version >= 7500 ? 8 : 4);
    return 'binary';
  }
  const text = new TextDecoder('latin1').decode(b.subarray(0, 4096));
  if (/^\s*(;|FBXHeaderExtension)/.test(text)) return 'ascii';
  throw new Error(`${name}: not an FBX file (no "Kaydara FBX Binary" header at byte 0, and not ASCII FBX)`);
}

// The top-level node records of a binary FBX: each starts with the offset of its end (4 or 8
// bytes, by version), and a zero record closes the list. A cut file ends inside one.
function checkFbxRecords(name, size, dv, w) {
  const read = (at) => (w === 8 ? Number(dv.getBigUint64(at, true)) : dv.getUint32(at, true));
  let at = 27;
  for (;;) {
    if (at + 3 * w + 1 > size)
      throw new Error(`${name}: truncated FBX: the file ends at byte ${size}, inside the node record at byte ${at} (no closing record)`);
    const end = read(at);
    if (end === 0) return;
    if (end <= at || end > size)
      throw new Error(`${name}: truncated or damaged FBX: the node record at byte ${at} says it ends at byte ${end}, the file has ${size} bytes`);
    at = end;
  }
}

const parseGltf = (bytes) => new Promise((ok, fail) => new GLTFLoader().parse(bytes, '', ok, fail));

// {root, clips, unitScale, names, format, unit}: the loaded scene and its animation clips.
async function loadScene(name, bytes, check) {
  if (/\.fbx$/i.test(name)) {
    const kind = checkFbxHeader(name, bytes);
    let group;
    try {
      group = new FBXLoader().parse(bytes, '');
    } catch (e) {
      throw new Error(`${name}: three.js FBXLoader could not read this ${kind} FBX (truncated or damaged?): ${e.message ?? e}`);
    }
    const factor = fbxUnitScaleFactor(bytes);
    return { root: group, clips: group.animations, unitScale: factor / 100, names: null, format: 'fbx',
      unit: factor === 1 ? 'cm' : factor === 100 ? 'm' : `${factor} cm` };
  }
  // The core's reader first: it names the defect (chunk, accessor, buffer) when there is one.
  const core = check ? await check(name, bytes) : null;
  let gltf;
  try {
    gltf = await parseGltf(bytes);
  } catch (e) {
    throw new Error(`${name}: three.js GLTFLoader could not read it: ${e.message ?? e}`);
  }
  if (core && core.motions.length !== gltf.animations.length)
    throw new Error(`${name}: three.js finds ${gltf.animations.length} animation(s), mograph's reader ${core.motions.length}`);
  return { root: gltf.scene, clips: gltf.animations, unitScale: 1, names: gltfNodeNames(gltf), format: 'gltf', unit: 'm' };
}

// One file -> [{layout, rootPosition, rotation, keyRate, keyFrames}], one per animation clip.
// check(name, bytes): the worker's checkFile (throws its error), or null.
export async function sampleAnimFile(name, bytes, fps, check = null) {
  const s = await loadScene(name, bytes, check);
  if (!s.clips.length) throw new Error(`${name}: the file has no animation (no clips to sample): export it with its animation (actions / takes)`);
  return s.clips.map((clip) => {
    let m;
    try {
      m = motionFromClip(s.root, clip, { fps, unitScale: s.unitScale, names: s.names });
    } catch (e) {
      throw new Error(`${name}: ${e.message ?? e}`);
    }
    const { keyRate, keyFrames } = clipKeys(s.root, clip);
    const layout = { name: `${name}#${clip.name}`, format: s.format, unit: s.unit, unitScale: s.unitScale, fps: m.fps,
      joints: m.joints, keyRate, keyFrames };
    return { layout, rootPosition: m.rootPosition, rotation: m.rotation };
  });
}

// The page's loadFiles for a drop: BVH/ASF/AMC/C3D go to the core as bytes; glTF/GLB/FBX are
// sampled here and handed over as motions. A drop mixing the two kinds is refused (a session
// holds the motions of one load).
export async function loadDroppedFiles(worker, payload, fps, options = {}) {
  const bin = payload.find((p) => /\.bin$/i.test(p.name));
  if (bin) throw new Error(`${bin.name}: separate glTF buffers are not read: export a .glb, or a .gltf with embedded buffers`);
  const anim = payload.filter((p) => isAnimFile(p.name));
  if (!anim.length) return worker.call('loadFiles', { files: payload, options }, null, payload.map((p) => p.bytes));
  if (anim.length !== payload.length)
    throw new Error(`drop glTF/GLB/FBX files on their own, not together with ${payload.filter((p) => !isAnimFile(p.name)).map((p) => p.name).join(', ')}`);
  const check = async (name, bytes) => worker.call('checkFile', { name, bytes });
  const motions = [];
  for (const f of anim) motions.push(...(await sampleAnimFile(f.name, f.bytes, fps, check)));
  const r = await worker.call('loadMotions', { motions }, null, motions.flatMap((m) => [m.rootPosition.buffer, m.rotation.buffer]));
  // What the file held, next to what the graph uses (keyFrames keys at keyRate -> frames at fps).
  r.motions.forEach((m, i) => Object.assign(m, { keyRate: motions[i].layout.keyRate, keyFrames: motions[i].layout.keyFrames }));
  return r;
}
