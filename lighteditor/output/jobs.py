"""Render jobs: presets in, files out, on this process's GL context, on N processes, or on Ray.

A job is plain data (picklable, so it travels to a process or a Ray node); `run_job` is the one
function every backend calls, and it reports failure as one line instead of raising, so a batch
goes on past a broken preset. Ctrl+C is not a failure: it propagates.
"""

from __future__ import annotations

import glob
import math
import os
import re
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from lighteditor.output.formats import check_size, gif_delay, video_format
from lighteditor.output.timeline import LoopError, Timeline, timeline
from lighteditor.scene.model import CHECKER, Ground, Scene
from lighteditor.scene.presets import PresetError, load_preset, parse_preset
from lighteditor.util import interrupts
from lighteditor.util.errors import RenderError

if TYPE_CHECKING:
    from lighteditor.gpu.options import RenderOptions
    from lighteditor.gpu.renderer import Renderer

SCHEMA_SUFFIX = ".schema.json"  # a folder of presets may hold the format's schema too


@dataclass(frozen=True, slots=True)
class RenderSettings:
    """What `render` was asked for, the same for every preset of a batch."""

    size: tuple[int, int] = (1920, 1200)
    method: str = "forward"
    time: float = 0.0
    fps: float = 60.0
    frames: int | None = None
    duration: float | None = None
    loop: bool = False
    verbose: bool = False  # with --method auto: say on stderr what it picked and why

    @property
    def animated(self) -> bool:
        return self.frames is not None or self.duration is not None or self.loop

    def timeline(self, scene: Scene) -> Timeline:
        return timeline(scene, self.fps, self.time, self.frames, self.duration, self.loop)

    def writes_sequence(self, output: Path) -> bool:
        """Whether `output` gets numbered PNG frames (an animation into a .png name), not one file."""
        return self.animated and video_format(output) is None

    def playing_as(self, output: Path) -> RenderSettings:
        """The settings for this output: a GIF plays at 100 / gif_delay frames a second (its delays are whole
        hundredths), so its frames are timed at that rate: the clip keeps its speed, a --loop its period."""
        if output.suffix.lower() == ".gif":
            return replace(self, fps=100.0 / gif_delay(self.fps))
        return self


@dataclass(frozen=True, slots=True)
class RenderJob:
    """One preset (or one stretch of a PNG sequence: frames first .. first+count-1) to one output."""

    preset: str
    output: str
    settings: RenderSettings
    first: int = 0
    count: int = 1  # frames this job renders
    preset_text: str | None = None  # set for remote nodes, which may not see the preset's file


@dataclass(slots=True)
class JobResult:
    preset: str
    output: str
    frames: int = 0
    error: str | None = None  # one line, naming the preset
    files: list[tuple[str, bytes]] = field(default_factory=list)  # only when collected (Ray)

    @property
    def ok(self) -> bool:
        return self.error is None


JOB_ERRORS = (PresetError, RenderError, LoopError, OSError)


def failure_line(preset: str, error: BaseException) -> str:
    if isinstance(error, OSError):
        message = f"cannot write {error.filename!r}: {error.strerror}" if error.filename else str(error)
    else:
        message = str(error)
    message = " ".join(message.split())
    return message if message.startswith(preset) else f"{preset}: {message}"


# --- which presets, which outputs -----------------------------------------------------------------

def expand_presets(inputs: Iterable[str | Path]) -> tuple[list[Path], list[str]]:
    """Files as given, folders as their *.json (the schema left out), globs as their matches, sorted.

    Returns the presets and a line for each input that named nothing.
    """
    presets: list[Path] = []
    problems: list[str] = []
    for item in inputs:
        text = str(item)
        path = Path(text)
        if path.is_dir():
            found = sorted(p for p in path.glob("*.json") if not p.name.endswith(SCHEMA_SUFFIX))
            if not found:
                problems.append(f"{text}: folder has no .json presets")
            presets.extend(found)
        elif glob.has_magic(text) and not path.exists():
            found = sorted(Path(p) for p in glob.glob(text, recursive=True)
                           if not p.endswith(SCHEMA_SUFFIX) and Path(p).is_file())
            if not found:
                problems.append(f"{text}: no file matches")
            presets.extend(found)
        else:
            presets.append(path)
    return presets, problems


