"""`lighteditor export --to html` opened in a real browser (headless Chromium, its software WebGL2): the same
picture as `render --method forward`, the fragment's pinned moment, names kept as data, no network, the Download
preset round trip and the message past the lights the browser holds."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scene_edits import with_light, with_part

from lighteditor.bench.browser import Page
from lighteditor.gpu.options import RenderOptions
from lighteditor.maths.accuracy import interior
from lighteditor.maths.reference import ground_hits
from lighteditor.scene.camera import view_projection
from lighteditor.scene.generate import light_field, random_scene
from lighteditor.scene.model import Scene
from lighteditor.scene.presets import PresetError, load_preset, save_preset
from lighteditor.util.images import write_png
from lighteditor.util.resources import presets_dir
from tests.web.pages import canvas_pixels, open_scene

SIZE = (640, 400)
TIME = 2.0
PINNED = f"#t={TIME:g}&size={SIZE[0]}x{SIZE[1]}&paused"
SHIPPED = sorted(p for p in presets_dir().glob("*.json") if not p.name.endswith(".schema.json"))


def random_scenes(folder: Path) -> list[tuple[str, Scene]]:
    """Seeded random scenes (the generator the GPU tests use), one with a PNG ground of odd size."""
    scenes = [(f"random seed {seed}", random_scene(np.random.default_rng(seed), textured=seed % 2 == 0))
              for seed in (3, 8, 21, 40)]
    texture = folder / "odd.png"
    write_png(texture, np.random.default_rng(5).integers(0, 256, (23, 37, 3), dtype=np.uint8))
    png = random_scene(np.random.default_rng(11), textured=True)
    png = with_part(png, "ground", texture=texture)
    scenes.append(("random seed 11, a 37 x 23 PNG ground", png))
    return scenes


def worst_difference(page: Page, renderer, scene: Scene, size: tuple[int, int]) -> int:
    """The page at `size`, paused at TIME, against forward: the worst channel on the ground's interior, in steps."""
    web = canvas_pixels(page)
    desktop = renderer.render(scene, size, TIME, RenderOptions.of("forward"))
    inside = interior(ground_hits(scene, size).mask)
    assert inside.sum() > size[0] * size[1] / 20  # the ground is in view: a blank page cannot pass
    return int(np.abs(web.astype(int) - desktop.astype(int)).max(axis=2)[inside].max())


def test_every_preset_and_random_ones_match_forward_within_one_step(page: Page, renderer, tmp_path: Path):
    worst = {}
    for name, scene in [(path.stem, load_preset(path)) for path in SHIPPED] + random_scenes(tmp_path):
        open_scene(page, scene, tmp_path, PINNED)
        assert page.evaluate("[lighteditorPage.error, lighteditorPage.storage]") == [None, "block"], name
        worst[name] = worst_difference(page, renderer, scene, SIZE)
    print("worst difference (8-bit steps) on the ground's interior:", worst)
    assert all(steps <= 1 for steps in worst.values()), worst


def test_past_the_uniform_block_the_lights_go_in_a_float_texture(page: Page, renderer, tmp_path: Path):
    """1100 lights, past WebGL2's 64 KiB block here (1024): at 160 x 100, SwiftShader taking 12 s at 640 x 400."""
    scene = light_field(1100, light_range=3.0, seed=2, size=(20.0, 20.0))
    open_scene(page, scene, tmp_path, f"#t={TIME:g}&size=160x100&paused")
    assert page.evaluate("[lighteditorPage.error, lighteditorPage.storage]") == [None, "texture"]
    assert worst_difference(page, renderer, scene, (160, 100)) <= 1


def test_the_page_uses_the_camera_maths_of_lighteditor(page: Page, tmp_path: Path):
    scene = load_preset(presets_dir() / "grid64.json")
    open_scene(page, scene, tmp_path, PINNED)
    matrices = page.evaluate(f"lighteditorPage.matrices({SIZE[0]}, {SIZE[1]})")
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    expected = view_projection(scene.camera, SIZE, eye)  # camera-relative, as frame_inputs
    assert np.allclose(np.reshape(matrices["vp"], (4, 4)), expected, rtol=1e-12, atol=1e-12)


