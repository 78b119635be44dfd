"""Gas plume models: the concentration a leak produces around its source, on the 0-100 scale.

Every model answers `concentration(xy, t_since_leak_s)` for points `xy` (N, 2) relative to the
source, t seconds after the leak started, and is zero before it. The reading is the model's
physical value times `PlumeConfig.scale_per_unit`, capped at 100. The scale is absolute, so
readings of different models and times compare; the cap is where the sensors' ADC saturates, and
it makes singular sources read 100 near the source instead of infinity.

- ``thesis``: Eq. 4.14 with the constant t the thesis chose (§4.3), the default.
- ``thesis_time``: Eq. 4.14 with t the time since the leak, D·t growing as in Appendix C.
- ``point2d``: the 2-D instantaneous point source M / (4·pi·D·t) · exp(-r² / (4·D·t)), whose
  integral over the plane is M at every t. Eq. 4.14 is Crank's 1-D plane source (the thesis'
  ref. [95]): over the plane it integrates to 2·M·sqrt(pi·D·t), growing with t. With wind the
  puff drifts, r being measured from source + wind·t.
- ``steady_wind``: a continuous source in a constant wind, the steady solution of the 2-D
  advection-diffusion equation, q / (2·pi·D) · exp(u·x / (2·D)) · K0(|u|·r / (2·D)), x along
  the wind. Chosen over the Gaussian plume, which is the 3-D solution for an elevated source that
  drops along-wind diffusion and so holds only far downwind at a high Peclet number: an indoor
  draft of 0.1 m/s with D = 0.05 m²/s gives u·r / (2·D) = 1 at a metre, where along-wind
  diffusion matters, and the K0 solution is exact in 2-D with the same D as the other models.
  It is the settled state, taken as reached at the leak time.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from scipy import special

from ..config.gas import PlumeConfig
from ..registry import Registry

SCALE_MAX = 100.0


class PlumeModel(Protocol):
    """A concentration field around a source at the origin, on the 0-100 scale."""

    def concentration(self, xy: np.ndarray, t_since_leak_s: float) -> np.ndarray: ...


def _points(xy: np.ndarray) -> np.ndarray:
    pts = np.asarray(xy, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"xy must have shape (N, 2), got {pts.shape}")
    return pts


def _scaled(config: PlumeConfig, log_value: np.ndarray) -> np.ndarray:
    """The scale reading of a model value given by its logarithm.

    Working in logs keeps a young puff's huge peak from overflowing into inf x 0 = nan far from
    the source: the exponent is capped at the top of the scale before it is taken.
    """
    log_top = np.log(SCALE_MAX)
    capped = np.minimum(np.log(config.scale_per_unit) + log_value, log_top)
    return np.minimum(np.exp(capped), SCALE_MAX)


def _log_spread(log_peak: np.ndarray | float, r2: np.ndarray, dt_m2: float) -> np.ndarray:
    """log(peak) - r² / (4·D·t); just after the release (D·t near 0) the term is -inf, not a
    floating-point overflow worth a warning."""
    with np.errstate(over="ignore"):
        return log_peak - r2 / (4.0 * dt_m2)


def _log_eq_4_14(config: PlumeConfig, r2: np.ndarray, t_s: float) -> np.ndarray:
    dt_m2 = config.diffusion_m2ps * t_s
    return _log_spread(np.log(config.amount / 2.0) - 0.5 * np.log(np.pi * dt_m2), r2, dt_m2)


def _diffused(config: PlumeConfig, t_s: float) -> bool:
    """Whether the release has spread at all: D·t > 0 (a point, or nothing, before)."""
    return config.diffusion_m2ps * t_s > 0.0


@dataclass(frozen=True)
class ThesisPlume:
    """Eq. 4.14 frozen at `thesis_time_s`: the thesis' field, present from the leak on."""

    config: PlumeConfig

    def concentration(self, xy: np.ndarray, t_since_leak_s: float) -> np.ndarray:
        pts = _points(xy)
        if t_since_leak_s < 0:
            return np.zeros(len(pts))
        r2 = np.einsum("ij,ij->i", pts, pts)
        return _scaled(self.config, _log_eq_4_14(self.config, r2, self.config.thesis_time_s))


