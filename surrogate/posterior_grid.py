"""A Gaussian process's posterior tabulated on a regular grid over its active features and
read back by cubic B-spline interpolation — the fast path of the GP surrogate.

Why: the exact GP costs n_train kernel evaluations per query for the mean and n_train² for
the variance (1e5 queries ≈ 10 s on 2 cores). After ARD pruning the reference targets
depend on two or three scaled features, with length scales ℓ ≥ 0.09 (scaled units), so
their posterior mean and variance are smooth functions of few variables (Matérn 5/2 is
twice differentiable): sampled every ℓ/``NODES_PER_LENGTH_SCALE`` and interpolated with
cubic splines they are reproduced to a small fraction of the noise, measured for every
model (:func:`interpolation_error`, recorded in the model card), at a cost per query of
4^d grid values instead of n_train kernel rows.

This is the idea of structured kernel interpolation (SKI/KISS-GP, Wilson & Nickisch 2015)
applied to the posterior itself rather than to the kernel: with ≤ 3 active inputs the grid
holds the posterior directly and no iterative solver (GPyTorch's CG/Lanczos, LOVE) is
needed at query time; scipy.ndimage does the interpolation (compiled, well kept). Points
outside the grid go to the exact GP (:class:`surrogate.gp.GPRegressor`).

References
----------
A. G. Wilson and H. Nickisch, "Kernel interpolation for scalable structured Gaussian
processes (KISS-GP)", ICML 2015. M. Unser, "Splines: a perfect fit for signal and image
processing", IEEE Signal Processing Magazine 16(6), 1999 (B-spline interpolation).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Grid nodes per length scale of each active feature (coarsened for large grids, see
#: MAX_NODES). Matérn 5/2 posteriors are only C², so the cubic-spline error falls as h²:
#: measured on the reference main target (2 active features), 8 nodes/ℓ gave a largest
#: mean error of 0.024 (log mm/s) and 6 % in sd; 24 nodes/ℓ is recorded in the model card.
NODES_PER_LENGTH_SCALE = 24
#: Fewest nodes per length scale before the grid is given up (the exact GP serves).
MIN_NODES_PER_LENGTH_SCALE = 4
#: Largest grid (nodes) a target may have; finer grids are coarsened towards the minimum
#: (three active features → ≈ 8 nodes/ℓ; 80 000 float32 values = 320 kB per target file).
MAX_NODES = 80_000
#: Extra nodes beyond the covered box on each side: cubic B-splines need two neighbours, and
#: the boundary condition of the spline prefilter stays outside the covered region.
PAD_NODES = 3


@dataclass(frozen=True)
class PosteriorGrid:
    """Posterior mean (and latent variance) of a GP on a regular grid over scaled features.

    Parameters
    ----------
    active : tuple of int
        Columns of the scaled feature matrix the grid spans (the GP ignores the others).
    lower, step : ndarray
        Coordinate of node 0 and node spacing per active column (scaled feature units).
    covered_lower, covered_upper : ndarray
        The box where the grid answers (``PAD_NODES`` inside its edges).
    mean : ndarray
        Posterior mean at the nodes (scaled target units), shape = nodes per column.
    log_var : ndarray or None
        Log of the posterior variance of a fresh observation at the nodes (latent + white
        noise, scaled units), or None when only the mean was tabulated.
    """

    active: tuple
    lower: np.ndarray
    step: np.ndarray
    covered_lower: np.ndarray
    covered_upper: np.ndarray
    mean: np.ndarray
    log_var: np.ndarray | None = None

    @property
    def n_nodes(self) -> int:
        """Number of grid nodes."""
        return int(self.mean.size)

    def covers(self, Xs: np.ndarray) -> np.ndarray:
        """Rows of ``Xs`` (scaled features, all columns) inside the covered box."""
        a = Xs[:, list(self.active)]
        return np.all((a >= self.covered_lower) & (a <= self.covered_upper), axis=1)

    def _coefficients(self, name: str) -> np.ndarray:
        # the B-spline coefficients of the node values, computed once per grid (the
        # prefilter is a recursive filter along each axis: O(nodes))
        cache = self.__dict__.setdefault("_coef", {})
        if name not in cache:
            from scipy.ndimage import spline_filter

            cache[name] = spline_filter(getattr(self, name), order=3, mode="mirror")
        return cache[name]

    def predict(self, Xs: np.ndarray, return_var: bool = False):
        """Mean (and variance, if tabulated and asked) at rows of ``Xs`` the grid covers."""
        from scipy.ndimage import map_coordinates

        coords = ((Xs[:, list(self.active)] - self.lower) / self.step).T
        mu = map_coordinates(self._coefficients("mean"), coords, order=3, mode="mirror", prefilter=False)
        if not return_var:
            return mu, None
        if self.log_var is None:
            raise ValueError("this grid holds the posterior mean only")
        lv = map_coordinates(self._coefficients("log_var"), coords, order=3, mode="mirror", prefilter=False)
        return mu, np.exp(lv)

    # -- persistence: plain arrays (see surrogate.persist) ---------------------------
    def to_arrays(self, prefix: str = "grid.") -> dict:
        """The grid as named arrays (saved with the model)."""
        out = {f"{prefix}active": np.asarray(self.active, float), f"{prefix}lower": self.lower,
               f"{prefix}step": self.step, f"{prefix}covered_lower": self.covered_lower,
               f"{prefix}covered_upper": self.covered_upper, f"{prefix}shape": np.asarray(self.mean.shape, float),
               f"{prefix}mean": self.mean.ravel().astype(np.float32)}
        if self.log_var is not None:  # float32: 6e-8 relative, far below the interpolation error
            out[f"{prefix}log_var"] = self.log_var.ravel().astype(np.float32)
        return out

    @classmethod
    def from_arrays(cls, arrays: dict, prefix: str = "grid.") -> "PosteriorGrid | None":
        """The grid saved by :meth:`to_arrays` (None when the arrays hold none)."""
        if f"{prefix}mean" not in arrays:
            return None
        shape = tuple(int(s) for s in arrays[f"{prefix}shape"])
        lv = arrays.get(f"{prefix}log_var")
        return cls(tuple(int(a) for a in arrays[f"{prefix}active"]), np.asarray(arrays[f"{prefix}lower"], float),
                   np.asarray(arrays[f"{prefix}step"], float), np.asarray(arrays[f"{prefix}covered_lower"], float),
                   np.asarray(arrays[f"{prefix}covered_upper"], float),
                   np.asarray(arrays[f"{prefix}mean"], float).reshape(shape),
                   None if lv is None else np.asarray(lv, float).reshape(shape))


def grid_axes(box_lower, box_upper, length_scales, nodes_per_length_scale: int = NODES_PER_LENGTH_SCALE,
              max_nodes: int = MAX_NODES):
    """Node origin, spacing and counts covering [box_lower, box_upper] (scaled units) with
    about ``nodes_per_length_scale`` nodes per length scale, coarsened until the grid has at
    most ``max_nodes`` nodes; None when even ``MIN_NODES_PER_LENGTH_SCALE`` is too many."""
    lo, hi, ls = (np.asarray(v, float) for v in (box_lower, box_upper, length_scales))
    span = np.maximum(hi - lo, 1e-9)
    per = float(nodes_per_length_scale)
    while per >= MIN_NODES_PER_LENGTH_SCALE:
        inner = np.maximum(np.ceil(span / ls * per), 4).astype(int)
        if math.prod(int(n) + 1 + 2 * PAD_NODES for n in inner) <= max_nodes:
            step = span / inner
            return lo - PAD_NODES * step, step, inner + 1 + 2 * PAD_NODES
        per *= 0.8
    return None


def node_coordinates(lower, step, counts) -> np.ndarray:
    """All nodes of the grid, one row each (C order: the last column varies fastest)."""
    axes = [lo + st * np.arange(n) for lo, st, n in zip(lower, step, counts)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(axes))


def interpolation_error(grid: PosteriorGrid, exact, Xs: np.ndarray) -> dict:
    """Largest differences between grid and exact posterior at rows ``Xs`` (scaled features
    the grid covers): ``exact(Xs, return_var)`` → (mean, variance) in scaled units."""
    with_var = grid.log_var is not None
    mu_g, var_g = grid.predict(Xs, with_var)
    mu_e, var_e = exact(Xs, with_var)
    out = {"points": int(len(Xs)), "max_abs_error_mean": float(np.max(np.abs(mu_g - mu_e)))}
    if with_var:
        out["max_rel_error_sd"] = float(np.max(np.abs(np.sqrt(var_g / var_e) - 1.0)))
    return out
