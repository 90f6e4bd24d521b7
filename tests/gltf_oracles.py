"""The two independent judges of a .glb: the Khronos glTF Validator (every issue it
reports, by severity and code) and three.js r187 playing the file's clip (GLTFLoader,
AnimationMixer at a time, updateMatrixWorld) and reading back every node's world matrix."""

from __future__ import annotations

import json
import struct
from pathlib import Path

from js_oracles import js_dir, run_node

VALIDATE = """
import validator from 'gltf-validator';
import fs from 'fs';
const out = {};
for (const f of process.argv.slice(2)) {
  const r = await validator.validateBytes(new Uint8Array(fs.readFileSync(f)), {maxIssues: 0});
  const codes = {};
  for (const m of r.issues.messages) if (m.severity <= 1) codes[m.code] = (codes[m.code] || 0) + 1;
  out[f] = {errors: r.issues.numErrors, warnings: r.issues.numWarnings, codes};
}
console.log(JSON.stringify(out));
"""

PLAY = """
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import fs from 'fs';
const buf = fs.readFileSync(process.argv[2]);
const data = buf.buffer.slice(buf.byteOffset, buf.byteOffset + buf.byteLength);
const gltf = await new Promise((ok, fail) => new GLTFLoader().parse(data, '', ok, fail));
const nodes = {};
gltf.scene.traverse((o) => {
  const a = gltf.parser.associations.get(o);
  if (a && a.nodes !== undefined) nodes[a.nodes] = o;
});
const clip = gltf.animations[0];
const mixer = new THREE.AnimationMixer(gltf.scene);
const action = mixer.clipAction(clip);
action.setLoop(THREE.LoopOnce, 1);
action.clampWhenFinished = true;   // the last key is played, not wrapped to the first
action.play();
const times = Array.from(clip.tracks[0].times);
const withVertices = new Set(JSON.parse(process.argv[3] || '[]'));
const v = new THREE.Vector3();
const frames = times.map((t, k) => {
  mixer.setTime(t);
  gltf.scene.updateMatrixWorld(true);
  const m = {}, w = {}, p = {};
  for (const [i, o] of Object.entries(nodes)) {
    m[i] = Array.from(o.matrixWorld.elements);
    if (o.morphTargetInfluences) w[i] = Array.from(o.morphTargetInfluences);
    if (o.isMesh && withVertices.has(k)) {   // morphed, skinned (bone matrices now), placed
      const n = o.geometry.attributes.position.count, out = new Array(3 * n);
      for (let j = 0; j < n; j++) {
        o.getVertexPosition(j, v).applyMatrix4(o.matrixWorld);
        out[3 * j] = v.x; out[3 * j + 1] = v.y; out[3 * j + 2] = v.z;
      }
      p[i] = out;
    }
  }
  return {t, m, w, p};
});
console.log(JSON.stringify({clip: clip.name, duration: clip.duration, frames}));
"""


def validate(*files: Path) -> dict[str, dict]:
    """file -> {errors, warnings, codes: {CODE: count}} (codes of errors and warnings)."""
    js_dir("gltf-validator")
    return json.loads(run_node(VALIDATE, *(str(f) for f in files)))


def play(file: Path, vertices: tuple[int, ...] = ()) -> dict:
    """three.js's world matrix (16 numbers, column-major) of every glTF node at each key
    time of the file's first clip, the morph weights of those with morph targets, and at
    the key indices in `vertices` every mesh's world vertex positions (morphed, skinned):
    {clip, duration, frames: [{t, m: {node: [16]}, w: {node: [M]}, p: {node: [3V]}}]}."""
    js_dir("three")
    return json.loads(run_node(PLAY, str(file), json.dumps(list(vertices))))


def gltf_json(file: Path) -> dict:
    """The JSON chunk of a .glb."""
    data = Path(file).read_bytes()
    (length,) = struct.unpack_from("<I", data, 12)
    return json.loads(data[20:20 + length])
