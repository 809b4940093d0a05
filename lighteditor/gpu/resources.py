"""GL objects shared by the methods, made once and kept: programs, ground textures and meshes."""

from __future__ import annotations

from pathlib import Path

import moderngl
import numpy as np

from lighteditor.gpu.programs import Defines, ShaderLibrary, compile_program
from lighteditor.maths.adaptive_mesh import uniform_triangles
from lighteditor.scene.model import CHECKER, Ground
from lighteditor.scene.textures import TextureError, ground_image

CLEAR_COLOR = (0.0, 0.0, 0.0, 0.0)  # the tutorial clears to black (the renderer before every frame)


def nearest_texture(ctx: moderngl.Context, size: tuple[int, int], components: int, dtype: str = "f4",
                    data: bytes | None = None) -> moderngl.Texture:
    """A texture that is read texel by texel (texelFetch) or drawn into, never filtered (an integer one cannot be)."""
    texture = ctx.texture(size, components, data, dtype=dtype)
    texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
    return texture


def ground_mesh_data(size: tuple[float, float], cells: int) -> tuple[np.ndarray, np.ndarray]:
    """The ground in its own frame (x 0..w, z 0..d, y 0) as cells x cells quads.

    Interleaved Position (3), TexCoord (2), Normal (3) floats, and triangle indices wound
    counter-clockwise seen from +y, so that culling back faces keeps the top side.
    """
    width, depth = size
    steps = np.linspace(0.0, 1.0, cells + 1)
    u, v = np.meshgrid(steps, steps, indexing="xy")  # row = z step, column = x step
    vertices = np.zeros((cells + 1, cells + 1, 8), dtype=np.float32)
    vertices[..., 0] = u * width
    vertices[..., 2] = v * depth
    vertices[..., 3] = u
    vertices[..., 4] = v
    vertices[..., 6] = 1.0
    # The triangles adaptive_mesh.check_uniform checks: (a, c, b), (b, c, d) per cell, a=(x,z) b=(x+1,z) c=(x,z+1)
    triangles = uniform_triangles(cells)
    return vertices.reshape(-1, 8), (triangles[..., 1] * (cells + 1) + triangles[..., 0]).astype(np.int32).ravel()


