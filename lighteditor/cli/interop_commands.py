"""lighteditor export | import: the command line of the converters in lighteditor.interop.

Kept apart from cli.py so that cli.py only lists the subcommands; every failure is a PresetError (GltfError
is one), which cli.main reports in one line with a non-zero exit.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

from lighteditor.scene.model import Scene
from lighteditor.scene.presets import PresetError, load_preset, save_preset
from lighteditor.util.atomic import write_atomically
from lighteditor.util.errors import complain

CODE_TARGETS = ("cpp", "glsl")
TARGETS = (*CODE_TARGETS, "html")
GLTF_SUFFIXES = (".gltf", ".glb")


def add_parsers(commands: Any) -> None:
    export = commands.add_parser("export", help="write a preset as glTF 2.0 (.gltf or .glb), as code for the "
                                                "tutorial or as a web page")
    export.add_argument("preset", type=Path, help="a preset JSON file")
    export.add_argument("-o", "--output", type=Path, default=None, metavar="OUT",
                        help="OUT.gltf or OUT.glb; with --to, the code file or OUT.html (default: print it)")
    export.add_argument("--to", choices=TARGETS, default=None,
                        help="C++ setting tutorial 20's own variables, a block of GLSL constants, or one "
                             "self-contained HTML page drawing the preset with the tutorial's shader in WebGL2")
    export.add_argument("--match-at", type=_positive_float, default=None, metavar="D",
                        help="glTF: the distance where point light intensities match the tutorial's (default 1)")
    export.add_argument("--intensity-scale", type=_positive_float, default=None, metavar="S",
                        help="glTF: write intensities divided by S, the exposure `lighteditor import` printed, to "
                             "give a file its own units back (default 1); the file states S, so an import gives "
                             "the same preset back")
    imported = commands.add_parser("import", help="read a glTF 2.0 file's KHR_lights_punctual lights into a preset")
    imported.add_argument("scene", type=Path, metavar="SCENE", help="SCENE.gltf or SCENE.glb")
    imported.add_argument("-o", "--output", type=Path, required=True, metavar="PRESET.json")
    imported.add_argument("--ground-like", type=Path, default=None, metavar="PRESET",
                          help="take the ground, the material (and the camera if the file has none) from this preset")
    imported.add_argument("--intensity-scale", type=_positive_float, default=None, metavar="S",
                          help="multiply the file's glTF intensities by S (1 keeps the file's numbers); default: "
                               "the exposure that brings the brightest point of the ground to a summed light of 1")


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not 0.0 < value < float("inf"):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text!r}")
    return value


def _write(path: Path, data: bytes) -> None:
    try:
        write_atomically(path, data)
    except OSError as error:
        raise PresetError(str(path), f"cannot write: {error.strerror or error}") from None


def _load(path: Path) -> Scene:
    """load_preset, its error naming the file as `lighteditor validate` does."""
    try:
        return load_preset(path)
    except PresetError as error:
        if str(error).startswith(str(path)):
            raise
        raise PresetError(str(path), str(error)) from None


def cmd_export(args: argparse.Namespace) -> int:
    from lighteditor.interop.code_export import CPP_SUFFIXES, GLSL_SUFFIXES, cpp_code, glsl_code
    from lighteditor.interop.conversion import REFERENCE_DISTANCE
    from lighteditor.interop.gltf_export import export_gltf

    scene = _load(args.preset)
    if args.output is not None and args.output.resolve() == args.preset.resolve():
        # whatever its suffix (a preset may be named x.html or x.h): the preset is never written over
        raise PresetError("--output", f"{str(args.output)!r} is the preset being exported; choose another file")
    if args.to == "html":
        return _export_html(args, scene)
    if args.to is not None:
        for given, flag in ((args.match_at, "--match-at"), (args.intensity_scale, "--intensity-scale")):
            if given is not None:
                raise PresetError(flag, "applies to glTF only, not to --to code")
        if args.output is not None and args.output.suffix.lower() in GLTF_SUFFIXES:
            raise PresetError("--output", f"--to {args.to} writes code, not glTF: {str(args.output)!r} needs "
                                          "another suffix (or drop --to)")
        other = GLSL_SUFFIXES if args.to == "cpp" else tuple(set(CPP_SUFFIXES) - {".h"})  # a .h may hold GLSL
        language = "C++" if args.to == "cpp" else "GLSL"
        if args.output is not None and args.output.suffix.lower() in other:
            raise PresetError("--output", f"--to {args.to} writes {language}: {str(args.output)!r} names the other "
                                          "language (change --to or the suffix)")
        mine = CPP_SUFFIXES if args.to == "cpp" else (*GLSL_SUFFIXES, ".h")
        if args.output is not None and args.output.suffix.lower() not in mine:
            # any other name was written over: the preset itself, a .json beside it
            raise PresetError("--output", f"--to {args.to} writes {language}: give a {', '.join(mine)} file, not "
                                          f"{str(args.output)!r}")
        code = cpp_code(scene) if args.to == "cpp" else glsl_code(scene)
        if args.output is None:
            sys.stdout.write(code)
        else:
            _write(args.output, code.encode("utf-8"))
        return 0
    if args.output is None or args.output.suffix.lower() not in GLTF_SUFFIXES:
        raise PresetError("--output", "give -o OUT.gltf or -o OUT.glb, or --to cpp|glsl for code")
    reference = args.match_at or REFERENCE_DISTANCE
    if args.match_at is not None:  # the default's min(1, range/2) is the documented conversion: no warning
        _warn_where_the_match_moves(scene, reference)
    export_gltf(scene, args.output, reference, args.intensity_scale or 1.0)
    return 0


def _export_html(args: argparse.Namespace, scene: Scene) -> int:
    from lighteditor.interop.html_export import HTML_SUFFIXES, html_page

    for given, flag in ((args.match_at, "--match-at"), (args.intensity_scale, "--intensity-scale")):
        if given is not None:
            raise PresetError(flag, "applies to glTF only, not to --to html")
    if args.output is not None and args.output.suffix.lower() not in HTML_SUFFIXES:
        # any other name was written over: the preset itself, a .json beside it
        raise PresetError("--output", f"--to html writes a web page: give a .html or .htm file, not "
                                      f"{str(args.output)!r}")
    page = html_page(scene, file_name=args.preset.with_suffix(".json").name)
    if args.output is None:
        sys.stdout.write(page)
    else:
        _write(args.output, page.encode("utf-8"))
    return 0


def _warn_where_the_match_moves(scene: Scene, reference: float) -> None:
    """--match-at is kept within half each light's reach (conversion.match_distance): say so where it moved."""
    from lighteditor.interop.conversion import match_distance
    from lighteditor.scene.falloff import STEP_8BIT, light_radius

    moved = []
    for light in scene.point_lights:
        reach = light_radius(light, scene.material, STEP_8BIT)
        if math.isfinite(reach) and reach > 0.0 and match_distance(reach, reference) < reference:
            moved.append(f"{light.name or '(unnamed)'!r} at {match_distance(reach, reference):.4g}")
    if moved:
        more = f" and {len(moved) - 3} more" if len(moved) > 3 else ""
        print(f"lighteditor: warning: --match-at {reference:g} is past half the reach of {len(moved)} light(s); "
              f"they match at half their reach instead: {', '.join(moved[:3])}{more}", file=sys.stderr)


def cmd_import(args: argparse.Namespace) -> int:
    from lighteditor.interop.gltf_import import import_gltf, texture_beside

    if args.output.suffix.lower() != ".json":
        raise PresetError("--output", f"the preset must be a .json file, got {str(args.output)!r}")
    ground_like = _load(args.ground_like) if args.ground_like is not None else None
    result = import_gltf(args.scene, ground_like, intensity_scale=args.intensity_scale)
    for note in result.notes:
        complain(f"note: {note}")
    for warning in result.warnings:
        complain(f"warning: {warning}")
    if result.texture_png is not None:
        texture = texture_beside(args.output, result.texture_png)
        if not texture.exists():
            _write(texture, result.texture_png)
            complain(f"note: the ground's embedded texture is written to {texture}")
        result.scene = replace(result.scene, ground=replace(result.scene.ground, texture=texture.resolve()))
    save_preset(result.scene, args.output)
    return 0

