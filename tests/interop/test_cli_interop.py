"""lighteditor export | import through the command line's main([...]) in this process (tests/cli_run.py); the
command line as a process is tested in tests/test_cli.py."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from cli_run import Ran, run_main

from lighteditor.interop.figures import main as figures_main
from lighteditor.scene.presets import load_preset
from lighteditor.util.resources import default_preset, presets_dir

TUTORIAL = default_preset()


def run(*args: str) -> Ran:
    return run_main(*args)


def assert_one_line_error(result: Ran, *words: str) -> None:
    assert result.returncode != 0
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    assert lines[0].startswith("lighteditor: ")
    for word in words:
        assert word in lines[0], lines[0]


def test_export_and_import_round_trip_through_the_command_line(tmp_path: Path):
    for suffix in (".gltf", ".glb"):
        scene = tmp_path / f"tutorial{suffix}"
        assert run("export", str(TUTORIAL), "-o", str(scene)).returncode == 0
        preset = tmp_path / f"back{suffix}.json"
        result = run("import", str(scene), "-o", str(preset))
        assert result.returncode == 0 and result.stderr == "", result.stderr
        assert preset.read_text() == TUTORIAL.read_text()


def test_export_code_prints_or_writes(tmp_path: Path):
    printed = run("export", str(TUTORIAL), "--to", "cpp")
    assert printed.returncode == 0 and "SetPointLights(PointLight* pl, float Scale)" in printed.stdout
    out = tmp_path / "lights.glsl"
    assert run("export", str(TUTORIAL), "--to", "glsl", "-o", str(out)).returncode == 0
    assert "const PointLight PointLightValues[2]" in out.read_text()


def test_export_match_at_changes_the_intensity(tmp_path: Path):
    import json

    near, far = tmp_path / "near.gltf", tmp_path / "far.gltf"
    assert run("export", str(TUTORIAL), "-o", str(near)).returncode == 0
    assert run("export", str(TUTORIAL), "-o", str(far), "--match-at", "10").returncode == 0
    intensity = [json.loads(p.read_text())["extensions"]["KHR_lights_punctual"]["lights"][1]["intensity"]
                 for p in (near, far)]
    assert intensity[1] / intensity[0] == __import__("pytest").approx(0.25 * 100 / (0.5 / 1.1), rel=1e-3)


def test_a_match_distance_past_half_a_lights_reach_is_moved_and_said(tmp_path: Path):
    out = tmp_path / "far.glb"
    result = run("export", str(TUTORIAL), "-o", str(out), "--match-at", "1e9")  # clamped without a word
    assert result.returncode == 0 and out.is_file()
    assert "warning: --match-at 1e+09 is past half the reach of 2 light(s)" in result.stderr
    assert "'orange' at 632.5" in result.stderr
    assert "warning" not in run("export", str(TUTORIAL), "-o", str(out), "--match-at", "10").stderr


def test_import_warns_in_lines_and_takes_a_ground(three_files: Path, tmp_path: Path):
    out = tmp_path / "three.json"
    result = run("import", str(three_files / "three.glb"), "-o", str(out),
                 "--ground-like", str(presets_dir() / "studio.json"))
    assert result.returncode == 0, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 3 and lines[0].startswith("lighteditor: note: three.glb: exposure: the file's "
                                                   "intensities x ")
    assert all(line.startswith("lighteditor: warning: ") for line in lines[1:])
    assert '"texture": null' in out.read_text()  # studio's white floor
    assert run("validate", str(out)).returncode == 0


def test_intensity_scale_sets_the_exposure_and_export_states_the_inverse(three_files: Path, tmp_path: Path):
    kept = tmp_path / "kept.json"
    result = run("import", str(three_files / "three.glb"), "-o", str(kept), "--intensity-scale", "1")
    assert result.returncode == 0 and "intensities x 1 (--intensity-scale)" in result.stderr, result.stderr
    doubled = tmp_path / "doubled.json"
    assert run("import", str(three_files / "three.glb"), "-o", str(doubled), "--intensity-scale", "2").returncode == 0
    one, two = load_preset(kept), load_preset(doubled)
    assert [light.diffuse_intensity * 2 for light in one.point_lights] == \
        pytest.approx([light.diffuse_intensity for light in two.point_lights])
    # export divided by 2: the glTF holds the file's own numbers again, and import still gives the preset back
    out = tmp_path / "back.gltf"
    assert run("export", str(doubled), "-o", str(out), "--intensity-scale", "2").returncode == 0
    lights = json.loads(out.read_text())["extensions"]["KHR_lights_punctual"]["lights"]
    assert lights[1]["intensity"] == pytest.approx(10.0, rel=1e-3)  # three.js's bulb: 10 cd
    again = tmp_path / "again.json"
    assert run("import", str(out), "-o", str(again)).returncode == 0
    assert again.read_text() == doubled.read_text()
    said = run("import", str(out), "-o", str(again), "--intensity-scale", "3")  # our extras hold the preset
    assert said.returncode == 0 and "--intensity-scale is not applied" in said.stderr, said.stderr
    assert again.read_text() == doubled.read_text()
    assert_one_line_error(run("import", str(out), "-o", str(again), "--intensity-scale", "0"), "--intensity-scale")


def test_errors_are_one_line_and_keep_the_old_file(tmp_path: Path):
    broken = tmp_path / "broken.glb"
    broken.write_bytes(b"glTF\x02\x00\x00\x00\xff\x00\x00\x00" + b"\x00" * 20)
    out = tmp_path / "out.json"
    out.write_text("previous")
    assert_one_line_error(run("import", str(broken), "-o", str(out)), "broken.glb", "truncated GLB")
    assert out.read_text() == "previous"
    assert_one_line_error(run("import", str(tmp_path / "none.gltf"), "-o", str(out)), "none.gltf", "cannot read")
    assert_one_line_error(run("import", str(broken), "-o", str(tmp_path / "out.txt")), ".json")
    assert_one_line_error(run("export", str(TUTORIAL), "-o", str(tmp_path / "x.obj")), "OUT.gltf")
    assert_one_line_error(run("export", str(TUTORIAL)), "--to cpp|glsl")
    assert_one_line_error(run("export", str(TUTORIAL), "--to", "cpp", "--match-at", "2"), "glTF only")
    assert_one_line_error(run("export", str(TUTORIAL), "--to", "java"), "invalid choice")
    assert_one_line_error(run("export", str(TUTORIAL), "-o", str(tmp_path / "x.glb"), "--match-at", "-1"), "> 0")


def test_figures_print_both_models_and_draw_the_plot(tmp_path: Path, capsys):
    assert figures_main(["--plot", str(tmp_path / "falloff.png")]) == 0
    table = capsys.readouterr().out
    assert "| tutorial20 | orange (+1 alike) | 1.428 | 1265 | 0.4545 | 0.4545 | 0.3333 | 0.01818 | 0.1667 |" in table
    assert (tmp_path / "falloff.png").stat().st_size > 10_000


def test_a_bad_preset_is_named_by_its_file(tmp_path: Path, capsys):
    from lighteditor.cli.commands import main

    notgltf = tmp_path / "notgltf.gltf"
    notgltf.write_text('{"version": 1}')
    glb = tmp_path / "x.glb"
    assert main(["export", str(TUTORIAL), "-o", str(glb)]) == 0
    for argv in (["export", str(notgltf), "-o", str(tmp_path / "old.glb")],
                 ["import", str(glb), "-o", str(tmp_path / "x.json"), "--ground-like", str(notgltf)]):
        capsys.readouterr()
        assert main(argv) == 1
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith(f"lighteditor: {notgltf}: preset: missing required key"), err


def test_a_huge_foreign_intensity_names_the_gltf_light(tmp_path: Path, capsys):
    import json

    from lighteditor.cli.commands import main

    scene = tmp_path / "huge.gltf"
    scene.write_text(json.dumps({
        "asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}],
        "nodes": [{"extensions": {"KHR_lights_punctual": {"light": 0}}}],
        "extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 1e300}]}}}))
    assert main(["import", str(scene), "-o", str(tmp_path / "huge.json")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "huge.gltf: extensions.KHR_lights_punctual.lights[0].intensity: must be <=" in err[0], err
    assert not (tmp_path / "huge.json").exists()


def test_code_is_not_written_into_a_gltf_file(tmp_path: Path, capsys):
    from lighteditor.cli.commands import main

    for target in ("cpp", "glsl"):
        out = tmp_path / f"x.{'glb' if target == 'cpp' else 'gltf'}"
        assert main(["export", str(TUTORIAL), "--to", target, "-o", str(out)]) == 1
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("lighteditor: --output: --to ") and "not glTF" in err[0], err
        assert not out.exists()
    # nor into the other language's file (C++ went into x.glsl without a word); a .h may hold either
    for target, name in (("cpp", "x.glsl"), ("glsl", "x.cpp")):
        assert main(["export", str(TUTORIAL), "--to", target, "-o", str(tmp_path / name)]) == 1
        assert "names the other language" in capsys.readouterr().err
        assert not (tmp_path / name).exists()
    assert main(["export", str(TUTORIAL), "--to", "glsl", "-o", str(tmp_path / "x.h")]) == 0


def test_export_never_writes_over_the_preset_or_a_file_of_another_kind(tmp_path: Path, capsys):
    from lighteditor.cli.commands import main

    preset, other = tmp_path / "self.json", tmp_path / "keep.json"
    preset.write_bytes(TUTORIAL.read_bytes())
    other.write_text("{}")
    # code never goes into the preset itself, or any .json, without a word: the preset would not load again
    for target, out, why in (("cpp", preset, "is the preset being exported"), ("glsl", other, "give a "),
                             ("cpp", tmp_path / "lights.txt", "give a ")):
        assert main(["export", str(preset), "--to", target, "-o", str(out)]) == 1
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and why in err[0], err
    assert preset.read_bytes() == TUTORIAL.read_bytes() and other.read_text() == "{}"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.json", "self.json"]
    named_gltf = tmp_path / "scene.gltf"  # a preset may have any name; glTF export must not replace it
    named_gltf.write_bytes(TUTORIAL.read_bytes())
    assert main(["export", str(named_gltf), "-o", str(tmp_path / "." / "scene.gltf")]) == 1
    assert "is the preset being exported" in capsys.readouterr().err
    assert named_gltf.read_bytes() == TUTORIAL.read_bytes()
    for name, to in (("scene.html", "html"), ("scene.h", "cpp"), ("scene.glsl", "glsl")):  # every --to alike
        named = tmp_path / name
        named.write_bytes(TUTORIAL.read_bytes())
        assert main(["export", str(named), "--to", to, "-o", str(tmp_path / "." / name)]) == 1
        assert "is the preset being exported" in capsys.readouterr().err
        assert named.read_bytes() == TUTORIAL.read_bytes()


def test_ground_like_wins_over_our_own_files_ground(tmp_path: Path):
    from lighteditor.cli.commands import main
    from lighteditor.scene.presets import load_preset

    glb, out = tmp_path / "tutorial20.glb", tmp_path / "back.json"
    assert main(["export", str(TUTORIAL), "-o", str(glb)]) == 0
    studio = load_preset(presets_dir() / "studio.json")
    assert main(["import", str(glb), "-o", str(out), "--ground-like", str(presets_dir() / "studio.json")]) == 0
    back = load_preset(out)
    assert back.ground == studio.ground and back.material == studio.material
    assert back.ground != load_preset(TUTORIAL).ground
    assert back.point_lights == load_preset(TUTORIAL).point_lights


def test_import_writes_an_embedded_texture_beside_the_preset_and_never_over_a_file(tmp_path: Path, capsys):
    import json

    from lighteditor.cli.commands import main
    from lighteditor.scene.presets import load_preset

    folder = tmp_path / "tex"
    folder.mkdir()
    document = json.loads(TUTORIAL.read_text())
    document["ground"]["texture"] = "g.png"
    (folder / "tex.json").write_text(json.dumps(document))
    texture = Path(__file__).parents[2] / "docs" / "tutorial20.png"
    (folder / "g.png").write_bytes(texture.read_bytes())
    glb = tmp_path / "tex.glb"
    assert main(["export", str(folder / "tex.json"), "-o", str(glb)]) == 0
    (folder / "g.png").unlink()  # gone: the import takes the copy embedded in the file
    mine = folder / "back.ground.png"
    mine.write_bytes(b"the user's own file")  # replaced without a word
    for _ in range(2):  # a re-import finds its own copy and writes no third
        capsys.readouterr()
        assert main(["import", str(glb), "-o", str(folder / "back.json")]) == 0
        written = folder / "back.ground-2.png"
        assert Path(load_preset(folder / "back.json").ground.texture) == written.resolve()
    assert mine.read_bytes() == b"the user's own file" and written.read_bytes() == texture.read_bytes()
    assert "back.ground" not in capsys.readouterr().err  # the second time nothing was written
    assert sorted(p.name for p in folder.iterdir()) == ["back.ground-2.png", "back.ground.png", "back.json",
                                                        "tex.json"]
