"""Screen pixels to degrees of visual angle from the viewing geometry, sample by sample.

One constant (``pixels_per_degree``) is exact only near the screen centre: a pixel far out
subtends a smaller angle. With the viewing distance and the screen's size in cm and in pixels,
each sample's position becomes the angle from the line of sight to the screen centre, per axis::

    x_deg = atan((x_px - centre_x) * width_cm / width_px / distance_cm)     (likewise y)

(as pymovements' ``pix2deg`` does). The pixel size comes from ``screen_pixels`` or, for EyeLink
files, from the ``GAZE_COORDS`` (else ``DISPLAY_COORDS``) message: ``(left, top, right,
bottom)`` gives ``right - left`` by ``bottom - top`` pixels centred on their midpoint.
"""

from dataclasses import dataclass, replace

import numpy as np

from .._checks import check_real
from ..errors import DataError, ParameterError
from .recording import Recording

__all__ = ["ScreenGeometry", "to_degrees"]


@dataclass(frozen=True)
class ScreenGeometry:
    """Where the eye is with respect to the screen.

    Parameters
    ----------
    distance : float
        Eye to screen centre, cm, > 0.
    width, height : float
        Size of the screen's visible area, cm, > 0.
    width_px, height_px : float, optional
        Its size in pixels, > 0; None: from the recording's ``GAZE_COORDS``.
    """

    distance: float
    width: float
    height: float
    width_px: float | None = None
    height_px: float | None = None

    def __post_init__(self):
        for name in ("distance", "width", "height"):
            object.__setattr__(self, name, check_real(f"screen_{name}", getattr(self, name),
                                                      low=0, low_open=True))
        for name in ("width_px", "height_px"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, check_real(
                    f"screen_pixels ({name})", getattr(self, name), low=0, low_open=True))
        if (self.width_px is None) != (self.height_px is None):
            raise ParameterError("screen_pixels: give both width and height in pixels, or neither")


def to_degrees(recording: Recording, geometry: ScreenGeometry) -> Recording:
    """``recording`` (positions in px, columns x and y) in degrees of visual angle, sample by
    sample (module notes).

    Raises
    ------
    ParameterError
        The positions are not in pixels, or not 2-D.
    DataError
        No screen size in pixels: neither in ``geometry`` nor in the file (``GAZE_COORDS``).
    """
    if recording.position_unit not in ("", "px") or recording.ndim != 2:
        raise ParameterError(
            f"screen_distance: the positions of {recording.source} are "
            f"{recording.ndim}-D in {recording.position_unit!r}; the screen geometry converts "
            "2-D screen pixels ('px')")
    if geometry.width_px is not None and geometry.height_px is not None:  # both or neither
        left, top = 0.0, 0.0
        right, bottom = geometry.width_px, geometry.height_px
    else:
        box = getattr(recording.events, "gaze_coords", None)
        if box is None:
            raise DataError(f"{recording.source}: has no GAZE_COORDS message; give the screen's "
                            "size in pixels (--screen-pixels W,H; in Python: width_px, height_px)")
        left, top, right, bottom = box
    wpx, hpx = right - left, bottom - top
    if not (wpx > 0 and hpx > 0):
        raise DataError(f"{recording.source}: screen coordinates {left:g} {top:g} {right:g} "
                        f"{bottom:g} span no area")
    cx, cy = (left + right) / 2.0, (top + bottom) / 2.0
    pos = recording.position
    x_cm = (pos[:, 0] - cx) * (geometry.width / wpx)
    y_cm = (pos[:, 1] - cy) * (geometry.height / hpx)
    deg = np.degrees(np.arctan2(np.column_stack([x_cm, y_cm]), geometry.distance))
    return replace(recording, position=deg, position_unit="deg")
