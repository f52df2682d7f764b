"""The conditioned Gaussian process that answers queries: exact posterior, its grid
(:mod:`surrogate.posterior_grid`), the local noise — with numpy and scipy only.

:class:`surrogate.gp.GPRegressor` (a scikit-learn estimator) searches the hyper-parameters
and builds a :class:`GPPosterior`; a model directory loads straight into one, so a what-if
query never imports scikit-learn (≈ 1.4 s cold, most of it scipy.stats). The exact path is
the standard GP regression algorithm (Rasmussen & Williams 2006, algorithm 2.1) on a
hand-written Matérn kernel: scikit-learn's kernels would bring that import back, and the
in-place kernel rows below are ≈ 3× faster for large batches.

References
----------
C. E. Rasmussen and C. K. I. Williams, *Gaussian Processes for Machine Learning*, MIT
Press 2006: algorithm 2.1 (prediction), eq. 4.17 (Matérn ν = 5/2), eq. 5.12 (LOO).
"""
from __future__ import annotations

import math
import threading

import numpy as np

from .posterior_grid import PosteriorGrid, grid_axes, interpolation_error, node_coordinates

_CONDITION_LOCK = threading.Lock()


def matern(r: np.ndarray, nu: float, constant: float) -> np.ndarray:
    """c·M_ν(r) in place on ``r`` (distances in length-scale units); ν ∈ {1/2, 3/2, 5/2}
    (R&W eq. 4.17): the three the estimator offers."""
    if nu == 2.5:
        r *= math.sqrt(5.0)                     # s = √5·r
        e = np.exp(-r)
        poly = r * r
        poly *= 1.0 / 3.0
        poly += r
        poly += 1.0                             # 1 + s + s²/3
        poly *= e
        poly *= constant
        return poly
    if nu == 1.5:
        r *= math.sqrt(3.0)
        e = np.exp(-r)
        r += 1.0
        r *= e
        r *= constant
        return r
    if nu == 0.5:
        np.exp(-r, out=r)
        r *= constant
        return r
    raise ValueError(f"Matérn ν = {nu}: supported 0.5, 1.5, 2.5")


