"""A batch: plan the jobs, run them on the chosen backend with a progress bar, sum up the failures."""

from __future__ import annotations

import sys
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from lighteditor.output.jobs import JobResult, RenderSettings, left_over_frames, plan, run_here, run_processes

CLUSTERS = ("local", "ray")


@dataclass(slots=True)
class BatchReport:
    presets: int
    results: list[JobResult] = field(default_factory=list)
    left_over: list[str] = field(default_factory=list)  # PNG frames of an earlier, longer run, one line each

    @property
    def failures(self) -> list[str]:
        """One line per preset that failed (its first error, if several of its stretches failed)."""
        lines: dict[str, str] = {}
        for result in self.results:
            if result.error is not None:
                lines.setdefault(result.preset, result.error)
        return list(lines.values())

    @property
    def frames(self) -> int:
        return sum(result.frames for result in self.results if result.ok)


def run_batch(pairs: Iterable[tuple[Path, Path]], settings: RenderSettings, jobs: int = 1,
              cluster: str = "local", address: str | None = None, progress: bool = True) -> BatchReport:
    """Render every (preset, output) pair; a preset that fails is reported and the others go on."""
    pairs = list(pairs)
    remote = cluster == "ray"
    # On Ray, --jobs only says how finely to cut PNG sequences; the cluster decides how many run at once.
    planned, failed = plan(pairs, settings, jobs=max(jobs, 2) if remote else jobs, ship_presets=remote)
    report = BatchReport(len(pairs), list(failed))
    total = sum(job.count for job in planned)
    bar = _bar(total) if progress and total > 1 else None
    try:
        if remote:
            from lighteditor.output.ray_backend import run_on_ray

            results: Iterable[JobResult] = run_on_ray(planned, address)
        elif jobs > 1 and len(planned) > 1:
            results = run_processes(planned, min(jobs, len(planned)))
        else:
            results = run_here(planned, bar.update if bar is not None else None)
        for result in results:
            report.results.append(result)
            if bar is not None and (remote or (jobs > 1 and len(planned) > 1)):
                bar.update(result.frames)
    finally:
        if bar is not None:
            bar.close()
    failed_outputs = {result.output for result in report.results if not result.ok}
    report.left_over = left_over_frames(job for job in planned if job.output not in failed_outputs)
    return report


def _bar(total: int):  # noqa: ANN202 - tqdm's own type
    from tqdm import tqdm

    return tqdm(total=total, desc="rendering", unit="frame", file=sys.stderr, smoothing=0.1)