def test_the_fragment_pins_time_size_and_pause_and_play_moves_on(page: Page, tmp_path: Path):
    scene = load_preset(presets_dir() / "tutorial20-elevated.json")
    open_scene(page, scene, tmp_path, "#t=2&size=320x200&paused")
    first = canvas_pixels(page)
    assert first.shape == (200, 320, 3)
    time.sleep(0.3)
    assert np.array_equal(canvas_pixels(page), first)  # paused: the same moment
    assert page.evaluate("document.getElementById('time').value") == "2"
    page.evaluate("document.getElementById('time').value = '5'; "
                  "document.getElementById('time').dispatchEvent(new Event('input'))")
    assert not np.array_equal(canvas_pixels(page), first)  # the slider moves the lights
    page.click("#play")
    drawn = page.evaluate("lighteditorPage.drawn")
    page.wait_for(f"lighteditorPage.drawn > {drawn + 2}")  # playing: frames keep coming
    assert float(page.evaluate("document.getElementById('time').value")) > 5
    # a device scale of 2 keeps the pinned size in device pixels
    page.viewport(800, 600, scale=2.0)
    open_scene(page, scene, tmp_path, "#t=2&size=320x200&paused")
    assert page.evaluate("[document.getElementById('view').width, document.getElementById('view').clientWidth]") \
        == [320, 160]
    assert np.array_equal(canvas_pixels(page), first)
    # no fragment: the window's width at 16:10, playing
    page.viewport(1000, 700)
    open_scene(page, scene, tmp_path)
    width, height = page.evaluate("[document.getElementById('view').width, document.getElementById('view').height]")
    assert height == round(width * 10 / 16) and width > 300
    assert page.evaluate("document.getElementById('play').textContent") == "Pause"


def test_a_fragment_the_page_cannot_use_is_named_and_the_slider_keeps_to_the_time(page: Page, tmp_path: Path):
    scene = load_preset(presets_dir() / "tutorial20.json")
    open_scene(page, scene, tmp_path, "#t=abc&size=0x0&bogus&paused")
    shown = page.evaluate("document.getElementById('note').textContent")
    assert "t=abc: t is a time" in shown and "size=0x0: size is W x H" in shown and "bogus: not one of" in shown
    assert page.evaluate("document.getElementById('note').hidden") is False
    open_scene(page, scene, tmp_path, "#t=%32&paused")  # %-encoded: t=2
    assert page.evaluate("[document.getElementById('time').value, document.getElementById('note').hidden]") \
        == ["2", True]
    for pinned in (99999, -3):  # past the period, before 0: the slider and the text say the same moment
        open_scene(page, scene, tmp_path, f"#t={pinned}&size=32x20&paused")
        slider, text = page.evaluate("[document.getElementById('time').value, "
                                     "document.getElementById('time-text').textContent]")
        assert float(slider) == pinned and text == f"{pinned:.2f} s"
    # a size the browser's drawing buffer cannot hold: the canvas is the buffer's size, and the page says so
    open_scene(page, scene, tmp_path, "#size=8192x8192&paused")
    canvas, buffer = page.evaluate("[[document.getElementById('view').width, document.getElementById('view').height],"
                                   " lighteditorPage.buffer()]")
    assert canvas == buffer
    if buffer != [8192, 8192]:
        assert "this browser draws at most" in page.evaluate("document.getElementById('note').textContent")


# Names a preset may hold, each trying to run code: the page sets window.__injected if any of it runs.
HOSTILE = [
    "</script><script>window.__injected = 'script'</script>",
    "<img src=x onerror=\"window.__injected = 'img'\">",
    "\"'><svg onload=window.__injected='svg'>",
    "back\\slash \\\" \\u003c/script> \\n",
    "line\u2028separator\u2029paragraph ${window.__injected = 'template'} `",
    "<!-- <script>window.__injected = 'comment'</script>",
    "&lt;b&gt; &amp; ]]> \u00e9\u6f22\U0001f600",
]
UNSAVABLE = ["lone \ud800 surrogate", "nul \u0000 character"]  # the loader refuses them: a scene made in code


