"""The docs stay true: the preset format page is what its generator makes of the schema, every relative link in the
README, the changelog and docs/ leads to a file (and a heading, for #anchors) that exists, and the README stays a
landing page with the two commands. No GL."""

from __future__ import annotations

import importlib.util
import re
import sys
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGES = [ROOT / "README.md", ROOT / "CHANGELOG.md", *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"!?\[(?:[^\]\[]|\[[^\]]*\])*\]\(([^)\s]+)\)")
FENCE = re.compile(r"^```.*?^```", re.MULTILINE | re.DOTALL)


def _generator() -> ModuleType:
    spec = importlib.util.spec_from_file_location("preset_format", ROOT / "scripts" / "preset_format.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("preset_format", module)
    spec.loader.exec_module(module)
    return module


def test_the_preset_format_page_is_generated_from_the_schema_and_up_to_date():
    generator = _generator()
    assert generator.main(["preset_format.py", "--check"]) == 0, "run: python scripts/preset_format.py"
    page = (ROOT / "docs" / "preset-format.md").read_text()
    # every key of the schema has its row, the nested ones under their parents
    for key in ("`camera.fov_y` | number > 0, < 180 | required", "`.attenuation.constant` | number > 0 | required",
                "`.motion` | object or `null` | optional", "`sun.color` | `[r, g, b]`, each >= 0 | required"):
        assert key in page


def test_the_check_fails_when_the_schema_changes_under_the_page(monkeypatch: pytest.MonkeyPatch, tmp_path: Path):
    generator = _generator()
    schema = generator.SCHEMA.read_text().replace("Eye position, world units.", "Where the eye is.")
    changed = tmp_path / "schema.json"
    changed.write_text(schema)
    monkeypatch.setattr(generator, "SCHEMA", changed)
    assert generator.main(["preset_format.py", "--check"]) == 1
    assert "| Where the eye is. |" in generator.page(__import__("json").loads(schema))


def test_a_shipped_preset_without_a_description_stops_the_generator(monkeypatch: pytest.MonkeyPatch):
    generator = _generator()
    monkeypatch.setattr(generator, "SHIPPED", {k: v for k, v in generator.SHIPPED.items() if k != "studio"})
    with pytest.raises(SystemExit, match="studio"):
        generator.main(["preset_format.py", "--check"])


def _slug(heading: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation but hyphens and underscores dropped, spaces to -."""
    text = re.sub(r"[`*]", "", heading.strip().lower())
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def _anchors(page: Path) -> set[str]:
    text = FENCE.sub("", page.read_text())
    return {_slug(line.lstrip("#")) for line in text.splitlines() if re.match(r"#{1,6} ", line)}


def links(page: Path) -> list[str]:
    return [target for target in LINK.findall(FENCE.sub("", page.read_text()))
            if not re.match(r"[a-z]+:", target)]  # http(s), mailto: not this test's business


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_relative_link_resolves(page: Path):
    assert page.exists(), f"{page.relative_to(ROOT)} is linked from the README and must exist"
    broken = []
    for target in links(page):
        path, _, anchor = target.partition("#")
        file = (page.parent / path).resolve() if path else page
        if not file.exists() or (anchor and file.suffix == ".md" and anchor not in _anchors(file)):
            broken.append(target)
    assert not broken, f"{page.relative_to(ROOT)}: broken links {broken}"


def test_the_link_check_sees_a_broken_link_and_a_broken_anchor(tmp_path: Path):
    (tmp_path / "a.md").write_text("# Title\n\n## A section\n\n[ok](#a-section) [no](#nowhere) [gone](b.md)\n"
                                   "```\n[inside a fence](ignored.md)\n```\n")
    found = links(tmp_path / "a.md")
    assert found == ["#a-section", "#nowhere", "b.md"]
    assert _anchors(tmp_path / "a.md") == {"title", "a-section"}


def test_the_readme_is_a_landing_page_with_the_two_commands_and_links_to_every_docs_page():
    readme = (ROOT / "README.md").read_text()
    assert len(readme.splitlines()) <= 200
    assert "| set up and run the main job | `bash scripts/edit` |" in readme
    assert "| set up and run the tests | `bash scripts/test` |" in readme
    linked = {target.partition("#")[0] for target in links(ROOT / "README.md")}
    # docs/pending-*.md: a helper's sections, to be folded into the README and docs (then linked or gone)
    for page in sorted(p for p in (ROOT / "docs").glob("*.md") if not p.name.startswith("pending-")):
        assert f"docs/{page.name}" in linked, f"the README does not link docs/{page.name}"
    assert "CHANGELOG.md" in linked


def test_the_layout_in_architecture_names_every_module_and_package():
    text = (ROOT / "docs" / "architecture.md").read_text()
    layout = text.split("## Layout", 1)[1].split("```", 2)[1]
    named = {line.split()[0].rstrip(",") for line in layout.splitlines() if line.strip()}
    package = ROOT / "lighteditor"
    folders = [p for p in package.iterdir() if (p / "__init__.py").exists()]
    # every folder, and every module of the folders below the renderer (the data, the maths, the utilities and
    # the command line, whose modules are few and each its own job)
    modules = {p.name for f in folders if f.name in ("util", "scene", "maths", "cli") for p in f.glob("*.py")}
    missing = sorted((modules | {f"{f.name}/" for f in folders}) - named - {"__init__.py", "cie1931.py"})
    # cie1931: colour.py's data table, named there
    assert not missing, f"docs/architecture.md's layout does not name {missing}"


def test_every_picture_in_docs_is_shown_somewhere():
    shown = {(page.parent / target.partition("#")[0]).resolve() for page in PAGES for target in links(page)}
    unshown = sorted(p.name for p in (ROOT / "docs").glob("*.png") if p.resolve() not in shown)
    assert not unshown, f"pictures no page shows: {unshown}"
