"""Model files: the DirectX .x reader (handedness, skins, clips), `engine convert`, and
bad files, each a one-line error; a fuzzer finds only the engine's own error type."""

from __future__ import annotations

import json
import struct

import numpy as np
import pytest
from fuzz_mutations import glb_parts, make_glb  # noqa: F401 (test_dqs imports them from here)
from helpers import ROOT, assert_one_line_error, engine

from engine.assets import load_model
from engine.commands.pose import pose_report

GUY = ROOT / "assets" / "lowpoly_guy.glb"

# A tiny skinned .x: a two-bone strip, matrix keys (the seed's exporter) and rotation keys.
SMALL_X = """xof 0303txt 0032
AnimTicksPerSecond { 10; }
Material Red { 1.0;0.0;0.0;1.0;; 10.0; 0.0;0.0;0.0;; 0.0;0.0;0.0;; }
Frame Root {
 FrameTransformMatrix { 1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1;; }
 Frame Bone {
  FrameTransformMatrix { 1,0,0,0, 0,1,0,0, 0,0,1,0, 0,1,0,1;; }
 }
 Mesh Strip {
  6;
  -0.1;0.0;0.0;, 0.1;0.0;0.0;, -0.1;1.0;0.0;, 0.1;1.0;0.0;, -0.1;2.0;0.5;, 0.1;2.0;0.5;;
  4;
  3;0,2,1;, 3;1,2,3;, 3;2,4,3;, 3;3,4,5;;
  MeshMaterialList { 1; 1; 0;; { Red } }
  SkinWeights { "Root"; 4; 0,1,2,3; 1.0,1.0,0.5,0.5; 1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1;; }
  SkinWeights { "Bone"; 4; 2,3,4,5; 0.5,0.5,1.0,1.0; 1,0,0,0, 0,1,0,0, 0,0,1,0, 0,-1,0,1;; }
 }
}
AnimationSet Bend {
 Animation { { Bone }
  AnimationKey { 0; 2; 0;4;1.0,0.0,0.0,0.0;;, 10;4;0.7071068,0.7071068,0.0,0.0;;; }
 }
 Animation { { Root }
  AnimationKey { 4; 2; 0;16;1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1;;, 10;16;1,0,0,0,0,1,0,0,0,0,1,0,2,0,3,1;;; }
 }
}
"""


def write(tmp_path, name, data):
    p = tmp_path / name
    p.write_bytes(data if isinstance(data, bytes) else data.encode())
    return p


def test_small_x_converts_handedness(tmp_path):
    model = load_model(write(tmp_path, "s.x", SMALL_X))
    prim = model.primitives[0]
    assert prim.color == (1.0, 0.0, 0.0, 1.0)
    # positions mirrored in z
    assert np.allclose(sorted(prim.positions[:, 2]), sorted([0, 0, 0, 0, -0.5, -0.5]))
    tri = prim.indices.reshape(-1, 3)
    p = prim.positions
    face = np.cross(p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]])
    # the file's faces wind clockwise seen from -z (D3D's front); mirrored, they face +z... and
    # the generated normals agree with the reversed winding everywhere
    assert np.all(np.einsum("ij,ij->i", face, prim.normals[tri[:, 0]]) > 0)
    clip = model.clip("Bend")
    assert clip.duration == pytest.approx(1.0)  # 10 ticks at 10 per second
    rep = pose_report(model, "Bend", [0.0, 1.0])
    top0 = np.array(rep["frames"][0]["meshes"][0]["positions"])
    top1 = np.array(rep["frames"][1]["meshes"][0]["positions"])
    # at t = 1 the root is moved by (2, 0, 3) in the file's frame = (2, 0, -3) here
    root = np.array(rep["frames"][1]["joints"]["Root"]).reshape(4, 4).T
    assert np.allclose(root[:3, 3], [2, 0, -3])
    # the bone turned 90 degrees about x (file), so the tip moved; the base stayed on the root
    assert np.allclose(top1[0] - top0[0], [2, 0, -3])
    assert not np.allclose(top1[4] - top0[4], [2, 0, -3])


