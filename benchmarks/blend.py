"""The blending benchmark (`python -m benchmarks.run blend`, issue 25): a pool of 1,000
guys (float32, as the crowd) posed each step by one clip, against the same pool blending
walk and idle by per-member weights (the locomotion case), and walk + idle with a wave
layer on an arm and an additive wave (every mode at once), per member: the sampling stage
alone and the whole pose (with local-to-world). Medians, side by side in one process;
the first blend in a fresh process with a cold and a warm numba cache."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

from benchmarks.registry import bench
from benchmarks.timing import median_time, python_json

ROOT = Path(__file__).resolve().parents[1]
COUNT = 1000

SETUP = """
import numpy as np
from engine.assets import character_models as ch_mod
from engine.animation.character import Character
from engine.animation.pool import Pool
from engine.animation.pool_blend import BlendSlot, PoolBlend
GUY = 'assets/lowpoly_guy.glb'

def make_pool(count):
    members = []
    for i in range(count):
        ch = Character(model=GUY, clip='walk', precision='float32')
        ch_mod.attach(ch, GUY, pose=False)
        members.append((i, ch))
    pool = Pool(GUY, members)
    pool.playback.time[:] = np.linspace(0.0, 1.0, count)
    return pool

def slots(pool, every_mode):
    idle, walk, wave = (pool.characters[0].clip_index(n) for n in ('idle', 'walk', 'wave'))
    w = np.linspace(0.0, 1.0, pool.count)
    out = [BlendSlot(walk, w), BlendSlot(idle, 1.0 - w)]
    if every_mode:
        arm = pool.skeleton.index('Bone06')
        out += [BlendSlot(wave, np.full(pool.count, 0.7), 'override', [arm]),
                BlendSlot(wave, np.full(pool.count, 0.5), 'additive')]
    return out
"""


def _costs() -> dict[str, float]:
    namespace: dict = {}
    exec(SETUP, namespace)  # noqa: S102  (the same set-up the cold/warm runs use)
    from engine.animation.pool_blend import PoolBlend

    pool = namespace["make_pool"](COUNT)
    out = {}
    for label, blend in (("one clip", None), ("walk + idle", namespace["slots"](pool, False)),
                         ("every mode", namespace["slots"](pool, True))):
        pool.blend = None if blend is None else PoolBlend(pool, blend)
        pool.sample()
        pool.finish()
        out[label] = median_time(pool.sample, 21) / COUNT

        def whole() -> None:
            pool.sample()
            pool.finish()
            pool.world  # noqa: B018  (built when read)

        out[label + ", whole pose"] = median_time(whole, 21) / COUNT
    return out


FIRST = SETUP + """
import json, time
pool = make_pool(50)
pool.blend = PoolBlend(pool, slots(pool, True))
t0 = time.perf_counter()
pool.sample()
print(json.dumps({'seconds': time.perf_counter() - t0}))
"""


def first_blend(cache: str | None) -> float:
    env = dict(os.environ)
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = cache
    return python_json(FIRST, env)["seconds"]


def rows() -> list[tuple[str, float, str, str]]:
    c = _costs()
    one, two, every = c["one clip"], c["walk + idle"], c["every mode"]
    whole1, whole2 = c["one clip, whole pose"], c["walk + idle, whole pose"]
    with tempfile.TemporaryDirectory() as cold:
        cold_s = first_blend(cold)
    warm_s = first_blend(None)
    return [
        ("pool of 1,000: one clip, sampling per member", one * 1e6, "us", "(baseline)"),
        ("  walk + idle blended, per member", two * 1e6, "us", f"<= 2x: {two / one:.2f}x"),
        ("  walk + idle + override layer + additive", every * 1e6, "us", f"{every / one:.2f}x"),
        ("  whole pose (+ local-to-world): one clip", whole1 * 1e6, "us", "(baseline)"),
        ("  whole pose: walk + idle blended", whole2 * 1e6, "us", f"<= 2x: {whole2 / whole1:.2f}x"),
        ("  first blend, cold numba cache", cold_s * 1e3, "ms", "(compiles the kernels)"),
        ("  first blend, warm cache", warm_s * 1e3, "ms", ""),
    ]


if __name__ == "__main__":
    print(json.dumps(rows()))


@bench
def blend():
    """issue 25: blending in pools against one clip per member at 1,000."""
    return rows()
