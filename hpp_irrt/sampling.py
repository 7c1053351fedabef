"""Sampling along the resulting pseudo-force ``Fr`` (paper §3.2.3, SAMPLED CONFIG).

A guided sample is drawn in the tangent space at the user's configuration, from a
Gaussian centred on ``q_user ⊕ λ·Fr`` whose covariance is an ellipsoid stretched along
``Fr``::

    v = λ·Fr + W⁻¹ (σ⊥·z + (σ∥ − σ⊥)(e·z)·e),   z ~ N(0, I),   q_rand = q_user ⊕ v

where ``W`` is the metric's weight matrix (so σ are problem units of the configuration
metric), ``e = W·Fr / ‖W·Fr‖`` the direction of ``Fr`` and ``σ∥ = √(σ⊥² + (κ·λ‖Fr‖)²) > σ⊥``.

σ⊥ follows the user's dexterity and the problem's size (SPEC §3)
    ``σ⊥ = dexterity.sigma × scale`` (:meth:`SamplingOptions.for_user`): the user's spread in
    units of the problem's interaction scale (:mod:`hpp_irrt.scale`) — 0.045 for a novice,
    0.03 medium, 0.02 expert (:data:`~hpp_irrt.devices.DEXTERITIES`): the less precise the
    user, the wider the planner looks around them. The spreads are of the order of the
    user's straying: a wider one aims most extensions of a tree in a narrow passage across
    its walls. An interactive session sets it from its device's dexterity;
    ``SamplingOptions()`` keeps the medium user's 0.03 of a metre-sized problem for planners
    built directly.

A fraction of samples is uniform (as RRT's, with its goal bias) so that the planner stays
probabilistically complete and can leave the parts of the user's path that collide: with
probability ``β`` while the user is active, and always when the user is idle (then
``activity = 0`` and IRRT *is* RRT: same random draws, same tree).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from .spaces.configuration_space import ConfigurationSpace


@dataclass(frozen=True)
class SamplingOptions:
    """Constants of the guided sampler.

    Attributes:
        uniform_fraction: β, share of uniform samples while the user is active.
        sigma: σ⊥ (problem units of the metric), spread of guided samples across ``Fr``;
            :meth:`for_user` derives it from the user's dexterity and the problem's scale.
        stretch: κ, stretch of the ellipsoid along ``Fr`` (σ∥ = √(σ⊥² + (κλ‖Fr‖)²)).
        gain: λ, the mean is ``q_user ⊕ λ·Fr``.
    """

    uniform_fraction: float = 0.1
    sigma: float = 0.03
    stretch: float = 1.0
    gain: float = 1.0

    def __post_init__(self) -> None:
        if not 0.0 <= self.uniform_fraction <= 1.0:
            raise ValueError(
                f"uniform_fraction (beta) must be in [0, 1], got {self.uniform_fraction}"
            )
        if not (np.isfinite(self.sigma) and self.sigma > 0):
            raise ValueError(f"sigma must be > 0, got {self.sigma}")
        if self.stretch < 0 or self.gain < 0:
            raise ValueError(f"stretch and gain must be >= 0, got {self.stretch}, {self.gain}")

    @classmethod
    def for_user(cls, scale: float, spread: float, **options: Any) -> SamplingOptions:
        """Options whose ``σ⊥ = spread × scale``: ``spread`` the user's (their dexterity's
        ``sigma``, in scales), ``scale`` the problem's interaction scale; ``options`` set the
        other fields."""
        if not (np.isfinite(scale) and scale > 0):
            raise ValueError(f"the problem's scale must be > 0, got {scale}")
        return replace(cls(**options), sigma=spread * scale)


def guided_samples(
    space: ConfigurationSpace,
    rng: np.random.Generator,
    q_user: np.ndarray,
    fr: np.ndarray,
    n: int,
    options: SamplingOptions,
) -> np.ndarray:
    """``n`` samples from the ellipsoidal Gaussian along ``Fr`` around ``q_user`` (clipped to
    the bounds)."""
    w = space.tangent_weights
    mean = options.gain * fr
    wf = w * mean
    norm = float(np.linalg.norm(wf))
    z = rng.standard_normal((n, space.nv))
    sigma = options.sigma
    u = sigma * z
    if norm > 1e-12:
        e = wf / norm
        sigma_par = float(np.hypot(sigma, options.stretch * norm))
        u += (sigma_par - sigma) * (z @ e)[:, None] * e[None, :]
    V = mean[None, :] + u / w[None, :]
    Q = space.integrates(np.repeat(q_user[None, :], n, 0), V)
    m = space.vector_mask
    Q[:, m] = np.clip(Q[:, m], space.lower[m], space.upper[m])
    return Q
