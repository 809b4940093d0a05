"""The markers select what they say: `-m gui` exactly the tests under tests/gui, `-m "not gui"` all the others."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

TESTS = Path(__file__).parent
REPORTER = '''
def pytest_collection_finish(session):
    for item in session.items:
        print("ITEM", item.nodeid, ",".join(sorted(m.name for m in item.iter_markers())))
'''


def collected_markers(tmp_path: Path, *args: str) -> dict[str, set[str]]:
    """Each collected test's markers, as pytest's -m sees them (collected in a fresh process)."""
    (tmp_path / "marker_reporter.py").write_text(REPORTER)
    result = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:cacheprovider",
                             "-p", "marker_reporter", *args, str(TESTS)], capture_output=True, text=True,
                            cwd=TESTS.parent, env={**os.environ, "PYTHONPATH": str(tmp_path)},
                            check=False)
    assert result.returncode in (0, 5), result.stdout[-2000:] + result.stderr[-2000:]
    items = [line.split(" ") for line in result.stdout.splitlines() if line.startswith("ITEM ")]
    return {parts[1]: set(filter(None, parts[2].split(","))) if len(parts) > 2 else set() for parts in items}


def session_markers(session: pytest.Session) -> dict[str, set[str]] | None:
    """Each test's markers as this session collected them, when it collected every test file (the whole suite,
    as scripts/test runs it, each xdist worker too); None for a part of the suite."""
    files = {Path(item.path) for item in session.items}
    if not {path for path in TESTS.rglob("test_*.py") if "node_modules" not in path.parts} <= files:
        return None
    return {item.nodeid: {marker.name for marker in item.iter_markers()} for item in session.items}


def test_gui_marks_exactly_the_gui_folder_and_gl_every_test_that_takes_the_context(request: pytest.FixtureRequest,
                                                                                 tmp_path: Path):
    # The whole suite's own collection when there is one: collecting it again in a process costs 10 s
    markers = session_markers(request.session) or collected_markers(tmp_path)
    gui = {test for test, names in markers.items() if "gui" in names}
    rest = set(markers) - gui
    assert len(gui) >= 10 and len(rest) >= 100
    assert gui == {test for test in markers if test.startswith("tests/gui/")}
    gl = {test for test, names in markers.items() if "gl" in names}
    assert "tests/test_registry.py::test_one_registry_entry_adds_a_method_everywhere" in gl
    assert "tests/test_registry.py::test_a_method_is_registered_once" not in gl
    assert "tests/test_bench.py::test_method_1_and_2_compile_and_upload_1024_lights" in gl  # by its fixture
    assert not gl & gui
