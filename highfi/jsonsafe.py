"""The one place that makes answers JSON-safe: numpy scalars/arrays → Python, NaN/inf → null."""
from __future__ import annotations

import math


def clean(obj):
    """Recursively convert ``obj`` for ``json.dumps(..., allow_nan=False)``."""
    try:
        import numpy as np
    except ImportError:  # pragma: no cover
        np = None
    if np is not None:
        if isinstance(obj, np.ndarray):
            obj = obj.tolist()
        elif isinstance(obj, (np.floating, np.integer, np.bool_)):
            obj = obj.item()
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {str(k): clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [clean(v) for v in obj]
    return obj