def textured_x(texture_name: str) -> str:
    """SMALL_X with texture coordinates and a texture on its material."""
    uvs = "MeshTextureCoords { 6; 0;1;, 1;1;, 0;0.5;, 1;0.5;, 0;0;, 1;0;; }"
    material_end = "0.0;0.0;0.0;; 0.0;0.0;0.0;; }"
    texture = f'0.0;0.0;0.0;; 0.0;0.0;0.0;; TextureFilename {{ "{texture_name}"; }} }}'
    return SMALL_X.replace(material_end, texture).replace("  MeshMaterialList", f"  {uvs}\n  MeshMaterialList")


def test_x_texture_is_read_beside_the_model(tmp_path):
    """TextureFilename, written as an absolute Windows path (as exporters do), is found by its
    last component beside the .x file; the image reaches the primitive top row first."""
    from PIL import Image

    img = Image.new("RGBA", (2, 2), (0, 0, 255, 255))
    img.putpixel((0, 0), (255, 0, 0, 255))
    img.save(tmp_path / "skin.png")
    prim = load_model(write(tmp_path, "t.x", textured_x("C:\\\\art\\\\skin.png"))).primitives[0]
    assert prim.color == (1.0, 0.0, 0.0, 1.0)
    assert prim.uvs is not None and prim.texture is not None and prim.texture.shape == (2, 2, 4)
    assert tuple(prim.texture[0, 0]) == (255, 0, 0, 255) and tuple(prim.texture[1, 1]) == (0, 0, 255, 255)


def test_x_missing_texture_is_a_warning_and_draws_untextured(tmp_path, caplog):
    (tmp_path / "broken.png").write_bytes(b"not an image")
    with caplog.at_level("WARNING"):
        missing = load_model(write(tmp_path, "m.x", textured_x("nowhere.tga"))).primitives[0]
        broken = load_model(write(tmp_path, "b.x", textured_x("broken.png"))).primitives[0]
    assert missing.texture is None and broken.texture is None and missing.color == (1.0, 0.0, 0.0, 1.0)
    text = caplog.text
    assert "'nowhere.tga' not found beside the model; drawn untextured" in text
    assert "'broken.png'" in text and "cannot decode image" in text


def test_x_rotation_key_matches_matrix_key(tmp_path):
    """A rotation key and the matrix key of the same rotation give the same pose. Keys are
    stored conjugated (tests/test_x_rotation_keys.py): the key of D3DXMatrixRotationY(60
    degrees) is the conjugate of D3DXQuaternionRotationAxis(+y, 60 degrees)."""
    rot = SMALL_X.replace("AnimationKey { 0; 2; 0;4;1.0,0.0,0.0,0.0;;, 10;4;0.7071068,0.7071068,0.0,0.0;;; }",
                          "AnimationKey { 0; 2; 0;4;1.0,0.0,0.0,0.0;;, 10;4;0.8660254,0.0,-0.5,0.0;;; }")
    c, s = np.cos(np.pi / 3), np.sin(np.pi / 3)
    # row-vector D3D matrix of a 60-degree turn about +y (D3DXMatrixRotationY)
    m = [c, 0, -s, 0, 0, 1, 0, 0, s, 0, c, 0, 0, 1, 0, 1]
    mat = SMALL_X.replace("AnimationKey { 0; 2; 0;4;1.0,0.0,0.0,0.0;;, 10;4;0.7071068,0.7071068,0.0,0.0;;; }",
                          "AnimationKey { 4; 2; 0;16;1,0,0,0,0,1,0,0,0,0,1,0,0,1,0,1;;, 10;16;"
                          + ",".join(f"{x:.9f}" for x in m) + ";;; }")
    a = pose_report(load_model(write(tmp_path, "a.x", rot)), "Bend", [1.0])
    b = pose_report(load_model(write(tmp_path, "b.x", mat)), "Bend", [1.0])
    pa = np.array(a["frames"][0]["meshes"][0]["positions"])
    pb = np.array(b["frames"][0]["meshes"][0]["positions"])
    assert np.abs(pa - pb).max() < 1e-6


