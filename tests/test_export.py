"""`engine export`: the run as one .glb that the Khronos validator passes with no error and
no warning, and that three.js r187 plays equal to the run's own `--dump-state` (node world
matrices against the dumped positions, rotations and joints, to 1e-4)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from gltf_oracles import gltf_json, play, validate
from helpers import ROOT, assert_one_line_error, engine, skin_once

from engine.math.quat import to_matrix


def export_and_dump(tmp_path, scene: str, *args: str):
    glb, dump = tmp_path / "run.glb", tmp_path / "run.jsonl"
    proc = engine("export", scene, "--out", str(glb), *args, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith(f"wrote {glb}")
    proc = engine("run", scene, "--no-render", "--dump-state", str(dump), *args, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return glb, [json.loads(line) for line in dump.read_text().splitlines()]


def played_errors(glb, lines) -> dict[str, float]:
    """The largest difference between three.js's node world matrices and the dump, for
    entity nodes (position, rotation matrix) and character nodes (the 16 numbers)."""
    doc, got = gltf_json(glb), play(glb)
    assert got["clip"] == "run" and len(got["frames"]) == len(lines) + 1  # frame 0 and every dumped one
    worst = {"entity": 0.0, "joint": 0.0}
    seen = {"entity": 0, "joint": 0}
    for line in lines:
        frame = got["frames"][line["frame"]]
        assert frame["t"] == pytest.approx(line["t"], abs=1e-6)
        for i, node in enumerate(doc["nodes"]):
            ex = node["extras"]
            item = line["entities"].get(ex["entity"])
            if item is None or "mesh" in ex or ("joint" in ex and "joints" not in item):
                continue
            m = np.array(frame["m"][str(i)]).reshape(4, 4).T
            if "joint" in ex:
                kind, err = "joint", np.abs(m - np.array(item["joints"][ex["joint"]]).reshape(4, 4).T).max()
            else:
                rot = m[:3, :3] / np.linalg.norm(m[:3, :3], axis=0)
                kind = "entity"
                err = max(np.abs(m[:3, 3] - item["position"]).max(),
                          np.abs(rot - to_matrix(np.array(item["rotation"]))).max())
            worst[kind] = max(worst[kind], float(err))
            seen[kind] += 1
    return worst, seen


def test_a_physics_run_plays_in_three_as_dumped(tmp_path):
    glb, lines = export_and_dump(tmp_path, "games/hw4.yaml", "--seconds", "1", "--set", "physics.substeps=2")
    assert validate(glb)[str(glb)] == {"errors": 0, "warnings": 0, "codes": {}}
    worst, seen = played_errors(glb, lines)
    assert seen["entity"] >= 60 * 20   # every link of the chain, every frame
    assert worst["entity"] < 1e-4
    bob = [line["entities"]["bob"]["position"] for line in lines]
    assert np.linalg.norm(np.subtract(bob[0], bob[-1])) > 0.1  # it did move


def test_a_character_and_ragdoll_run_plays_in_three_as_dumped(tmp_path):
    """The guy walks, is hit and falls limp: his 26 model nodes, the ball and his 15
    capsules (entities named guy.BoneNN, as the joints they follow) against the dump."""
    glb, lines = export_and_dump(tmp_path, "games/ragdoll.yaml", "--seconds", "1.2")
    assert validate(glb)[str(glb)] == {"errors": 0, "warnings": 0, "codes": {}}
    worst, seen = played_errors(glb, lines)
    assert seen["joint"] == 72 * 26 and seen["entity"] >= 72 * 17
    assert worst["joint"] < 1e-4 and worst["entity"] < 1e-4


def test_a_replayed_ik_run_and_its_file_layout(tmp_path):
    """hw3's drag replay: IK-edited joints play as dumped; the file holds a node per
    entity, ENTITY.JOINT nodes, root skinned meshes and one clip keyed at n * dt."""
    replay = str(ROOT / "tests/replays/hw3_drag.yaml")
    glb, lines = export_and_dump(tmp_path, "games/hw3.yaml", "--replay", replay)
    doc = gltf_json(glb)
    names = [n["name"] for n in doc["nodes"]]
    assert {"guy", "target", "camera", "guy.Bone09", "guy.Dummy01"} <= set(names)
    guy = names.index("guy")
    assert names[doc["nodes"][guy]["children"][0]] == "guy.Dummy01"
    skinned = [n for n in doc["nodes"] if "skin" in n]
    assert skinned and all(doc["nodes"].index(n) in doc["scenes"][0]["nodes"] for n in skinned)
    assert not any(k in n for n in skinned for k in ("translation", "rotation", "scale"))
    cam = doc["nodes"][names.index("camera")]
    assert doc["cameras"][cam["camera"]]["perspective"]["aspectRatio"] == pytest.approx(1280 / 720)
    (clip,) = doc["animations"]
    times = doc["accessors"][clip["samplers"][0]["input"]]
    assert times["count"] == len(lines) + 1 and times["max"] == [pytest.approx(len(lines) / 60)]
    worst, seen = played_errors(glb, lines)
    assert seen["joint"] == len(lines) * 26 and worst["joint"] < 1e-4 and worst["entity"] < 1e-4
    assert validate(glb)[str(glb)]["warnings"] == 0


def test_rigid_meshes_on_bones_and_four_skins(tmp_path, conformance):
    """RobotExpressive (4 skins sharing 43 joints, 15 meshes parented to bones), turned
    and tinted, plays as dumped."""
    scene = tmp_path / "robot.yaml"
    scene.write_text(f"name: robot\nentities:\n  - name: robot\n    transform: {{position: [1, 0, 0.5], "
                     f"rotation: [0, 0.3826834, 0, 0.9238795]}}\n    character: {{model: "
                     f"{conformance / 'gltf/RobotExpressive.glb'}, clip: Dance, tint: [1.0, 0.8, 0.8]}}\n")
    glb, lines = export_and_dump(tmp_path, str(scene), "--frames", "30")
    assert validate(glb)[str(glb)] == {"errors": 0, "warnings": 0, "codes": {}}
    doc = gltf_json(glb)
    assert len(doc["skins"]) == 4 and sum("skin" not in n and "mesh" in n for n in doc["nodes"]) == 15
    worst, seen = played_errors(glb, lines)
    assert worst["joint"] < 1e-4 and seen["joint"] > 30 * 40


def test_committed_models_pass_the_validator():
    """Every .glb the engine writes and ships (its generator, in content/, names itself
    in asset.generator): no error, no warning. (twist_arm.glb had
    1,260 ACCESSOR_JOINTS_USED_ZERO_WEIGHT warnings before the writer named joint 0 for
    its unused influences.) The eight-influence test file is malformed on purpose
    (weights that sum to 36) and the validator says so: the check bites."""
    files = [f for f in sorted((ROOT / "assets").glob("*.glb"))   # those the engine wrote (not a
             if gltf_json(f)["asset"].get("generator", "").startswith(("content.", "engine"))]  # sample's own)
    assert {f.name for f in files} >= {"lowpoly_guy.glb", "twist_arm.glb"}
    eight = ROOT / "tests/data/eight_influences.glb"
    report = validate(*files, eight)
    for f in files:
        assert report[str(f)] == {"errors": 0, "warnings": 0, "codes": {}}, f
    assert report[str(eight)]["codes"].get("ACCESSOR_WEIGHTS_NON_NORMALIZED", 0) > 0


def test_export_is_deterministic_and_without_length_runs_the_scenes_own(tmp_path):
    a, b = tmp_path / "a.glb", tmp_path / "b.glb"
    for out in (a, b):
        proc = engine("export", "games/hw2.yaml", "--out", str(out), "--seconds", "0.5", "--dt", "0.02")
        assert proc.returncode == 0, proc.stderr
    assert a.read_bytes() == b.read_bytes()
    doc = gltf_json(a)
    times = doc["accessors"][doc["animations"][0]["samplers"][0]["input"]]
    assert times["count"] == 26 and times["min"] == [0.0] and times["max"] == [pytest.approx(0.5)]
    proc = engine("export", "games/empty.yaml", "--out", str(a))
    assert proc.returncode == 0, proc.stderr
    times = gltf_json(a)["accessors"][gltf_json(a)["animations"][0]["samplers"][0]["input"]]
    assert times["count"] == 601   # 10 s, the default length where a scene suggests none


@pytest.mark.parametrize("args, needles", [
    (["games/empty.yaml", "--out", "run.gltf"], ["ending in .glb"]),
    (["games/nope.yaml", "--out", "x.glb"], ["nope.yaml"]),
    (["games/empty.yaml", "--out", "x.glb", "--set", "settings.dt=-1"], ["dt"]),
    (["games/empty.yaml", "--out", "x.glb", "--frames", "-3"], ["--frames"]),
    (["games/empty.yaml", "--out", "x.glb", "--replay", "tests/replays/nope.yaml"], ["nope.yaml"]),
    (["games/empty.yaml"], ["--out"]),
])
def test_bad_input_is_one_line(tmp_path, args, needles):
    args = [str(tmp_path / a) if a.endswith(("x.glb", "run.gltf")) else a for a in args]
    assert_one_line_error(engine("export", *args), *needles)
    assert not (tmp_path / "x.glb").exists()


def test_an_unwritable_out_is_one_line(tmp_path):
    (tmp_path / "file").write_text("")
    assert_one_line_error(engine("export", "games/empty.yaml", "--frames", "2", "--out",
                                 str(tmp_path / "file" / "run.glb")), "run.glb")


def test_morph_weights_play_as_the_engine_samples_them(tmp_path):
    """games/robot.yaml (RobotExpressive, Surprised set by hand): the weights channel of
    every morphed mesh node plays, in three.js, the weights the engine's pool drew."""
    from engine.assets.model import Primitive

    scene = ROOT / "games/robot.yaml"
    if "morph_positions" not in Primitive.__dataclass_fields__ or not scene.exists():
        pytest.skip("no morph targets in this build (the loader reads none, or games/robot.yaml is absent)")
    import engine as engine_pkg
    from engine.animation.character import Character
    from engine.run.record import morph_weights

    glb = tmp_path / "robot.glb"
    proc = engine("export", str(scene), "--out", str(glb), "--frames", "20")
    assert proc.returncode == 0, proc.stderr
    assert validate(glb)[str(glb)] == {"errors": 0, "warnings": 0, "codes": {}}
    doc, got = gltf_json(glb), play(glb)
    morphed = {i: n["extras"]["primitive"] for i, n in enumerate(doc["nodes"]) if "mesh" in n
               and "targets" in doc["meshes"][n["mesh"]]["primitives"][0]}
    assert morphed and all(doc["meshes"][doc["nodes"][i]["mesh"]]["extras"]["targetNames"] for i in morphed)
    with engine_pkg.open(str(scene)) as sim:
        (_, ch), = sim.app.world.query(Character)
        for frame in got["frames"][:21]:
            for i, prim in morphed.items():
                want = morph_weights(ch, prim)
                assert np.allclose(frame["w"][str(i)], want, atol=1e-6), (frame["t"], prim)
            sim.step()
        assert any(np.max(w) == 1.0 for w in got["frames"][-1]["w"].values())   # Surprised is on


