"""The ways point lights reach the shader, each a `POINT_LIGHTS_IN_*` branch of lighting.fs.

- `uniforms`: the tutorial's method 1, one uniform per field per light;
- `arrays`: the tutorial's method 2, one array per field (a struct-of-arrays conversion);
- `block`: a std140 uniform block, one buffer write per frame (up to 64 KiB of lights);
- `texture`: three RGBA32F texels per light, no limit on the count.
"""

from __future__ import annotations

import moderngl
import numpy as np

from lighteditor.scene.light_table import LightTable

STD140_FLOATS_PER_LIGHT = 16  # PointLight in std140: Base (32 bytes), Position (16), Atten (16)
LIGHTS_PER_ROW = 1024  # texture storage: 3 texels each, 3072 texels per row
BLOCK_BINDING = 0


def capacity_for(count: int) -> int:
    """MAX_POINT_LIGHTS to compile with: a power of two, so adding lights rarely recompiles."""
    return 1 << max(count - 1, 0).bit_length()


def most_for_capacity(limit: int) -> int:
    """The most lights a storage holding `limit` can take: its arrays are compiled capacity_for(count) long, so
    the largest power of two within the limit (0 if none)."""
    return 1 << (limit.bit_length() - 1) if limit >= 1 else 0


def pack_std140(lights: LightTable, positions: np.ndarray) -> np.ndarray:
    """n x 16 float32 in the std140 layout of lighting.fs's PointLight."""
    packed = np.zeros((len(lights), STD140_FLOATS_PER_LIGHT), dtype=np.float32)
    packed[:, 0:3] = lights.color
    packed[:, 3] = lights.ambient_intensity
    packed[:, 4] = lights.diffuse_intensity
    packed[:, 8:11] = positions
    packed[:, 12] = lights.constant
    packed[:, 13] = lights.linear
    packed[:, 14] = lights.exp
    return packed


