"""What a bench run records: a row per case, per light storage's upload, and the run's results (read by the
report, the chart and the oracle's table)."""

from __future__ import annotations

from dataclasses import dataclass, field

from lighteditor.bench.plan import BenchPlan


@dataclass(slots=True)
class Row:
    method: str
    scene: str
    lights: int
    size: str
    median_ms: float
    cpu_ms: float
    reps: int
    accuracy_size: str = ""
    rmse_steps: float | None = None
    max_steps: int | None = None
    within_one: float | None = None
    mean_flip: float | None = None
    non_finite: int | None = None


@dataclass(slots=True)
class UploadRow:
    storage: str
    lights: int  # what was measured (the requested count, unless that did not compile)
    requested: int
    median_us: float
    reps: int
    note: str = ""


@dataclass(slots=True)
class Results:
    plan: BenchPlan
    renderer: str
    rows: list[Row] = field(default_factory=list)
    uploads: list[UploadRow] = field(default_factory=list)
    oracle: list = field(default_factory=list)  # lighteditor.bench.oracle.OracleRow per scene
    # (method, scene) -> ms per frame when timed in the oracle's rounds, all its methods taking turns frame by
    # frame (the machine's load drifts alike over them): the fairer base for a ratio of two methods
    together: dict[tuple[str, str], float] = field(default_factory=dict)
    seconds: float = 0.0

    def find(self, method: str, scene: str) -> Row | None:
        return next((r for r in self.rows if r.method == method and r.scene == scene), None)

    def series(self, prefix: str = "field-", method: str = "culled") -> list[tuple[int, float]]:
        """(lights, ms) of a method over the scenes named prefix-N; the spread- series starts at field-1024."""
        points = {r.lights: r.median_ms for r in self.rows if r.method == method and r.scene.startswith(prefix)}
        if prefix == "spread-" and points:
            start = self.find(method, "field-1024")
            if start is not None:
                points[start.lights] = start.median_ms
        return sorted(points.items())