def output_name(preset: Path, fmt: str) -> str:
    """The output named after the preset, as an output name: a % in the preset's name is written as it is
    (%% in the name, which frame_paths and one_file read as one %), never taken as a frame-number field."""
    return f"{preset.stem.replace('%', '%%')}.{fmt}"


def duplicate_names(presets: list[Path]) -> list[str]:
    """Lines for presets that would write the same output in one folder."""
    seen: dict[str, Path] = {}
    problems = []
    for preset in presets:
        other = seen.setdefault(preset.stem, preset)
        if other != preset:
            problems.append(f"{preset}: its output would overwrite that of {other} (same name {preset.stem!r})")
    return problems


# In an output's name %% is one %. A PNG sequence's name may hold one frame-number field, %d or %0Nd (N digits:
# %04d); any other % there is refused. One file (a still, a video) takes no field, and a lone % is literal.
SEQUENCE_FIELD = re.compile(r"%(%|(?:0(\d+))?d)?")
ONE_FILE_FIELD = re.compile(r"%(%|[-+ #0]*\d*d)")  # the fields refused in one file's name: those Python's % took
MAX_FIELD_WIDTH = 255  # a file name's length on most file systems: wider would only fail once frames are written
SEQUENCE_RULE = "use at most one frame-number field, %d or %0Nd such as %04d, and no other % (%% for a literal %)"


def _sequence_name(name: str) -> tuple[str, int | None, str]:
    """The name's text before and after its frame-number field, %% read as %, and the field's width (0 for %d);
    width None when the name has no field (all its text is then `before`). ValueError for any other %."""
    before: list[str] = []
    after: list[str] = []
    width: int | None = None
    end = 0
    for match in SEQUENCE_FIELD.finditer(name):
        text = before if width is None else after
        text.append(name[end:match.start()])
        end = match.end()
        if match.group(1) == "%":
            text.append("%")
        elif match.group(1) is None or width is not None:  # a % of no field, or a second field
            raise ValueError(f"{name!r}: {SEQUENCE_RULE}")
        elif int(match.group(2) or 0) > MAX_FIELD_WIDTH:
            raise ValueError(f"{name!r}: a frame-number field is at most {MAX_FIELD_WIDTH} digits wide")
        else:
            width = int(match.group(2) or 0)
    (before if width is None else after).append(name[end:])
    return "".join(before), width, "".join(after)


def frame_paths(output: Path, count: int) -> list[Path]:
    """Frame i of an animation to OUT_iiii.png, or to the %d / %0Nd field of OUT if it has one."""
    before, width, after = _sequence_name(output.name)
    if width is not None:
        return [output.with_name(f"{before}{i:0{width}d}{after}") for i in range(count)]
    plain = output.with_name(before)
    digits = max(4, len(str(count - 1)))
    return [plain.with_name(f"{plain.stem}_{i:0{digits}d}{plain.suffix}") for i in range(count)]


def one_file(output: Path) -> Path:
    """The file a still or a video is written to: %% in its name is one %, any other % is literal. ValueError
    for a frame-number field, which only numbers the PNG frames of an animation."""
    def literal(match: re.Match[str]) -> str:
        if match.group(1) != "%":
            raise ValueError(f"{output.name!r}: a %d-style field only numbers the PNG frames of an animation")
        return "%"

    return output.with_name(ONE_FILE_FIELD.sub(literal, output.name))


def left_over_frames(jobs: Iterable[RenderJob]) -> list[str]:
    """Per PNG sequence: the frame after its last where it already exists, from an earlier and longer run
    (a tool that assembles the sequence, ffmpeg's %04d, would take it as this run's)."""
    ends: dict[str, int] = {}
    for job in jobs:
        if job.settings.writes_sequence(Path(job.output)):
            ends[job.output] = max(ends.get(job.output, 0), job.first + job.count)
    lines = []
    for output, count in ends.items():
        after = frame_paths(Path(output), count + 1)[count]
        if after.exists():
            lines.append(f"{after} is left from an earlier, longer run (this one wrote {count} "
                         f"frame{'s' if count != 1 else ''}): remove it "
                         "and the frames after it before assembling the sequence")
    return lines


