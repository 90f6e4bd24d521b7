"""Typed resources (engine/core/resources.py): one value per type, found by its type or by
its name as an attribute; a missing one is a KeyError (or AttributeError) that says what
is there; plain string keys still work; the engine's own resources are typed."""

from __future__ import annotations

from dataclasses import dataclass, field

import pytest
from helpers import ROOT

from engine.core.resources import Resources, resource_name


@dataclass
class WobbleLog:
    lines: list[str] = field(default_factory=list)


class Weather:
    resource_name = "sky"


def test_insert_and_look_up_by_type_name_and_attribute():
    res = Resources()
    log = res.insert(WobbleLog())
    assert res[WobbleLog] is log and res.get(WobbleLog) is log and res.wobble_log is log
    assert res["wobble_log"] is log and WobbleLog in res and "wobble_log" in res
    sky = res.insert(Weather())
    assert res.sky is sky and resource_name(Weather) == "sky"
    again = res.insert(WobbleLog())   # one value per type: the new one replaces it
    assert res[WobbleLog] is again is not log
    assert res.remove(WobbleLog) is again and WobbleLog not in res and res.get(WobbleLog) is None
    assert res.values() == [sky]


def test_missing_resources_say_what_is_there():
    res = Resources()
    res.insert(Weather())
    with pytest.raises(KeyError, match=r"no resource of type WobbleLog \(there are: Weather\)"):
        res[WobbleLog]
    with pytest.raises(AttributeError, match=r"no resource named 'wobble_log' \(there are: sky\)"):
        _ = res.wobble_log
    assert res.remove(WobbleLog, None) is None
    with pytest.raises(TypeError, match="insert"):
        res[WobbleLog] = WobbleLog()


def test_string_keys_still_work():
    res = Resources()
    res["physics"] = state = object()
    assert res["physics"] is state and res.get("physics") is state and "physics" in res
    assert res.setdefault("follow", {}) == {} and res.pop("follow") == {}
    assert res.values() == [state]


def test_the_engines_resources_are_typed():
    from engine.animation.pool import Pools
    from engine.builtins.picking import PickState
    from engine.run.app import App

    app = App.load(str(ROOT / "games/hw4.yaml"))
    assert isinstance(app.resources[PickState], PickState) and app.resources.picking is app.resources[PickState]
    app = App.load(str(ROOT / "games/crowd.yaml"), ["crowd.count=3"])
    from plugins.crowd import CrowdState

    pools = app.resources[Pools]
    assert isinstance(pools, Pools) and app.resources.pools is pools and pools[0].count == 3
    assert len(app.resources[CrowdState].entities) == 3 and app.resources.crowd is app.resources[CrowdState]


def test_a_pools_resources_are_typed_too():
    """A pool keeps per-pool values as the app does, one per type: found by type and by
    name, and each released (then forgotten) with the pool."""
    from engine.animation.pool import Pools
    from engine.run.app import App

    @dataclass
    class FootCache:
        released: list = field(default_factory=list)

        def release(self) -> None:
            self.released.append(True)

    app = App.load(str(ROOT / "games/crowd.yaml"), ["crowd.count=2"])
    app.step()
    pool = app.resources[Pools][0]
    assert isinstance(pool.resources, Resources)
    cache = pool.resources.insert(FootCache())
    assert pool.resources[FootCache] is cache and pool.resources.foot_cache is cache
    assert pool.resources.get(FootCache) is cache and FootCache in pool.resources
    pool.release()
    assert cache.released == [True] and FootCache not in pool.resources and not pool.resources.values()
