"""Surrogates of the high-fidelity model (GP, NN ensemble), their persistence and the
retraining pipeline; experiment campaigns live in :mod:`surrogate.campaign`.

    from surrogate import load_reference
    load_reference().predict(temperature_K=450, speed_rpm=27000, initial_clearance_mm=0.005)

The learner names below are imported on first use (PEP 562), so that a what-if query does
not pay for torch or scikit-learn's model selection before it needs them.
"""
from importlib import import_module

_WHERE = {
    "ALL_TARGETS": "model", "MAIN_TARGET": "model", "VibrationSurrogate": "model", "fit_surrogate": "model",
    "ModelFileError": "persist", "load_model": "persist", "load_reference": "persist", "save_model": "persist",
}
__all__ = sorted(_WHERE)


def __getattr__(name):
    if name in _WHERE:
        return getattr(import_module(f".{_WHERE[name]}", __name__), name)
    raise AttributeError(f"module 'surrogate' has no attribute {name!r}")
