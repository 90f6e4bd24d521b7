// three.js r187 as the reference for `engine pose`'s blending flags: the model's clips
// played by an AnimationMixer at the same clip-local times, then every joint's world
// matrix and every mesh's world vertex positions (morphs, then skinning) as JSON.
//
//   node js/pose_oracle.mjs SPEC.json      (SPEC: {model, clip, times, loop, weight,
//       with: {C: w}, additive: {C: w}, layers: [[C, JOINT]], morph: {T: w}})
//
// --with clips are actions in normal blend mode, in order after the main clip;
// --additive clips are AnimationUtils.makeClipAdditive(clip, 0) (additive blend mode);
// a layer C@J plays C's tracks of J's subtree, and the other clips lose theirs there.
// Positions: mesh.matrixWorld * Mesh.getVertexPosition(i) (morphs, then skinning with the
// bind matrix set to I), the convention of the conformance references.
import { readFileSync } from "node:fs";
import * as THREE from "three";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";

const spec = JSON.parse(readFileSync(process.argv[2], "utf8"));
const data = readFileSync(spec.model);
const buffer = data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength);
const gltf = await new Promise((resolve, reject) => new GLTFLoader().parse(buffer, "", resolve, reject));
const scene = gltf.scene;
scene.updateMatrixWorld(true);

const clipByName = (name) => {
  const c = gltf.animations.find((a) => a.name === name) ?? gltf.animations[Number(name)];
  if (!c) throw new Error(`no clip ${name}`);
  return c.clone();
};
const trackNode = (track) => THREE.PropertyBinding.parseTrackName(track.name).nodeName;
const masked = new Set();
for (const [, joint] of spec.layers ?? []) {
  scene.getObjectByName(joint).traverse((o) => masked.add(o.name));
}
const mixer = new THREE.AnimationMixer(scene);
const actions = [];
const add = (clip, weight, mode) => {
  const action = mixer.clipAction(clip);
  action.blendMode = mode;
  action.setLoop(spec.loop ? THREE.LoopRepeat : THREE.LoopOnce);
  action.clampWhenFinished = true;
  action.play();
  action.setEffectiveWeight(weight);
  actions.push(action);
};
const base = (clip) => { clip.tracks = clip.tracks.filter((t) => !masked.has(trackNode(t))); return clip; };
add(base(clipByName(spec.clip)), spec.weight ?? 1, THREE.NormalAnimationBlendMode);
for (const [c, w] of Object.entries(spec.with ?? {})) add(base(clipByName(c)), w, THREE.NormalAnimationBlendMode);
for (const [c, joint] of spec.layers ?? []) {
  const clip = clipByName(c);
  const sub = new Set();
  scene.getObjectByName(joint).traverse((o) => sub.add(o.name));
  clip.tracks = clip.tracks.filter((t) => sub.has(trackNode(t)));
  add(clip, 1, THREE.NormalAnimationBlendMode);
}
for (const [c, w] of Object.entries(spec.additive ?? {})) {
  add(THREE.AnimationUtils.makeClipAdditive(clipByName(c), 0), w, THREE.AdditiveAnimationBlendMode);
}

const nodeOf = (o) => {
  for (let p = o; p; p = p.parent) {
    const a = gltf.parser.associations.get(p);
    if (a && a.nodes !== undefined) return a.nodes;
  }
  return -1;
};
const meshes = [];
scene.traverse((o) => { if (o.isMesh) meshes.push(o); });
for (const m of meshes) if (m.isSkinnedMesh) m.bind(m.skeleton, new THREE.Matrix4());
const bones = new Map();
for (const m of meshes) if (m.isSkinnedMesh) for (const b of m.skeleton.bones) bones.set(b.name, b);

const frames = [];
for (const t of spec.times) {
  for (const a of actions) {
    const d = a.getClip().duration;
    a.time = spec.loop ? (d > 0 ? t % d : 0) : Math.min(Math.max(t, 0), d);
  }
  mixer.update(0);
  for (const m of meshes) {
    if (!m.morphTargetDictionary) continue;
    for (const [name, w] of Object.entries(spec.morph ?? {})) {
      const i = m.morphTargetDictionary[name];
      if (i !== undefined) m.morphTargetInfluences[i] = w;
    }
  }
  scene.updateMatrixWorld(true);
  const joints = {};
  for (const [name, b] of bones) joints[name] = Array.from(b.matrixWorld.elements);
  const out = [];
  for (const m of meshes) {
    const v = new THREE.Vector3();
    const n = m.geometry.attributes.position.count;
    const positions = [];
    for (let i = 0; i < n; i++) {
      m.getVertexPosition(i, v);
      v.applyMatrix4(m.matrixWorld);
      positions.push([v.x, v.y, v.z]);
    }
    out.push({ name: m.name, node: nodeOf(m), positions,
               morph_weights: m.morphTargetInfluences ? Array.from(m.morphTargetInfluences) : [] });
  }
  frames.push({ t, joints, meshes: out });
}
process.stdout.write(JSON.stringify({ model: spec.model, clip: spec.clip, three: THREE.REVISION, frames }));