def test_conformance_x_files_load(conformance):
    x = conformance / "x"
    bcn = load_model(x / "BCN_Epileptic.X")
    assert len(bcn.primitives) == 3 and len(bcn.skeleton) == 57 and bcn.clips[0].name == "Epileptisch"
    wuson = load_model(x / "Testwuson.X")
    assert [c.name for c in wuson.clips] == ["Wuson_Run", "Wuson_Walk", "Wuson_Bind"]
    cube = load_model(x / "test_cube_text.x")
    assert np.abs(cube.primitives[0].positions).max() == pytest.approx(1.0, abs=1e-5)
    anim = load_model(x / "anim_test.x")
    assert anim.clips[0].extras["ticks_per_second"] == 24.0


@pytest.mark.parametrize("name", ["Testwuson.X", "BCN_Epileptic.X"])
def test_convert_x_to_glb_keeps_the_pose(conformance, tmp_path, name):
    src = conformance / "x" / name
    out = tmp_path / "out.glb"
    proc = engine("convert", str(src), str(out))
    assert proc.returncode == 0, proc.stderr
    a, b = load_model(src), load_model(out)
    times = [0.0, 0.3, 0.77]
    ra, rb = pose_report(a, "0", times), pose_report(b, "0", times)
    for fa, fb in zip(ra["frames"], rb["frames"], strict=True):
        for ma, mb in zip(fa["meshes"], fb["meshes"], strict=True):
            pa, pb = np.array(ma["positions"]), np.array(mb["positions"])
            assert np.abs(pa - pb).max() <= 1e-5 * np.ptp(pa, axis=0).max()


def test_convert_round_trips_the_guy(tmp_path):
    out = tmp_path / "guy.glb"
    assert engine("convert", str(GUY), str(out)).returncode == 0
    a, b = load_model(GUY), load_model(out)
    ra, rb = pose_report(a, "walk", [0.4]), pose_report(b, "walk", [0.4])
    assert ra["frames"][0]["joints"] == rb["frames"][0]["joints"]


def mutated_guy(tmp_path, mutate) -> str:
    doc, blob = glb_parts(GUY.read_bytes())
    blob = mutate(doc, blob) or blob
    return str(write(tmp_path, "m.glb", make_glb(doc, blob)))


def _short_buffer(doc, blob):
    return blob[:100]


def _accessor_range(doc, blob):
    doc["accessors"][3]["count"] = 10**6


def _bad_joint(doc, blob):
    skin_joints = len(doc["skins"][0]["joints"])
    acc = doc["accessors"][doc["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"]]
    view = doc["bufferViews"][acc["bufferView"]]
    b = bytearray(blob)
    struct.pack_into("<H", b, view["byteOffset"], skin_joints + 5)
    return bytes(b)


def _zero_weights(doc, blob):
    acc = doc["accessors"][doc["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"]]
    view = doc["bufferViews"][acc["bufferView"]]
    b = bytearray(blob)
    struct.pack_into("<4f", b, view["byteOffset"], 0, 0, 0, 0)
    return bytes(b)


def _nan_keys(doc, blob):
    out = doc["animations"][0]["samplers"][0]["output"]
    view = doc["bufferViews"][doc["accessors"][out]["bufferView"]]
    b = bytearray(blob)
    struct.pack_into("<f", b, view["byteOffset"], float("nan"))
    return bytes(b)


@pytest.mark.parametrize("mutate, needles", [
    (_short_buffer, ["buffer 0: has 100 bytes"]),
    (_accessor_range, ["accessor 3: reads past the end of bufferView"]),
    (_bad_joint, ["joint index is beyond the skin's 22 joints"]),
    (_zero_weights, ["weights of vertex 0 sum to zero"]),
    (_nan_keys, ["NaN or infinite"]),
])
def test_bad_glb_files(tmp_path, mutate, needles):
    path = mutated_guy(tmp_path, mutate)
    out = tmp_path / "p.json"
    proc = engine("pose", path, "--clip", "walk", "--json", str(out))
    assert_one_line_error(proc, "m.glb: ", *needles)
    assert not out.exists()


