"""Schemas of the gas leak (the plume model) and the AMR's gas sensors (`robots/gas_sensors.yaml`).

Concentrations are on the thesis' 0-100 scale (§4.3: the threshold ranges from 0 to 100), read as
percent of the gas sensor ADC's full scale, so a concentration and a sensor reading share one unit
(``_pct``). The plume defaults are the thesis' model with the numbers it leaves out chosen here;
`factory_sim.world.plume` says how each model reaches the scale.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from .layout import first_duplicate

PlumeModelName = Literal["thesis", "thesis_time", "point2d", "steady_wind"]
Window = Literal["hamming", "hann", "blackman", "boxcar"]
Combine = Literal["max", "mean", "most_sensitive"]
# A sensor's response time: a millisecond to a few hours.
_TAU = {"min": 0.001, "max": 10_000.0, "unit": "s"}


@dataclass(frozen=True)
class PlumeConfig:
    """A leak's dispersion: which model, and the parameters of Eq. 4.14 and its alternatives.

    The thesis gives the formula but no values for M, D or t. D = 0.05 m²/s is an indoor eddy
    diffusivity (molecular diffusion, ~1e-5 m²/s, would not spread a leak over a room); t = 100 s
    makes D·t = 5 m², inside the 0.5-15 m² range of Appendix C, so the plume spans metres of the
    10 x 10 m thesis floor; M = 790 puts Eq. 4.14's peak, M / (2·sqrt(pi·D·t)) = 99.7, just under
    the top of the 0-100 scale. `wind_mps` drifts the `point2d` puff and carries `steady_wind`;
    the thesis models ignore it, as §4.3 does. A model's value times `scale_per_unit`, clipped to
    0-100, is the scale reading.
    """

    model: PlumeModelName = "thesis"
    amount: float = field(default=790.0, metadata={"gt": 0.0, "max": 1e9, "unit": ""})
    diffusion_m2ps: float = field(default=0.05,
                                  metadata={"min": 1e-6, "max": 100.0, "unit": "m²/s"})
    thesis_time_s: float = field(default=100.0, metadata={"min": 0.001, "max": 1e6, "unit": "s"})
    emission_rate_per_s: float = field(default=10.0,
                                       metadata={"gt": 0.0, "max": 1e9, "unit": "1/s"})
    wind_mps: tuple[float, float] = field(default=(0.0, 0.0),
                                         metadata={"min": -50.0, "max": 50.0, "unit": "m/s"})
    scale_per_unit: float = field(default=1.0, metadata={"gt": 0.0, "max": 1e9, "unit": ""})

    def validate(self) -> None:
        if self.model == "steady_wind" and not any(self.wind_mps):
            raise ValueError("wind_mps: the steady_wind model needs a wind; in still air a "
                             "continuous 2-D source has no steady state")


@dataclass(frozen=True)
class GasSensorConfig:
    """One MQ sensor: its gain for the leak gas, first-order response times, noise and ADC.

    `sensitivity` is the reading per unit of true concentration, both in percent of full scale.
    The response follows the true value with `rise_tau_s` while rising and `decay_tau_s` while
    falling (MOS sensors recover more slowly than they respond). The ADC has `adc_bits` bits and
    reaches its reference voltage at `adc_full_scale_pct`.
    """

    name: str
    sensitivity: float = field(metadata={"gt": 0.0, "max": 1000.0, "unit": ""})
    rise_tau_s: float = field(metadata=_TAU)
    decay_tau_s: float = field(metadata=_TAU)
    noise_std_pct: float = field(default=0.0, metadata={"min": 0.0, "max": 100.0, "unit": "%"})
    adc_bits: int = field(default=10, metadata={"min": 1, "max": 24, "unit": "bits"})
    adc_full_scale_pct: float = field(default=100.0,
                                      metadata={"min": 1.0, "max": 10_000.0, "unit": "%"})


@dataclass(frozen=True)
class FilterConfig:
    """The low-pass FIR after each sensor (§4.1.2, Fig. 4.13), designed by the window method."""

    order: int = field(default=2, metadata={"min": 1, "max": 255, "unit": ""})
    cutoff_hz: float = field(default=342.96, metadata={"gt": 0.0, "max": 10_000.0, "unit": "Hz"})
    # The sensors are stepped sample by sample: at most 20 kHz (the ATmega328P ADC's ceiling).
    sample_rate_hz: float = field(default=2000.0,
                                  metadata={"min": 1.0, "max": 20_000.0, "unit": "Hz"})
    window: Window = "hamming"

    def validate(self) -> None:
        if self.cutoff_hz >= self.sample_rate_hz / 2:
            raise ValueError(f"cutoff_hz must be below the Nyquist frequency "
                             f"{self.sample_rate_hz / 2:g} Hz, got {self.cutoff_hz:g}")


@dataclass(frozen=True)
class GasArrayConfig:
    """The AMR's gas sensors, the filter each one feeds, and how their readings are combined."""

    sensors: tuple[GasSensorConfig, ...] = field(metadata={"max_len": "MAX_GAS_SENSORS"})
    filter: FilterConfig = FilterConfig()
    combine: Combine = "max"

    def validate(self) -> None:
        if not self.sensors:
            raise ValueError("sensors: at least one sensor is needed")
        dup = first_duplicate(s.name for s in self.sensors)
        if dup is not None:
            raise ValueError(f"sensors: duplicate name {dup!r}")
