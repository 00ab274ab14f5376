"""Offscreen video of an execution (``mp-gym run --video OUT.mp4``), headless through EGL.

Each frame carries an overlay of the abstract state being executed (its primitive type and the
controller's phase) and the abstract event that led into it, and the video ends on a still of
the terminal state reached with the outcome. Text is drawn with Pillow (which matplotlib
requires); without it the frames are written bare.

:func:`offscreen_renderer` makes a ``mujoco.Renderer`` that works on a machine with no display
even when ``MUJOCO_GL`` was not set before MuJoCo was imported (it then uses EGL).
"""

from __future__ import annotations

import math
import os
import sys
from pathlib import Path

import numpy as np

from mp_gym.errors import MpGymError


def headless() -> bool:
    """Whether this is a Linux machine without a display (no window can open: no GLFW, no
    ``render_mode="human"``)."""
    return sys.platform.startswith("linux") and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    )


def prefer_egl() -> None:
    """Choose EGL for offscreen rendering on a display-less Linux machine, if nothing was chosen
    and MuJoCo is not imported yet (MuJoCo reads ``MUJOCO_GL`` once, at import)."""
    if headless() and "mujoco" not in sys.modules:
        os.environ.setdefault("MUJOCO_GL", "egl")


def _glfw_without_display():
    """MuJoCo's GL-context module when it chose GLFW (its default) on a machine that has no
    display, where GLFW cannot work; else None."""
    if not headless():
        return None
    try:
        from mujoco.rendering.classic import gl_context
    except ImportError:
        return None
    chosen = getattr(gl_context, "GLContext", None)
    return gl_context if getattr(chosen, "__module__", "").startswith("mujoco.glfw") else None


#: The process that first rendered through EGL. A process forked from it after that (the
#: Linux default of ``multiprocessing``, and so of Gymnasium's async vector envs) inherits the
#: driver's state, and its first EGL call blocks forever.
_egl_pid: int | None = None


def _refuse_forked_egl() -> None:
    if _egl_pid is not None and _egl_pid != os.getpid():
        raise MpGymError(
            f"offscreen rendering in a process forked from one that had already rendered through "
            f"EGL (pid {_egl_pid}) would hang: start the workers with the 'spawn' or "
            "'forkserver' context, e.g. gym.make_vec(..., vectorization_mode='async', "
            "vector_kwargs={'context': 'spawn'}), or render in the parent only after they start"
        )


def offscreen_renderer(model, height: int, width: int):
    """A ``mujoco.Renderer`` of ``height`` x ``width`` pixels; grows the model's offscreen buffer
    if it is smaller, and falls back to EGL on a display-less machine where MuJoCo was imported
    with its default (GLFW) backend. Refused (an error, not a hang) in a process forked from one
    that had rendered through EGL."""
    global _egl_pid
    prefer_egl()
    import mujoco

    _refuse_forked_egl()
    vis = model.vis.global_
    vis.offwidth, vis.offheight = max(vis.offwidth, width), max(vis.offheight, height)
    gl_context = _glfw_without_display()
    if gl_context is not None:
        try:
            from mujoco.egl import GLContext as EglContext
        except (ImportError, AttributeError, OSError):
            pass
        else:
            chosen = gl_context.GLContext
            gl_context.GLContext = EglContext
            try:
                renderer = mujoco.Renderer(model, height=height, width=width)
            except Exception as exc:
                raise _no_gl(exc) from None
            finally:
                gl_context.GLContext = chosen
            _egl_pid = _egl_pid or os.getpid()
            return renderer
    try:
        renderer = mujoco.Renderer(model, height=height, width=width)
    except Exception as exc:
        raise _no_gl(exc) from None
    if os.environ.get("MUJOCO_GL", "").lower() == "egl":
        _egl_pid = _egl_pid or os.getpid()
    return renderer


def software_gl(renderer) -> bool | None:
    """Whether ``renderer`` draws through a software OpenGL (Mesa llvmpipe, softpipe, swrast),
    where shadows cost ~10x a frame; None when it cannot be told. Renders one frame."""
    try:
        renderer.render()
        from OpenGL import GL

        name = (GL.glGetString(GL.GL_RENDERER) or b"").decode(errors="replace").lower()
    except Exception:
        return None
    return any(word in name for word in ("llvmpipe", "softpipe", "swrast", "software"))


def _no_gl(exc: Exception) -> MpGymError:
    return MpGymError(
        f"offscreen rendering is unavailable ({type(exc).__name__}: {exc}); on a machine without "
        "a display set MUJOCO_GL=egl (or osmesa) before starting Python"
    )


# -- the overlay -----------------------------------------------------------------------------------


