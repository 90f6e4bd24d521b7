"""`engine retarget SOURCE.bvh --to TARGET.glb [--map MAP.yaml] [--out OUT.glb] [--name CLIP]
[--feet free|lock]`: the source's clip retargeted onto the target's skeleton, written as
the target with that clip added (replacing a clip of the same name), with the fidelity
figures printed."""

from __future__ import annotations

import argparse
from pathlib import Path

from engine.errors import EngineError


def add_arguments(r: argparse.ArgumentParser) -> None:
    """The `retarget` subcommand's arguments (engine/cli.py's COMMANDS holds its help line)."""
    r.add_argument("source", help="motion to retarget (.bvh; or any model: its first clip)")
    r.add_argument("--to", required=True, metavar="TARGET", help="model to receive the clip (.glb, .gltf, .x)")
    r.add_argument("--map", metavar="MAP.yaml", help="joint map, source name: target name (default: a built-in "
                   "CMU map chosen from the names found)")
    r.add_argument("--out", metavar="OUT.glb", help="file to write (default: TARGET itself when it is .glb)")
    r.add_argument("--name", metavar="CLIP", help="the new clip's name (default: the source file's stem)")
    r.add_argument("--feet", choices=["free", "lock"], default="free",
                   help="lock: hold the feet while the source's are planted (two-bone leg IK)")


def run(args: argparse.Namespace) -> int:
    from engine.animation.retarget import rest_world
    from engine.animation.retarget_measure import measure
    from engine.assets.gltf_write import to_glb
    from engine.assets.retarget_files import retarget_files
    from engine.core.output import write_atomic

    out = args.out
    if out is None:
        to = Path(args.to)
        out = str(to if to.suffix.lower() == ".glb" else to.with_suffix(".glb"))
    if not out.lower().endswith(".glb"):
        raise EngineError("retarget writes glTF binary: give an --out ending in .glb", out)
    model, result = retarget_files(args.source, args.to, args.map, args.name, args.feet)
    write_atomic(out, to_glb(model, generator=f"engine retarget {Path(args.source).name}"))
    m = measure(result, model.skeleton, rest_world(model.skeleton)[0])
    clip = result.clip
    print(f"wrote {out}: clip '{clip.name}' ({m['frames']} frames, {clip.duration:.2f} s) from "
          f"{Path(args.source).name} with joint map {clip.extras['joint_map']}, leg ratio {result.ratio:.5g}")
    for part in ("knees", "elbows"):
        if part in m:
            f = m[part]
            print(f"  {part}: flexion correlation {f['correlation']:.4f}, mean difference "
                  f"{f['mean_difference_deg']:+.2f} deg (source range {f['source_range_deg']:.0f} deg)")
    t = m["travel"]
    print(f"  travel: {t['target_m']:.3f} m, the source's scaled by leg length {t['source_scaled_m']:.3f} m")
    toes = m["toes_planted"]
    if toes["frames"]:
        print(f"  toes while the source's feet are planted ({toes['frames']} foot-frames): height "
              f"{_cm(toes['min_m'])} to {_cm(toes['max_m'])} cm, mean {_cm(toes['mean_m'])} cm; "
              f"ankles slide at {m['planted_ankle_speed_mps'] * 100:.1f} cm/s (the source's, scaled: "
              f"{m['source_planted_ankle_speed_mps'] * 100:.1f} cm/s)")
    return 0


def _cm(metres: float) -> str:
    """Centimetres to two places, with round-off below the floor (-6e-16 m) shown as 0.00."""
    value = round(metres * 100, 2)
    return f"{value + 0.0:.2f}"  # + 0.0 turns -0.0 into 0.0
