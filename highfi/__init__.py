"""High-fidelity model of a full-ceramic ball bearing whose outer ring sits in a steel
pedestal with a temperature-dependent fit clearance δ(T).

Main entry points::

    from highfi import ModelParams, simulate, clearance_table
    clearance_table([100, 300, 600]).to_records()
    simulate(temperature_K=450, speed_rpm=27000, initial_clearance_mm=0.005).metrics
"""
from .params import (BearingGeometry, Dynamics, Loads, Material, ModelParams, ParameterError, Pedestal,
                     Thermal, load_params, save_params)
from .simulation import SimulationError, SimulationResult, simulate, settle_time_s
from .thermal import clearance_table, fit_clearance_m, lame_fit
from .metrics import HARMONIC_ORDERS, Metrics
from .version import code_version, package_version

__version__ = package_version()

__all__ = [
    "BearingGeometry", "Dynamics", "Loads", "Material", "ModelParams", "ParameterError", "Pedestal", "Thermal",
    "load_params", "save_params", "SimulationError", "SimulationResult", "simulate", "settle_time_s",
    "clearance_table", "fit_clearance_m", "lame_fit", "HARMONIC_ORDERS", "Metrics", "code_version",
    "package_version", "__version__",
]