def test_names_are_data_never_markup_or_script(page: Page, tmp_path: Path):
    scene = load_preset(presets_dir() / "tutorial20.json")
    lights = scene.point_lights
    names = [*HOSTILE, *UNSAVABLE]
    scene = replace(scene, name=HOSTILE[0] + HOSTILE[1],
                    point_lights=[replace(lights[i % 2], name=name) for i, name in enumerate(names)])
    # what a file can hold goes through the loader; the two it refuses are tried as a scene in code
    saved = replace(scene, point_lights=scene.point_lights[: len(HOSTILE)])
    save_preset(saved, tmp_path / "hostile.json")
    assert [light.name for light in load_preset(tmp_path / "hostile.json").point_lights] == HOSTILE
    for name in UNSAVABLE:
        text = json.dumps({**json.loads((tmp_path / "hostile.json").read_text()), "name": name})
        (tmp_path / "unsavable.json").write_text(text)
        with pytest.raises(PresetError):
            load_preset(tmp_path / "unsavable.json")
    for named, fragment in ((saved, PINNED), (scene, "")):  # paused, and playing
        open_scene(page, named, tmp_path, fragment, name="hostile.html")
        expected = [light.name for light in named.point_lights]
        # compared in the page: a lone surrogate cannot cross the DevTools protocol's UTF-8 as it is
        seen = page.evaluate(f"""(() => {{ const names = {json.dumps(expected)}, title = {json.dumps(scene.name)};
            const options = [...document.querySelectorAll('#lights option')].map((o) => o.textContent);
            return {{
            injected: window.__injected === undefined ? null : String(window.__injected),
            violations: lighteditorPage.violations, error: lighteditorPage.error,
            scripts: document.scripts.length, markup: document.querySelectorAll('img, svg, b').length,
            options: options.length === names.length && options.every((text, i) => text === names[i]),
            chosen: document.getElementById('light-name').textContent === names[0],
            title: document.getElementById('title').textContent === title,
            tab: document.title === title + ' - lighteditor' }}; }})()""")
        assert seen["injected"] is None and seen["violations"] == [] and seen["error"] is None
        assert seen["scripts"] == 2 and seen["markup"] == 0  # the data block and the page's script, nothing else
        assert seen["options"] and seen["chosen"] and seen["title"] and seen["tab"]
    assert page.events("Runtime.exceptionThrown") == []


def test_the_page_fetches_nothing_and_its_policy_forbids_it(page: Page, tmp_path: Path):
    scene = load_preset(presets_dir() / "tutorial20.json")
    url = open_scene(page, scene, tmp_path)  # playing: frames, the texture, the panel all run
    page.click("#play")
    page.click("#view")
    time.sleep(0.3)
    requests = [event["params"]["request"]["url"] for event in page.events("Network.requestWillBeSent")]
    texture = page.evaluate("JSON.parse(document.getElementById('lighteditor-data').textContent).texture")
    # the page itself, and its own embedded texture decoded from a data: URI (no fetch leaves the page)
    assert [u for u in requests if u != texture] == [url]
    policy = page.evaluate("document.querySelector('meta[http-equiv=Content-Security-Policy]').content")
    assert "default-src 'none'" in policy and "unsafe" not in policy
    refused = page.evaluate("fetch('http://127.0.0.1:9/x').then(() => 'fetched', () => 'refused')")
    assert refused == "refused" and "connect-src" in page.evaluate("lighteditorPage.violations")


def test_download_preset_writes_what_validate_accepts_with_the_edits(page: Page, tmp_path: Path):
    downloads = tmp_path / "downloads"
    downloads.mkdir()
    scene = load_preset(presets_dir() / "tutorial20.json")
    open_scene(page, scene, tmp_path, PINNED, file_name="tutorial20.json")
    page.allow_downloads(downloads)
    # edits through the panel, as a user types them: the second light's linear attenuation, and values the format
    # refuses (marked, not kept): a constant of 0, a negative diffuse, a sun direction of zero, not a number
    typed = page.evaluate("""(() => { const select = document.getElementById('lights');
        select.value = '1'; select.dispatchEvent(new Event('change'));
        const type = (box, label, value, i = 0) => {
            const row = [...document.querySelectorAll(`#${box} label`)].find((l) => l.textContent === label);
            const field = row.querySelectorAll('input')[i];
            field.value = value; field.dispatchEvent(new Event('input'));
            return field.classList.contains('bad'); };
        return [type('light', 'linear', '0.25'), type('light', 'constant', '0'), type('light', 'diffuse', '-1'),
                type('sun', 'direction', '0', 0), type('sun', 'direction', '0', 1), type('sun', 'ambient', '1e39'),
                type('sun', 'diffuse', '')]; })()""")
    assert typed == [False, True, True, False, True, True, True]  # the sun's x of 0 leaves (0, -1, 0): kept
    page.click("#download")
    page.wait_download()
    saved = downloads / "tutorial20.json"
    checked = subprocess.run([sys.executable, "-m", "lighteditor", "validate", str(saved)], capture_output=True,
                             text=True, timeout=120)
    assert checked.returncode == 0, checked.stderr
    expected = with_light(scene, 1, attenuation=replace(scene.point_lights[1].attenuation, linear=0.25))
    expected = with_part(expected, "sun", direction=(0.0, -1.0, 0.0))
    assert load_preset(saved) == expected  # what `lighteditor edit` opens