class GPPosterior:
    """A GP conditioned on scaled training data, with optional posterior grid.

    All arrays are in scaled units: features (x − x_mean)/x_scale, targets (y − y_mean)/y_scale.

    Parameters
    ----------
    x_mean, x_scale, y_mean, y_scale : array_like, float
        The affine scalings of features and target.
    theta : array_like
        Log hyper-parameters of the full kernel (constant, length scales, white noise), in
        scikit-learn's order — a warm start reads them.
    nu : float
        Matérn smoothness.
    active : array_like of bool
        The features the kernel uses (ARD pruning).
    X_train, y_train : array_like
        Training data.
    jitter : array_like
        Per-sample noise variance added to the diagonal (the sample noise + 1e-8).
    train_noise_var : array_like
        Per-sample noise variance (the heteroscedastic part of a fresh observation).
    noise_neighbours : int
        k of the k-NN that spreads ``train_noise_var`` to new points.
    grid : PosteriorGrid, optional
        The tabulated posterior (the fast path).
    """

    CHUNK = 1024

    def __init__(self, x_mean, x_scale, y_mean, y_scale, theta, nu, active, X_train, y_train, jitter,
                 train_noise_var, noise_neighbours: int = 10, grid: PosteriorGrid | None = None,
                 grid_record: dict | None = None, pruning: dict | None = None, random_state: int = 0,
                 estimator_params: dict | None = None):
        self.x_mean, self.x_scale = np.asarray(x_mean, float), np.asarray(x_scale, float)
        self.y_mean, self.y_scale = float(y_mean), float(y_scale)
        self.theta = np.asarray(theta, float)
        d = len(self.x_mean)
        self.constant = float(np.exp(self.theta[0]))
        self.length_scales = np.exp(self.theta[1:1 + d])
        self.white = float(np.exp(self.theta[-1]))
        self.nu = float(nu)
        self.active = np.asarray(active, bool)
        self.X_train, self.y_train = np.asarray(X_train, float), np.asarray(y_train, float)
        self.jitter = np.asarray(jitter, float)
        self.train_noise_var = np.asarray(train_noise_var, float)
        self.noise_neighbours = int(noise_neighbours)
        self.grid, self.grid_record, self.pruning = grid, grid_record, pruning
        self.random_state = random_state
        #: the parameters of the estimator that built it (recorded in the model card)
        self.estimator_params = dict(estimator_params or {})
        self._ls = self.length_scales[self.active]
        self._xl = self.X_train[:, self.active] / self._ls
        self._xl_sq = np.sum(self._xl ** 2, axis=1)
        self._chol = None  # (L, α) of K + σ²I: computed on the first exact prediction

    @property
    def n_features(self) -> int:
        """Number of feature columns the posterior takes."""
        return len(self.x_mean)

    # -- exact posterior --------------------------------------------------------------
    def kernel_rows(self, Xs: np.ndarray) -> np.ndarray:
        """k(X*, X_train) of the Matérn part (the white noise has no cross-covariance) on
        the active columns, computed in place on one buffer (batch × n_train is the cost)."""
        xl = Xs[:, self.active] / self._ls
        r = xl @ self._xl.T
        r *= -2.0
        r += np.sum(xl ** 2, axis=1)[:, None]
        r += self._xl_sq[None, :]
        np.clip(r, 0.0, None, out=r)
        np.sqrt(r, out=r)
        return matern(r, self.nu, self.constant)

    def _factor(self):
        """Cholesky factor L of K + (σ_w² + jitter)·I and α = K⁻¹y (R&W algorithm 2.1)."""
        if self._chol is None:
            from scipy.linalg import cho_solve, cholesky

            with _CONDITION_LOCK:  # service threads may ask at once
                if self._chol is None:
                    K = self.kernel_rows(self.X_train)
                    K[np.diag_indices_from(K)] += self.white + self.jitter
                    L = cholesky(K, lower=True, check_finite=False, overwrite_a=True)
                    self._chol = (L, cho_solve((L, True), self.y_train, check_finite=False))
        return self._chol

    def prior_var(self) -> float:
        """Prior variance of the latent function (scaled units)."""
        return self.constant + self.white

    def predict_exact(self, Xs: np.ndarray, return_var: bool = False):
        """Exact posterior (scaled units): mean k*·α and the variance of a fresh observation
        k** + σ_w² − ‖L⁻¹k*‖² (a triangular solve, O(n²) per point)."""
        from scipy.linalg import solve_triangular

        L, alpha = self._factor()
        mu = np.empty(len(Xs))
        var = np.empty(len(Xs)) if return_var else None
        for start in range(0, len(Xs), self.CHUNK):
            ks = self.kernel_rows(Xs[start:start + self.CHUNK])
            mu[start:start + len(ks)] = ks @ alpha
            if return_var:
                v = solve_triangular(L, ks.T, lower=True, check_finite=False)
                var[start:start + len(ks)] = np.clip(self.prior_var() - np.sum(v ** 2, axis=0), 1e-12, None)
        return mu, var

    def loo_rmse(self) -> float:
        """Leave-one-out RMSE (scaled units): r_i = α_i / [K⁻¹]_ii (R&W eq. 5.12)."""
        from scipy.linalg import solve_triangular

        L, alpha = self._factor()
        Linv = solve_triangular(L, np.eye(len(L)), lower=True, check_finite=False)
        return float(np.sqrt(np.mean((alpha / np.sum(Linv ** 2, axis=0)) ** 2)))

    # -- the fast path ----------------------------------------------------------------
    def predict_scaled(self, Xs: np.ndarray, return_var: bool = False):
        """Grid where it covers the point (and holds what is asked), exact elsewhere."""
        grid = self.grid
        if grid is None or (return_var and grid.log_var is None):
            return self.predict_exact(Xs, return_var)
        inside = grid.covers(Xs)
        if inside.all():
            return grid.predict(Xs, return_var)
        mu = np.empty(len(Xs))
        var = np.empty(len(Xs)) if return_var else None
        for mask, fn in ((inside, grid.predict), (~inside, self.predict_exact)):
            if mask.any():
                m, v = fn(Xs[mask], return_var)
                mu[mask] = m
                if return_var:
                    var[mask] = v
        return mu, var

    def tabulate(self, box_lower, box_upper, with_variance: bool = True, check_points: int = 2000) -> dict | None:
        """Tabulate the posterior on a grid covering the feature box [box_lower, box_upper]
        (feature units) over the active features, and measure the interpolation error
        against the exact GP at ``check_points`` random points of the box (latent units).
        Returns that record, or None when the grid would be too large (exact GP serves)."""
        act = np.flatnonzero(self.active)
        lo = ((np.asarray(box_lower, float) - self.x_mean) / self.x_scale)[act]
        hi = ((np.asarray(box_upper, float) - self.x_mean) / self.x_scale)[act]
        axes = grid_axes(lo, hi, self._ls)
        self.grid = self.grid_record = None
        if axes is None:
            return None
        lower, step, counts = axes
        nodes = np.zeros((int(np.prod(counts)), self.n_features))
        nodes[:, act] = node_coordinates(lower, step, counts)
        mu, var = self.predict_exact(nodes, with_variance)
        shape = tuple(int(c) for c in counts)
        grid = PosteriorGrid(tuple(int(a) for a in act), lower, step, lo, hi, mu.reshape(shape),
                             np.log(var).reshape(shape) if with_variance else None)
        rng = np.random.default_rng(self.random_state)
        pts = np.zeros((check_points, self.n_features))
        pts[:, act] = rng.uniform(lo, hi, (check_points, len(act)))
        err = interpolation_error(grid, self.predict_exact, pts)
        record = {"nodes": grid.n_nodes, "shape": list(shape), "active_features": [int(a) for a in act],
                  "check_points": err["points"],
                  "max_abs_error_mean_latent": err["max_abs_error_mean"] * self.y_scale}
        if "max_rel_error_sd" in err:
            record["max_rel_error_sd"] = err["max_rel_error_sd"]
        self.grid, self.grid_record = grid, record
        return record

    def local_noise_var(self, Xs: np.ndarray) -> np.ndarray:
        """Heteroscedastic noise variance at scaled inputs: mean of the ``noise_neighbours``
        nearest training points' sample noise variances (scaled-target units)."""
        if not np.any(self.train_noise_var > 0):
            return np.zeros(len(Xs))
        tree = self.__dict__.get("_noise_tree")
        if tree is None:
            from scipy.spatial import cKDTree

            tree = self._noise_tree = cKDTree(self.X_train)
        k = min(self.noise_neighbours, len(self.train_noise_var))
        _, idx = tree.query(Xs, k=k, workers=-1 if len(Xs) > 4096 else 1)
        idx = np.asarray(idx).reshape(len(Xs), k)
        return np.clip(self.train_noise_var[idx].mean(axis=1), 0.0, None)

    def predict(self, X, return_std: bool = False, include_noise: bool = True):
        """Posterior mean (and sd of a fresh observation: latent + white + local noise) in
        target units at feature rows ``X``; ``include_noise=False`` gives the sd of the
        latent function alone (what more runs can reduce: the acquisition's measure)."""
        X = np.asarray(X, float)
        if X.ndim != 2 or X.shape[1] != self.n_features:
            raise ValueError(f"X must have {self.n_features} feature columns, got shape {X.shape}")
        Xs = (X - self.x_mean) / self.x_scale
        mu, var = self.predict_scaled(Xs, return_std)
        mean = mu * self.y_scale + self.y_mean
        if not return_std:
            return mean
        if not include_noise:
            return mean, np.sqrt(np.clip(var - self.white, 0.0, None)) * self.y_scale
        return mean, np.sqrt(var + self.local_noise_var(Xs)) * self.y_scale

    # -- persistence: arrays + JSON (surrogate.persist) ---------------------------------
    def state(self) -> tuple[dict, dict]:
        """Arrays (safetensors) and metadata (model card) that :meth:`from_state` rebuilds this
        posterior from."""
        arrays = {"x_mean": self.x_mean, "x_scale": self.x_scale, "X_train_scaled": self.X_train,
                  "y_train_scaled": self.y_train, "jitter": self.jitter, "train_noise_var": self.train_noise_var,
                  "theta": self.theta, "active": self.active.astype(float)}
        if self.grid is not None:
            arrays.update(self.grid.to_arrays())
        ls = ", ".join(f"{v:.3g}" for v in self.length_scales)
        meta = {"params": self.estimator_params, "y_mean": self.y_mean, "y_scale": self.y_scale,
                "kernel": f"{math.sqrt(self.constant):.3g}**2 * Matern(length_scale=[{ls}], nu={self.nu:g}) "
                          f"+ WhiteKernel(noise_level={self.white:.3g})",
                "n_features_in": self.n_features, "pruning": self.pruning, "grid": self.grid_record}
        return arrays, meta

    @classmethod
    def from_state(cls, arrays: dict, meta: dict) -> "GPPosterior":
        """The posterior saved by :meth:`state` (arrays from safetensors, metadata from the
        model card)."""
        d = int(meta["n_features_in"])
        params = meta.get("params", {})
        # models written before ARD pruning have no mask: every feature active
        active = np.asarray(arrays["active"]) > 0.5 if "active" in arrays else np.ones(d, bool)
        # the per-sample jitter was saved as "alpha_train" before it got its own name
        jitter = arrays["jitter"] if "jitter" in arrays else arrays["alpha_train"]
        return cls(arrays["x_mean"], arrays["x_scale"], meta["y_mean"], meta["y_scale"], arrays["theta"],
                   params.get("nu", 2.5), active, arrays["X_train_scaled"], arrays["y_train_scaled"],
                   jitter, arrays["train_noise_var"], params.get("noise_neighbours", 10),
                   PosteriorGrid.from_arrays(arrays), meta.get("grid"), meta.get("pruning"),
                   params.get("random_state", 0), params)