class Overlay:
    """Draws lines of text on a dark band at the top of a frame (Pillow; a no-op without it)."""

    def __init__(self, height: int) -> None:
        self.size = max(10, height // 28)
        try:
            from PIL import Image, ImageDraw, ImageFont
        except ImportError:  # pragma: no cover - Pillow comes with matplotlib
            self.available = False
            return
        self.available = True
        self._image, self._draw = Image, ImageDraw
        try:
            self.font = ImageFont.load_default(size=self.size)
        except TypeError:  # Pillow < 10.1: the fixed bitmap font
            self.font = ImageFont.load_default()

    def __call__(self, frame: np.ndarray, lines: list[str], chip: str | None = None) -> np.ndarray:
        if not self.available or not lines:
            return frame
        pad = max(3, self.size // 3)
        band = min(frame.shape[0], len(lines) * (self.size + pad) + 2 * pad)
        frame[:band] = (frame[:band] * 0.35).astype(np.uint8)
        image = self._image.fromarray(frame)
        draw = self._draw.Draw(image)
        x = pad
        if chip is not None:
            draw.rectangle((pad, pad, pad + self.size, pad + self.size), fill=chip)
            x = 2 * pad + self.size
        for i, line in enumerate(lines):
            draw.text((x, pad + i * (self.size + pad)), line, fill=(255, 255, 255), font=self.font)
        return np.asarray(image)


class VideoRecorder:
    """An ``on_tick`` callback that renders a frame every ``1 / fps`` simulated seconds and streams
    them to an MP4 (``path``); :meth:`close` adds ``hold`` seconds of the final frame with the
    outcome, then finishes the file.

    Frame ``k`` is due ``k / fps`` s after the first tick; a tick that is due several frames (a
    control period longer than ``1 / fps``) repeats its frame, so the video runs at real time:
    ``floor((t_end - t_first) * fps) + 1`` frames, plus ``round(hold * fps)`` at the end.

    ``trace``: the :class:`~mp_gym.execution.Trace` being filled by the run, from which the
    overlay names the event that led into each state and, at the end, the outcome.
    ``shadows``: None turns them off where OpenGL is software-rendered (a CPU-only machine's
    Mesa llvmpipe, where they cost ~10x a frame) and on elsewhere.
    """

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
        trace=None,
        overlay: bool = True,
        hold: float = 0.5,
        shadows: bool | None = None,
    ) -> None:
        self.model, self.data, self.path, self.fps = model, data, str(path), int(fps)
        # frames go to PATH's ".partial" sibling, renamed to PATH once the run completes: an
        # interrupted run leaves no valid-looking truncated video under the name asked for
        final = Path(self.path)
        self.partial_path = str(final.with_name(f"{final.stem}.partial{final.suffix}"))
        if self.fps <= 0:
            raise MpGymError(f"video fps must be a positive integer, got {fps}")
        import mujoco

        self.renderer = offscreen_renderer(model, height, width)
        self._shadow_flag = mujoco.mjtRndFlag.mjRND_SHADOW
        if shadows is None:  # shadows dominate a software-rendered frame: off there
            self.renderer.scene.flags[self._shadow_flag] = 0
            shadows = not software_gl(self.renderer)
        self.shadows = bool(shadows)
        self.camera = camera
        self.trace = trace
        self.hold = float(hold)
        self.overlay = Overlay(height) if overlay else None
        self.frames_written = 0
        self.last_frame: np.ndarray | None = None
        self._writer = None
        self._t0: float | None = None
        self._due = 0  # index of the next frame due
        self._state: tuple | None = None
        self._now = 0.0
        self._entered = ""  # how the current state was entered

    def _open(self):
        import imageio.v2 as imageio

        Path(self.path).parent.mkdir(parents=True, exist_ok=True)
        return imageio.get_writer(self.partial_path, fps=self.fps, macro_block_size=1, quality=7)

    def _write(self, frame: np.ndarray, copies: int = 1) -> None:
        if self._writer is None:
            self._writer = self._open()
        for _ in range(copies):
            self._writer.append_data(frame)
        self.frames_written += copies
        self.last_frame = frame

    def on_tick(self, context, state) -> None:
        now = context.plant.time
        if self._t0 is None:
            self._t0 = now
        self._now = now
        visit = (state.name, len(getattr(self.trace, "steps", ()) or ()))
        if visit != self._state:
            self._state = visit
            self._entered = self._entry_text()
        due = math.floor((now - self._t0) * self.fps + 1e-6) + 1
        if due <= self._due:
            return
        copies, self._due = due - self._due, due
        frame = self._render()
        if self.overlay is not None:
            phase = getattr(context.controller, "phase", "") or ""
            head = f"{state.name}  [{state.type}" + (f": {phase}]" if phase else "]")
            lines = [head, f"t = {now:5.2f} s   {self._entered}"]
            frame = self.overlay(frame.copy(), lines, _colour(state.type))
        self._write(frame, copies)

    def _render(self) -> np.ndarray:
        self.renderer.update_scene(self.data, camera=self.camera)
        self.renderer.scene.flags[self._shadow_flag] = int(self.shadows)
        return self.renderer.render()

    def _entry_text(self) -> str:
        steps = getattr(self.trace, "steps", None)
        if not steps:
            return "start"
        last = steps[-1]
        return f"<- {last.event} from {last.state}"

    def _final_frame(self) -> np.ndarray | None:
        if self.last_frame is None or self.trace is None:
            return None
        trace = self.trace
        final = trace.final_state or "?"
        kind = "success" if trace.outcome == "success" else "failure"
        frame = self._render().copy()
        if self.overlay is not None:
            last = trace.steps[-1] if trace.steps else None
            how = f"<- {last.event} from {last.state}" if last and last.event else ""
            if last and not last.event:
                how = last.detail or "no transition fired"
            lines = [f"{final}  [{trace.outcome}]", f"t = {self._now:5.2f} s   {how}"]
            frame = self.overlay(frame, lines, _colour(kind))
        return frame

    def close(self, complete: bool = True) -> None:
        """Finish the video: the final still and the rename to :attr:`path` when ``complete``;
        else what was written stays at :attr:`partial_path`."""
        try:
            if complete and self.hold > 0 and self.frames_written:
                frame = self._final_frame()
                if frame is not None:
                    self._write(frame, round(self.hold * self.fps))
        finally:
            if self._writer is not None:
                self._writer.close()
                self._writer = None
                if complete:
                    os.replace(self.partial_path, self.path)
            self.renderer.close()


def _colour(kind: str) -> str | None:
    from mp_gym.recording import TYPE_COLOURS

    return TYPE_COLOURS.get(kind)
