"""`engine ...`: the command line (a contract, see DESIGN.md). Bad input exits 2 with one
`error: FILE:LINE: what is wrong` line; an internal failure exits 1."""

from __future__ import annotations

import argparse
import sys

from engine.errors import EngineError, PluginError


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2, as for any other bad input
        print(f"error: arguments: {message} (see 'engine {self.prog.split()[-1]} --help')",
              file=sys.stderr)
        sys.exit(2)


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WxH, like 1280x720, got {text!r}") from None
    if w < 16 or h < 16:
        raise argparse.ArgumentTypeError("size must be at least 16x16")
    return w, h


def _positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if v < 0:
        raise argparse.ArgumentTypeError("must be 0 or more")
    return v


def _positive_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not v > 0 or v != v or v == float("inf"):
        raise argparse.ArgumentTypeError("must be a finite number above 0")
    return v


def _run_options(r: argparse.ArgumentParser) -> None:
    """The options `run` and `view` share."""
    mode = r.add_mutually_exclusive_group()
    mode.add_argument("--headless", action="store_true", help="render offscreen through EGL")
    mode.add_argument("--no-render", action="store_true", help="simulate only, no OpenGL")
    length = r.add_mutually_exclusive_group()
    length.add_argument("--frames", type=_positive_int, help="fixed steps to run")
    length.add_argument("--seconds", type=_positive_float, help="simulated seconds to run")
    r.add_argument("--dt", type=_positive_float, help="fixed step in seconds (default 1/60)")
    r.add_argument("--replay", metavar="FILE", help="play recorded input")
    r.add_argument("--record", metavar="FILE", help="record input to a replay file")
    r.add_argument("--dump-state", metavar="FILE", help="write the state of every frame (JSONL)")
    r.add_argument("--screenshot", metavar="FILE", help="save the last frame as PNG")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scene value by dotted path (YAML value)")
    r.add_argument("--size", type=_size, metavar="WxH", help="window size in pixels")


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="engine", description="Character animation and physics engine.")
    p.add_argument("--log-level", default="warning",
                   choices=["debug", "info", "warning", "error"], help="logging detail")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    r = sub.add_parser("run", help="run a scene (window, --headless or --no-render)")
    r.add_argument("scene", help="scene file (YAML)")
    _run_options(r)

    v = sub.add_parser("validate", help="check a scene; exit 0 or print the error, exit 2")
    v.add_argument("scene")
    v.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")

    pl = sub.add_parser("plugins", help="list the installed plugins and the hooks each implements; "
                                        "with SCENE, also that scene's frame schedule")
    pl.add_argument("scene", nargs="?", help="a scene: print the stages of its fixed step, in order")
    pl.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")

    vw = sub.add_parser("view", help="look at a glTF or .x model with the hw1 controls")
    vw.add_argument("model", help=".gltf, .glb or .x file")
    vw.add_argument("--clip", help="clip name or index to play (default: the first)")
    _run_options(vw)

    i = sub.add_parser("inspect", help="a model's joint tree, clips and meshes")
    i.add_argument("model", help=".gltf, .glb or .x file")

    po = sub.add_parser("pose", help="world joint matrices and skinned positions at clip times")
    po.add_argument("model", help=".gltf, .glb or .x file")
    po.add_argument("--clip", help="clip name or index (default: the rest pose)")
    po.add_argument("--times", default="0", help="clip-local times, comma separated (default 0)")
    po.add_argument("--loop", action="store_true", help="wrap times into the clip instead of clamping")
    po.add_argument("--json", metavar="OUT", help="write JSON here (default: standard output)")

    pl = sub.add_parser("plot", help="run a scene without rendering and plot its curves and metrics")
    pl.add_argument("scene", help="scene file (YAML)")
    pl.add_argument("out", help="PNG file to write")
    pl.add_argument("--seconds", type=_positive_float, help="simulated seconds (default: the scene's own)")
    pl.add_argument("--dt", type=_positive_float, help="fixed step in seconds")
    pl.add_argument("--replay", metavar="FILE", help="play recorded input")
    pl.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")

    c = sub.add_parser("convert", help="convert a model (.x, .gltf, .glb) to glTF binary (.glb)")
    c.add_argument("input", help=".x, .gltf or .glb file")
    c.add_argument("output", help=".glb file to write")
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from engine.system import setup_logging

    setup_logging(args.log_level)
    try:
        return _dispatch(args)
    except EngineError as exc:
        if exc.file is None:
            exc.file = (getattr(args, "scene", None) or getattr(args, "model", None)
                        or getattr(args, "input", None) or "engine")
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except PluginError as exc:
        print(f"error: {exc}", file=sys.stderr)
        if args.log_level == "debug":
            import traceback

            traceback.print_exception(exc.original)
        else:
            print("(run with --log-level debug for the traceback)", file=sys.stderr)
        return 1
    except BrokenPipeError:  # `engine pose ... | head`: the reader left, nothing is wrong
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


