"""Morph targets on the GPU agree with the CPU: shaders/lit.vert and shaders/skinned.vert
built with MORPH (shaders/morph.glsl, through engine.graphics.shaders.source), the
deltas in engine.graphics.morph_gpu's texture and its uniforms, run on the GL (llvmpipe
here) with transform feedback capturing world positions, against engine.animation.morph
followed by the CPU skinning job."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
from helpers import ROOT, assert_one_line_error, engine

SCRIPT = textwrap.dedent("""
    import sys
    sys.path.insert(0, 'tests')
    import numpy as np
    from gl_capture import capture, feedback_program, headless_context
    w = headless_context()
    from pyglet import gl
    from engine.assets import load_model
    from engine.animation.sampling import compile_clip, sample
    from engine.animation.local_to_world import world_matrices
    from engine.animation.morph import morphed
    from engine.animation.palette import palette
    from engine.animation.influences import gpu_influences
    from helpers import skin_once
    from engine.graphics.gpu_mesh import GpuMesh
    from engine.graphics.morph_gpu import MorphTexture, bind_morphs
    from engine.graphics.shaders import SHADER_DIR, source
    from engine.graphics.skinned import _Palette

    model = load_model(sys.argv[1])
    prim = model.primitives[int(sys.argv[2])]
    weights = np.array([float(x) for x in sys.argv[3].split(",")])
    sk = model.skeleton
    T, R, S = sample(compile_clip(model.clips[0]), sk, 0.5)
    world = world_matrices(sk, T, R, S)

    name = "skinned" if prim.skin is not None else "lit"
    prog = feedback_program(source(SHADER_DIR / f"{name}.vert", "vertex", ("MORPH",))[0])

    class Uniforms:  # what bind_morphs sets, through plain GL calls
        def __setitem__(self, key, value):
            loc = gl.glGetUniformLocation(prog, key.encode())
            if isinstance(value, list):
                kind, fn = (gl.GLint, gl.glUniform1iv) if isinstance(value[0], int) else (gl.GLfloat, gl.glUniform1fv)
                fn(loc, len(value), (kind * len(value))(*value))
            elif isinstance(value, float):
                gl.glUniform1f(loc, value)
            else:
                gl.glUniform1i(loc, value)
        def matrix(self, key, m):
            loc = gl.glGetUniformLocation(prog, key.encode())
            n = m.shape[0]
            fn = gl.glUniformMatrix4fv if n == 4 else gl.glUniformMatrix3fv
            fn(loc, 1, gl.GL_FALSE, (gl.GLfloat * (n * n))(*m.T.reshape(-1)))

    u = Uniforms()
    model_m = np.eye(4) if prim.skin is not None else world[prim.node]
    u.matrix("u_model", model_m)
    u.matrix("u_view_proj", np.eye(4))
    u.matrix("u_normal_matrix", np.eye(3))
    attrs = {"position": prim.positions, "normal": prim.normals}
    tex = MorphTexture(prim.morph_positions, prim.morph_normals)   # (uploading binds it on the active unit)
    if prim.skin is not None:
        pal = palette(world, model.skins[prim.skin])
        p = _Palette(); p.upload(pal); p.bind(1); u["u_palette"] = 1
        attrs.update(gpu_influences(prim.joints, prim.weights))
    bind_morphs(u, tex, weights)
    n = len(prim.positions)
    mesh = GpuMesh(attrs, None, gl.GL_POINTS)
    gpu = capture(mesh, n)
    def cpu_pose(bind):
        if prim.skin is not None:
            return skin_once(pal, bind, prim.joints, prim.weights)
        return bind @ model_m[:3, :3].T + model_m[:3, 3]
    cpu = cpu_pose(morphed(prim, {prim.node: weights})[0])
    moved = float(np.abs(cpu - cpu_pose(prim.positions)).max())
    print(float(np.abs(gpu - cpu).max()), float(np.ptp(cpu, axis=0).max()), moved, n)
""")


def run(model: str, prim: int, weights: str) -> tuple[float, float, float, int]:
    """GPU minus CPU (largest coordinate difference), the posed mesh's size, how far the
    morph moved a vertex there, and the vertex count."""
    proc = subprocess.run([sys.executable, "-c", SCRIPT, model, str(prim), weights], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    err, size, moved, n = proc.stdout.split()
    return float(err), float(size), float(moved), int(n)


def test_gpu_morph_on_a_skinned_mesh():
    err, size, moved, n = run(str(ROOT / "tests" / "data" / "morph_sample.gltf"), 0, "0.5,0.25")
    assert n == 3 and moved > 0.3   # (0.5, 0, 0.25) turned 45 degrees about z
    assert err < 1e-5 * size


def test_gpu_morph_on_the_robots_rigid_face():
    model = str(ROOT / "assets" / "RobotExpressive.glb")
    err, size, moved, n = run(model, 5, "0.5,1,0")   # Head_4 (node 8), Angry 0.5 + Surprised 1
    assert n == 564 and moved > 0.05 * size
    assert err < 1e-5 * size


def test_scene_morphs_field_changes_the_face(tmp_path):
    from PIL import Image

    shots = {}
    for w in ("1", "0"):
        out = tmp_path / f"robot{w}.png"
        proc = engine("run", "games/robot.yaml", "--headless", "--seconds", "0.3",
                      "--set", f"entities.robot.character.morphs.Surprised={w}", "--screenshot", str(out))
        assert proc.returncode == 0, proc.stderr
        shots[w] = np.asarray(Image.open(out)).astype(int)
    changed = np.abs(shots["1"] - shots["0"]).sum(axis=2) > 30
    ys = np.flatnonzero(changed.any(axis=1))
    assert changed.sum() > 2000                 # the eyebrows and eyes move
    assert ys.min() < 0.4 * changed.shape[0]    # up at the head (its shadow moves too)


def test_scene_unknown_morph_target_is_one_line():
    proc = engine("run", "games/robot.yaml", "--headless", "--seconds", "0.1",
                  "--set", "entities.robot.character.morphs.Happy=1")
    assert_one_line_error(proc, "morphs", "no morph target 'Happy'", "Surprised")
