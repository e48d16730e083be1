"""Frames of the plants, drawn in NumPy: the environments' ``render_mode="rgb_array"``.

:class:`Renderer` draws a plant's current state as an ``(HEIGHT, WIDTH, 3)`` ``uint8`` RGB
frame (400 x 600 pixels, as Gymnasium's ``CartPole-v1``) without pygame or a display. The
scene comes from the plant registry: the family of a plant is the rapier plant it is a twin of
(``NativePlant.twin_of``), or the plant itself, and

* ``cartpole`` and ``double-cartpole``: the cart on its track, which ends at
  ``+-position_limit``, and the pole(s) of full length ``2 * pole_half_length`` (the long pole
  ``2 * long_half_length``, the short one ``2 * short_half_length``, side by side on one hinge);
  ``theta = 0`` is upright and positive leans towards ``+x``;
* ``pendulum``: the rod of length ``2 * half_length`` on its pivot, ``theta = 0`` upright and
  positive counter-clockwise, with the failure bound ``+-angle_limit`` drawn as two grey rays;
* any other plant (the linear plant): the plane of its first two state components, the
  episode's trace in it and the current state as a dot. Each axis spans ``+-S``, with ``S``
  the larger of 1 and 1.25 times the start's component, doubled whenever the state leaves it.

Every length is taken from the plant's registered parameters (``NativePlant.parameters``),
so a plant made with other parameters (``pole_half_length=1.0``) is drawn with them. A frame
depends only on the states given since the last :meth:`Renderer.reset`: the same episode
gives the same frames, bit for bit. :class:`Window` shows frames with pygame (the
``render_mode="human"`` of the environments; ``pip install edhdp[render]``).
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

__all__ = ["HEIGHT", "WIDTH", "Renderer", "Window", "fps"]

#: The frame's size in pixels.
HEIGHT, WIDTH = 400, 600
#: Frames per second of a plant defined in discrete time (no ``dt``): one step a frame.
DISCRETE_FPS = 50

_BACKGROUND = (255, 255, 255)
_INK = (0, 0, 0)
_GREY = (190, 190, 190)
_CART = (40, 40, 40)
_POLE = (202, 152, 101)
_SHORT_POLE = (101, 152, 202)
_AXLE = (129, 132, 203)
_TRACE = (120, 160, 220)
_DOT = (200, 40, 40)


def fps(plant: Any) -> int:
    """The frames per second that show a plant in real time: ``round(1 / dt)`` (at least 1),
    or :data:`DISCRETE_FPS` for a plant without a ``dt``."""
    dt = plant.dt
    if dt is None:
        return DISCRETE_FPS
    return max(1, round(1.0 / float(dt)))


class Canvas:
    """An RGB image and the shapes the scenes draw on it, in pixel coordinates (``x`` to the
    right, ``y`` down, pixel ``(i, j)`` covering ``[j, j+1) x [i, i+1)``). A pixel is painted
    when its centre lies in the shape; shapes outside the image are clipped."""

    def __init__(self, height: int = HEIGHT, width: int = WIDTH):
        self.pixels = np.empty((height, width, 3), dtype=np.uint8)
        self.pixels[...] = _BACKGROUND

    def segment(
        self,
        p: Sequence[float],
        q: Sequence[float],
        radius: float,
        colour: tuple[int, int, int],
    ) -> None:
        """The points within ``radius`` of the segment ``pq`` (a disc when ``p == q``)."""
        (px, py), (qx, qy) = p, q
        height, width = self.pixels.shape[:2]
        x0 = max(0, math.floor(min(px, qx) - radius))
        x1 = min(width, math.ceil(max(px, qx) + radius) + 1)
        y0 = max(0, math.floor(min(py, qy) - radius))
        y1 = min(height, math.ceil(max(py, qy) + radius) + 1)
        if x0 >= x1 or y0 >= y1:
            return
        ys, xs = np.mgrid[y0:y1, x0:x1] + 0.5
        dx, dy = qx - px, qy - py
        length2 = dx * dx + dy * dy
        if length2 > 0:
            t = np.clip(((xs - px) * dx + (ys - py) * dy) / length2, 0.0, 1.0)
        else:
            t = 0.0
        inside = (xs - px - t * dx) ** 2 + (ys - py - t * dy) ** 2 <= radius * radius
        self.pixels[y0:y1, x0:x1][inside] = colour

    def rect(
        self, x0: float, y0: float, x1: float, y1: float, colour: tuple[int, int, int]
    ) -> None:
        """The axis-aligned rectangle ``[x0, x1] x [y0, y1]``."""
        height, width = self.pixels.shape[:2]
        j0, j1 = max(0, round(min(x0, x1))), min(width, round(max(x0, x1)))
        i0, i1 = max(0, round(min(y0, y1))), min(height, round(max(y0, y1)))
        if j0 < j1 and i0 < i1:
            self.pixels[i0:i1, j0:j1] = colour


class _Carts:
    """A cart on a track with poles hinged at its top (the cart-pole, the double-pole cart)."""

    def __init__(
        self,
        names: Sequence[str],
        params: dict[str, float],
        poles: Sequence[tuple[str, float, tuple[int, int, int]]],
        height: int,
        width: int,
    ):
        self._x = list(names).index("x")
        # (index of the angle in the state, full length in m, colour), longest drawn first.
        self._poles = sorted(
            ((list(names).index(angle), length, colour) for angle, length, colour in poles),
            key=lambda pole: -pole[1],
        )
        self._track = params["position_limit"]
        longest = max(length for _, length, _ in poles)
        # The track and a margin across the width; the longest pole and the cart in the height.
        self._scale = min(width / (2.5 * self._track), 0.6 * height / (longest + 0.3))
        self._ground = 0.75 * height
        self._centre = width / 2

    def draw(self, canvas: Canvas, x: np.ndarray) -> None:
        s, ground, centre = self._scale, self._ground, self._centre
        cart_w, cart_h = 0.5 * s, 0.3 * s
        # The track from -position_limit to +position_limit, with its end stops.
        left, right = centre - self._track * s, centre + self._track * s
        canvas.segment((left, ground), (right, ground), 1.0, _INK)
        for end in (left, right):
            canvas.segment((end, ground - 0.1 * s), (end, ground), 1.5, _INK)
        cx = centre + x[self._x] * s
        top = ground - cart_h
        canvas.rect(cx - cart_w / 2, top, cx + cart_w / 2, ground, _CART)
        width = max(2.0, 0.05 * s)
        for angle, length, colour in self._poles:
            theta = x[angle]
            tip = (cx + length * s * math.sin(theta), top - length * s * math.cos(theta))
            canvas.segment((cx, top), tip, width / 2, colour)
        canvas.segment((cx, top), (cx, top), width / 2, _AXLE)


class _Pendulum:
    """A rod on a pivot, with the failure bound ``+-angle_limit``."""

    def __init__(self, names: Sequence[str], params: dict[str, float], height: int, width: int):
        self._theta = list(names).index("theta")
        self._length = 2.0 * params["half_length"]
        self._limit = params["angle_limit"]
        self._scale = 0.4 * min(height, width) / self._length
        self._pivot = (width / 2, height / 2)

    def _point(self, theta: float, length: float) -> tuple[float, float]:
        # theta = 0 upright, counter-clockwise positive (to the left on the screen).
        px, py = self._pivot
        return (px - length * self._scale * math.sin(theta),
                py - length * self._scale * math.cos(theta))

    def draw(self, canvas: Canvas, x: np.ndarray) -> None:
        for bound in (-self._limit, self._limit):
            canvas.segment(self._pivot, self._point(bound, 1.2 * self._length), 1.0, _GREY)
        width = max(3.0, 0.05 * self._length * self._scale)
        canvas.segment(self._pivot, self._point(x[self._theta], self._length), width / 2, _POLE)
        canvas.segment(self._pivot, self._pivot, width / 2, _AXLE)


class _StatePlane:
    """The plane of the first two state components: axes, the episode's trace, the state."""

    def __init__(self, height: int, width: int):
        self._height, self._width = height, width
        self._trace: list[tuple[float, float]] = []
        self._span = (1.0, 1.0)
        self._layer = Canvas(height, width)

    def _pixel(self, point: tuple[float, float]) -> tuple[float, float]:
        (a, b), (sa, sb) = point, self._span
        half_w, half_h = self._width / 2, self._height / 2
        return (half_w + 0.9 * half_w * a / sa, half_h - 0.9 * half_h * b / sb)

    def _redraw(self) -> None:
        self._layer = Canvas(self._height, self._width)
        mid_x, mid_y = self._width / 2, self._height / 2
        self._layer.segment((0, mid_y), (self._width, mid_y), 0.5, _GREY)
        self._layer.segment((mid_x, 0), (mid_x, self._height), 0.5, _GREY)
        for p, q in zip(self._trace, self._trace[1:]):
            self._layer.segment(self._pixel(p), self._pixel(q), 1.0, _TRACE)

    def _fit(self, point: tuple[float, float]) -> bool:
        """Doubles each axis's span until ``point`` is inside; whether a span changed."""
        spans = list(self._span)
        for i, v in enumerate(point):
            while abs(v) > spans[i] and math.isfinite(v):
                spans[i] *= 2.0
        changed = tuple(spans) != self._span
        self._span = (spans[0], spans[1])
        return changed

    def reset(self, x: np.ndarray) -> None:
        point = self._point(x)
        self._trace = [point]
        self._span = tuple(max(1.0, 1.25 * abs(v)) for v in point)  # type: ignore[assignment]
        self._redraw()

    def step(self, x: np.ndarray) -> None:
        point = self._point(x)
        self._trace.append(point)
        if self._fit(point):
            self._redraw()
        else:
            p, q = self._trace[-2], point
            self._layer.segment(self._pixel(p), self._pixel(q), 1.0, _TRACE)

    @staticmethod
    def _point(x: np.ndarray) -> tuple[float, float]:
        return (float(x[0]), float(x[1]) if len(x) > 1 else 0.0)

    def draw(self, canvas: Canvas, x: np.ndarray) -> None:
        canvas.pixels[...] = self._layer.pixels
        a, b = self._pixel(self._point(x))
        # The dot stays on the frame's edge when the state is beyond the axes.
        a = min(max(a, 0.0), self._width - 1.0)
        b = min(max(b, 0.0), self._height - 1.0)
        canvas.segment((a, b), (a, b), 5.0, _DOT)


