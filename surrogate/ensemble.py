"""Deep ensemble of torch MLPs (CPU) with mean and variance heads — a scikit-learn
estimator on generic X (Lakshminarayanan et al. 2017).

Each member is trained by Gaussian negative log-likelihood from its own seed (derived from
``random_state``) on a bootstrap-free full data set with its own initialisation and batch
order. The prediction is the mixture: mean of the member means, variance = mean of the
member variances (noise, heteroscedastic) + variance of the member means (model).
"""
from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.utils.validation import check_is_fitted, validate_data


def _double(nets):
    """float64 copies of trained nets, for inference."""
    import copy

    return [copy.deepcopy(net).double().eval() for net in nets]


def _mlp(d_in: int, hidden: int, layers: int):
    import torch.nn as nn

    mods, d = [], d_in
    for _ in range(layers):
        mods += [nn.Linear(d, hidden), nn.SiLU()]
        d = hidden
    mods.append(nn.Linear(d, 2))  # mean, log-variance
    return nn.Sequential(*mods)


class MLPEnsemble(RegressorMixin, BaseEstimator):
    """``n_members`` MLPs (``hidden`` units × ``layers``), Adam(``learning_rate``),
    ``epochs`` passes in mini-batches of ``batch_size``, weight decay ``weight_decay``."""

    def __init__(self, n_members: int = 5, hidden: int = 64, layers: int = 3, epochs: int = 400,
                 batch_size: int = 128, learning_rate: float = 3e-3, weight_decay: float = 1e-5,
                 random_state: int = 0):
        self.n_members = n_members
        self.hidden = hidden
        self.layers = layers
        self.epochs = epochs
        self.batch_size = batch_size
        self.learning_rate = learning_rate
        self.weight_decay = weight_decay
        self.random_state = random_state

    def fit(self, X, y, sample_noise_var=None):
        """Train the ensemble members on features ``X`` and targets ``y`` (Gaussian negative log-
        likelihood)."""
        import torch

        X, y = validate_data(self, X, y, y_numeric=True, dtype=float)
        if self.n_members < 1:
            raise ValueError("n_members must be ≥ 1")
        self.x_mean_, self.x_scale_ = X.mean(0), X.std(0)
        self.x_scale_[self.x_scale_ == 0] = 1.0
        self.y_mean_, self.y_scale_ = float(y.mean()), float(y.std()) or 1.0
        Xt = torch.tensor((X - self.x_mean_) / self.x_scale_, dtype=torch.float32)
        yt = torch.tensor((y - self.y_mean_) / self.y_scale_, dtype=torch.float32)
        n = len(yt)
        self.members_ = []
        torch.set_num_threads(1)
        for m in range(self.n_members):
            gen = torch.Generator().manual_seed(int(self.random_state) * 1000 + m)
            torch.manual_seed(int(self.random_state) * 1000 + m)
            net = _mlp(X.shape[1], self.hidden, self.layers)
            opt = torch.optim.Adam(net.parameters(), lr=self.learning_rate, weight_decay=self.weight_decay)
            sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=max(self.epochs, 1))
            bs = min(self.batch_size, n)
            for _ in range(self.epochs):
                perm = torch.randperm(n, generator=gen)
                for i in range(0, n, bs):
                    idx = perm[i:i + bs]
                    out = net(Xt[idx])
                    mu, logvar = out[:, 0], out[:, 1].clamp(-12, 6)
                    loss = 0.5 * (logvar + (yt[idx] - mu) ** 2 / logvar.exp()).mean()
                    opt.zero_grad()
                    loss.backward()
                    opt.step()
                sched.step()
            net.eval()
            self.members_.append(net)
        self.members64_ = _double(self.members_)
        return self

    def _member_outputs(self, X):
        """Member outputs in float64 (``members64_``, double copies of the trained nets):
        float32 matrix products depend on the batch size, so a point's prediction would
        depend on the batch it comes in (scikit-learn's subset-invariance check)."""
        import torch

        Xs = torch.tensor((X - self.x_mean_) / self.x_scale_, dtype=torch.float64)
        with torch.no_grad():
            outs = torch.stack([net(Xs) for net in self.members64_])  # (M, n, 2)
        mu = outs[..., 0].double().numpy()
        var = outs[..., 1].clamp(-12, 6).exp().double().numpy()
        return mu, var

    def predict(self, X, return_std: bool = False):
        """Mean (and, with ``return_std``, the sd of the mixture of members) at feature rows ``X``."""
        check_is_fitted(self, "members_")
        X = validate_data(self, X, dtype=float, reset=False)
        mu, var = self._member_outputs(X)
        mean = mu.mean(0)
        if not return_std:
            return mean * self.y_scale_ + self.y_mean_
        total = var.mean(0) + mu.var(0)
        return mean * self.y_scale_ + self.y_mean_, np.sqrt(total) * self.y_scale_

    # -- persistence: safetensors state dicts + JSON ---------------------------------
    def state(self) -> tuple[dict, dict]:
        """Arrays and tensors (safetensors) and metadata (model card) of the fitted ensemble."""
        check_is_fitted(self, "members_")
        tensors = {}
        for m, net in enumerate(self.members_):
            for k, v in net.state_dict().items():
                tensors[f"member{m}.{k}"] = v.detach().clone().contiguous()
        arrays = {"x_mean": self.x_mean_, "x_scale": self.x_scale_}
        meta = {"params": self.get_params(), "y_mean": self.y_mean_, "y_scale": self.y_scale_,
                "n_features_in": int(self.n_features_in_)}
        return {"arrays": arrays, "tensors": tensors}, meta

    @classmethod
    def from_state(cls, state: dict, meta: dict) -> "MLPEnsemble":
        """The ensemble saved by :meth:`state`."""
        est = cls(**meta["params"])
        est.x_mean_, est.x_scale_ = state["arrays"]["x_mean"], state["arrays"]["x_scale"]
        est.y_mean_, est.y_scale_ = float(meta["y_mean"]), float(meta["y_scale"])
        est.n_features_in_ = int(meta["n_features_in"])
        est.members_ = []
        for m in range(est.n_members):
            net = _mlp(est.n_features_in_, est.hidden, est.layers)
            prefix = f"member{m}."
            net.load_state_dict({k[len(prefix):]: v for k, v in state["tensors"].items() if k.startswith(prefix)})
            net.eval()
            est.members_.append(net)
        est.members64_ = _double(est.members_)
        return est