def plan(pairs: Iterable[tuple[Path, Path]], settings: RenderSettings, jobs: int = 1,
         ship_presets: bool = False) -> tuple[list[RenderJob], list[JobResult]]:
    """Jobs for (preset, output) pairs, and a failed result for each preset that does not load.

    With several processes a PNG sequence is cut into stretches so that they share it; a video is
    one job, since its frames go through one encoder in order.
    """
    planned: list[RenderJob] = []
    failed: list[JobResult] = []
    for preset, output in pairs:
        settings_here = settings.playing_as(output)
        try:
            scene = load_preset(preset)
            line = _size_problem(output, settings_here)
            if line:
                raise RenderError(line)
            count = settings_here.timeline(scene).count
            line = _texture_problem(scene, output, settings_here, count)
            if line:
                raise RenderError(line)
        except (*JOB_ERRORS, ValueError) as error:  # ValueError: a % the output's name may not hold
            failed.append(JobResult(str(preset), str(output), error=failure_line(str(preset), error)))
            continue
        text = preset.read_text(encoding="utf-8") if ship_presets else None
        job = RenderJob(str(preset), str(output), settings_here, count=count, preset_text=text)
        if settings.writes_sequence(output) and jobs > 1:
            stretch = max(8, math.ceil(count / (4 * jobs)))
            planned.extend(replace(job, first=first, count=min(stretch, count - first))
                           for first in range(0, count, stretch))
        else:
            planned.append(job)
    return planned, failed


def is_ground_texture(ground: Ground, path: Path) -> bool:
    """Whether writing `path` writes over the ground's texture file (which every later render reads); a path that
    links to it counts (the texture is resolved as the preset loaded, the path here)."""
    return ground.texture not in (None, CHECKER) and path.resolve() == Path(ground.texture)


def _texture_problem(scene: Scene, output: Path, settings: RenderSettings, count: int) -> str | None:
    """An output (or a frame of a sequence) that is the preset's own ground texture: writing it would lose
    the texture, which every later render reads."""
    texture = scene.ground.texture
    if texture in (None, CHECKER):
        return None
    if not settings.writes_sequence(output):
        written = one_file(output)
        return f"{written} is the preset's ground texture; choose another output" \
            if is_ground_texture(scene.ground, written) else None
    texture_path = Path(texture)
    if output.parent.resolve() != texture_path.parent:
        return None
    if texture_path.name in {p.name for p in frame_paths(output, count)}:
        return f"{output.parent / texture_path.name} is the preset's ground texture; choose another output"
    return None


def _size_problem(output: Path, settings: RenderSettings) -> str | None:
    fmt = video_format(output)
    return check_size(fmt, settings.size) if fmt is not None else None


# --- running one job ------------------------------------------------------------------------------

def run_job(job: RenderJob, progress: Callable[[int], None] | None = None) -> JobResult:
    """Render one job on this process's headless context; failures come back as one line."""
    result = JobResult(job.preset, job.output)
    try:
        result.frames = _render_job(job, progress)
    except (*JOB_ERRORS, ValueError) as error:  # ValueError: a % the output's name may not hold
        interrupts.raise_if_heard()  # a signal that broke the frame ends the run as the signal, not a failure
        result.error = failure_line(job.preset, error)
    return result


def _load(job: RenderJob) -> Scene:
    if job.preset_text is None:
        return load_preset(job.preset)
    path = Path(job.preset)
    return parse_preset(job.preset_text, base_dir=path.parent, default_name=path.stem)


def _render_job(job: RenderJob, progress: Callable[[int], None] | None) -> int:
    from lighteditor.gpu.headless import headless
    from lighteditor.gpu.options import RenderOptions
    from lighteditor.output.pipeline import FrameSink, PngSequence, VideoFile
    from lighteditor.output.sequence import render_overlapped

    scene = _load(job)
    settings = job.settings
    frames = settings.timeline(scene)
    count = job.count
    output = Path(job.output)
    fmt = video_format(output)
    options = RenderOptions.parse(settings.method)
    with headless() as renderer:
        # the sink (a video's temporary file) only once GL is up: render_overlapped aborts it from its first line
        if fmt is not None:
            sink: FrameSink = VideoFile(one_file(output), fmt, settings.size, settings.fps)
        elif settings.writes_sequence(output):
            sink = PngSequence(frame_paths(output, frames.count)[job.first:job.first + count])
        else:
            sink = PngSequence([one_file(output)])
        render_overlapped(renderer, scene, settings.size, frames, options, sink, progress=progress,
                          first=job.first, count=count, stop=_stopping)
        if settings.verbose:
            _explain(job.preset, renderer, options)
    return count


