"""lighteditor render | validate | edit | bench.

Every failure the user can cause ends in one line on stderr and a non-zero exit, never a traceback,
and never a damaged output file.
"""

from __future__ import annotations

import argparse
import io
import re
import sys
from collections.abc import Sequence
from pathlib import Path

from lighteditor import cli_interop
from lighteditor.atomic import write_atomically
from lighteditor.errors import RenderError
from lighteditor.presets import PresetError, load_preset
from lighteditor.resources import default_preset

EXIT_USAGE = 2
EXIT_FAILURE = 1
MAX_SIZE = 16384


class UserError(Exception):
    """A problem to report in one line."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        raise UserError(f"{message} (see '{self.prog} --help')")


def parse_size(text: str) -> tuple[int, int]:
    match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
    if not match:
        raise argparse.ArgumentTypeError(f"size must look like 1920x1200, got {text!r}")
    width, height = int(match.group(1)), int(match.group(2))
    if not (1 <= width <= MAX_SIZE and 1 <= height <= MAX_SIZE):
        raise argparse.ArgumentTypeError(f"size must be 1..{MAX_SIZE} pixels each way, got {text!r}")
    return width, height


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def _finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if value != value or value in (float("inf"), float("-inf")):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def _method(text: str) -> str:
    from lighteditor.gpu.options import RenderOptions

    try:
        RenderOptions.parse(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None
    return text


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="lighteditor", description="Tune, save and render the lights of OGLDev tutorial 20.")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    render = commands.add_parser("render", help="render a preset to PNG without a display")
    render.add_argument("preset", type=Path, help="a preset JSON file")
    render.add_argument("-o", "--output", type=Path, required=True,
                        help="PNG to write; with --frames, frame i goes to OUT_iiii.png (or fills a %%04d in OUT)")
    render.add_argument("--size", type=parse_size, default=(1920, 1200), metavar="WxH",
                        help="output size in pixels (default 1920x1200, the tutorial's window)")
    render.add_argument("--time", type=_finite_float, default=0.0, metavar="SECONDS",
                        help="animation time of the (first) frame (default 0)")
    render.add_argument("--frames", type=_positive_int, default=None, metavar="N",
                        help="write an animation of N frames")
    render.add_argument("--fps", type=_finite_float, default=60.0, metavar="F",
                        help="frames per second of the animation (default 60)")
    render.add_argument("--method", type=_method, default="forward",
                        help="rendering method and settings, e.g. auto:max_error=1, forward, vertex:cells=32, "
                             "culled:budget=0.5")
    render.add_argument("-v", "--verbose", action="store_true",
                        help="with --method auto: say what it picked and why")

    validate = commands.add_parser("validate", help="check preset files and report the first problem of each")
    validate.add_argument("presets", type=Path, nargs="+", metavar="PRESET")

    edit = commands.add_parser("edit", help="open the editor (renders headlessly when there is no display)")
    edit.add_argument("preset", type=Path, nargs="?", default=None,
                      help="preset to open (default: the tutorial's)")
    edit.add_argument("--screenshot", type=Path, default=None, metavar="OUT.png",
                      help="draw --frames frames, save the whole window to OUT.png and exit")
    edit.add_argument("--frames", type=_positive_int, default=30, metavar="N",
                      help="frames to draw before --screenshot (default 30)")

    bench = commands.add_parser("bench", help="measure every method's speed and accuracy")
    bench.add_argument("--quick", action="store_true", help="a smaller run that finishes in about 2 minutes")
    bench.add_argument("--out", type=Path, default=Path("bench-results"), metavar="DIR",
                       help="where results.csv, results.md and speed_vs_accuracy.png go")
    bench.add_argument("--tutorial", action="store_true",
                       help="only time the tutorial preset at 1920x1200: GPU against the numpy reference")
    bench.add_argument("--editor", action="store_true",
                       help="frame times of the editor at a 1280x720 viewport (needs a display, e.g. xvfb-run)")
    bench.add_argument("--calibrate", action="store_true",
                       help="redo auto's calibration on this GL (cached per GL renderer in the config folder)")
    bench.add_argument("--smoke", action="store_true", help=argparse.SUPPRESS)  # a few-second run, for the tests

    cli_interop.add_parsers(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help(sys.stderr)
            return EXIT_USAGE
        return _COMMANDS[args.command](args)
    except UserError as error:
        _complain(str(error))
        return EXIT_USAGE
    except (PresetError, RenderError) as error:
        _complain(str(error))
        return EXIT_FAILURE
    except KeyboardInterrupt:
        _complain("interrupted")
        return 130


def _complain(message: str) -> None:
    print(f"lighteditor: {' '.join(message.split())}", file=sys.stderr)


def frame_paths(output: Path, count: int) -> list[Path]:
    if "%" in output.name:
        try:
            return [output.with_name(output.name % i) for i in range(count)]
        except (TypeError, ValueError):
            raise UserError(f"--output {output.name!r}: use one %d-style field such as %04d") from None
    digits = max(4, len(str(count - 1)))
    return [output.with_name(f"{output.stem}_{i:0{digits}d}{output.suffix}") for i in range(count)]


def encode_png(pixels: object) -> bytes:
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(pixels).save(buffer, format="PNG")  # type: ignore[arg-type]
    return buffer.getvalue()


def _write_png(path: Path, pixels: object) -> None:
    try:
        write_atomically(path, encode_png(pixels))
    except OSError as error:
        raise UserError(f"cannot write {str(path)!r}: {error.strerror or error}") from None


def cmd_render(args: argparse.Namespace) -> int:
    from lighteditor.gpu.headless import headless
    from lighteditor.gpu.options import RenderOptions

    scene = load_preset(args.preset)
    if args.output.suffix.lower() != ".png":
        raise UserError(f"--output must be a .png file, got {str(args.output)!r}")
    if args.fps <= 0:
        raise UserError(f"--fps must be > 0, got {args.fps}")
    if not args.output.parent.is_dir():
        raise UserError(f"cannot write {str(args.output)!r}: folder {str(args.output.parent)!r} does not exist")
    options = RenderOptions.parse(args.method)
    with headless() as renderer:
        if args.frames is None:
            _write_png(args.output, renderer.render(scene, args.size, args.time, options))
            _explain(renderer, options, args.verbose)
            return 0
        from tqdm import tqdm

        paths = frame_paths(args.output, args.frames)
        for i, path in enumerate(tqdm(paths, desc="rendering", unit="frame", file=sys.stderr)):
            _write_png(path, renderer.render(scene, args.size, args.time + i / args.fps, options))
        _explain(renderer, options, args.verbose)
    return 0


def _explain(renderer, options, verbose: bool) -> None:  # noqa: ANN001 - a Renderer and RenderOptions
    """With -v and --method auto: what auto picked and why, on stderr."""
    if verbose and options.method == "auto":
        choice = renderer.method("auto").last_choice
        if choice is not None:
            print(choice.explain(), file=sys.stderr)


def cmd_validate(args: argparse.Namespace) -> int:
    failures = 0
    for path in args.presets:
        try:
            load_preset(path)
            print(f"{path}: ok")
        except PresetError as error:
            failures += 1
            message = str(error)
            print(message if message.startswith(str(path)) else f"{path}: {message}", file=sys.stderr)
    return EXIT_FAILURE if failures else 0


def cmd_edit(args: argparse.Namespace) -> int:
    from lighteditor.editor.launch import launch

    return launch(args.preset or default_preset(), args.screenshot, args.frames)


def cmd_bench(args: argparse.Namespace) -> int:
    from lighteditor.bench.methods import BenchDependencyError
    from lighteditor.bench.run import run_bench

    if args.editor:
        from lighteditor.editor.launch import has_display

        if not has_display():
            raise UserError("bench --editor opens the editor's window and needs a display: try xvfb-run -a")
    try:
        return run_bench(quick=args.quick, out=args.out, tutorial_only=args.tutorial, smoke=args.smoke,
                         calibrate=args.calibrate,
                         editor=args.editor)
    except BenchDependencyError as error:
        _complain(str(error))
        return EXIT_FAILURE
    except OSError as error:
        raise UserError(f"cannot write to {str(args.out)!r}: {error.strerror or error}") from None


_COMMANDS = {"render": cmd_render, "validate": cmd_validate, "edit": cmd_edit, "bench": cmd_bench,
             "export": cli_interop.cmd_export, "import": cli_interop.cmd_import}

if __name__ == "__main__":
    sys.exit(main())
