"""How faithful a retargeted clip is: knee and elbow flexion against the source's
(correlation, mean difference in degrees), travel against the source's scaled by the
leg-length ratio, and, on the frames where the source's feet are planted, the target's
toe heights (above their rest height) and how fast his ankles slide along the floor."""

from __future__ import annotations

import numpy as np

from engine.animation.foot_contact import foot_joints
from engine.animation.retarget import Retargeted
from engine.animation.skeleton import Skeleton

GUY_ARMS = [("Bone07", "Bone08", "Bone09"), ("Bone11", "Bone12", "Bone13")]


def flexion(pos: np.ndarray, a: int, b: int, c: int) -> np.ndarray:
    """Degrees between the bone a->b and the bone b->c at every frame (0: straight)."""
    u, v = pos[b] - pos[a], pos[c] - pos[b]
    cos = np.sum(u * v, axis=-1) / (np.linalg.norm(u, axis=-1) * np.linalg.norm(v, axis=-1))
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def _compare(r: Retargeted, triples) -> dict:
    src, tgt = [], []
    for a, b, c in triples:
        tgt.append(flexion(r.target.positions, a, b, c))
        src.append(flexion(r.source.positions, r.mapped[a], r.mapped[b], r.mapped[c]))
    s, t = np.concatenate(src), np.concatenate(tgt)
    corr = float(np.corrcoef(s, t)[0, 1]) if s.std() > 0 and t.std() > 0 else float("nan")
    return {"correlation": corr, "mean_difference_deg": float(np.mean(t - s)),
            "mean_abs_difference_deg": float(np.mean(np.abs(t - s))), "source_range_deg": float(np.ptp(s))}


def measure(r: Retargeted, target: Skeleton, rest_t: np.ndarray) -> dict:
    """The figures above as a dict (`rest_t`: the target's rest world joint positions)."""
    out: dict = {"frames": len(r.source.times), "leg_ratio": r.ratio}
    out["knees"] = _compare(r, r.legs)
    arms = [tuple(target.names.index(n) for n in arm) for arm in GUY_ARMS
            if all(n in target.names and target.names.index(n) in r.mapped for n in arm)]
    if arms:
        out["elbows"] = _compare(r, arms)
    root = min(r.mapped)
    src_root, tgt_root = r.source.positions[r.mapped[root]], r.target.positions[root]
    ds = (src_root[-1] - src_root[0])[[0, 2]] * r.ratio
    dt = (tgt_root[-1] - tgt_root[0])[[0, 2]]
    out["travel"] = {"target_m": float(np.linalg.norm(dt)), "source_scaled_m": float(np.linalg.norm(ds)),
                     "difference_m": float(np.linalg.norm(dt - ds))}
    contacts = r.contacts
    toes = []
    for (_, _, a), flags in zip(r.legs, contacts, strict=True):
        foot = foot_joints(target, a)
        toe = foot[1] if len(foot) > 1 else a
        toes.append(r.target.positions[toe, flags, 1] - rest_t[toe, 1])
    h = np.concatenate(toes)
    times = r.target.times
    for key, pos, scale in (("planted_ankle_speed_mps", r.target.positions, 1.0),
                            ("source_planted_ankle_speed_mps", r.source.positions, r.ratio)):
        slides = []
        for (_, _, a), flags in zip(r.legs, contacts, strict=True):
            j = a if pos is r.target.positions else r.mapped[a]
            v = np.gradient(pos[j][:, [0, 2]] * scale, times, axis=0) if len(times) > 1 else np.zeros((1, 2))
            slides.append(np.linalg.norm(v, axis=-1)[flags])
        slide = np.concatenate(slides)
        out[key] = float(slide.mean()) if len(slide) else float("nan")
    out["toes_planted"] = {"frames": int(contacts.sum()), "min_m": float(h.min()) if len(h) else float("nan"),
                           "mean_m": float(h.mean()) if len(h) else float("nan"),
                           "max_m": float(h.max()) if len(h) else float("nan")}
    return out