def pack_texels(lights: LightTable, positions: np.ndarray) -> np.ndarray:
    """rows x (3 * LIGHTS_PER_ROW) x 4 float32: (Color, Ka), (Position, Kd), (Kc, Kl, Ke, 0) per light."""
    n = len(lights)
    rows = max(1, -(-n // LIGHTS_PER_ROW))
    texels = np.zeros((rows * LIGHTS_PER_ROW, 3, 4), dtype=np.float32)
    texels[:n, 0, :3] = lights.color
    texels[:n, 0, 3] = lights.ambient_intensity
    texels[:n, 1, :3] = positions
    texels[:n, 1, 3] = lights.diffuse_intensity
    texels[:n, 2, 0] = lights.constant
    texels[:n, 2, 1] = lights.linear
    texels[:n, 2, 2] = lights.exp
    return texels.reshape(rows, 3 * LIGHTS_PER_ROW, 4)


class LightStorage:
    """Uploads the frame's lights to one program; `define` selects the matching shader branch."""

    name = ""
    define = ""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx

    def max_lights(self) -> int | None:
        """Most lights this storage can hold on this context, None if unlimited."""
        return None

    def defines(self, count: int) -> tuple[tuple[str, str], ...]:
        return ((self.define, "1"), ("MAX_POINT_LIGHTS", str(capacity_for(count))),
                ("LIGHTS_PER_ROW", str(LIGHTS_PER_ROW)))

    def upload(self, program: moderngl.Program, lights: LightTable, positions: np.ndarray) -> None:
        raise NotImplementedError

    def release(self) -> None:
        """Free the GL objects this storage made."""


class UniformStructs(LightStorage):
    """Method 1: as the tutorial does, each field of each light set through its own location."""

    name = "uniforms"
    define = "POINT_LIGHTS_IN_UNIFORMS"
    _FIELDS = (("Base.Color", "color"), ("Base.AmbientIntensity", "ambient_intensity"),
               ("Base.DiffuseIntensity", "diffuse_intensity"), ("Position", None),
               ("Atten.Constant", "constant"), ("Atten.Linear", "linear"), ("Atten.Exp", "exp"))

    def __init__(self, ctx: moderngl.Context) -> None:
        super().__init__(ctx)
        self._locations: dict[int, list[list[moderngl.Uniform | None]]] = {}

    def max_lights(self) -> int:
        # Mesa counts 11 components per light against the fragment shader's budget.
        return most_for_capacity(min(1024, (self.ctx.info["GL_MAX_FRAGMENT_UNIFORM_COMPONENTS"] - 64) // 11))

    def upload(self, program: moderngl.Program, lights: LightTable, positions: np.ndarray) -> None:
        locations = self._locations.get(program.glo)
        if locations is None or len(locations) < len(lights):
            # Looked up once per program, as the tutorial caches m_pointLightsLocation.
            capacity = capacity_for(len(lights))
            locations = [[program.get(f"gPointLights[{i}].{field}", None) for field, _ in self._FIELDS]
                         for i in range(capacity)]
            self._locations[program.glo] = locations
        columns = [positions.tolist() if attr is None else getattr(lights, attr).tolist()
                   for _, attr in self._FIELDS]
        for i in range(len(lights)):
            for uniform, column in zip(locations[i], columns, strict=True):
                if uniform is not None:
                    uniform.value = column[i]


class UniformArrays(LightStorage):
    """Method 2: one upload per field, after converting the array of structs to arrays."""

    name = "arrays"
    define = "POINT_LIGHTS_IN_ARRAYS"
    _FIELDS = (("gPointLightColor", "color", 3), ("gPointLightAmbientIntensity", "ambient_intensity", 1),
               ("gPointLightDiffuseIntensity", "diffuse_intensity", 1), ("gPointLightPosition", None, 3),
               ("gPointLightConstant", "constant", 1), ("gPointLightLinear", "linear", 1),
               ("gPointLightExp", "exp", 1))

    def max_lights(self) -> int:
        return UniformStructs.max_lights(self)  # type: ignore[arg-type]

    def upload(self, program: moderngl.Program, lights: LightTable, positions: np.ndarray) -> None:
        capacity = capacity_for(len(lights))
        for name, attr, width in self._FIELDS:
            uniform = program.get(name, None)
            if uniform is None:
                continue
            column = np.zeros((capacity, width), dtype=np.float32)
            column[: len(lights)] = (positions if attr is None else getattr(lights, attr)).reshape(-1, width)
            uniform.write(column.tobytes())


class UniformBlock(LightStorage):
    """A std140 block: the whole light list in one buffer write."""

    name = "block"
    define = "POINT_LIGHTS_IN_BLOCK"

    def __init__(self, ctx: moderngl.Context) -> None:
        super().__init__(ctx)
        self._buffer: moderngl.Buffer | None = None

    def max_lights(self) -> int:
        return most_for_capacity(self.ctx.info["GL_MAX_UNIFORM_BLOCK_SIZE"] // (4 * STD140_FLOATS_PER_LIGHT))

    def upload(self, program: moderngl.Program, lights: LightTable, positions: np.ndarray) -> None:
        size = capacity_for(len(lights)) * 4 * STD140_FLOATS_PER_LIGHT
        if self._buffer is None or self._buffer.size < size:
            self.release()
            self._buffer = self.ctx.buffer(reserve=size)
        if len(lights):
            self._buffer.write(pack_std140(lights, positions).tobytes())
        block = program.get("PointLightBlock", None)
        if block is not None:
            block.binding = BLOCK_BINDING
        self._buffer.bind_to_uniform_block(BLOCK_BINDING)

    def release(self) -> None:
        if self._buffer is not None:
            self._buffer.release()
            self._buffer = None


def block_holds(block: UniformBlock, count: int) -> bool:
    """upload=auto's rule (forward and culled): the uniform block while the lights fit in it, on llvmpipe about
    a fifth faster to read than the texture (a GL that reports no block size: always)."""
    return count <= (block.max_lights() or count)


class LightTexture(LightStorage):
    """A float texture read with texelFetch: no count limit (culled and deferred use it)."""

    name = "texture"
    define = "POINT_LIGHTS_IN_TEXTURE"
    unit = 1

    def __init__(self, ctx: moderngl.Context) -> None:
        super().__init__(ctx)
        self._texture: moderngl.Texture | None = None

    def upload(self, program: moderngl.Program, lights: LightTable, positions: np.ndarray) -> None:
        texels = pack_texels(lights, positions)
        size = (texels.shape[1], texels.shape[0])
        if self._texture is None or self._texture.size != size:
            self.release()
            self._texture = self.ctx.texture(size, 4, dtype="f4")
            self._texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self._texture.write(texels.tobytes())
        self._texture.use(self.unit)
        sampler = program.get("gPointLightTexels", None)
        if sampler is not None:
            sampler.value = self.unit

    def release(self) -> None:
        if self._texture is not None:
            self._texture.release()
            self._texture = None


STORAGES: dict[str, type[LightStorage]] = {
    cls.name: cls for cls in (UniformStructs, UniformArrays, UniformBlock, LightTexture)
}
