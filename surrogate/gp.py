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
        self.gpr_ = GaussianProcessRegressor(self.kernel_, alpha=alpha, optimizer=None, normalize_y=False)
        self.gpr_.fit(Xs, ys)
        self.X_train_scaled_ = Xs
        self.y_train_scaled_ = ys
        self.alpha_train_ = alpha
        # fast prediction: kernel rows by one GEMM (see _predict_fast); the Nyström basis
        # of the large-batch variance is computed on first need
        self._nys = None  # the Nyström basis of the variance belongs to this conditioning
        ls = np.atleast_1d(self.kernel_.k1.k2.length_scale).astype(float)
        self._xl = Xs / ls
        self._xl_sq = np.sum(self._xl ** 2, axis=1)
        self._ls = ls

    def _kernel_rows(self, Xs):
        """k(X*, X_train) of the Matérn part (the white noise has no cross-covariance),
        computed in place on one buffer (the batch × n_train arrays are the cost)."""
        xl = Xs / self._ls
        r = xl @ self._xl.T
        r *= -2.0
        r += np.sum(xl ** 2, axis=1)[:, None]
        r += self._xl_sq[None, :]
        np.clip(r, 0.0, None, out=r)
        np.sqrt(r, out=r)
        c = float(self.kernel_.k1.k1.constant_value)
        nu = self.kernel_.k1.k2.nu
        if nu == 2.5:
            r *= np.sqrt(5.0)                       # s = √5·r
            e = np.exp(-r)
            poly = r * r
            poly *= 1.0 / 3.0
            poly += r
            poly += 1.0                             # 1 + s + s²/3
            poly *= e
            poly *= c
            return poly
        if nu == 1.5:
            r *= np.sqrt(3.0)
            e = np.exp(-r)
            r += 1.0
            r *= e
            r *= c
            return r
        if nu == 0.5:
            np.exp(-r, out=r)
            r *= c
            return r
        return c * self.kernel_.k1.k2(Xs, self.X_train_scaled_)

    #: Batches up to NYSTROM_MIN_BATCH take the exact triangular-solve path for the variance.
    #: Query rows per block of kernel rows (block × n_train doubles stay cache-sized).
    CHUNK = 1024
    #: Batches above this size take the Nyström path for the variance (below: exact).
    NYSTROM_MIN_BATCH = 2048
    #: Inducing points of the Nyström variance (farthest-point subset of the training
    #: inputs in length-scale units). Measured on the shipped hold-out set (3000 training
    #: runs): 800 → latent sd within 2.4 % (max) / 0.03 % (median) of the exact one;
    #: 400 → 11 % / 0.4 %; 200 → 36 % / 3.6 %.
    NYSTROM_INDUCING = 800

    def _nystrom(self):
        """(indices Z, B) with var(x*) ≈ k** − k*Zᵀ·B·k*Z, B = KZZ⁻¹·KZX·(K+Σ)⁻¹·KXZ·KZZ⁻¹:
        the exact GP variance with k* replaced by its projection on the inducing kernel
        functions (Nyström). Cost per point O(m²) instead of O(n²); computed once."""
        nys = self.__dict__.get("_nys")
        if nys is not None:
            return nys
        from scipy.linalg import cho_factor, cho_solve

        with _CONDITION_LOCK:
            if self.__dict__.get("_nys") is None:
                xl = self._xl
                m = min(self.NYSTROM_INDUCING, len(xl))
                idx = [0]
                d = np.sum((xl - xl[0]) ** 2, axis=1)
                for _ in range(m - 1):
                    j = int(np.argmax(d))
                    idx.append(j)
                    d = np.minimum(d, np.sum((xl - xl[j]) ** 2, axis=1))
                idx = np.asarray(idx)
                kzx = self._kernel_rows(self.X_train_scaled_[idx])          # m × n
                kzz = kzx[:, idx] + 1e-8 * np.eye(m)
                W = cho_solve(cho_factor(kzz), kzx)                           # m × n
                self._nys = (idx, W @ cho_solve((self.gpr_.L_, True), W.T))    # W·(K+Σ)⁻¹·Wᵀ
        return self._nys

    def _predict_fast(self, Xs, return_std: bool):
        """Mean K*·α (exact) and variance. Batches up to NYSTROM_MIN_BATCH: the exact
        variance k** − ‖L⁻¹k*‖² (a triangular solve, O(n²) per point: the numbers of
        sklearn's predict). Larger batches: the Nyström variance (:meth:`_nystrom`), O(m²)
        per point, its accuracy measured at NYSTROM_INDUCING."""
        from scipy.linalg import solve_triangular

        out_mu = np.empty(len(Xs))
        out_sd = np.empty(len(Xs)) if return_std else None
        prior = float(self.kernel_.k1.k1.constant_value) + self.white_noise_var_
        nystrom = return_std and len(Xs) > self.NYSTROM_MIN_BATCH and len(self.X_train_scaled_) > self.NYSTROM_INDUCING
        if nystrom:
            idx, B = self._nystrom()
        exact = return_std and not nystrom
        for start in range(0, len(Xs), self.CHUNK):
            ks = self._kernel_rows(Xs[start:start + self.CHUNK])
            out_mu[start:start + len(ks)] = ks @ self.gpr_.alpha_
            if exact:
                v = solve_triangular(self.gpr_.L_, ks.T, lower=True, check_finite=False)
                var = prior - np.sum(v ** 2, axis=0)
            elif nystrom:
                kz = ks[:, idx]
                var = prior - np.einsum("ij,ij->i", kz @ B, kz)
            if return_std:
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
