"""three.js r187 (pinned in js/package.json) as the comparison the animation rows are
measured beside, in the same run: node scripts timing the AnimationMixer + world matrices
+ skin palette of one model, and CCDIKSolver on a chain built as a SkinnedMesh. Installed
with `npm ci` on first use (as tests/js_oracles.py does); a row is skipped with the reason
when node, npm or the package is missing."""

from __future__ import annotations

import fcntl
import json
import shutil
import subprocess
from pathlib import Path

from benchmarks.timing import ROOT

JS = ROOT / "js"
LOADER = """
import fs from 'fs';
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
function load(path) {   // textures are not needed for posing: none are decoded
  const data = fs.readFileSync(path);
  const loader = new GLTFLoader();
  loader.register(() => ({ name: 'no_textures', loadTexture: () => Promise.resolve(new THREE.Texture()) }));
  return new Promise((ok, fail) => loader.parse(data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength),
                                                '', ok, fail));
}
function median(xs) { xs.sort((a, b) => a - b); return xs[Math.floor(xs.length / 2)]; }
function time(fn, runs, n) {   // median microseconds per call over `runs` runs of `n` calls
  const out = [];
  for (let r = 0; r < runs; r++) {
    const t0 = process.hrtime.bigint();
    for (let i = 0; i < n; i++) fn();
    out.push(Number(process.hrtime.bigint() - t0) / 1e3 / n);
  }
  return median(out);
}
"""

POSE = LOADER + """
const gltf = await load(process.argv[2]);
const mixer = new THREE.AnimationMixer(gltf.scene);
mixer.clipAction(gltf.animations[0]).play();
let mesh = null;
gltf.scene.traverse((o) => { if (o.isSkinnedMesh && !mesh) mesh = o; });
function frame() { mixer.update(1 / 60); gltf.scene.updateMatrixWorld(true); mesh.skeleton.update(); }
time(frame, 3, 2000);   // the JIT warmed
console.log(JSON.stringify({ frame_us: time(frame, 7, 1000), bones: mesh.skeleton.bones.length }));
"""

CCD = LOADER.replace("import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';",
                     "import { CCDIKSolver } from 'three/examples/jsm/animation/CCDIKSolver.js';") + """
const spec = JSON.parse(fs.readFileSync(process.argv[2], 'utf8'));
const origin = new THREE.Bone();
const base = new THREE.Bone();
base.position.fromArray(spec.base_pos);
base.quaternion.fromArray(spec.base_rot);
origin.add(base);
const bones = [origin, base];
let parent = base;
for (let i = 0; i < spec.offsets.length; i++) {
  const b = new THREE.Bone();
  b.position.fromArray(spec.offsets[i]);
  b.quaternion.fromArray(spec.rest[i]);
  parent.add(b);
  bones.push(b);
  parent = b;
}
const target = new THREE.Bone();
origin.add(target);
bones.push(target);
const geometry = new THREE.BufferGeometry();
geometry.setAttribute('position', new THREE.Float32BufferAttribute([0, 0, 0], 3));
geometry.setAttribute('skinIndex', new THREE.Uint16BufferAttribute([0, 0, 0, 0], 4));
geometry.setAttribute('skinWeight', new THREE.Float32BufferAttribute([1, 0, 0, 0], 4));
const mesh = new THREE.SkinnedMesh(geometry, new THREE.MeshBasicMaterial());
mesh.add(origin);
mesh.bind(new THREE.Skeleton(bones));
const n = spec.offsets.length;
// each link limited to its rest pose's Euler angles +- twice its half-angle limit (three.js
// limits per axis, not by a cone): at a target out of reach every link is clamped each time
const links = spec.priority.filter((i) => i !== n - 1).map((i) => {
  const e = new THREE.Euler().setFromQuaternion(new THREE.Quaternion().fromArray(spec.rest[i]));
  const r = 2 * spec.limits[i];
  return { index: i + 2, rotationMin: new THREE.Vector3(e.x - r, e.y - r, e.z - r),
           rotationMax: new THREE.Vector3(e.x + r, e.y + r, e.z + r) };
});
const solver = new CCDIKSolver(mesh, [{ target: bones.length - 1, effector: n + 1, links, iteration: 1 }]);
function rest() {
  for (let i = 0; i < n; i++) bones[i + 2].quaternion.fromArray(spec.rest[i]);
  mesh.updateMatrixWorld(true);
}
target.position.fromArray(spec.far);
mesh.updateMatrixWorld(true);
time(() => solver.update(), 3, 5000);
const far = time(() => solver.update(), 15, 200);
function reaching() {
  for (const t of spec.targets) {
    target.position.fromArray(t);
    rest();
    for (let k = 0; k < 8; k++) solver.update();
  }
}
reaching();
const reach = time(reaching, 5, 1) / (8 * spec.targets.length);
console.log(JSON.stringify({ far_us: far, reach_us: reach }));
"""


def unavailable() -> str | None:
    """Why three.js cannot run here (None when it can): installs js/ with npm ci once."""
    if shutil.which("node") is None or shutil.which("npm") is None:
        return "node and npm are not installed"
    with open(ROOT / ".js-install.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not (JS / "node_modules" / "three" / "package.json").is_file():
            proc = subprocess.run(["npm", "ci", "--no-audit", "--no-fund"], cwd=JS, capture_output=True, text=True,
                                  timeout=600)
            if proc.returncode != 0:
                return "npm ci in js/ failed: " + " ".join(proc.stderr.strip().splitlines()[-1:])
    return None


def run(script: str, *args: str) -> dict:
    """Run a node script (ES module source) in js/; the JSON object on its last line."""
    proc = subprocess.run(["node", "--input-type=module", "-", *args], input=script, cwd=JS, capture_output=True,
                          text=True, timeout=600, check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def pose(model: Path) -> dict:
    """three.js's mixer.update + updateMatrixWorld + skeleton.update per frame of `model`."""
    return run(POSE, str(model))


def ccd(spec_file: Path) -> dict:
    """CCDIKSolver, one iteration per update, on the chain described in `spec_file`."""
    return run(CCD, str(spec_file))
