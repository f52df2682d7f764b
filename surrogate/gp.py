"""Gaussian-process regressor with an anisotropic Matérn kernel, learned white noise and
optional per-sample (heteroscedastic) noise — a scikit-learn estimator on generic X.

Noise model: training sample i has noise variance ``sample_noise_var[i]`` (e.g. the
high-fidelity run's own scatter between sub-windows) on top of a learned homoscedastic
white-noise level. For a new point the heteroscedastic part is predicted by a
k-nearest-neighbour average of the training noise variances, so
``predict(X, return_std=True)`` returns the spread of a *fresh observation* (latent
variance + white + local noise), not only of the mean.

Scale: after the hyper-parameter search, features whose length scale says they do not
matter are pruned (ARD pruning, accepted only when the leave-one-out error does not rise),
and :meth:`GPRegressor.tabulate` stores the posterior on a grid over the remaining
features (:mod:`surrogate.posterior_grid`). The conditioned GP is a
:class:`surrogate.gp_posterior.GPPosterior` (numpy/scipy only), which is what a model
directory loads into.
"""
from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.utils.validation import check_is_fitted, validate_data

from .gp_posterior import GPPosterior


class GPRegressor(RegressorMixin, BaseEstimator):
    """Anisotropic Matérn GP (ν = ``nu``) with white + per-sample noise on scaled inputs.

    Hyper-parameters are fitted on at most ``max_hyper_samples`` points (random subset,
    ``random_state``) with ``n_restarts_optimizer`` restarts, then the GP is conditioned on
    all points with those hyper-parameters fixed (cost O(n³) once).
    """

    #: ARD pruning: a feature whose fitted length scale is at least this (scaled units; the
    #: training data spread over about ±1.7) changes the kernel by < 1 % across the whole
    #: domain ((5/6)·(3.5/40)² ≈ 0.6 % for Matérn 5/2) ...
    PRUNE_LENGTH_SCALE = 40.0
    #: ... and is dropped only if the leave-one-out RMSE of the GP without it is at most
    #: (1 + PRUNE_LOO_TOLERANCE) × that of the GP with it. Measured on the reference data
    #: (3000 runs, physics 80b0fac2f2db): accepted for eight targets (main target LOO
    #: 0.04279 → 0.04273), refused for contact_fraction (0.263 → 0.275). On the data of
    #: physics 706c44048875 it was accepted for all nine (contact_fraction 0.1004 → 0.1011),
    #: on e70f52cef24c refused for contact_fraction (0.148 → 0.162): the rule decides per
    #: dataset, nothing is hard-wired.
    PRUNE_LOO_TOLERANCE = 0.01

    def __init__(self, nu: float = 2.5, n_restarts_optimizer: int = 2, max_hyper_samples: int = 600,
                 noise_neighbours: int = 10, random_state: int = 0, kernel_theta=None):
        self.nu = nu
        self.n_restarts_optimizer = n_restarts_optimizer
        self.max_hyper_samples = max_hyper_samples
        self.noise_neighbours = noise_neighbours
        self.random_state = random_state
        #: log hyper-parameters to start from and keep (warm start: no optimisation), e.g. a
        #: previous model's ``theta``; None searches them.
        self.kernel_theta = kernel_theta

    def _kernel(self, d: int):
        from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel

        return (ConstantKernel(1.0, (1e-3, 1e3)) * Matern(np.ones(d), (1e-2, 1e2), nu=self.nu)
                + WhiteKernel(1e-2, (1e-6, 1e1)))

    def fit(self, X, y, sample_noise_var=None):
        """Search the kernel hyper-parameters (or keep ``kernel_theta``), prune inactive features
        (ARD) if the leave-one-out error holds, and condition on ``X``, ``y`` with per-sample
        noise ``sample_noise_var``."""
        X, y = validate_data(self, X, y, y_numeric=True, dtype=float)
        n, d = X.shape
        self.x_mean_ = X.mean(axis=0)
        self.x_scale_ = X.std(axis=0)
        self.x_scale_[self.x_scale_ == 0] = 1.0
        self.y_mean_ = float(y.mean())
        self.y_scale_ = float(y.std()) or 1.0
        Xs = (X - self.x_mean_) / self.x_scale_
        ys = (y - self.y_mean_) / self.y_scale_
        nv = np.zeros(n) if sample_noise_var is None else np.asarray(sample_noise_var, float) / self.y_scale_ ** 2
        if nv.shape != (n,) or not np.all(np.isfinite(nv)) or np.any(nv < 0):
            raise ValueError("sample_noise_var must be n finite non-negative values")
        if self.kernel_theta is not None:
            theta = np.asarray(self.kernel_theta, float)
            if theta.shape != self._kernel(d).theta.shape:
                raise ValueError(f"kernel_theta has {theta.size} values; this kernel has {self._kernel(d).theta.size}")
            self.kernel_ = self._kernel(d).clone_with_theta(theta)
        else:
            from sklearn.gaussian_process import GaussianProcessRegressor

            rng = np.random.default_rng(self.random_state)
            sub = rng.choice(n, size=min(n, self.max_hyper_samples), replace=False)
            hyper = GaussianProcessRegressor(self._kernel(d), alpha=nv[sub] + 1e-8,
                                             n_restarts_optimizer=self.n_restarts_optimizer,
                                             random_state=self.random_state, normalize_y=False)
            hyper.fit(Xs[sub], ys[sub])
            self.kernel_ = hyper.kernel_
        params = {k: (None if k == "kernel_theta" else v) for k, v in self.get_params().items()}

        def posterior(active):
            return GPPosterior(self.x_mean_, self.x_scale_, self.y_mean_, self.y_scale_, self.kernel_.theta, self.nu,
                               active, Xs, ys, nv + 1e-8, nv, self.noise_neighbours,
                               random_state=self.random_state, estimator_params=params)

        full = posterior(np.ones(d, bool))
        keep = full.length_scales < self.PRUNE_LENGTH_SCALE
        if keep.all() or not keep.any():
            self.posterior_ = full
        else:  # ARD pruning, kept only if the leave-one-out error does not rise
            pruned = posterior(keep)
            loo_all, loo_pruned = full.loo_rmse(), pruned.loo_rmse()
            accepted = loo_pruned <= (1 + self.PRUNE_LOO_TOLERANCE) * loo_all
            record = {"dropped_features": [int(i) for i in np.flatnonzero(~keep)], "loo_rmse_all": loo_all,
                      "loo_rmse_pruned": loo_pruned, "accepted": bool(accepted)}
            self.posterior_ = pruned if accepted else full
            self.posterior_.pruning = record
        return self

    @property
    def theta(self) -> np.ndarray:
        """Log hyper-parameters (constant, length scales, white noise): a warm start's input."""
        return self.kernel_.theta

    @property
    def active_(self) -> np.ndarray:
        """Mask of the features the fitted GP depends on (after ARD pruning)."""
        return self.posterior_.active

    @property
    def pruning_(self) -> dict | None:
        """What ARD pruning tried and kept (leave-one-out errors), for the model card."""
        return self.posterior_.pruning

    def tabulate(self, box_lower, box_upper, with_variance: bool = True) -> dict | None:
        """The posterior on a grid over the feature box (see :meth:`GPPosterior.tabulate`)."""
        check_is_fitted(self, "posterior_")
        return self.posterior_.tabulate(box_lower, box_upper, with_variance)

    def local_noise_var(self, Xs) -> np.ndarray:
        """Run-to-run noise variance near feature rows ``X`` (mean of the nearest training
        points')."""
        return self.posterior_.local_noise_var(Xs)

    def predict(self, X, return_std: bool = False, include_noise: bool = True):
        """Mean (and sd of a fresh observation, or of the latent function alone with
        ``include_noise=False``), see :meth:`GPPosterior.predict`."""
        check_is_fitted(self, "posterior_")
        X = validate_data(self, X, dtype=float, reset=False)
        return self.posterior_.predict(X, return_std, include_noise)

    def state(self) -> tuple[dict, dict]:
        """(arrays, json) enough to rebuild identical predictions (:meth:`GPPosterior.from_state`)."""
        check_is_fitted(self, "posterior_")
        return self.posterior_.state()