SPAWN = '''
import numpy as np

from engine.components import Material, Shape, Transform
from engine.plugins import hookimpl


@hookimpl
def fixed_update(app, dt):
    if app.frame == 4:   # stepping from frame 4 to 5: a ball appears, the box goes
        app.world.create("late", Transform(position=np.array([0.0, 1.0, 0.0])), Shape(kind="sphere", radius=0.2),
                         Material(color=np.array([0.2, 0.4, 0.9]), opacity=0.5))
        app.world.destroy(app.world.find("box"))
    for _, tr in app.world.query(Transform):
        tr.position = tr.position + [0.0, 0.0, 0.1]
'''


def test_entities_that_come_and_go_are_hidden_while_absent(tmp_path):
    (tmp_path / "spawn.py").write_text(SPAWN)
    (tmp_path / "s.yaml").write_text("name: s\nplugins: [spawn.py]\nentities:\n  - name: box\n"
                                     "    transform: {position: [1, 0, 0], scale: [2, 1, 1]}\n    shape: {kind: box}\n")
    glb, lines = export_and_dump(tmp_path, str(tmp_path / "s.yaml"), "--frames", "8")
    assert validate(glb)[str(glb)] == {"errors": 0, "warnings": 0, "codes": {}}
    doc, got = gltf_json(glb), play(glb)
    names = [n["name"] for n in doc["nodes"]]
    box, late = names.index("box"), names.index("late")
    prim = doc["meshes"][doc["nodes"][late]["mesh"]]["primitives"][0]
    assert doc["materials"][prim["material"]]["alphaMode"] == "BLEND"   # opacity 0.5
    assert doc["nodes"][late]["scale"] == [0.0, 0.0, 0.0]   # absent in frame 0
    for n, frame in enumerate(got["frames"]):
        m = {i: np.array(frame["m"][str(i)]).reshape(4, 4).T for i in (box, late)}
        box_scale, late_scale = (np.linalg.norm(m[i][:3, :3], axis=0) for i in (box, late))
        assert np.allclose(box_scale, [2, 1, 1] if n <= 4 else 0, atol=1e-6), n
        assert np.allclose(late_scale, 1 if n >= 5 else 0, atol=1e-6), n
        item = lines[n - 1]["entities"] if n else {}
        for name, i in (("box", box), ("late", late)):
            if name in item:
                assert np.allclose(m[i][:3, 3], item[name]["position"], atol=1e-6)
    present = [("box" in x["entities"], "late" in x["entities"]) for x in lines]
    assert present == [(True, False)] * 4 + [(False, True)] * 4