def _explain(preset: str, renderer: Renderer, options: RenderOptions) -> None:
    """With -v and --method auto: what auto picked for the preset and why, on stderr (a line of its own: the
    progress bar may hold the line)."""
    if options.method != "auto":  # a pinned method has no choice to explain, but a -v that prints nothing looks broken
        print(f"\n{preset}: drew with {options.label()}, as --method gave (only auto picks, and -v says why)",
              file=sys.stderr)
        return
    choice = renderer.method("auto").last_choice
    if choice is not None:
        print(f"\n{preset}:\n{choice.explain()}", file=sys.stderr)


# --- backends -------------------------------------------------------------------------------------

def run_here(jobs: list[RenderJob], progress: Callable[[int], None] | None = None) -> Iterator[JobResult]:
    """One after another on this process's one GL context."""
    for job in jobs:
        interrupts.raise_if_heard()  # a Ctrl+C lost while the previous job ran still stops the batch
        yield run_job(job, progress)


def run_processes(jobs: list[RenderJob], workers: int) -> Iterator[JobResult]:
    """On `workers` processes, each with its own headless EGL context; results as they finish.

    On Ctrl+C (or any error here) the workers are told to stop: each aborts its job between two
    frames, as one process does, so only complete files stay.
    """
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    # spawn, not fork: a forked child would share the parent's EGL and driver state.
    context = multiprocessing.get_context("spawn")
    stop = context.Event()
    with ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_start_worker,
                             initargs=(stop, os.getpid())) as pool:
        with _workers_start_with_ctrl_c_held():
            pending = {pool.submit(_run_in_worker, job) for job in jobs}  # submit starts the workers
        try:
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    yield future.result()
        except BaseException:
            stop.set()
            for future in pending:
                future.cancel()
            raise


@contextmanager
def _workers_start_with_ctrl_c_held() -> Iterator[None]:
    """Ctrl+C blocked in this thread while it starts the workers: they inherit the mask, so one still importing
    when Ctrl+C comes holds it, pending, until _start_worker has set its own handling (not a KeyboardInterrupt
    traceback). Here it is held, not lost: unblocked, a pending one is delivered at once."""
    if not hasattr(signal, "pthread_sigmask"):  # not on POSIX
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


_stop: Any = None  # in a --jobs worker process: the parent's event that asks every job to stop
_busy = False  # in a --jobs worker process: a job is running
PARENT_POLL_S = 0.5  # how often a --jobs worker checks that its parent is alive


def _start_worker(stop: Any, parent: int) -> None:
    global _stop
    interrupts.stop_between_frames()  # the parent decides on Ctrl+C, and says so by `stop`
    if hasattr(signal, "pthread_sigmask"):  # started with Ctrl+C held (_workers_start_with_ctrl_c_held)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    _stop = stop
    # the parent's pid as it gave it: one that died while this worker started would otherwise never be missed
    threading.Thread(target=_exit_with_the_parent, args=(parent,), name="parent-watch", daemon=True).start()


def _run_in_worker(job: RenderJob) -> JobResult:
    global _busy
    _busy = True
    try:
        return run_job(job)
    finally:
        _busy = False


def _exit_with_the_parent(parent: int) -> None:
    """A worker whose parent died (SIGKILL, or SIGHUP from a closed terminal before it had a handler) would
    wait for its next job forever: it stops its job between two frames, as on SIGTERM, and exits."""
    while os.getppid() == parent:
        time.sleep(PARENT_POLL_S)
    interrupts.remember(signal.SIGTERM)
    while _busy:
        time.sleep(0.05)
    os._exit(1)  # no one is left to report to; the job's sink was aborted, only complete files stay


def _stopping() -> bool:
    # heard(): this process's own signal (or its parent's death), also when its exception was lost
    return interrupts.heard() or (_stop is not None and _stop.is_set())
