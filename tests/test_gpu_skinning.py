"""The vertex shaders and the CPU skinning agree: shaders/skinned.vert (linear blend) and
shaders/skinned_dqs.vert (dual quaternions), each built for 4 or 8 influences as the
renderer picks, run on the GL (llvmpipe here) with transform feedback capturing their
world positions, compared with engine.animation.dqs on the same palette and influences."""

from __future__ import annotations

import subprocess
import sys
import textwrap

from helpers import ROOT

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
    from engine.animation.palette import palette
    from engine.animation import dqs
    from engine.animation.influences import gpu_influences
    from helpers import skin_once
    from engine.graphics.gpu_mesh import GpuMesh
    from engine.graphics.shaders import SHADER_DIR
    from engine.graphics.skinned import _Palette

    model = load_model(sys.argv[1])
    sk = model.skeleton
    T, R, S = sample(compile_clip(model.clips[0]), sk, float(sys.argv[2]))
    pal = palette(world_matrices(sk, T, R, S), model.skins[0])
    prim = next(p for p in model.primitives if p.skin is not None)
    attrs = gpu_influences(prim.joints, prim.weights)
    eight = "joints1" in attrs
    joints = np.concatenate([attrs[k] for k in ("joints", "joints1") if k in attrs], axis=1)
    weights = np.concatenate([attrs[k] for k in ("weights", "weights1") if k in attrs], axis=1)
    results = []

    def source(method):
        text = (SHADER_DIR / ("skinned_dqs.vert" if method == "dqs" else "skinned.vert")).read_text()
        head, _, rest = text.partition("\\n")
        return head + "\\n" + ("#define EIGHT_INFLUENCES\\n" if eight else "") + rest

    for method in ("linear", "dqs"):
        prog = feedback_program(source(method))
        def loc(n): return gl.glGetUniformLocation(prog, n.encode())
        eye = (gl.GLfloat * 16)(*np.eye(4).reshape(-1))
        gl.glUniformMatrix4fv(loc("u_model"), 1, gl.GL_FALSE, eye)
        gl.glUniformMatrix4fv(loc("u_view_proj"), 1, gl.GL_FALSE, eye)
        gl.glUniformMatrix3fv(loc("u_normal_matrix"), 1, gl.GL_FALSE, (gl.GLfloat * 9)(*np.eye(3).reshape(-1)))
        p = _Palette()
        if method == "dqs":
            p.upload_texels(dqs.dual_palette(pal).texels())
        else:
            p.upload(pal)
        p.bind(1)
        gl.glUniform1i(loc("u_palette"), 1)
        n = len(prim.positions)
        mesh = GpuMesh({"position": prim.positions, "normal": prim.normals, **attrs}, None, gl.GL_POINTS)
        gpu = capture(mesh, n)
        cpu = skin_once(pal, prim.positions, joints, weights, method)
        results.append(float(np.abs(gpu - cpu).max()))
    print(results[0], results[1], float(np.ptp(cpu, axis=0).max()), n, int(eight))
""")


def run(model: str, t: float) -> tuple[float, float, float, int, bool]:
    """GPU minus CPU (largest coordinate difference) for linear blend and dual
    quaternions, the model's size, its vertex count and whether 8 influences were used."""
    proc = subprocess.run([sys.executable, "-c", SCRIPT, model, str(t)], cwd=ROOT, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    lin, dq, size, n, eight = proc.stdout.split()
    return float(lin), float(dq), float(size), int(n), eight == "1"


def test_gpu_skinning_matches_cpu_for_the_guy():
    lin, dq, size, n, eight = run(str(ROOT / "assets" / "lowpoly_guy.glb"), 0.37)
    assert n > 100 and not eight
    assert lin < 1e-5 * size and dq < 1e-5 * size


def test_gpu_skinning_matches_cpu_for_the_twisting_arm():
    lin, dq, size, n, _ = run(str(ROOT / "assets" / "twist_arm.glb"), 1.5)  # 153 degrees of twist
    assert n == 1830
    assert lin < 1e-5 * size and dq < 1e-5 * size


def test_gpu_skinning_matches_cpu_with_eight_influences():
    lin, dq, size, n, eight = run(str(ROOT / "tests" / "data" / "eight_influences.glb"), 0.7)
    assert n == 6 and eight
    assert lin < 1e-5 * size and dq < 1e-5 * size


def test_gpu_skinning_matches_cpu_on_cesium_man(conformance):
    lin, dq, size, n, _ = run(str(conformance / "gltf" / "CesiumMan.glb"), 1.3)
    assert n == 3273
    assert lin < 1e-5 * size and dq < 1e-5 * size