def engine_vertices(ch, tr) -> dict[int, np.ndarray]:
    """The engine's own world positions of each primitive of a character now: CPU
    skinning with its palettes (a rigid one: its node's world matrix)."""

    model = tr.matrix()
    out = {}
    for i, p in enumerate(ch.asset.primitives):
        if p.skin is not None:
            local = skin_once(ch.palettes[p.skin], p.positions, p.joints, p.weights)
            out[i] = local @ model[:3, :3].T + model[:3, 3]
        else:
            m = model @ ch.world[p.node]
            out[i] = p.positions @ m[:3, :3].T + m[:3, 3]
    return out


@pytest.mark.parametrize("scene, frames, at", [("games/ragdoll.yaml", 70, (0, 30, 70)),
                                               ("games/hw3.yaml", 40, (10, 40))])
def test_skinned_vertices_in_three_are_the_engines(tmp_path, scene, frames, at):
    """The skins bind to the right joints with the right inverse binds: three.js's skinned
    world vertices against the engine's CPU skinning, frame by frame (ragdoll: walking,
    then limp after the hit at about frame 32)."""
    import engine as engine_pkg
    from engine.animation.character import Character
    from engine.components import Transform

    glb = tmp_path / "run.glb"
    assert engine("export", scene, "--out", str(glb), "--frames", str(frames)).returncode == 0
    doc, got = gltf_json(glb), play(glb, vertices=at)
    nodes = {n["extras"]["primitive"]: i for i, n in enumerate(doc["nodes"]) if "primitive" in n["extras"]}
    worst = 0.0
    with engine_pkg.open(str(ROOT / scene)) as sim:
        for k in range(frames + 1):
            if k in at:
                (entity, ch), = sim.app.world.query(Character)
                want = engine_vertices(ch, sim.app.world.get(entity, Transform))
                for prim, pos in want.items():
                    three = np.array(got["frames"][k]["p"][str(nodes[prim])]).reshape(-1, 3)
                    worst = max(worst, float(np.abs(three - pos).max()))
            sim.step()
    print(f"{scene}: skinned vertices, largest difference {worst:.2e} m")
    assert 0 < worst < 1e-4


def test_converted_models_pass_the_validator(tmp_path, conformance):
    """`engine convert` of every public sample (glTF, .x, BVH): no error, no warning. The
    writer merges a joint named twice in one vertex (anim_test.x names two missing frames,
    both bound to the mesh's) and gives joints with no common root one (glTF requires it)."""
    sources = sorted(p for d in ("gltf", "x", "bvh") for p in (conformance / d).glob("*.*")
                     if p.suffix.lower() in (".glb", ".gltf", ".x", ".bvh"))
    outs = []
    for src in sources:
        out = tmp_path / f"{src.name}.glb"
        proc = engine("convert", str(src), str(out))
        assert proc.returncode == 0, proc.stderr
        outs.append(out)
    assert any(o.name == "anim_test.x.glb" for o in outs)
    for out, report in validate(*outs).items():
        assert report == {"errors": 0, "warnings": 0, "codes": {}}, out
