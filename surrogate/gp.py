"""Gaussian-process regressor with an anisotropic Matérn kernel, learned white noise and
optional per-sample (heteroscedastic) noise — a scikit-learn estimator on generic X.

Noise model: training sample i has noise variance ``sample_noise_var[i]`` (e.g. the
high-fidelity run's own scatter between sub-windows) on top of a learned homoscedastic
white-noise level. For a new point the heteroscedastic part is predicted by a
k-nearest-neighbour average of the training noise variances, so
``predict(X, return_std=True)`` returns the spread of a *fresh observation* (latent
variance + white + local noise), not only of the mean.
"""
from __future__ import annotations

import threading

import numpy as np
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel
from sklearn.utils.validation import check_is_fitted, validate_data

_CONDITION_LOCK = threading.Lock()


class GPRegressor(RegressorMixin, BaseEstimator):
    """Anisotropic Matérn GP (ν = ``nu``) with white + per-sample noise on scaled inputs.

    Hyper-parameters are fitted on at most ``max_hyper_samples`` points (random subset,
    ``random_state``) with ``n_restarts_optimizer`` restarts, then the GP is conditioned on
    all points with those hyper-parameters fixed (cost O(n³) once).
    """

    def __init__(self, nu: float = 2.5, n_restarts_optimizer: int = 2, max_hyper_samples: int = 600,
                 noise_neighbours: int = 10, random_state: int = 0, kernel_theta=None):
        self.nu = nu
        self.n_restarts_optimizer = n_restarts_optimizer
        self.max_hyper_samples = max_hyper_samples
        self.noise_neighbours = noise_neighbours
        self.random_state = random_state
        #: log hyper-parameters to start from and keep (warm start: no optimisation), e.g. a
        #: previous model's ``kernel_.theta``; None searches them.
        self.kernel_theta = kernel_theta

    def _kernel(self, d: int):
        return (ConstantKernel(1.0, (1e-3, 1e3)) * Matern(np.ones(d), (1e-2, 1e2), nu=self.nu)
                + WhiteKernel(1e-2, (1e-6, 1e1)))

    def fit(self, X, y, sample_noise_var=None):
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
        alpha = nv + 1e-8
        if self.kernel_theta is not None:
            theta = np.asarray(self.kernel_theta, float)
            if theta.shape != self._kernel(d).theta.shape:
                raise ValueError(f"kernel_theta has {theta.size} values; this kernel has {self._kernel(d).theta.size}")
            self.kernel_ = self._kernel(d).clone_with_theta(theta)
        else:
            rng = np.random.default_rng(self.random_state)
            sub = rng.choice(n, size=min(n, self.max_hyper_samples), replace=False)
            hyper = GaussianProcessRegressor(self._kernel(d), alpha=alpha[sub],
                                             n_restarts_optimizer=self.n_restarts_optimizer,
                                             random_state=self.random_state, normalize_y=False)
            hyper.fit(Xs[sub], ys[sub])
            self.kernel_ = hyper.kernel_
        self._condition(Xs, ys, alpha)
        self.train_noise_var_ = nv
        return self

    def _condition(self, Xs, ys, alpha) -> None:
        from scipy.linalg import cho_solve

        self.gpr_ = GaussianProcessRegressor(self.kernel_, alpha=alpha, optimizer=None, normalize_y=False)
        self.gpr_.fit(Xs, ys)
        self.X_train_scaled_ = Xs
        self.y_train_scaled_ = ys
        self.alpha_train_ = alpha
        # fast prediction: K⁻¹ once, kernel rows by one GEMM (see _predict_fast)
        self._kinv = cho_solve((self.gpr_.L_, True), np.eye(len(Xs)))
        ls = np.atleast_1d(self.kernel_.k1.k2.length_scale).astype(float)
        self._xl = Xs / ls
        self._xl_sq = np.sum(self._xl ** 2, axis=1)
        self._ls = ls

    def _kernel_rows(self, Xs):
        """k(X*, X_train) of the Matérn part (the white noise has no cross-covariance)."""
        xl = Xs / self._ls
        d2 = np.sum(xl ** 2, axis=1)[:, None] + self._xl_sq[None, :] - 2.0 * xl @ self._xl.T
        r = np.sqrt(np.clip(d2, 0.0, None))
        c = float(self.kernel_.k1.k1.constant_value)
        nu = self.kernel_.k1.k2.nu
        if nu == 2.5:
            s5 = np.sqrt(5.0) * r
            return c * (1.0 + s5 + s5 * s5 / 3.0) * np.exp(-s5)
        if nu == 1.5:
            s3 = np.sqrt(3.0) * r
            return c * (1.0 + s3) * np.exp(-s3)
        if nu == 0.5:
            return c * np.exp(-r)
        return c * self.kernel_.k1.k2(Xs, self.X_train_scaled_)

    #: Batches up to this size take the triangular-solve path for the variance.
    SMALL_BATCH = 64

    def _predict_fast(self, Xs, return_std: bool):
        """Mean K*·α and variance k** − rowsum((K*·K⁻¹) ∘ K*): the same numbers as
        sklearn's predict, an order of magnitude faster on large batches. Small batches
        (what-if queries) compute the variance as k** − ‖L⁻¹k*‖², a triangular solve that
        reads half the memory of a product with K⁻¹."""
        from scipy.linalg import solve_triangular

        out_mu = np.empty(len(Xs))
        out_sd = np.empty(len(Xs)) if return_std else None
        prior = float(self.kernel_.k1.k1.constant_value) + self.white_noise_var_
        for start in range(0, len(Xs), 4096):
            ks = self._kernel_rows(Xs[start:start + 4096])
            out_mu[start:start + len(ks)] = ks @ self.gpr_.alpha_
            if return_std:
                if len(ks) <= self.SMALL_BATCH:
                    v = solve_triangular(self.gpr_.L_, ks.T, lower=True, check_finite=False)
                    var = prior - np.sum(v ** 2, axis=0)
                else:
                    var = prior - np.einsum("ij,ij->i", ks @ self._kinv, ks)
                out_sd[start:start + len(ks)] = np.sqrt(np.clip(var, 1e-12, None))
        return out_mu, out_sd

    def local_noise_var(self, Xs) -> np.ndarray:
        """Heteroscedastic noise variance at scaled inputs: mean of the ``noise_neighbours``
        nearest training points' sample noise variances (scaled-target units)."""
        from scipy.spatial import cKDTree

        if getattr(self, "_noise_tree", None) is None:
            self._noise_tree = cKDTree(self.X_train_scaled_)
        k = min(self.noise_neighbours, len(self.train_noise_var_))
        _, idx = self._noise_tree.query(Xs, k=k)
        idx = np.asarray(idx).reshape(len(Xs), k)
        return np.clip(self.train_noise_var_[idx].mean(axis=1), 0.0, None)

    @property
    def white_noise_var_(self) -> float:
        return float(self.kernel_.k2.noise_level)

    def predict(self, X, return_std: bool = False):
        self._ensure_conditioned()
        check_is_fitted(self, "gpr_")
        X = validate_data(self, X, dtype=float, reset=False)
        Xs = (X - self.x_mean_) / self.x_scale_
        mu, sd = self._predict_fast(Xs, return_std)
        if not return_std:
            return mu * self.y_scale_ + self.y_mean_
        # sd is latent + white (k(x, x) has the white term); add the local sample noise
        het = self.local_noise_var(Xs)
        total = np.sqrt(sd ** 2 + het)
        return mu * self.y_scale_ + self.y_mean_, total * self.y_scale_

    # -- persistence without pickle: arrays + JSON ---------------------------------
    def state(self) -> tuple[dict, dict]:
        """(arrays, json) enough to rebuild identical predictions (see :meth:`from_state`)."""
        self._ensure_conditioned()
        check_is_fitted(self, "gpr_")
        arrays = {"x_mean": self.x_mean_, "x_scale": self.x_scale_, "X_train_scaled": self.X_train_scaled_,
                  "y_train_scaled": self.y_train_scaled_, "alpha_train": self.alpha_train_,
                  "train_noise_var": self.train_noise_var_, "theta": self.kernel_.theta}
        params = {k: (None if k == "kernel_theta" else v) for k, v in self.get_params().items()}
        meta = {"params": params, "y_mean": self.y_mean_, "y_scale": self.y_scale_,
                "kernel": repr(self.kernel_), "n_features_in": int(self.n_features_in_)}
        return arrays, meta

    @classmethod
    def from_state(cls, arrays: dict, meta: dict) -> "GPRegressor":
        est = cls(**{k: v for k, v in meta["params"].items() if k != "kernel_theta"})
        d = int(meta["n_features_in"])
        est.x_mean_, est.x_scale_ = arrays["x_mean"], arrays["x_scale"]
        est.y_mean_, est.y_scale_ = float(meta["y_mean"]), float(meta["y_scale"])
        est.kernel_ = est._kernel(d).clone_with_theta(arrays["theta"])
        # conditioning (Cholesky, K⁻¹) is deferred to the first prediction: loading a
        # multi-target model stays fast, and unused targets cost nothing
        est._pending = (arrays["X_train_scaled"], arrays["y_train_scaled"], arrays["alpha_train"])
        est.X_train_scaled_ = arrays["X_train_scaled"]
        est.train_noise_var_ = arrays["train_noise_var"]
        est.n_features_in_ = d
        return est

    def _ensure_conditioned(self) -> None:
        if "_pending" not in self.__dict__:
            return
        with _CONDITION_LOCK:  # service threads may ask at once
            pending = self.__dict__.get("_pending")
            if pending is not None:
                self._condition(*pending)
                del self.__dict__["_pending"]
