"""Offscreen video of an execution (``--video OUT.mp4``); headless with ``MUJOCO_GL=egl``."""

from __future__ import annotations

import os

import numpy as np


class VideoRecorder:
    """Renders a frame every ``1 / fps`` simulated seconds and writes an MP4 on :meth:`close`."""

    def __init__(
        self,
        model,
        data,
        path: str | os.PathLike,
        *,
        fps: int = 30,
        width: int = 640,
        height: int = 480,
        camera: str | int = -1,
    ) -> None:
        os.environ.setdefault("MUJOCO_GL", "egl")
        import mujoco

        self.model, self.data, self.path, self.fps = model, data, str(path), fps
        self.renderer = mujoco.Renderer(model, height=height, width=width)
        self.camera = camera
        self.frames: list[np.ndarray] = []
        self._next = 0.0
        self._time = 0.0

    def on_tick(self, context, state) -> None:
        now = context.plant.time
        if now + 1e-9 >= self._next:
            self._next = now + 1.0 / self.fps
            self.renderer.update_scene(self.data, camera=self.camera)
            self.frames.append(self.renderer.render().copy())

    def close(self) -> None:
        import imageio.v2 as imageio

        if self.frames:
            imageio.mimwrite(self.path, self.frames, fps=self.fps, macro_block_size=1)
        self.renderer.close()