class Renderer:
    """Frames of one plant (a ``NativePlant``): call :meth:`reset` with an episode's start,
    :meth:`step` with each new state, :meth:`frame` for the frame of the last state."""

    def __init__(self, plant: Any, height: int = HEIGHT, width: int = WIDTH):
        self.family = plant.twin_of or plant.name
        params = {name: value for name, value, _unit in plant.parameters}
        names = plant.state_names
        self._height, self._width = height, width
        self._history = False
        if self.family == "cartpole":
            poles = [("theta", 2.0 * params["pole_half_length"], _POLE)]
            self._scene: Any = _Carts(names, params, poles, height, width)
        elif self.family == "double-cartpole":
            poles = [
                ("theta1", 2.0 * params["long_half_length"], _POLE),
                ("theta2", 2.0 * params["short_half_length"], _SHORT_POLE),
            ]
            self._scene = _Carts(names, params, poles, height, width)
        elif self.family == "pendulum":
            self._scene = _Pendulum(names, params, height, width)
        else:
            self._scene = _StatePlane(height, width)
            self._history = True
        self._x = np.array(plant.state(), dtype=np.float64)
        self.reset(self._x)

    def reset(self, x: Sequence[float] | np.ndarray) -> None:
        """A new episode starting at ``x`` (the trace of the state plane starts afresh)."""
        self._x = np.array(x, dtype=np.float64)
        if self._history:
            self._scene.reset(self._x)

    def step(self, x: Sequence[float] | np.ndarray) -> None:
        """The state after the next step."""
        self._x = np.array(x, dtype=np.float64)
        if self._history:
            self._scene.step(self._x)

    def frame(self) -> np.ndarray:
        """The frame of the last state: a new ``(height, width, 3)`` ``uint8`` array."""
        canvas = Canvas(self._height, self._width)
        self._scene.draw(canvas, self._x)
        return canvas.pixels


