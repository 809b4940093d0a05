"""The interface every rendering method implements (see lighteditor.gpu.registry for how one is added)."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the interface names these types; importing it loads no GL
    import moderngl

    from lighteditor.gpu.frame import FrameInputs
    from lighteditor.gpu.options import RenderOptions
    from lighteditor.gpu.resources import GpuResources
    from lighteditor.scene.model import Scene

MethodLookup = Callable[[str], "Method"]  # the renderer's method(name): made on first use, kept


class Method(ABC):
    """One way to draw the scene. A Renderer makes each method once per GL context, on first use, keeps it
    and releases it with the context (or when the shaders are reloaded: programs are cached per method)."""

    def __init__(self, gpu: GpuResources, methods: MethodLookup) -> None:
        self.gpu = gpu
        self.methods = methods  # the renderer's other methods, for a method that hands a frame on (auto)

    @abstractmethod
    def draw(self, scene: Scene, frame: FrameInputs, target: moderngl.Framebuffer,
             options: RenderOptions) -> None:
        """Draw the ground into `target`, already bound, cleared and sized; `options.method` names this method
        and its settings are attributes (`options.eps`)."""

    def release(self) -> None:  # noqa: B027 - optional: a method without GL objects of its own skips it
        """Free this method's GL objects (programs belong to GpuResources and are freed there)."""
