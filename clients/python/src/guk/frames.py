"""The columns of a run's samples and the binary frame messages of its stream, with numpy.

The binary layout is the server's (``server/runs/frame_codec.h``, docs/api.md "Binary frame
stream"), all little-endian: a 40-byte header, one column of ``robots`` values per field of the
mask (lowest bit first), then a 16-byte trailer with the frame's closest pair.
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np

#: The columns of ``samples.csv`` (``guk run``) and of ``GET /api/runs/ID/samples``, in order.
SAMPLE_COLUMNS: Tuple[str, ...] = (
    "t", "robot", "x", "y", "theta", "vx", "vy", "omega", "ex", "ey", "etheta", "e_norm",
    "uce_r", "uce_l", "uci_r", "uci_l", "region_active",
)

#: The per-robot fields a binary stream can carry; bit j of the field mask is ``FRAME_FIELDS[j]``
#: (``engine/frame_fields.h``).
FRAME_FIELDS: Tuple[str, ...] = (
    "x", "y", "theta", "vx", "vy", "omega", "ex", "ey", "etheta", "e_norm",
    "uce_r", "uce_l", "uci_r", "uci_l",
)

#: The fields the server sends when a binary stream names none.
DEFAULT_FIELDS: Tuple[str, ...] = ("x", "y", "theta", "e_norm")

_HEADER = np.dtype([
    ("type", "u1"), ("width", "u1"), ("region_active", "u1"), ("pad0", "u1"), ("robots", "<u4"),
    ("run", "<i8"), ("index", "<i8"), ("t", "<f8"), ("mask", "<u4"), ("pad1", "<u4"),
])
_TRAILER = np.dtype([("min_robot_distance", "<f8"), ("first", "<i4"), ("second", "<i4")])
_FRAME_TYPE = 1


def decode_frame(message: bytes) -> Dict[str, Any]:
    """One binary frame message as a dict like the JSON frame's, with numpy columns.

    Returns ``{"type": "frame", "run", "index", "t", "region_active", "min_robot_distance",
    "closest_robots", FIELD: ndarray, …}``: one array of ``robots`` values (leader first) per
    field the stream carries, float32 or float64 as the stream's encoding. ``closest_robots`` is
    ``(i, j)``, or None with one robot.

    Raises:
        ValueError: the message is not a whole frame message.
    """
    if len(message) < _HEADER.itemsize + _TRAILER.itemsize:
        raise ValueError(f"a binary frame has at least 56 bytes, got {len(message)}")
    header = np.frombuffer(message, dtype=_HEADER, count=1)[0]
    if header["type"] != _FRAME_TYPE or header["width"] not in (4, 8):
        raise ValueError(f"not a frame message: type {header['type']}, width {header['width']}")
    n, width, mask = int(header["robots"]), int(header["width"]), int(header["mask"])
    fields = [name for j, name in enumerate(FRAME_FIELDS) if mask >> j & 1]
    expected = _HEADER.itemsize + len(fields) * n * width + _TRAILER.itemsize
    if len(message) != expected:
        raise ValueError(f"a frame of {n} robots and {len(fields)} fields has {expected} bytes, "
                         f"got {len(message)}")
    frame: Dict[str, Any] = {
        "type": "frame",
        "run": int(header["run"]),
        "index": int(header["index"]),
        "t": float(header["t"]),
        "region_active": bool(header["region_active"]),
    }
    value = np.dtype("<f4" if width == 4 else "<f8")
    offset = _HEADER.itemsize
    for name in fields:
        frame[name] = np.frombuffer(message, dtype=value, count=n, offset=offset)
        offset += n * width
    trailer = np.frombuffer(message, dtype=_TRAILER, count=1, offset=offset)[0]
    frame["min_robot_distance"] = float(trailer["min_robot_distance"])
    first, second = int(trailer["first"]), int(trailer["second"])
    frame["closest_robots"] = (first, second) if first >= 0 else None
    return frame


def fields_query(fields: Optional[Sequence[str]]) -> Optional[str]:
    """The ``?fields=`` value for a list of field names (None: the server's default).

    Raises:
        ValueError: a name that is not one of FRAME_FIELDS.
    """
    if fields is None:
        return None
    unknown = [name for name in fields if name not in FRAME_FIELDS]
    if unknown:
        raise ValueError(f"unknown frame field {unknown[0]!r}; valid fields: {', '.join(FRAME_FIELDS)}")
    return ",".join(fields)
