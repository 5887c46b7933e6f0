"""What is drawn over the scene while watching a trial: the belief, the goal, the collision sphere.

Above each box a bar as tall as the scheduler's belief that the person is going
for that box (paper, "Human-Robot Teaming": the belief the robot acts on), in
the box's colour; the robot's current goal box outlined; a sphere of the
collision threshold (the paper's 8 cm) around the person's hand, red while the
robot's end effector is inside it. Two backends draw the same
:class:`OverlayState`: :class:`GuiOverlay` as PyBullet debug items in the GUI,
:func:`annotate_frame` with Pillow on a headless frame (debug items are not
rendered by the software renderer). :func:`overlay_state` reads one
``teaming.episode.Tick``; this package sits above the episode.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import pybullet
from numpy.typing import NDArray

from teaming.sim.render import Camera
from teaming.sim.colours import box_colour_hex

if TYPE_CHECKING:
    from teaming.episode import Tick
OUTLINE_COLOUR = "#404040"

GOAL_COLOUR = "#ffd700"
SAFE_COLOUR = "#2ca02c"
COLLISION_COLOUR = "#d62728"
TRACK_COLOUR = "#b0b0b0"

BAR_BASE_M = 0.06
"""Height of a belief bar's foot above its box's top surface."""
BAR_LENGTH_M = 0.25
"""Height of a bar at belief 1."""


def rgb(hex_colour: str) -> tuple[float, float, float]:
    """``"#rrggbb"`` as (r, g, b) in [0, 1]."""
    value = hex_colour.lstrip("#")
    return tuple(int(value[i:i + 2], 16) / 255.0 for i in (0, 2, 4))  # type: ignore[return-value]


def rgb255(hex_colour: str) -> tuple[int, int, int]:
    """``"#rrggbb"`` as (r, g, b) in 0..255."""
    value = hex_colour.lstrip("#")
    return tuple(int(value[i:i + 2], 16) for i in (0, 2, 4))  # type: ignore[return-value]


@dataclass(frozen=True)
class OverlayState:
    """Everything the overlay shows at one instant (world frame, SI units).

    ``box_top_centres``: (n_boxes, 3); ``half_footprint_xy_m``: (2,) half the box
    top along x and y; ``belief``: (n_boxes,) or None (a scheduler that does not
    predict); ``tied`` / ``stamped``: (n_boxes,) bool; ``hand_position``: (3,).
    """

    t_s: float
    box_top_centres: NDArray[np.float64]
    half_footprint_xy_m: NDArray[np.float64]
    belief: NDArray[np.float64] | None
    goal_box: int | None
    tied: NDArray[np.bool_]
    stamped: NDArray[np.bool_]
    hand_position: NDArray[np.float64]
    distance_m: float
    threshold_m: float
    activity: str = ""

    @property
    def n_boxes(self) -> int:
        """Number of boxes."""
        return len(self.box_top_centres)

    @property
    def in_collision(self) -> bool:
        """The hand-robot distance is under the collision threshold (the paper's "in collision")."""
        return bool(self.distance_m < self.threshold_m)

    def bar(self, k: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Foot and head (3,) of box ``k``'s belief bar; foot == head at belief 0 or no belief."""
        foot = self.box_top_centres[k] + np.array([0.0, 0.0, BAR_BASE_M])
        value = 0.0 if self.belief is None or not np.isfinite(self.belief[k]) else float(self.belief[k])
        return foot, foot + np.array([0.0, 0.0, BAR_LENGTH_M * min(max(value, 0.0), 1.0)])

    def goal_outline(self) -> NDArray[np.float64] | None:
        """The goal box's top rectangle, (4, 3) corners slightly above the top, or None without a goal."""
        if self.goal_box is None:
            return None
        hx, hy = self.half_footprint_xy_m
        centre = self.box_top_centres[self.goal_box] + np.array([0.0, 0.0, 0.004])
        return centre + np.array([[-hx, -hy, 0.0], [hx, -hy, 0.0], [hx, hy, 0.0], [-hx, hy, 0.0]])


def overlay_state(tick: Tick, threshold_m: float) -> OverlayState:
    """The overlay of one ``teaming.episode.Tick`` (its world, task, command and decision)."""
    command = tick.command
    belief = None if command.belief is None else np.asarray(command.belief, dtype=float).copy()
    goal = None if command.goal_box is None else int(command.goal_box)
    task = tick.task
    return OverlayState(
        t_s=float(tick.t_s),
        box_top_centres=np.asarray(tick.world.box_top_centres, dtype=float).copy(),
        half_footprint_xy_m=np.asarray(task.half_footprint_xy, dtype=float).copy(),
        belief=belief, goal_box=goal, tied=np.asarray(task.tied, dtype=bool).copy(),
        stamped=np.asarray(task.stamped, dtype=bool).copy(),
        hand_position=np.asarray(tick.hand_position, dtype=float).copy(),
        distance_m=float(tick.distance_m), threshold_m=float(threshold_m),
        activity=str(getattr(tick.decision, "activity", "")))


def caption(state: OverlayState, title: str = "") -> str:
    """One line: trial time, the goal, the distance (and ``title``, e.g. participant and condition)."""
    goal = "none" if state.goal_box is None else f"box {state.goal_box}"
    parts = [f"t {state.t_s:6.2f} s", f"robot goal {goal}", f"hand-robot {100 * state.distance_m:5.1f} cm"]
    if state.in_collision:
        parts.append("COLLISION")
    return "  ".join(([title] if title else []) + parts)


def sphere_wireframe(centre: NDArray[np.float64], radius_m: float, segments: int = 12) -> NDArray[np.float64]:
    """Three great circles of a sphere as line segments, (3 * segments, 2, 3) endpoints."""
    angles = np.linspace(0.0, 2.0 * math.pi, segments + 1)
    c, s = np.cos(angles), np.sin(angles)
    zero = np.zeros_like(c)
    circles = [np.stack([c, s, zero], axis=1), np.stack([c, zero, s], axis=1), np.stack([zero, c, s], axis=1)]
    out = [np.stack([ring[:-1], ring[1:]], axis=1) for ring in circles]
    return centre + radius_m * np.concatenate(out)


class GuiOverlay:
    """The overlay as debug items in a PyBullet GUI (client ``client``), updated in place.

    Every debug call waits for the GUI's thread, and a text item costs about a
    rendered frame, so: lines are redrawn only when they moved, the collision
    sphere can hang on the hand link (:meth:`attach_sphere`) and then needs no
    redraw but for its colour, and one changed text is redrawn every
    ``text_every`` updates, the others on later ones (beliefs shown in whole percent,
    the caption's time in half seconds).
    """

    SPHERE_SEGMENTS = 12

    def __init__(self, client: int, title: str = "", text_every: int = 3):
        if text_every < 1:
            raise ValueError(f"GuiOverlay.text_every = {text_every!r}: expected a whole number >= 1")
        self.client = client
        self.title = title
        self.text_every = text_every
        self._updates = 0
        self._lines: dict[Any, int] = {}
        self._drawn: dict[Any, tuple[Any, ...]] = {}
        self.hand_anchor: tuple[int, int, NDArray[np.float64]] | None = None
        self._texts: dict[Any, int] = {}
        self._shown_text: dict[Any, str] = {}
        self._pending_text: dict[Any, tuple[str, NDArray[np.float64], str, float]] = {}

    def _line(self, key: Any, start: NDArray[np.float64], end: NDArray[np.float64], colour: str,
              width: float, parent: tuple[int, int] | None = None) -> None:
        # Every GUI call waits for the viewer's thread: redraw only what moved (to the millimetre).
        drawn = (tuple(np.round(start, 3)), tuple(np.round(end, 3)), colour, width, parent)
        if self._drawn.get(key) == drawn:
            return
        replace = self._lines.get(key, -1)
        extra = {} if parent is None else {"parentObjectUniqueId": parent[0], "parentLinkIndex": parent[1]}
        item = pybullet.addUserDebugLine(list(map(float, start)), list(map(float, end)), rgb(colour),
                                         lineWidth=width, replaceItemUniqueId=replace,
                                         physicsClientId=self.client, **extra)
        if replace < 0:
            self._lines[key] = item
        self._drawn[key] = drawn

    def _text(self, key: Any, text: str, position: NDArray[np.float64], colour: str = "#000000",
              size: float = 1.2) -> None:
        if self._shown_text.get(key) != text:
            self._pending_text[key] = (text, position, colour, size)
        else:
            self._pending_text.pop(key, None)

    def flush_all(self) -> None:
        """Redraw every text still waiting (e.g. on the last state of a trial)."""
        self._flush_texts(len(self._pending_text))

    def _flush_texts(self, limit: int | None = None) -> None:
        if limit is None:
            limit = 1 if self._updates % self.text_every == 0 else 0
        for key in list(self._pending_text)[:limit]:
            text, position, colour, size = self._pending_text.pop(key)
            replace = self._texts.get(key, -1)
            item = pybullet.addUserDebugText(text, list(map(float, position)), rgb(colour), textSize=size,
                                             replaceItemUniqueId=replace, physicsClientId=self.client)
            if replace < 0:
                self._texts[key] = item
            self._shown_text[key] = text

    def attach_sphere(self, body_id: int, link_index: int, hand_position: NDArray[np.float64]) -> None:
        """Draw the collision sphere in the frame of link ``link_index`` of ``body_id`` (the hand),
        centred on ``hand_position`` (3,), world frame, where the hand is now; the GUI then
        moves it with the hand and only a change of colour costs calls."""
        state = pybullet.getLinkState(body_id, link_index, computeForwardKinematics=1, physicsClientId=self.client)
        # Debug items hang on the link's inertial frame (getLinkState's first pose).
        inverse = pybullet.invertTransform(state[0], state[1], physicsClientId=self.client)
        local, _ = pybullet.multiplyTransforms(inverse[0], inverse[1], list(map(float, hand_position)),
                                               [0.0, 0.0, 0.0, 1.0], physicsClientId=self.client)
        self.hand_anchor = (body_id, link_index, np.asarray(local, dtype=float))

    @staticmethod
    def label_position(state: OverlayState, k: int) -> NDArray[np.float64]:
        """Where box ``k``'s label goes: on the table in front of the box, on the person's side (3,)."""
        hx = float(state.half_footprint_xy_m[0])
        return state.box_top_centres[k] + np.array([hx + 0.05, 0.0, -0.07])

    def update(self, state: OverlayState) -> None:
        """Redraw the overlay for ``state``."""
        for k in range(state.n_boxes):
            foot, head = state.bar(k)
            self._line(("track", k), foot, foot + np.array([0.0, 0.0, BAR_LENGTH_M]), TRACK_COLOUR, 1.0)
            self._line(("bar", k), foot, head, box_colour_hex(k), 8.0)
            if state.belief is not None:
                self._text(("belief", k), f"{100 * float(state.belief[k]):.0f}%",
                           foot + np.array([0.0, 0.0, BAR_LENGTH_M + 0.03]))
            marks = "".join(m for m, done in (("S", state.stamped[k]), ("T", state.tied[k])) if done)
            self._text(("done", k), f"box {k} {marks}".rstrip(), self.label_position(state, k), "#333333", 1.0)
        outline = state.goal_outline()
        for i in range(4):
            if outline is None:  # hide by collapsing the line onto a point below the table
                far = np.array([0.0, 0.0, -1.0])
                self._line(("goal", i), far, far, GOAL_COLOUR, 4.0)
            else:
                self._line(("goal", i), outline[i], outline[(i + 1) % 4], GOAL_COLOUR, 4.0)
        colour = COLLISION_COLOUR if state.in_collision else SAFE_COLOUR
        if self.hand_anchor is None:
            centre, parent = state.hand_position, None
        else:  # drawn in the hand link's frame, the sphere moves with the hand by itself
            body, link, centre = self.hand_anchor
            parent = (body, link)
        for i, (a, b) in enumerate(sphere_wireframe(centre, state.threshold_m, self.SPHERE_SEGMENTS)):
            self._line(("sphere", i), a, b, colour, 3.0 if state.in_collision else 1.5, parent)
        centre = state.box_top_centres.mean(axis=0)
        if self.title:
            self._text("title", self.title, centre + np.array([0.0, 0.0, 0.62]), "#000000", 1.3)
        # The caption's time is shown to 0.5 s so that it does not take every text update.
        coarse = OverlayState(**{**state.__dict__, "t_s": math.floor(2 * state.t_s) / 2})
        self._text("caption", caption(coarse), centre + np.array([0.0, 0.0, 0.50]), "#000000", 1.2)
        self._flush_texts()
        self._updates += 1

    @property
    def n_items(self) -> int:
        """Debug items created so far (they are reused, so this stops growing after the first updates)."""
        return len(self._lines) + len(self._texts)


def _font(size_px: int) -> Any:
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size_px)
    except TypeError:  # Pillow < 10.1 has one bitmap size only
        return ImageFont.load_default()


def annotate_frame(frame: NDArray[np.uint8], state: OverlayState, camera: Camera,
                   title: str = "") -> NDArray[np.uint8]:
    """``frame`` (height, width, 3) uint8 with the overlay drawn on it (a new array)."""
    from PIL import Image, ImageDraw

    image = Image.fromarray(frame, "RGB").convert("RGBA")
    layer = Image.new("RGBA", image.size, (0, 0, 0, 0))
    draw = ImageDraw.Draw(layer)
    height = image.size[1]
    bar_width = max(3, round(height / 50))
    font = _font(max(8, round(height / 32)))
    for k in range(state.n_boxes):
        foot, head = state.bar(k)
        top = foot + np.array([0.0, 0.0, BAR_LENGTH_M])
        (p_foot, p_head, p_top), front = camera.project(np.stack([foot, head, top]))
        if not front.all():
            continue
        draw.line([tuple(p_foot), tuple(p_top)], fill=(*rgb255(TRACK_COLOUR), 160), width=1)
        if state.belief is not None:
            # a bar is a rectangle in the box's colour, outlined so that a white box's bar shows
            half = bar_width / 2
            if p_foot[1] - p_head[1] >= 1:
                draw.rectangle([p_foot[0] - half, p_head[1], p_foot[0] + half, p_foot[1]],
                               fill=(*rgb255(box_colour_hex(k)), 255),
                               outline=(*rgb255(OUTLINE_COLOUR), 255), width=1)
            draw.text((p_top[0], p_top[1] - 2), f"{100 * float(state.belief[k]):.0f}%", fill=(0, 0, 0, 255),
                      font=font, anchor="mb")
    outline = state.goal_outline()
    if outline is not None:
        corners, front = camera.project(outline)
        if front.all():
            draw.polygon([tuple(p) for p in corners], outline=(*rgb255(GOAL_COLOUR), 255), width=max(2, bar_width // 2))
    (hand,), front = camera.project(state.hand_position)
    if front[0]:
        r = camera.pixel_radius(state.hand_position, state.threshold_m)
        box = [hand[0] - r, hand[1] - r, hand[0] + r, hand[1] + r]
        if state.in_collision:
            draw.ellipse(box, fill=(*rgb255(COLLISION_COLOUR), 90), outline=(*rgb255(COLLISION_COLOUR), 255), width=2)
        else:
            draw.ellipse(box, outline=(*rgb255(SAFE_COLOUR), 220), width=1)
    text = "\n".join(([title] if title else []) + [caption(state)])
    left, top, right, bottom = draw.multiline_textbbox((4, 4), text, font=font)
    draw.rectangle([left - 2, top - 2, right + 2, bottom + 2], fill=(255, 255, 255, 200))
    draw.multiline_text((4, 4), text, fill=(0, 0, 0, 255), font=font)
    return np.asarray(Image.alpha_composite(image, layer).convert("RGB"))