def test_bad_json_missing_buffer_unknown_clip_truncated_x(tmp_path):
    assert_one_line_error(engine("inspect", str(write(tmp_path, "a.gltf", '{"asset": {"version": "2.0"'))),
                          "a.gltf:1:", "malformed glTF JSON")
    doc = {"asset": {"version": "2.0"}, "buffers": [{"uri": "missing.bin", "byteLength": 12}],
           "bufferViews": [{"buffer": 0, "byteLength": 12}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": 1, "type": "VEC3"}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}], "nodes": [{"mesh": 0}]}
    assert_one_line_error(engine("inspect", str(write(tmp_path, "b.gltf", json.dumps(doc)))),
                          "b.gltf: ", "cannot read 'missing.bin'")
    assert_one_line_error(engine("pose", str(GUY), "--clip", "dance"), "no clip 'dance'", "0: idle, 1: walk")
    truncated = SMALL_X[: SMALL_X.index("SkinWeights { \"Bone\"") + 30]
    assert_one_line_error(engine("inspect", str(write(tmp_path, "t.x", truncated))), "t.x:", "truncated")
    assert_one_line_error(engine("inspect", str(write(tmp_path, "bin.x", b"xof 0303bin 0032\x00\x01"))),
                          "only the text .x format")
    assert_one_line_error(engine("inspect", str(tmp_path / "nope.glb")), "nope.glb: model not found")
    # found by the derandomized fuzzer: a tick count past what its tick rate can turn into seconds
    slow = SMALL_X.replace("AnimTicksPerSecond { 10; }", "AnimTicksPerSecond { 1e-300; }").replace(
        "10;4;0.7071068", "1e10;4;0.7071068")
    assert_one_line_error(engine("inspect", str(write(tmp_path, "slow.x", slow))), "slow.x:21:",
                          "key time 1e+10 ticks at 1e-300 ticks a second is no finite number of seconds")
    assert_one_line_error(engine("convert", str(GUY), str(tmp_path / "x.obj")), "ending in .glb")


def test_tga_bottom_to_top_decodes_top_row_first():
    """The seed's textures: 32-bit uncompressed TGA stored bottom to top."""
    from engine.assets.image import decode_image

    w, h = 2, 2
    header = struct.pack("<BBBHHBHHHHBB", 0, 0, 2, 0, 0, 0, 0, 0, w, h, 32, 8)  # origin bottom-left
    # BGRA rows, bottom row first: bottom = red, red; top = blue, blue
    bottom = bytes([0, 0, 255, 255]) * 2
    top = bytes([255, 0, 0, 255]) * 2
    img = decode_image(header + bottom + top, "t.tga")
    assert img.shape == (2, 2, 4)
    assert tuple(img[0, 0]) == (0, 0, 255, 255) and tuple(img[1, 0]) == (255, 0, 0, 255)


STRIP_X = ROOT / "tests" / "data" / "fuzz" / "skinned_strip.x"
IDENTITY = "FrameTransformMatrix { 1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1;; }"


def test_values_too_large_to_compose_are_one_line(tmp_path):
    """Found by tests/test_fuzz_loaders.py: finite values whose products overflow posed to
    infinities (and pose JSON's rounding turned 1e300 into one). Now a rest pose that
    overflows fails the load, a clip pose that does fails `engine pose` at its time, and
    large finite positions stay finite."""
    doc = json.loads((ROOT / "tests" / "data" / "fuzz" / "strip.gltf").read_text())
    doc["nodes"][1]["scale"] = doc["nodes"][2]["scale"] = [1e200, 1.0, 1.0]
    assert_one_line_error(engine("inspect", str(write(tmp_path, "s.gltf", json.dumps(doc)))),
                          "s.gltf: node 'Lower': its rest transform overflows (values too large to compose)")
    text = STRIP_X.read_text()
    big = "FrameTransformMatrix { 1e100,0,0,0, 0,1e100,0,0, 0,0,1e100,0, 0,0,0,1;; }"
    x = write(tmp_path, "k.x", text.replace(IDENTITY, big, 1).replace("24;3;1.0,1.5,1.0;;;", "24;3;1.0,1e250,1.0;;;"))
    at_rest = engine("pose", str(x), "--clip", "0", "--times", "0")
    assert at_rest.returncode == 0, at_rest.stderr  # 1e100 * 1 * 1: finite
    assert_one_line_error(engine("pose", str(x), "--clip", "0", "--times", "0,1"),
                          "k.x: clip 'Bend': node 'Lower' overflows in the pose at t=1")
    doc = json.loads((ROOT / "tests" / "data" / "fuzz" / "strip.gltf").read_text())
    doc["nodes"][1]["translation"] = [1e300, 0.0, 0.0]
    report = pose_report(load_model(write(tmp_path, "far.gltf", json.dumps(doc))), None, [0.0])
    xs = [p[0] for m in report["frames"][0]["meshes"] for p in m["positions"]]
    assert max(xs) == pytest.approx(1e300, rel=1e-12) and all(np.isfinite(xs))


def test_inspect_a_chain_deeper_than_pythons_recursion_limit(tmp_path):
    """Found while fuzzing: `engine inspect` walked the node tree recursively."""
    doc = json.loads((ROOT / "tests" / "data" / "fuzz" / "strip.gltf").read_text())
    first = len(doc["nodes"])
    doc["nodes"] += [{"name": f"n{i}", "children": [first + i + 1]} for i in range(4999)] + [{"name": "tip"}]
    doc["scenes"][0]["nodes"].append(first)
    proc = engine("inspect", str(write(tmp_path, "deep.gltf", json.dumps(doc))))
    assert proc.returncode == 0, proc.stderr[-300:]
    tree = proc.stdout.split("tree:\n")[1].split("\nclips:")[0].splitlines()
    assert len(tree) == 5 + 5000 and tree[-1] == "  " + "  " * 4999 + "tip"


def _nested_x(n: int) -> str:
    frame = "Frame F{} {{ FrameTransformMatrix {{ 1,0,0,0, 0,1,0,0, 0,0,1,0, 0,1,0,1;; }}\n"
    return "xof 0303txt 0032\n" + "".join(frame.format(i) for i in range(n)) + "}" * n + "\n"


def test_x_nesting_deeper_than_the_parser_reads_is_one_line(tmp_path):
    """Found while fuzzing: 3000 nested frames overflowed the parser's recursion. 250
    levels load (the chain's tip 250 m up); deeper than 256 is one error line."""
    model = load_model(write(tmp_path, "ok.x", _nested_x(250)))
    tip = pose_report(model, None, [0.0])  # no skin: no joints in pose JSON; the skeleton has them
    assert len(model.skeleton) == 250 and tip["frames"][0]["joints"] == {}
    from engine.animation.local_to_world import world_matrices

    sk = model.skeleton
    assert world_matrices(sk, sk.rest_t, sk.rest_r, sk.rest_s)[-1][1, 3] == pytest.approx(250.0)
    assert_one_line_error(engine("inspect", str(write(tmp_path, "deep.x", _nested_x(3000)))),
                          "deep.x:257: objects nest more than 256 levels deep")


def test_a_line_break_inside_an_error_stays_one_line(tmp_path):
    """Found by the long fuzz run: a .x header's format field holding a newline was echoed
    into the message, which then ran on to a second line."""
    assert_one_line_error(engine("inspect", str(write(tmp_path, "h.x", b"xof 0303t\nxt 0032\n"))),
                          "h.x:1: only the text .x format is supported (this file is 't\\nxt')")
    from engine.errors import EngineError

    assert str(EngineError("a\nb\rc", "f.yaml", 3)) == "f.yaml:3: a\\nb\\rc"
