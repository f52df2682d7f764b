"""What the handlers share: the loaded model and the service's pools and queue."""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class ServiceState:
    """Everything a request handler reads, kept on ``app.state.service``.

    Attributes
    ----------
    model : VibrationSurrogate
        The loaded, integrity-checked surrogate.
    predict_pool, advise_pool : anyio.CapacityLimiter
        Threads for /predict and /clearance work; for advice computations.
    admission : AdviceAdmission
        The bounded /advise queue.
    allow_ungated : bool
        Let /advise answer from a model that has not passed its quality gates.
    started : float
        ``time.time()`` at start-up.
    """

    model: object
    predict_pool: object
    advise_pool: object
    admission: object
    allow_ungated: bool = False
    started: float = field(default=0.0)


def service_state(request) -> ServiceState:
    """The :class:`ServiceState` of the app serving ``request``."""
    return request.app.state.service
