"""The same jobs on a Ray cluster: each task is a Ray worker process with its own headless EGL context.

A node needs only lighteditor (with its Python) and OpenGL 3.3 through EGL: Mesa's llvmpipe on a
CPU node, or a GPU with its driver's EGL. Tasks get the preset's text (nodes need not see the
driver's files), render into a folder of their own and send the finished files back; the driver
writes them, atomically, where the user asked. So no shared filesystem is needed.
"""

from __future__ import annotations

import tempfile
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

from lighteditor.output.jobs import JobResult, RenderJob, run_job
from lighteditor.util.atomic import write_atomically
from lighteditor.util.errors import RenderError

RAY_EXTRA_MISSING = ("--cluster ray needs Ray, lighteditor's 'ray' extra: pip install 'lighteditor[ray]' "
                     "(on the driver and on every node)")


class ClusterError(RenderError):
    """Ray is missing or cannot be reached; one line."""


def require_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise ClusterError(RAY_EXTRA_MISSING) from None
    return ray


def connect(address: str | None = None) -> Any:
    """Ray's own conventions: an address ('auto', 'HOST:6379', 'ray://HOST:10001'), else RAY_ADDRESS,
    else a local Ray instance started for this run. Returns the ray module, initialised."""
    ray = require_ray()
    if not ray.is_initialized():
        try:
            ray.init(address=address, include_dashboard=False, log_to_driver=False)
        except (ConnectionError, RuntimeError, ValueError) as error:
            where = address or "RAY_ADDRESS / a new local instance"
            raise ClusterError(f"cannot start or reach Ray at {where}: {' '.join(str(error).split())}") from None
    return ray


def run_collected(job: RenderJob) -> JobResult:
    """run_job into a private folder; the result carries the files' bytes (runs on a Ray worker)."""
    with tempfile.TemporaryDirectory(prefix="lighteditor-") as folder:
        local = Path(folder) / Path(job.output).name
        result = run_job(replace(job, output=str(local)))
        result.output = job.output
        if result.error is not None:
            result.error = result.error.replace(str(local.parent), str(Path(job.output).parent))
        result.files = [(path.name, path.read_bytes()) for path in sorted(Path(folder).iterdir())
                        if not path.name.startswith(".")]
    return result


def run_on_ray(jobs: list[RenderJob], address: str | None = None,
               cpus_per_task: float = 1.0) -> Iterator[JobResult]:
    """Submit every job, then write each one's files beside its output as it finishes."""
    ray = connect(address)
    remote = ray.remote(num_cpus=cpus_per_task, max_retries=1)(run_collected)
    pending = {remote.remote(job): job for job in jobs}
    try:
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                job = pending.pop(ref)
                try:
                    result = ray.get(ref)
                except ray.exceptions.RayError as error:
                    yield JobResult(job.preset, job.output,
                                    error=f"{job.preset}: the Ray task failed: {' '.join(str(error).split())[:300]}")
                    continue
                yield _write_files(result)
    except BaseException:
        for ref in pending:
            ray.cancel(ref, force=True)
        raise


def _write_files(result: JobResult) -> JobResult:
    folder = Path(result.output).parent
    try:
        for name, data in result.files:
            write_atomically(folder / name, data)
    except OSError as error:
        result.error = f"{result.preset}: cannot write {error.filename!r}: {error.strerror}"
    result.files = []
    return result
