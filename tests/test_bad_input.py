"""Every class of bad input found so far gets one line naming the file or field, and a non-zero exit: ground
textures (damaged, truncated, bombs, folders, links), preset files (encodings, sizes, nesting, misspelt keys) and
command-line arguments. Good PNGs of every colour type and bit depth load with the right colours."""

from __future__ import annotations

import json
import struct
import zlib
from pathlib import Path

import numpy as np
import pytest

from lighteditor.cli.commands import main
from lighteditor.scene.presets import PresetError, load_preset
from lighteditor.scene.textures import TextureError, load_png
from lighteditor.util.errors import RenderError
from lighteditor.util.images import MAX_SIDE, encode_png, read_png
from lighteditor.util.resources import default_preset

pytestmark = pytest.mark.gl  # render runs the GL path
TUTORIAL = json.loads(default_preset().read_text())


def raw_png(width: int, height: int, depth: int, colour_type: int, rows: list[bytes] | None = None) -> bytes:
    """A PNG written by hand, for what Pillow will not write (16-bit RGB, 40000 x 40000 of 1 bit)."""
    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    channels = {0: 1, 2: 3, 4: 2, 6: 4}[colour_type]
    row = b"\0" + bytes(-(-width * channels * depth // 8))
    compressor = zlib.compressobj(9)
    data = b"".join(compressor.compress(r) for r in (rows or [row] * height)) + compressor.flush()
    header = struct.pack(">IIBBBBB", width, height, depth, colour_type, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", data) + chunk(b"IEND", b"")


GOOD = encode_png((np.random.default_rng(1).random((48, 48, 3)) * 255).astype(np.uint8))


def textured_preset(folder: Path, texture: str, data: bytes | None = None) -> Path:
    if data is not None:
        (folder / texture).write_bytes(data)
    doc = json.loads(json.dumps(TUTORIAL))
    doc["ground"]["texture"] = texture
    path = folder / "preset.json"
    path.write_text(json.dumps(doc))
    return path


def one_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


def broken(data: bytes, at: int) -> bytes:
    return data[:at] + bytes(20) + data[at + 20:]


BAD_TEXTURES = [  # (name, file bytes or a maker, words of the one-line message)
    ("truncated", GOOD[: len(GOOD) // 2], "cannot decode"),
    ("corrupt", broken(GOOD, 60), "cannot decode"),
    ("header only", GOOD[:20], "damaged PNG file"),
    ("empty", b"", "is empty"),
    ("gif", b"GIF89a" + bytes(40), "is not a PNG file"),
    ("zero size", raw_png(0, 0, 8, 2, rows=[]), "0 x 0"),
    ("bomb", raw_png(40000, 40000, 1, 0), "is 40000 x 40000 pixels; textures are limited to 8192 x 8192"),
    ("wide", raw_png(MAX_SIDE + 1, 2, 1, 0), f"is {MAX_SIDE + 1} x 2 pixels"),
]


@pytest.mark.parametrize(("name", "data", "words"), BAD_TEXTURES, ids=[b[0] for b in BAD_TEXTURES])
def test_bad_textures_are_one_line_from_validate_and_render(name, data, words, tmp_path, capsys):
    preset = textured_preset(tmp_path, "ground.png", data)
    assert main(["validate", str(preset)]) == 1
    err = one_line(capsys)
    assert err.startswith(f"{preset}: ground.texture: ") and words in err
    out = tmp_path / "out.png"
    out.write_bytes(b"previous")
    assert main(["render", str(preset), "-o", str(out), "--size", "32x20"]) == 1
    assert words in one_line(capsys)
    assert out.read_bytes() == b"previous"
    with pytest.raises(TextureError, match=r"ground\.png"):
        load_png(tmp_path / "ground.png")


def test_the_bomb_is_refused_before_decoding(tmp_path):
    """40000 x 40000 of 1 bit is 190 KB on disk and 4.8 GB as RGB: the header alone decides."""
    path = tmp_path / "bomb.png"
    path.write_bytes(raw_png(40000, 40000, 1, 0))
    assert path.stat().st_size < 250_000
    with pytest.raises(RenderError, match="limited to 8192 x 8192"):
        read_png(path)


def test_texture_paths_that_are_not_files(tmp_path, capsys):
    (tmp_path / "folder.png").mkdir()
    (tmp_path / "loop.png").symlink_to("loop.png")
    (tmp_path / "dangling.png").symlink_to("nowhere.png")
    cases = {"folder.png": "is a folder", "loop.png": "Too many levels of symbolic links",
             "dangling.png": "no such file", "missing.png": "no such file", "x" * 300 + ".png": "too long",
             "a\u0000.png": "NUL character", "/dev/null.png": "no such file"}
    for texture, words in cases.items():
        preset = textured_preset(tmp_path, texture)
        assert main(["validate", str(preset)]) == 1
        err = one_line(capsys)
        assert "ground.texture: " in err and words in err, (texture, err)


def test_every_png_colour_type_and_depth_loads_with_its_colours(tmp_path):
    from PIL import Image

    def saved(name: str, image: Image.Image, **options: object) -> Path:
        path = tmp_path / name
        image.save(path, format="PNG", **options)
        return path

    rgb16 = tmp_path / "rgb16.png"
    rgb16.write_bytes(raw_png(3, 2, 16, 2, rows=[b"\0" + struct.pack(">HHH", 65535, 32896, 0) * 3] * 2))
    grey_alpha16 = tmp_path / "la16.png"
    grey_alpha16.write_bytes(raw_png(2, 2, 16, 4, rows=[b"\0" + struct.pack(">HH", 25700, 0) * 2] * 2))
    palette = Image.fromarray(np.array([[0, 1], [2, 3]], np.uint8), mode="P")
    palette.putpalette([10, 20, 30, 40, 50, 60, 70, 80, 90, 250, 240, 230])
    expected = {
        rgb16: (255, 128, 0),
        grey_alpha16: (100, 100, 100),
        saved("grey16.png", Image.fromarray(np.full((2, 2), 40000, np.uint16))): (156, 156, 156),
        saved("rgba.png", Image.new("RGBA", (2, 2), (200, 100, 50, 0))): (200, 100, 50),  # alpha is dropped
        saved("la.png", Image.new("LA", (2, 2), (77, 128))): (77, 77, 77),
        saved("one-bit.png", Image.new("1", (2, 2), 1)): (255, 255, 255),
        saved("palette.png", palette, transparency=0): None,
    }
    for path, colour in expected.items():
        image = load_png(path)
        assert image.dtype == np.uint8 and image.shape[2] == 3, path
        if colour is None:
            assert image.tolist() == [[[10, 20, 30], [40, 50, 60]], [[70, 80, 90], [250, 240, 230]]]
        else:
            assert (image == colour).all(), (path, image[0, 0])
        load_preset(textured_preset(tmp_path, path.name))  # validate decodes it: ok


def test_output_paths_that_would_lose_data(tmp_path, capsys):
    preset = textured_preset(tmp_path, "ground.png", GOOD)
    assert main(["render", str(preset), "-o", str(tmp_path / "ground.png"), "--size", "16x10"]) == 1
    assert f"{tmp_path / 'ground.png'} is the preset's ground texture; choose another output" in one_line(capsys)
    assert (tmp_path / "ground.png").read_bytes() == GOOD
    # --out-dir names the output after the preset, and a sequence after its frames: neither may land on it
    (tmp_path / "preset.png").write_bytes(GOOD)
    textured_preset(tmp_path, "preset.png")
    assert main(["render", str(preset), "--out-dir", str(tmp_path), "--size", "16x10"]) == 1
    assert "preset.png is the preset's ground texture" in capsys.readouterr().err.splitlines()[0]
    (tmp_path / "s_0001.png").write_bytes(GOOD)
    textured_preset(tmp_path, "s_0001.png")
    assert main(["render", str(preset), "-o", str(tmp_path / "s.png"), "--frames", "3", "--size", "16x10"]) == 1
    assert "s_0001.png is the preset's ground texture" in one_line(capsys)
    assert [p.read_bytes() for p in (tmp_path / "preset.png", tmp_path / "s_0001.png")] == [GOOD, GOOD]
    assert not (tmp_path / "s_0000.png").exists()  # refused before anything rendered
    textured_preset(tmp_path, "ground.png")
    (tmp_path / "link.png").symlink_to("ground.png")  # an output that links to the texture
    assert main(["render", str(preset), "-o", str(tmp_path / "link.png"), "--size", "16x10"]) == 1
    assert "link.png is the preset's ground texture" in one_line(capsys)
    textured_preset(tmp_path, "link.png")  # a texture named by a link: the link is what the preset reads
    assert main(["render", str(preset), "-o", str(tmp_path / "ground.png"), "--size", "16x10"]) == 1
    assert "ground.png is the preset's ground texture" in one_line(capsys)
    assert (tmp_path / "link.png").is_symlink() and (tmp_path / "ground.png").read_bytes() == GOOD
    textured_preset(tmp_path, "ground.png")
    (tmp_path / "folder.png").mkdir()
    assert main(["render", str(preset), "-o", str(tmp_path / "folder.png"), "--size", "16x10"]) == 2
    assert "it is a folder" in one_line(capsys)
    (tmp_path / "file").write_text("x")
    assert main(["render", str(preset), "-o", str(tmp_path / "file" / "x.png")]) == 2
    assert "does not exist" in one_line(capsys)
    assert main(["render", str(preset), "-o", "/proc/x.png", "--size", "16x10"]) == 1  # a folder nothing is made in
    assert "cannot write '/proc/x.png'" in one_line(capsys)  # the file asked for, not the temporary beside it


@pytest.mark.parametrize(("size", "words"), [
    ("9000x9000", "81,000,000 pixels; at most 67,108,864"), ("8193x8193", "67,125,249 pixels; at most 67,108,864"),
    ("16385x10", "1..16384"), ("-5x10", "expected one argument"),
    ("=-5x10", "must look like"), ("10x", "must look like")])
def test_sizes_beyond_what_a_render_can_hold(size, words, capsys):
    size_args = [f"--size{size}"] if size.startswith("=") else ["--size", size]
    assert main(["render", str(default_preset()), "-o", "never.png", *size_args]) == 2
    assert words in one_line(capsys)


def test_the_renderer_refuses_sizes_the_gl_cannot_hold(renderer):
    scene = load_preset(default_preset())
    for size in ((0, 10), (10, -1), (100_000, 4)):
        with pytest.raises(RenderError, match="this GL takes 1 to"):
            renderer.render(scene, size)


BAD_FILES = [  # (name, bytes, words): preset files that are not presets
    ("empty", b"", "not valid JSON"),
    ("latin-1", json.dumps(TUTORIAL).replace('"name": "', '"name": "\xe9', 1).encode("latin-1"),
     "not UTF-8 text: byte 0xe9"),
    ("utf-16", json.dumps(TUTORIAL).encode("utf-16"), "not UTF-8 text"),
    ("big integer", json.dumps(TUTORIAL).replace('"version": 1', '"version": 1' + "0" * 5000).encode(),
     "Exceeds the limit (4300 digits)"),
    ("nested", json.dumps({**TUTORIAL, "name": [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[["x"]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]}
                          ).encode(), "nested more than 32 levels deep"),
    ("odd key", json.dumps({**TUTORIAL, "a\nb": 1}).encode(), "preset: unknown key 'a\\nb'"),
    ("odd key, odd value", json.dumps({**TUTORIAL, "a\nb": float("nan")}).encode(),
     'preset["a\\nb"]: NaN is not allowed'),
]


@pytest.mark.parametrize(("name", "data", "words"), BAD_FILES, ids=[b[0] for b in BAD_FILES])
def test_preset_files_that_are_not_presets(name, data, words, tmp_path, capsys):
    path = tmp_path / "bad.json"
    path.write_bytes(data)
    assert main(["validate", str(path)]) == 1
    err = one_line(capsys)
    assert err.startswith(f"{path}: ") and words in err, err


def test_a_percent_in_a_presets_name_is_literal_in_its_outputs(tmp_path, capsys):
    # --out-dir names the outputs after the preset, as it is: a % there is no frame-number field ("50%" failed
    # naming an --output '50%.png' never given, "a%d" wrote a0.png, a1.png)
    for stem in ("50%", "a%d", "p%%"):
        (tmp_path / f"{stem}.json").write_text(json.dumps(TUTORIAL))
        assert main(["render", str(tmp_path / f"{stem}.json"), "--out-dir", str(tmp_path / "seq"), "--frames", "2",
                     "--size", "32x20"]) == 0, capsys.readouterr().err
        assert main(["render", str(tmp_path / f"{stem}.json"), "--out-dir", str(tmp_path / "still"),
                     "--size", "32x20"]) == 0, capsys.readouterr().err
    assert sorted(p.name for p in (tmp_path / "seq").iterdir()) == [
        "50%_0000.png", "50%_0001.png", "a%d_0000.png", "a%d_0001.png", "p%%_0000.png", "p%%_0001.png"]
    assert sorted(p.name for p in (tmp_path / "still").iterdir()) == ["50%.png", "a%d.png", "p%%.png"]
    assert "Traceback" not in capsys.readouterr().err


def test_preset_paths_that_are_not_files(tmp_path, capsys):
    (tmp_path / "folder.json").mkdir()
    (tmp_path / "loop.json").symlink_to("loop.json")
    # validate takes a folder as its presets, as render does: an empty one has none
    for path, words in ((tmp_path / "folder.json", "folder has no .json presets"),
                        (tmp_path / "loop.json", "symbolic links"),
                        (Path("/dev/zero"), "not a regular file"), (tmp_path / "absent.json", "No such file")):
        assert main(["validate", str(path)]) == 1
        assert words in one_line(capsys), path


def test_a_byte_order_mark_is_allowed(tmp_path):
    path = tmp_path / "bom.json"
    path.write_bytes(b"\xef\xbb\xbf" + default_preset().read_bytes())
    assert load_preset(path) == load_preset(default_preset())


@pytest.mark.parametrize(("key", "message"), [
    ("difuse_intensity", "unknown key 'difuse_intensity' (did you mean 'diffuse_intensity'?)"),
    ("Diffuse_Intensity", "unknown key 'Diffuse_Intensity' (did you mean 'diffuse_intensity'?)"),
    ("brightness", "unknown key 'brightness' (expected one of: name, enabled, color"),
])
def test_a_misspelt_required_key_is_named_with_the_key_it_resembles(key, message):
    from lighteditor.scene.presets import parse_preset

    doc = json.loads(json.dumps(TUTORIAL))
    light = doc["point_lights"][1]
    light[key] = light.pop("diffuse_intensity")
    with pytest.raises(PresetError) as caught:
        parse_preset(json.dumps(doc))
    assert caught.value.field == "point_lights[1]"
    assert message in caught.value.problem
    if key == "brightness":
        assert "(and missing required key 'diffuse_intensity')" in caught.value.problem


UNENCODABLE_NAMES = [("lone surrogate", '"\\ud800"', "lone surrogate"), ("NUL", '"a\\u0000b"', "NUL character")]


@pytest.mark.parametrize("label, name, words", UNENCODABLE_NAMES, ids=[n[0] for n in UNENCODABLE_NAMES])
@pytest.mark.parametrize("where", ["preset", "light"])
def test_names_that_cannot_be_saved_are_refused_alike_by_every_command(label, name, words, where, tmp_path, capsys):
    """Issue 24: a name of "\\ud800" passed validate and render, then crashed edit, export and save."""
    document = json.loads(json.dumps(TUTORIAL))
    text = json.dumps(document)
    if where == "preset":
        text = text.replace('"name": "', f'"name": {name}, "_x": "', 1).replace(', "_x": "', ', "_": "', 1)
        document = json.loads(text)
        document.pop("_")
    else:
        document["point_lights"][0]["name"] = json.loads(name)
    preset = tmp_path / "odd.json"
    preset.write_text(json.dumps(document), encoding="utf-8")  # json.dumps escapes: the file itself is UTF-8
    field = "name" if where == "preset" else "point_lights[0].name"
    for command in (["validate", str(preset)], ["render", str(preset), "-o", str(tmp_path / "o.png")],
                    ["export", str(preset), "-o", str(tmp_path / "o.glb")]):
        assert main(command) != 0, command
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and f"{field}: holds a" in err[0] and words in err[0], (command, err)
    with pytest.raises(PresetError, match=words):
        load_preset(preset)
    assert not (tmp_path / "o.png").exists() and not (tmp_path / "o.glb").exists()


def test_the_clipboard_has_a_preset_files_limits():
    """Issue 24: `[` x 100000 pasted as a light raised RecursionError out of the menu and the editor exited."""
    from lighteditor.interop.clipboard import light_from_text

    for text, words in (("[" * 100_000, "nested too deeply"), ("[" * 100_000 + "]" * 100_000, "nested too deeply"),
                        ("[" * 40 + "]" * 40, "nested more than 32 levels"), ("[" * 20 + "]" * 20, "not a JSON object"),
                        ('{"name": "\\ud800"}', "lone surrogate"), ("x" * 10, "not JSON")):
        with pytest.raises(PresetError, match=words) as caught:
            light_from_text(text)
        assert str(caught.value).startswith("light"), str(caught.value)


def test_hex_colours_say_what_is_wrong():
    from lighteditor.scene.colour import parse_hex, to_hex

    assert parse_hex("#FFF") == (1.0, 1.0, 1.0) and parse_hex("f80") == parse_hex("#ff8800")
    with pytest.raises(ValueError, match="alpha"):
        parse_hex("#ff800080")
    with pytest.raises(ValueError, match="#rrggbb or #rgb"):
        parse_hex("zzz")
    assert to_hex((float("nan"), 2.0, -1.0)) == "#00ff00"


def test_a_path_the_system_cannot_look_up_is_one_line():
    """Found by the hostile walk: a path with a NUL raised ValueError out of load_preset (compare's 'A from
    preset' would have ended the editor); a name too long is one line too."""
    for path, words in ((Path("a\0b.json"), "holds a NUL"), (Path("x" * 10_000 + ".json"), "too long")):
        with pytest.raises(PresetError, match=words):
            load_preset(path)