def _dispatch(args) -> int:
    if args.command in ("run", "view"):
        from engine.app import App
        from engine.runner import RunOptions, run

        if args.command == "run":
            app = App.load(args.scene, args.set, dt=args.dt)
        else:
            from engine import scene as scene_mod
            from engine.assets import load_model
            from engine.commands.view import view_lines, view_scene

            load_model(args.model)  # a bad model fails here, with its own message
            data, lines = view_scene(args.model, args.clip), view_lines(args.model)
            for item in args.set:
                scene_mod.apply_override(data, lines, item)
            app = App.from_data(args.model, data, lines, dt=args.dt)
        run(app, RunOptions(headless=args.headless, no_render=args.no_render,
                            frames=args.frames, seconds=args.seconds, replay=args.replay,
                            record=args.record, dump_state=args.dump_state,
                            screenshot=args.screenshot, size=args.size))
        return 0
    if args.command == "plot":
        from engine.app import App, ReplayFeed
        from engine.commands.plot import plot_scene
        from engine.input import check_replay, load_replay

        app = App.load(args.scene, args.set, dt=args.dt)
        feed = None
        if args.replay:
            replay = load_replay(args.replay)
            check_replay(replay, args.replay, args.scene, app.dt)
            feed = ReplayFeed(replay, int(app.settings.window[0]), int(app.settings.window[1]))
        frames = plot_scene(app, args.out, args.seconds, feed)
        print(f"wrote {args.out} ({frames} steps)")
        return 0
    if args.command == "convert":
        from engine.assets import load_model
        from engine.assets.gltf_write import to_glb
        from engine.output import write_atomic

        if not args.output.lower().endswith(".glb"):
            raise EngineError("convert writes glTF binary: give an output ending in .glb", args.output)
        model = load_model(args.input)
        write_atomic(args.output, to_glb(model, generator=f"engine convert {args.input}"))
        print(f"wrote {args.output}: {len(model.skeleton)} nodes, {len(model.primitives)} meshes, "
              f"{len(model.clips)} clips")
        return 0
    if args.command == "validate":
        from engine import plugins as pm
        from engine.app import App

        app = App.load(args.scene, args.set)
        builtin = {name.rsplit(".", 1)[-1] for name in pm.BUILTINS}
        names = [n for n in app.plugins.names() if n not in builtin]
        print(f"ok: {args.scene}: {len(app.scene.entities)} entities, "
              f"plugins: {', '.join(names) or 'none'}")
        return 0
    if args.command == "plugins":
        schedule = None
        if args.scene:
            from engine.app import App

            schedule = App.load(args.scene, args.set).schedule.describe()
        code = _plugins()
        if schedule is not None:
            print(f"schedule of {args.scene} (each fixed step, in this order):")
            print("\n".join("  " + line for line in schedule))
        return code
    if args.command == "inspect":
        from engine.assets import load_model
        from engine.commands.inspect import inspect_text

        print(inspect_text(load_model(args.model)))
        return 0
    if args.command == "pose":
        from engine.assets import load_model
        from engine.commands import pose

        times = pose.parse_times(args.times)
        report = pose.pose_report(load_model(args.model), args.clip, times, loop=args.loop)
        pose.write(report, args.json)
        return 0
    raise AssertionError(args.command)


def _plugins() -> int:
    from engine import plugins as pm

    plugins = pm.Plugins()
    for name in pm.BUILTINS:
        plugins.register(pm.load_module(name), name)
    for name, ep in sorted(pm.installed().items()):
        try:
            plugins.register(ep.load(), name)
        except Exception as exc:  # a broken plugin is listed, not fatal
            print(f"{name}: cannot load ({type(exc).__name__}: {exc})")
    for name, hooks in pm.describe(plugins):
        kind = "builtin" if name in pm.BUILTINS else "entry point"
        print(f"{name} ({kind}): {', '.join(hooks) or 'no hooks'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
