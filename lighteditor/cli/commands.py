"""lighteditor render | validate | edit | generate | bench.

Every failure the user can cause ends in one line on stderr and a non-zero exit, never a traceback,
and never a damaged output file.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from lighteditor.cli import interop_commands
from lighteditor.output.batch import CLUSTERS
from lighteditor.output.formats import FORMAT_NAMES, video_format
from lighteditor.scene.presets import PresetError, load_preset
from lighteditor.util import interrupts
from lighteditor.util.errors import RenderError, complain
from lighteditor.util.resources import default_preset

if TYPE_CHECKING:
    from lighteditor.output.jobs import RenderSettings

EXIT_USAGE = 2
EXIT_FAILURE = 1
MAX_SIZE = 16384  # a side: GL_MAX_RENDERBUFFER_SIZE on llvmpipe and most GPUs
SCREENSHOT_FRAMES = 30  # edit --screenshot: frames drawn before the window is saved
MAX_FRAMES = 1_000_000  # about 4.6 hours at 60 fps: more is a typo (--duration 1e9), not a clip
MIN_VIDEO_FPS, MAX_VIDEO_FPS = 0.01, 1000.0  # a frame every 100 s (a GIF holds at most 655 s) to a millisecond
MAX_PIXELS = 8192 * 8192  # about 1 GB while rendering (target, read-back, PNG encoding): a poster, not a bomb


class UserError(Exception):
    """A problem to report in one line."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        raise UserError(f"{message} (see '{self.prog} --help')")


def _scene_names(text: str) -> list[str]:
    names = [name.strip() for name in text.split(",") if name.strip()]
    if not names:  # an empty list would mean every scene: the whole 15-minute bench, surely not what was meant
        raise argparse.ArgumentTypeError("give one or more bench scenes, comma-separated (e.g. random-2,tutorial20)")
    return names


def parse_size(text: str) -> tuple[int, int]:
    match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
    if not match:
        raise argparse.ArgumentTypeError(f"size must look like 1920x1200, got {text!r}")
    width, height = int(match.group(1)), int(match.group(2))
    if not (1 <= width <= MAX_SIZE and 1 <= height <= MAX_SIZE):
        raise argparse.ArgumentTypeError(f"size must be 1..{MAX_SIZE} pixels each way, got {text!r}")
    if width * height > MAX_PIXELS:
        raise argparse.ArgumentTypeError(f"size {width}x{height} is {width * height:,} pixels; "
                                         f"at most {MAX_PIXELS:,} (8192x8192)")
    return width, height


def _whole_number(text: str, least: int) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < least:
        raise argparse.ArgumentTypeError(f"must be at least {least}, got {value}")
    return value


def _positive_int(text: str) -> int:
    return _whole_number(text, 1)


