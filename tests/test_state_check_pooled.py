"""The non-finite check's pooled path (engine/run/state_check.py): a crowd's Transform fields
are rows of the crowd's arrays, summed as whole blocks; a NaN written in place into one
member's row, or a new array assigned to one member, still stops the run at its step
naming the member, the field and the frame (exit 1)."""

from __future__ import annotations

import math
import textwrap

import numpy as np
import pytest

from engine.components import Transform
from engine.errors import StateError
from engine.run.app import App
from tests.helpers import assert_one_line_error, engine

CROWD = "games/crowd.yaml"


def test_few_entities_are_read_one_by_one():
    app = App.load(CROWD, ["crowd.count=20"])   # under POOLED: no plan
    app.step()
    assert Transform not in app.state_check.plans
    app.world.get(app.world.by_name("guy0002"), Transform).scale[0] = math.nan
    with pytest.raises(StateError, match="guy0002': transform.scale holds a non-finite"):
        app.state_check(app)


def test_crowd_transforms_are_checked_as_blocks():
    app = App.load(CROWD, ["crowd.count=40"])
    app.step()
    plan = app.state_check.plans[Transform]
    st = app.resources.crowd
    blocks = [b for b in plan.blocks if isinstance(b, np.ndarray)]
    assert any(b is st.pos for b in blocks) and any(b is st.rot for b in blocks)
    assert len(plan.blocks) == 3 and plan.loose_at == []   # position, rotation, scale: no loose rows


@pytest.mark.parametrize("how", ["in place", "new array"])
@pytest.mark.parametrize("field, value", [("position", math.nan), ("rotation", math.inf), ("scale", -math.inf)])
def test_one_members_bad_value_is_named_at_its_frame(how, field, value):
    app = App.load(CROWD, ["crowd.count=40"])
    for _ in range(3):
        app.step()
    e = app.world.by_name("guy0017")
    tr = app.world.get(e, Transform)
    if how == "in place":
        getattr(tr, field)[1] = value
    else:
        bad = getattr(tr, field).copy()
        bad[0] = value
        setattr(tr, field, bad)
    with pytest.raises(StateError) as err:
        app.state_check(app)
    msg = str(err.value)
    assert "frame 3: entity 'guy0017':" in msg and f"transform.{field} holds a non-finite" in msg
    assert "'crowd'" in msg


@pytest.mark.parametrize("later", [1, 60])
def test_a_good_new_array_is_planned_again_and_later_edits_caught(later):
    """Right after a member gets a new array, the slow pass (no search within 50 passes of
    the last); later the blocks again, with the new array loose beside them."""
    app = App.load(CROWD, ["crowd.count=40"])
    app.step()
    tr = app.world.get(app.world.by_name("guy0003"), Transform)
    tr.position = np.array([1.0, 0.0, 2.0])   # not a row of the block any more
    for _ in range(later):
        app.step()                             # finite: no error
    plan = app.state_check.plans[Transform]
    assert (len(plan.loose_at), len(plan.blocks)) == ((0, 0) if later == 1 else (1, 3))
    tr.position[2] = math.nan                  # in place into the loose one
    with pytest.raises(StateError, match=f"frame {1 + later}: entity 'guy0003': transform.position holds a non"):
        app.state_check(app)


def test_a_list_in_a_pooled_class_is_named():
    app = App.load(CROWD, ["crowd.count=40"])
    app.step()
    assert app.state_check.plans[Transform].blocks
    app.world.get(app.world.by_name("guy0005"), Transform).rotation = [0.0, 0.0, 0.0, 1.0]
    with pytest.raises(StateError, match="guy0005': transform.rotation holds a list of 4"):
        app.state_check(app)


def test_nan_from_a_crowd_plugin_step_exits_1(tmp_path):
    (tmp_path / "spoil.py").write_text(textwrap.dedent("""\
        import math

        from engine.components import Transform
        from engine.plugins import hookimpl


        @hookimpl(trylast=True)  # after the crowd's own step, which would meet the NaN first
        def fixed_update(app, dt):
            if app.frame == 4:
                app.world.get(app.world.by_name("guy0009"), Transform).position[0] = math.nan
        """))
    scene = tmp_path / "s.yaml"
    src = (__import__("pathlib").Path(__file__).resolve().parents[1] / CROWD).read_text()
    scene.write_text(src.replace("plugins: [crowd]", "plugins: [crowd, spoil.py]")
                     .replace("count: 200", "count: 30"))
    assert_one_line_error(engine("run", str(scene), "--no-render", "--frames", "10", cwd=tmp_path),
                          "frame 5:", "entity 'guy0009'", "transform.position", "nan", code=1)