class Window:
    """A pygame window that shows frames at ``fps`` frames per second (``render_mode="human"``).

    It needs pygame (``pip install edhdp[render]``); without it the constructor raises
    ``gymnasium.error.DependencyNotInstalled``, one line naming the extra.
    """

    def __init__(self, fps: int):
        try:
            import pygame
        except ImportError:
            from gymnasium.error import DependencyNotInstalled

            raise DependencyNotInstalled(
                "render_mode='human' needs pygame: "
                "pip install edhdp[render] (or pip install pygame)"
            ) from None
        self._pygame = pygame
        self._fps = fps
        self._screen: Any = None
        self._clock: Any = None

    def show(self, frame: np.ndarray) -> None:
        """Shows ``frame`` (an ``(H, W, 3)`` ``uint8`` array), then waits for the next tick."""
        pygame = self._pygame
        if self._screen is None:
            pygame.display.init()
            pygame.display.set_caption("edhdp")
            self._screen = pygame.display.set_mode((frame.shape[1], frame.shape[0]))
            self._clock = pygame.time.Clock()
        surface = pygame.surfarray.make_surface(np.transpose(frame, (1, 0, 2)))
        self._screen.blit(surface, (0, 0))
        pygame.event.pump()
        self._clock.tick(self._fps)
        pygame.display.flip()

    def close(self) -> None:
        """Closes the window (if one was opened)."""
        if self._screen is not None:
            self._pygame.display.quit()
            self._screen = None