def _seed(text: str) -> int:
    return _whole_number(text, 0)  # numpy's SeedSequence takes none below 0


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
    from lighteditor.gpu.options import DEFAULT_METHOD

    parser = _Parser(prog="lighteditor", description="Tune, save and render the lights of OGLDev tutorial 20.")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    render = commands.add_parser("render", help="render presets to PNG, video or animated images without a display")
    render.add_argument("presets", type=Path, nargs="+", metavar="PRESET",
                        help="preset JSON files, folders of them, or globs ('presets/*.json')")
    render.add_argument("-o", "--output", type=Path, default=None,
                        help="file to write (.png, .mp4, .webm, .gif, .webp); with --frames and .png, frame i goes "
                             "to OUT_iiii.png (or fills a %%04d in OUT)")
    render.add_argument("--out-dir", type=Path, default=None, metavar="DIR",
                        help="write each preset's output into DIR, named after the preset")
    render.add_argument("--format", choices=FORMAT_NAMES, default=None,
                        help="with --out-dir: what to write (default png)")
    render.add_argument("--size", type=parse_size, default=(1920, 1200), metavar="WxH",
                        help="output size in pixels (default 1920x1200, the tutorial's window)")
    render.add_argument("--time", type=_finite_float, default=0.0, metavar="SECONDS",
                        help="animation time of the (first) frame (default 0)")
    length = render.add_mutually_exclusive_group()
    length.add_argument("--frames", type=_positive_int, default=None, metavar="N",
                        help="write an animation of N frames")
    length.add_argument("--duration", type=_finite_float, default=None, metavar="SECONDS",
                        help="write an animation this long (frames = duration * fps)")
    length.add_argument("--loop", action="store_true",
                        help="write exactly one period of the scene's motion, so the clip loops without a jump")
    render.add_argument("--fps", type=_finite_float, default=60.0, metavar="F",
                        help="frames per second of the animation (default 60)")
    render.add_argument("--method", type=_method, default=DEFAULT_METHOD,
                        help=f"rendering method and settings (default {DEFAULT_METHOD}: the cheapest within a "
                             "step), e.g. forward (exact), vertex:cells=32, culled:budget=0.5")
    render.add_argument("-v", "--verbose", action="store_true",
                        help="say which method drew each preset; with auto, what it picked and why")
    render.add_argument("--jobs", type=_positive_int, default=1, metavar="N",
                        help="render with N processes, each with its own headless OpenGL context (default 1)")
    render.add_argument("--cluster", choices=CLUSTERS, default="local",
                        help="local (default) or ray: run the jobs on a Ray cluster")
    render.add_argument("--ray-address", default=None, metavar="ADDRESS",
                        help="with --cluster ray: the cluster ('auto', 'HOST:6379', 'ray://HOST:10001'); "
                             "default: $RAY_ADDRESS, else a local Ray instance")

    validate = commands.add_parser("validate", help="check preset files and report the first problem of each")
    validate.add_argument("presets", type=Path, nargs="+", metavar="PRESET")

    edit = commands.add_parser("edit", help="open the editor (renders headlessly when there is no display)")
    edit.add_argument("preset", type=Path, nargs="?", default=None,
                      help="preset to open (default: the tutorial's)")
    edit.add_argument("--screenshot", type=Path, default=None, metavar="OUT.png",
                      help="draw --frames frames, save the whole window to OUT.png and exit")
    edit.add_argument("--frames", type=_positive_int, default=None, metavar="N",
                      help=f"with --screenshot: frames to draw before it is saved (default {SCREENSHOT_FRAMES})")

    generate = commands.add_parser("generate", help="write random, valid presets for data sets (reproducible)")
    generate.add_argument("--count", type=_positive_int, required=True, metavar="N", help="how many presets")
    generate.add_argument("--seed", type=_seed, default=0, metavar="S", help="the same seed gives the same files")
    generate.add_argument("--max-lights", type=_positive_int, default=8, metavar="K",
                          help="each preset has 1..K point lights (default 8)")
    generate.add_argument("-o", "--out-dir", type=Path, required=True, metavar="DIR", help="folder to write into")

    bench = commands.add_parser("bench", help="measure every method's speed and accuracy")
    bench.add_argument("--quick", action="store_true", help="a smaller run that finishes in about 3 minutes")
    bench.add_argument("--out", type=Path, default=None, metavar="DIR",
                       help="where results.csv, results.md and speed_vs_accuracy.png/.html go (default bench-results)")
    bench.add_argument("--docs", type=Path, default=None, metavar="DIR",
                       help="also write benchmarks.md and both charts there from this run (the docs: --docs docs)")
    bench.add_argument("--tutorial", action="store_true",
                       help="only time the tutorial preset at 1920x1200: GPU against the numpy reference")
    bench.add_argument("--editor", action="store_true",
                       help="frame times of the editor at a 1280x720 viewport (needs a display, e.g. xvfb-run)")
    bench.add_argument("--editor-lights", type=int, metavar="N",
                       help="with --editor: only a committed edit's, an undo's and a redo's cost and a person's steps "
                            "at N lights (a 320x180 viewport; issue 23 measured 100000)")
    bench.add_argument("--mesh", action="store_true",
                       help="vertices against worst error: the adaptive mesh against uniform ones on three presets")
    bench.add_argument("--calibrate", action="store_true",
                       help="redo auto's calibration on this GL (cached per GL renderer in the config folder)")
    bench.add_argument("--output", action="store_true",
                       help="frame throughput: tutorial20 at 1920x1200, 120 frames to PNG, plain loop against the "
                            "overlapped pipeline and the render-only ceiling, and --jobs 1 against --jobs 2")
    bench.add_argument("--tree", action="store_true",
                       help="the light tree (culled:tree=true) against culled:budget=0.5 on fields of 1,000, 10,000 "
                            "and 100,000 lights, towards the horizon and from above (--quick: 1,000 and 10,000)")
    bench.add_argument("--oracle", metavar="SCENES", type=_scene_names,
                       help="only auto against the oracle on these bench scenes (comma-separated, e.g. "
                            "random-2,tutorial20): its table, printed")
    bench.add_argument("--choice", action="store_true",
                       help="auto's whole job, choosing included, against the best pinned method's, for jobs of 1, "
                            "60 and 600 frames on the bench's scenes: its table, printed")
    bench.add_argument("--web", action="store_true",
                       help="the exported web page's frame time in headless Chromium against forward's at 1280x720 "
                            "(tutorial20, grid64, a 256-light field), and the page's size per shipped preset")
    bench.add_argument("--screenshot", type=Path, default=None, metavar="OUT.png",
                       help="with --web: also a screenshot of the page, as the browser shows it (docs/web-page.png)")
    bench.add_argument("--smoke", action="store_true", help=argparse.SUPPRESS)  # a few-second run, for the tests

    interop_commands.add_parsers(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    interrupts.stop_here()
    try:
        parser = build_parser()  # in the try: a Ctrl+C while the parser is built ends as one too
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help(sys.stderr)
            return EXIT_USAGE
        code = _COMMANDS[args.command](args)
        interrupts.raise_if_heard()  # heard, but its exception lost (a ctypes callback) in a still's one frame
        return code
    except UserError as error:
        complain(str(error))
        return EXIT_USAGE
    except (PresetError, RenderError) as error:
        if interrupts.heard():  # what a signal broke, reported as the signal
            complain("terminated" if interrupts.terminated() else "interrupted")
            return interrupts.exit_code()
        complain(str(error))
        return EXIT_FAILURE
    except KeyboardInterrupt:  # Terminated too; a lost SIGTERM comes back as the frame loop's KeyboardInterrupt
        complain("terminated" if interrupts.terminated() else "interrupted")
        return interrupts.exit_code()
    except Exception:
        # The signal's exception raised inside a numba kernel's dispatch comes out as SystemError ("returned
        # a result with an exception set"), or as whatever the code it broke raised next: the signal decides.
        if interrupts.heard():
            complain("terminated" if interrupts.terminated() else "interrupted")
            return interrupts.exit_code()
        raise


def cmd_render(args: argparse.Namespace) -> int:
    from lighteditor.output.batch import run_batch
    from lighteditor.output.jobs import RenderSettings

    if args.fps <= 0:
        raise UserError(f"--fps must be > 0, got {args.fps}")
    if args.duration is not None and args.duration <= 0:
        raise UserError(f"--duration must be > 0 seconds, got {args.duration}")
    if args.frames is not None and args.frames > MAX_FRAMES:
        raise UserError(f"--frames must be at most {MAX_FRAMES:,}, got {args.frames:,}")
    if args.duration is not None and args.duration * args.fps > MAX_FRAMES:
        raise UserError(f"--duration {args.duration:g} s at {args.fps:g} fps is {args.duration * args.fps:,.0f} "
                        f"frames; at most {MAX_FRAMES:,}")
    settings = RenderSettings(args.size, args.method, args.time, args.fps, args.frames, args.duration, args.loop,
                              args.verbose)
    pairs, single = _render_pairs(args, settings)
    if any(video_format(output) for _, output in pairs):
        from lighteditor.output.video import require_av

        if not MIN_VIDEO_FPS <= args.fps <= MAX_VIDEO_FPS:  # a container's rate is a fraction, a GIF's delay 16 bits
            raise UserError(f"--fps must be {MIN_VIDEO_FPS:g} to {MAX_VIDEO_FPS:g} for a video or an animated image, "
                            f"got {args.fps:g}")

        require_av()  # before anything renders: one line saying what to install
    report = run_batch(pairs, settings, jobs=args.jobs, cluster=args.cluster, address=args.ray_address)
    failures = report.failures
    for line in report.left_over:
        complain(f"note: {line}")
    for line in failures:
        complain(line)
    if failures and not single:
        rest = "nothing was written" if len(failures) == report.presets else "the others were written"
        complain(f"{len(failures)} of {report.presets} presets failed; {rest}")
    return EXIT_FAILURE if failures else 0


def _render_pairs(args: argparse.Namespace, settings: RenderSettings) -> tuple[list[tuple[Path, Path]], bool]:
    """(preset, output) for each preset asked for, and whether it is the one-preset, -o form."""
    from lighteditor.output.formats import is_supported
    from lighteditor.output.jobs import duplicate_names, expand_presets, frame_paths, one_file, output_name

    if args.output is not None and args.out_dir is not None:
        raise UserError("give either -o/--output (one preset) or --out-dir DIR (any number), not both")
    if args.output is None and args.out_dir is None:
        raise UserError("give -o/--output for one preset, or --out-dir DIR for several")
    if args.output is not None and args.format is not None:
        raise UserError("--format goes with --out-dir; with -o/--output the file's suffix says what to write")
    presets, problems = expand_presets(args.presets)
    if problems:
        raise UserError(problems[0])
    if args.output is not None:
        if len(presets) != 1:
            raise UserError(f"-o/--output takes one preset, got {len(presets)}: use --out-dir DIR for several")
        output = args.output
        if not is_supported(output):
            raise UserError(f"--output must be a .png, .mp4, .webm, .gif or .webp file, got {str(output)!r}")
        if not output.parent.is_dir():
            raise UserError(f"cannot write {str(output)!r}: folder {str(output.parent)!r} does not exist")
        if output.is_dir():
            raise UserError(f"cannot write {str(output)!r}: it is a folder")
        if settings.writes_sequence(output):
            try:
                frame_paths(output, 1)
            except ValueError as error:
                raise UserError(f"--output {error}") from None
        else:
            try:
                one_file(output)
            except ValueError:
                # the field numbers PNG frames; one file would get the pattern as its literal name
                what = (f"{output.suffix} output" if video_format(output) else
                        "a still (no --frames, --duration or --loop)")
                raise UserError(f"--output {output.name!r}: {what} is one file, and a %d-style field only numbers "
                                "the PNG frames of an animation; drop the field") from None
        return [(presets[0], output)], True
    clashes = duplicate_names(presets)
    if clashes:
        raise UserError(clashes[0])
    missing = [preset for preset in presets if not preset.exists()]
    if len(missing) == len(presets):  # nothing could be rendered: say so, and make no empty --out-dir
        more = f" (and {len(missing) - 1} more)" if len(missing) > 1 else ""
        raise UserError(f"{missing[0]}: no such file{more}")
    try:
        args.out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise UserError(f"cannot make --out-dir {str(args.out_dir)!r}: {error.strerror or error}") from None
    fmt = args.format or "png"
    return [(preset, args.out_dir / output_name(preset, fmt)) for preset in presets], False


def cmd_validate(args: argparse.Namespace) -> int:
    from lighteditor.output.jobs import expand_presets

    presets, problems = expand_presets(args.presets)  # folders and globs, as render takes them
    for line in problems:
        print(line, file=sys.stderr)
    failures = len(problems)
    for path in presets:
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

    preset = args.preset or default_preset()
    if args.screenshot is None and args.frames is not None:
        raise UserError("--frames counts the frames drawn before --screenshot saves the window: give --screenshot "
                        "OUT.png too (the editor itself runs until you close it)")
    try:
        if args.screenshot is not None:
            _check_screenshot(args.screenshot, preset)
        return launch(preset, args.screenshot, args.frames or SCREENSHOT_FRAMES)
    except PresetError as error:  # the file the user named, as render and validate say
        if str(error).startswith(str(preset)):
            raise
        raise PresetError(str(preset), str(error)) from None


def _check_screenshot(screenshot: Path, preset: Path) -> None:
    """The screenshot is a PNG, and not the preset or its ground texture (it replaced either without a word)."""
    if screenshot.suffix.lower() != ".png":
        raise UserError(f"--screenshot writes a PNG: {str(screenshot)!r} needs the .png suffix")
    if screenshot.resolve() == preset.resolve():
        raise UserError(f"--screenshot {str(screenshot)!r} is the preset being opened; choose another file")
    from lighteditor.output.jobs import is_ground_texture

    if is_ground_texture(load_preset(preset).ground, screenshot):
        raise UserError(f"--screenshot {str(screenshot)!r} is the preset's ground texture; choose another file")


def cmd_generate(args: argparse.Namespace) -> int:
    from lighteditor.output.dataset import other_scenes, write_dataset

    if args.out_dir.exists() and not args.out_dir.is_dir():  # mkdir's "File exists" did not say which
        raise UserError(f"-o {str(args.out_dir)!r} is a file, not a folder: generate writes a folder of presets")
    try:
        paths = write_dataset(args.out_dir, args.count, args.seed, args.max_lights)
    except OSError as error:
        raise UserError(f"cannot write to {str(args.out_dir)!r}: {error.strerror or error}") from None
    print(f"wrote {len(paths)} preset{'s' if len(paths) != 1 else ''} to {args.out_dir} (seed {args.seed})")
    others = other_scenes(args.out_dir, paths)
    if others:  # the user's files: named, not deleted
        which = f"{others[0]} and {len(others) - 1} more are" if len(others) > 1 else f"{others[0]} is"
        complain(f"note: {which} not from this run; remove them before using {args.out_dir} as one data set")
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from lighteditor.bench.methods import BenchDependencyError
    from lighteditor.bench.run import run_bench

    others = [flag for flag in ("tutorial", "editor", "mesh", "calibrate", "output", "oracle") if getattr(args, flag)]
    if args.docs is not None and others:
        raise UserError(f"bench --docs writes the main run's page: leave out --{others[0]}")
    if args.screenshot is not None and not args.web:
        raise UserError("bench --screenshot is the web page's: add --web")
    if args.web:
        from lighteditor.bench.browser import BrowserError
        from lighteditor.bench.web import run_web_bench

        try:
            return run_web_bench(frames=1 if args.smoke else 10, screenshot_to=args.screenshot, smoke=args.smoke)
        except BrowserError as error:
            raise UserError(f"bench --web: {error}") from None
    if args.output:
        from lighteditor.output.bench import run_output_bench

        return run_output_bench(smoke=args.smoke)
    if args.choice:
        from lighteditor.bench.choice import run_choice_bench

        return run_choice_bench()

    if args.oracle and args.out is not None:
        raise UserError("bench --oracle prints its table and writes no files: leave out --out (the full bench "
                        "writes the table, the chart and the records there)")
    if args.editor_lights is not None and (not args.editor or args.editor_lights < 1):
        raise UserError("bench --editor-lights N goes with --editor, and N is at least 1")
    if args.editor:
        from lighteditor.editor.launch import has_display

        if not has_display():
            raise UserError("bench --editor opens the editor's window and needs a display: try xvfb-run -a")
    args.out = args.out or Path("bench-results")
    try:
        return run_bench(quick=args.quick, out=args.out, tutorial_only=args.tutorial, smoke=args.smoke,
                         calibrate=args.calibrate, mesh=args.mesh,
                         editor=args.editor, oracle=args.oracle, docs=args.docs, tree=args.tree,
                         editor_lights=args.editor_lights)
    except BenchDependencyError as error:
        complain(str(error))
        return EXIT_FAILURE
    except OSError as error:
        raise UserError(f"cannot write to {str(args.out)!r}: {error.strerror or error}") from None


_COMMANDS = {"render": cmd_render, "validate": cmd_validate, "edit": cmd_edit, "generate": cmd_generate,
             "bench": cmd_bench, "export": interop_commands.cmd_export, "import": interop_commands.cmd_import}

if __name__ == "__main__":
    sys.exit(main())