def test_past_what_the_browser_holds_the_page_says_so(browser, tmp_path: Path):
    """The browser's limits lowered before the page runs (its block to 16 lights, its textures to 8 texels a
    side: 16 lights), grid64's 64 lights: the page draws nothing and says why."""
    tab = browser.page()
    lowered = """(() => { const real = WebGL2RenderingContext.prototype.getParameter;
        WebGL2RenderingContext.prototype.getParameter = function (name) {
            if (name === this.MAX_UNIFORM_BLOCK_SIZE) return 16 * 64;
            if (name === this.MAX_TEXTURE_SIZE) return 8;
            return real.call(this, name); }; })()"""
    tab.call("Page.addScriptToEvaluateOnNewDocument", {"source": lowered})
    try:
        open_scene(tab, load_preset(presets_dir() / "grid64.json"), tmp_path, PINNED)
        shown = tab.evaluate("[document.getElementById('message').textContent, "
                             "document.getElementById('message').hidden, lighteditorPage.error]")
        assert shown[0].startswith("64 point lights are more than this browser's WebGL2 holds (16 ")
        assert shown[1:] == [False, None]
        assert canvas_pixels(tab).max() == 0
        # muted down to the limit, the picture comes back and the message goes
        tab.evaluate("lighteditorPage.preset.point_lights.slice(16).forEach((l) => { l.enabled = false; }); "
                     "lighteditorPage.redraw()")
        assert tab.evaluate("document.getElementById('message').hidden") is True
        assert canvas_pixels(tab).max() > 0
    finally:
        browser.call("Target.closeTarget", {"targetId": tab.target})


def test_orbit_zoom_and_pan_move_the_presets_camera(page: Page, tmp_path: Path):
    scene = load_preset(presets_dir() / "tutorial20-elevated.json")
    open_scene(page, scene, tmp_path, PINNED)
    before = canvas_pixels(page)
    box = page.evaluate("(() => { const r = document.getElementById('view').getBoundingClientRect();"
                        " return [r.x + r.width / 2, r.y + r.height / 2]; })()")
    x, y = box
    for kind, dx in (("mousePressed", 0), ("mouseMoved", 40), ("mouseReleased", 40)):
        page.call("Input.dispatchMouseEvent", {"type": kind, "x": x + dx, "y": y, "button": "left",
                                               "buttons": 1, "clickCount": 1})
    page.call("Input.dispatchMouseEvent", {"type": "mouseWheel", "x": x, "y": y, "deltaX": 0, "deltaY": 100})
    camera = page.evaluate("lighteditorPage.preset.camera")
    target = np.asarray(scene.camera.target)
    distance = np.linalg.norm(np.asarray(scene.camera.position) - target)
    assert camera["target"] == list(scene.camera.target)  # orbit and zoom turn about the target
    assert math.isclose(np.linalg.norm(np.asarray(camera["position"]) - target), distance * math.exp(0.1),
                        rel_tol=1e-9)
    assert camera["position"][0] != scene.camera.position[0]
    assert not np.array_equal(canvas_pixels(page), before)
    for kind, dy in (("mousePressed", 0), ("mouseMoved", 30), ("mouseReleased", 30)):  # shift-drag: pan
        page.call("Input.dispatchMouseEvent", {"type": kind, "x": x, "y": y + dy, "button": "left", "buttons": 1,
                                               "clickCount": 1, "modifiers": 8})
    panned = page.evaluate("lighteditorPage.preset.camera")
    moved = np.asarray(panned["target"]) - np.asarray(camera["target"])
    assert np.linalg.norm(moved) > 0.1  # target and eye move together
    assert np.allclose(np.asarray(panned["position"]) - np.asarray(camera["position"]), moved, atol=1e-9)