class GpuResources:
    """Caches keyed by what the object depends on; the editor's hot reload clears the programs."""

    def __init__(self, ctx: moderngl.Context, shader_dir: Path | None = None) -> None:
        self.ctx = ctx
        self.shaders = ShaderLibrary(shader_dir)
        self._programs: dict[tuple[str, str, Defines], moderngl.Program] = {}
        self._textures: dict[tuple, moderngl.Texture] = {}
        self._meshes: dict[tuple, tuple[moderngl.Buffer, moderngl.Buffer, int]] = {}
        self._vertex_arrays: dict[tuple, moderngl.VertexArray] = {}
        self._parking: moderngl.Framebuffer | None = None

    def program(self, vertex: str, fragment: str, defines: Defines = ()) -> moderngl.Program:
        key = (vertex, fragment, defines)
        program = self._programs.get(key)
        if program is None:
            program = compile_program(self.ctx, vertex, fragment, defines, self.shaders)
            self._programs[key] = program
        return program

    def replace_programs(self, programs: dict[tuple[str, str, Defines], moderngl.Program],
                         shaders: ShaderLibrary | None = None) -> None:
        """Swap in freshly compiled programs (hot reload), dropping the old ones and their arrays."""
        if shaders is not None:
            self.shaders = shaders
        for program in self._programs.values():
            program.release()
        for vao in self._vertex_arrays.values():
            vao.release()
        self._vertex_arrays.clear()
        self._programs = dict(programs)

    def program_keys(self) -> list[tuple[str, str, Defines]]:
        return list(self._programs)

    def ground_texture(self, ground: Ground) -> moderngl.Texture:
        key = _texture_key(ground)
        texture = self._textures.get(key)
        if texture is None:
            image = ground_image(ground)
            limit = int(self.ctx.info["GL_MAX_TEXTURE_SIZE"]) or image.shape[1]  # 0: not reported
            if max(image.shape[:2]) > limit:  # images.MAX_SIDE fits every GL 3.3 driver seen; ask anyway
                raise TextureError(f"the ground texture is {image.shape[1]} x {image.shape[0]} pixels; this GL "
                                   f"takes at most {limit} a side")
            texture = self.ctx.texture((image.shape[1], image.shape[0]), 3, np.ascontiguousarray(image).tobytes())
            # As the tutorial: GL_LINEAR both ways, no mipmaps; clamped so that the quad's edges
            # do not blend with the opposite side.
            texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
            texture.repeat_x = texture.repeat_y = False
            self._textures[key] = texture
        return texture

    def ground_vertex_array(self, program: moderngl.Program, size: tuple[float, float],
                            cells: int) -> moderngl.VertexArray:
        mesh_key = (tuple(size), cells)
        mesh = self._meshes.get(mesh_key)
        if mesh is None:
            vertices, indices = ground_mesh_data(size, cells)
            mesh = (self.ctx.buffer(vertices.tobytes()), self.ctx.buffer(indices.tobytes()), len(indices))
            self._meshes[mesh_key] = mesh
        key = (program.glo, mesh_key)
        vao = self._vertex_arrays.get(key)
        if vao is None:
            vbo, ibo, _ = mesh
            layout = [(vbo, *vertex_format(program))]
            vao = self.ctx.vertex_array(program, layout, index_buffer=ibo, index_element_size=4)
            self._vertex_arrays[key] = vao
        return vao

    def fullscreen_array(self, program: moderngl.Program) -> moderngl.VertexArray:
        """fullscreen.vs's triangle for `program` (no buffers: it comes from gl_VertexID), made once."""
        key = (program.glo, "fullscreen")
        vao = self._vertex_arrays.get(key)
        if vao is None:
            vao = self._vertex_arrays[key] = self.ctx.vertex_array(program, [])
        return vao

    def park(self) -> None:
        """Bind a 1 x 1 framebuffer kept for this: moderngl restores the framebuffer it last bound after a read,
        and binding a released one is GL_INVALID_OPERATION, so a framebuffer is released only while unbound."""
        if self._parking is None:
            self._parking = self.ctx.simple_framebuffer((1, 1))
        self._parking.use()

    def start_queued(self) -> None:
        """Have the GL start on the draws queued so far, while the CPU goes on. llvmpipe rasterises a framebuffer's
        draws only when a later operation finds another framebuffer bound (binding it alone does not), and
        moderngl has no glFlush: a clear of the 1 x 1 parking framebuffer is that operation."""
        self.park()
        assert self._parking is not None
        self._parking.clear()

    def release(self) -> None:
        if self._parking is not None:
            self.ctx.detect_framebuffer(0).use()  # as park() says: never release the bound one
            self._parking.release()
            self._parking = None
        self.replace_programs({})
        for texture in self._textures.values():
            texture.release()
        for vbo, ibo, _ in self._meshes.values():
            vbo.release()
            ibo.release()
        self._textures.clear()
        self._meshes.clear()


def vertex_format(program: moderngl.Program) -> tuple[str, ...]:
    """moderngl's format for Position, TexCoord, Normal, padding over those the compiler removed."""
    parts, names = [], []
    for name, width in (("Position", 3), ("TexCoord", 2), ("Normal", 3)):
        if name in program:
            parts.append(f"{width}f")
            names.append(name)
        else:
            parts.append(f"{width}x4")
    return (" ".join(parts), *names)


def _texture_key(ground: Ground) -> tuple:
    if ground.texture is None or ground.texture == CHECKER:
        return (ground.texture,)
    path = Path(ground.texture)
    stat = path.stat()
    return (str(path), stat.st_mtime_ns, stat.st_size)
