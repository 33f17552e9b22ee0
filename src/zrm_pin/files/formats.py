"""Text formats of outputs: JSON and CSV.

JSON (:func:`json_text`) is always valid JSON: a non-finite number (inf, -inf, nan) is written as ``null``.
"""

from __future__ import annotations

import io
import json
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from numpy.typing import ArrayLike


def _plain(x: Any) -> Any:
    import numpy as np

    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, (np.integer, np.bool_)):
        return x.item()
    if isinstance(x, (float, np.floating)) and not isinstance(x, bool):
        v = float(x)
        return v if math.isfinite(v) else None
    return x


def json_text(obj: Any) -> str:
    """Return ``obj`` (dicts, lists, numbers, numpy arrays and scalars) as indented JSON.

    Always valid JSON: inf, -inf and nan are written as ``null`` (JSON has no such numbers).
    """
    return json.dumps(_plain(obj), indent=2, allow_nan=False)


def csv_text(header: Sequence[str], columns: Sequence[ArrayLike]) -> str:
    """Return columns (each (N,) or (N, k)) as CSV text under a header line, 12 significant digits."""
    import numpy as np

    data = np.column_stack([np.asarray(c, dtype=float) for c in columns])
    if data.shape[1] != len(header):
        raise ValueError(f"{len(header)} names for {data.shape[1]} columns")
    buf = io.StringIO()
    np.savetxt(buf, data, delimiter=",", header=",".join(header), comments="", fmt="%.12g")
    return buf.getvalue()
