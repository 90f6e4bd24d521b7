"""`engine inspect MODEL`: the joint tree, clips with durations and channel counts, and
meshes with vertex, triangle and influence counts (the largest per vertex, over every
JOINTS_n / WEIGHTS_n set)."""

from __future__ import annotations

import numpy as np

from engine.animation.influences import GPU_INFLUENCES
from engine.assets.model import Model


def inspect_text(model: Model) -> str:
    sk = model.skeleton
    joints = {int(j) for skin in model.skins for j in skin.joints}
    children: dict[int, list[int]] = {}
    for i, p in enumerate(sk.parents):
        children.setdefault(int(p), []).append(i)
    lines = [f"model: {model.path}", f"nodes: {len(sk)} ({len(joints)} joints in "
             f"{len(model.skins)} skin{'s' if len(model.skins) != 1 else ''})", "tree:"]

    stack = [(root, 0) for root in reversed(children.get(-1, []))]
    while stack:  # depth first with a stack, not recursion: a chain of 5000 nodes is a tree too
        i, depth = stack.pop()
        tag = " [joint]" if i in joints else ""
        label = sk.keys[i]
        if sk.names[i] and sk.names[i] != label:
            label += f" ({sk.names[i]})"
        lines.append(f"  {'  ' * depth}{label}{tag}")
        stack.extend((c, depth + 1) for c in reversed(children.get(i, [])))
    lines.append(f"clips: {len(model.clips)}")
    for i, c in enumerate(model.clips):
        paths = {}
        for ch in c.channels:
            paths[ch.path] = paths.get(ch.path, 0) + 1
        detail = ", ".join(f"{n} {p}" for p, n in sorted(paths.items()))
        extras = f", extras {c.extras}" if c.extras else ""
        lines.append(f"  {i}: {c.name}: {c.duration:.4f} s, {len(c.channels)} channels ({detail}){extras}")
    lines.append(f"meshes: {len(model.primitives)}")
    for p in model.primitives:
        tris = len(p.indices) // 3
        if p.weights is not None:
            influences = np.count_nonzero(p.weights > 0, axis=1)
            gpu = f" (the GPU draws the {GPU_INFLUENCES} heaviest)" if influences.max() > GPU_INFLUENCES else ""
            infl = (f", skin {p.skin}, influences per vertex max {influences.max()}{gpu} "
                    f"mean {influences.mean():.2f}")
        else:
            infl = f", static on {sk.keys[p.node]}"
        tex = f", texture {p.texture.shape[1]}x{p.texture.shape[0]}" if p.texture is not None else ""
        lines.append(f"  {p.name}: {len(p.positions)} vertices, {tris} triangles{infl}{tex}")
    return "\n".join(lines)
