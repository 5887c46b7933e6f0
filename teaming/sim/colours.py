"""The colours the gift-wrap scene paints its boxes: one owner for the world, the viewer and the plots.

Pure data (no PyBullet call), so that ``analysis`` draws box k in box k's colour
without building a world.
"""

from __future__ import annotations

RGBA = tuple[float, float, float, float]

BOX_COLOURS: tuple[RGBA, ...] = (
    (0.85, 0.2, 0.2, 1.0), (0.2, 0.65, 0.3, 1.0), (0.95, 0.95, 0.95, 1.0),
    (0.25, 0.4, 0.85, 1.0), (0.95, 0.75, 0.2, 1.0), (0.6, 0.3, 0.7, 1.0),
)
"""Box k is painted ``BOX_COLOURS[k % len(BOX_COLOURS)]`` (RGBA in [0, 1])."""


def hex_colour(rgba: RGBA) -> str:
    """``"#rrggbb"`` of an RGBA colour in [0, 1] (alpha dropped)."""
    return "#" + "".join(f"{round(255 * c):02x}" for c in rgba[:3])


BOX_COLOURS_HEX: tuple[str, ...] = tuple(hex_colour(rgba) for rgba in BOX_COLOURS)
""":data:`BOX_COLOURS` as ``"#rrggbb"`` strings (matplotlib, Pillow)."""


def box_colour_hex(box: int) -> str:
    """The ``"#rrggbb"`` colour of box ``box`` (boxes beyond the palette reuse it, modulo its length)."""
    return BOX_COLOURS_HEX[box % len(BOX_COLOURS_HEX)]