@dataclass(frozen=True)
class ThesisTimePlume:
    """Eq. 4.14 with t the time since the leak (Appendix C); still a point at t = 0."""

    config: PlumeConfig

    def concentration(self, xy: np.ndarray, t_since_leak_s: float) -> np.ndarray:
        pts = _points(xy)
        if not _diffused(self.config, t_since_leak_s):
            return np.zeros(len(pts))
        r2 = np.einsum("ij,ij->i", pts, pts)
        return _scaled(self.config, _log_eq_4_14(self.config, r2, t_since_leak_s))


@dataclass(frozen=True)
class PointSource2D:
    """The instantaneous 2-D point source of amount M, drifting with the wind."""

    config: PlumeConfig

    def concentration(self, xy: np.ndarray, t_since_leak_s: float) -> np.ndarray:
        pts = _points(xy)
        if not _diffused(self.config, t_since_leak_s):
            return np.zeros(len(pts))
        rel = pts - np.asarray(self.config.wind_mps) * t_since_leak_s
        r2 = np.einsum("ij,ij->i", rel, rel)
        dt_m2 = self.config.diffusion_m2ps * t_since_leak_s
        log_peak = np.log(self.config.amount) - np.log(4.0 * np.pi * dt_m2)
        return _scaled(self.config, _log_spread(log_peak, r2, dt_m2))


@dataclass(frozen=True)
class SteadyWindPlume:
    """The steady continuous source of rate q in a constant wind (the K0 solution)."""

    config: PlumeConfig

    def __post_init__(self) -> None:
        if not any(self.config.wind_mps):
            raise ValueError("steady_wind needs a wind: in still air a continuous 2-D source "
                             "has no steady state")

    def concentration(self, xy: np.ndarray, t_since_leak_s: float) -> np.ndarray:
        pts = _points(xy)
        if t_since_leak_s < 0:
            return np.zeros(len(pts))
        wind = np.asarray(self.config.wind_mps)
        two_d = 2.0 * self.config.diffusion_m2ps
        z = np.linalg.norm(wind) * np.hypot(pts[:, 0], pts[:, 1]) / two_d
        # exp(u.x/2D)·K0(z) = k0e(z)·exp(u.x/2D - z) with u.x/2D <= z; K0 is infinite at the source.
        log_value = (np.log(self.config.emission_rate_per_s / (np.pi * two_d))
                     + np.log(special.k0e(z)) + (pts @ wind / two_d - z))
        return _scaled(self.config, log_value)


PLUME_MODELS: Registry[Callable[[PlumeConfig], PlumeModel]] = Registry("plume model")
PLUME_MODELS.register("thesis", ThesisPlume)
PLUME_MODELS.register("thesis_time", ThesisTimePlume)
PLUME_MODELS.register("point2d", PointSource2D)
PLUME_MODELS.register("steady_wind", SteadyWindPlume)


def make_plume(config: PlumeConfig) -> PlumeModel:
    """The model `config.model` names, built from `config`; an unknown name is a one-line
    ConfigError."""
    return PLUME_MODELS[config.model](config)


@dataclass(frozen=True)
class Leak:
    """A leak: where its source is, when it starts on the simulation clock, and how it spreads."""

    source_xy: tuple[float, float]
    start_s: float
    model: PlumeModel


def field_at(leak: Leak, xy: np.ndarray, t_s: float) -> np.ndarray:
    """The leak's concentration (0-100) at world points `xy` (N, 2) at simulation time `t_s`."""
    rel = _points(xy) - np.asarray(leak.source_xy, dtype=float)
    return leak.model.concentration(rel, t_s - leak.start_s)
