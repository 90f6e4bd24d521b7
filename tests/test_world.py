"""Components take plain values (lists and tuples become the declared arrays, with a clear
error for the wrong length or type), and World.destroy / World.find."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from engine.components import Camera, Material, Transform
from engine.core.objects import Registry, World


def test_lists_and_tuples_become_float_arrays():
    tr = Transform(position=[1, 2, 3], rotation=(0, 0, 0, 2), scale=[2, 2, 2])
    assert isinstance(tr.position, np.ndarray) and tr.position.dtype == np.float64
    np.testing.assert_array_equal(tr.position, [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(tr.rotation, [0.0, 0.0, 0.0, 1.0])  # normalised after coercion
    tr.position += [1, 1, 1]  # an array: arithmetic works as for scene-built components
    np.testing.assert_array_equal(tr.position, [2.0, 3.0, 4.0])
    assert isinstance(Camera(target=(0, 1, 0)).target, np.ndarray)


def test_an_array_given_is_copied_only_when_it_must_be():
    p = np.array([1.0, 2.0, 3.0])
    assert Transform(position=p).position is p
    ints = np.array([1, 2, 3])
    got = Transform(position=ints).position
    assert got.dtype == np.float64 and got is not ints


@pytest.mark.parametrize("value, message", [
    ([1, 2], "position: expected 3 numbers, got a list of 2"),
    ("abc", "position: expected 3 numbers, got str 'abc'"),
    ([1, "x", 3], "position: expected 3 numbers, got a list of 3"),
    (np.zeros((3, 1)), "position: expected 3 numbers, got an array of shape (3, 1)"),
])
def test_wrong_length_or_type_is_a_clear_error(value, message):
    with pytest.raises(ValueError) as exc:
        Transform(position=value)
    assert str(exc.value) == message


def test_number_fields_reject_non_numbers():
    with pytest.raises(ValueError, match="opacity: expected a number, got str"):
        Material(opacity="half")


def test_registered_plugin_components_take_plain_values():
    @dataclass
    class Wind:
        direction: tuple[float, float, float] = (1.0, 0.0, 0.0)
        strength: float = 1.0

    Registry().component("wind", Wind)
    w = Wind(direction=[0, 0, 1])
    assert isinstance(w.direction, np.ndarray) and w.direction.tolist() == [0.0, 0.0, 1.0]
    assert isinstance(Wind().direction, np.ndarray)  # the default tuple too
    with pytest.raises(ValueError, match="direction: expected 3 numbers"):
        Wind(direction=[1, 2, 3, 4])


def test_destroy_removes_components_and_name():
    world = World()
    a = world.create("a", Transform(), Material())
    b = world.create("b", Transform())
    assert world.destroy(a) is True
    assert world.find("a") is None and world.name_of(a) is None
    assert not world.has(a, Transform) and world.components(a) == []
    assert [e for e, _ in world.query(Transform)] == [b]
    assert world.destroy(a) is False  # once only
    c = world.create("a", Transform())  # the name is free again; ids are never reused
    assert c not in (a, b) and world.find("a") == c
    with pytest.raises(KeyError):
        world.add(a, Material())


def test_destroy_during_a_query_takes_effect_at_once():
    world = World()
    ids = [world.create(f"e{i}", Transform(position=[i, 0, 0])) for i in range(6)]
    seen = []
    for entity, tr in world.query(Transform):
        seen.append(entity)
        if entity == ids[1]:
            world.destroy(ids[1])  # itself: the held component stays usable
            world.destroy(ids[4])  # a later one: never yielded
            assert tr.position[0] == 1.0
    assert seen == [ids[0], ids[1], ids[2], ids[3], ids[5]]
    assert [world.name_of(e) for e, _ in world.query(Transform)] == ["e0", "e2", "e3", "e5"]


def test_find_and_by_name():
    world = World()
    e = world.create("box", Transform())
    assert world.find("box") == e and world.by_name("box") == e
    assert world.find("nobody") is None
    with pytest.raises(KeyError):
        world.by_name("nobody")


def test_plugin_built_component_dumps(tmp_path):
    """Transform(position=[...]) built by plugin code dumps like a scene-built one."""
    import json

    from helpers import engine

    (tmp_path / "maker.py").write_text(
        "from engine.components import Transform\nfrom engine.plugins import hookimpl\n\n\n"
        "@hookimpl\ndef scene_loaded(app):\n    app.world.create('made', Transform(position=[1, 2, 3]))\n")
    (tmp_path / "s.yaml").write_text("plugins: [maker.py]\n")
    out = tmp_path / "d.jsonl"
    proc = engine("run", "s.yaml", "--no-render", "--frames", "2", "--dump-state", str(out), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(out.read_text().splitlines()[-1])["entities"]["made"]["position"] == [1.0, 2.0, 3.0]
