"""The AMR's gas sensing chain (thesis §4.1.2): MQ sensors, the Nano's 10-bit ADC, the FIR filter.

Each sensor follows the true concentration with a first-order lag, gets additive noise and is
quantised by the ADC; each reading then passes a second-order low-pass FIR designed, as in the
thesis, from its cut-off and the ADC's sample rate. The Nano samples at that rate (2 kHz), far
faster than the 40 ms control step, so `GasArray.sample` runs the chain sample by sample through
each step and reports the values at its end.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from scipy import signal

from ..config.gas import FilterConfig, GasArrayConfig, GasSensorConfig


def adc_counts(value_pct: np.ndarray, bits: int, full_scale_pct: float) -> np.ndarray:
    """ADC codes 0 .. 2**bits - 1 as the ATmega328P converts: round(V·2**bits / Vref), clipped."""
    top = 2**bits
    return np.clip(np.rint(np.asarray(value_pct) * top / full_scale_pct), 0, top - 1).astype(int)


def counts_to_pct(counts: np.ndarray, bits: int, full_scale_pct: float) -> np.ndarray:
    """ADC codes back on the 0-100 scale: one code is full_scale / 2**bits (one LSB)."""
    return np.asarray(counts) * (full_scale_pct / 2**bits)


class GasSensor:
    """One MQ sensor and its ADC channel; the noise comes from the generator it is handed.

    The response level L moves towards sensitivity x concentration as
    L(t + dt) = target + (L(t) - target)·exp(-dt / tau), the exact solution of the first-order
    lag for an input held over the step, with tau the rise or the decay constant depending on
    the direction: an exponential never crosses its target, so the choice holds for the step.
    """

    def __init__(self, config: GasSensorConfig, rng: np.random.Generator) -> None:
        self.config = config
        self._rng = rng
        self.level_pct = 0.0

    def respond(self, concentration_pct: float, dt_s: float, n_samples: int = 1) -> np.ndarray:
        """Noise-free levels at `n_samples` instants evenly spread over the next `dt_s`, ending
        at its end; the sensor is left at the last one."""
        cfg = self.config
        target = cfg.sensitivity * concentration_pct
        tau_s = cfg.rise_tau_s if target > self.level_pct else cfg.decay_tau_s
        times_s = dt_s * np.arange(1, n_samples + 1) / n_samples
        levels = target + (self.level_pct - target) * np.exp(-times_s / tau_s)
        self.level_pct = float(levels[-1])
        return levels

    def read(self, levels_pct: np.ndarray) -> np.ndarray:
        """What the ADC reports for these levels, with noise, on the 0-100 scale."""
        cfg = self.config
        noisy = levels_pct + self._rng.normal(0.0, cfg.noise_std_pct, np.shape(levels_pct))
        counts = adc_counts(noisy, cfg.adc_bits, cfg.adc_full_scale_pct)
        return counts_to_pct(counts, cfg.adc_bits, cfg.adc_full_scale_pct)

    def sample(self, concentration_pct: float, dt_s: float, n_samples: int = 1) -> np.ndarray:
        """The ADC readings at `n_samples` instants over the next `dt_s`."""
        return self.read(self.respond(concentration_pct, dt_s, n_samples))


class FirFilter:
    """A streaming FIR filter: each sample in gives one filtered sample out.

    It starts from zero history, as the firmware's buffer does; the start-up transient lasts
    `order` samples, a millisecond at the thesis' rate.
    """

    def __init__(self, taps: Sequence[float] | np.ndarray) -> None:
        self.taps = np.array(taps, dtype=float)
        if self.taps.ndim != 1 or len(self.taps) == 0:
            raise ValueError("taps must be a non-empty 1-D sequence")
        self._history = np.zeros(len(self.taps) - 1)

    @classmethod
    def design(cls, config: FilterConfig) -> FirFilter:
        """The window-method low-pass of §4.1.2: order + 1 taps, unity gain at DC."""
        taps = signal.firwin(config.order + 1, config.cutoff_hz, window=config.window,
                             fs=config.sample_rate_hz)
        return cls(taps)

    def step(self, x: float) -> float:
        """Filter one sample."""
        return float(self.run(np.array([x]))[0])

    def run(self, xs: np.ndarray) -> np.ndarray:
        """Filter consecutive samples; the same as calling `step` on each in turn."""
        joined = np.concatenate((self._history, np.asarray(xs, dtype=float).ravel()))
        self._history = joined[len(joined) - len(self._history):]
        return np.convolve(joined, self.taps, mode="valid")


_COMBINE: dict[str, Callable[[np.ndarray, np.ndarray], float]] = {
    "max": lambda filtered, _sens: float(np.max(filtered)),
    "mean": lambda filtered, _sens: float(np.mean(filtered)),
    "most_sensitive": lambda filtered, sens: float(filtered[np.argmax(sens)]),
}


class GasArray:
    """The AMR's gas sensors, each feeding its own FIR filter, sampled at the filter's rate.

    The threshold is tested on `combined`: by default the highest filtered reading, since the
    thesis carries four sensors to cover a variety of gases (§4.1.2), so whichever responds most
    to the leak raises the alarm; "mean" and "most_sensitive" are the alternatives.
    """

    def __init__(self, config: GasArrayConfig, rng: np.random.Generator) -> None:
        self.config = config
        self.names = tuple(s.name for s in config.sensors)
        self.sensors = [GasSensor(s, rng) for s in config.sensors]
        self.filters = [FirFilter.design(config.filter) for _ in config.sensors]
        self._sensitivity = np.array([s.sensitivity for s in config.sensors])
        self._combine = _COMBINE[config.combine]

    def sample(self, concentration_true: float, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
        """Advance `dt_s` with the true concentration (0-100) held at the robot's position.

        Returns the last raw ADC reading and the last filtered reading of each sensor (0-100).
        """
        if dt_s <= 0:
            raise ValueError(f"dt_s must be > 0, got {dt_s}")
        n = max(1, round(dt_s * self.config.filter.sample_rate_hz))
        raw = np.empty(len(self.sensors))
        filtered = np.empty(len(self.sensors))
        for i, (sensor, fir) in enumerate(zip(self.sensors, self.filters, strict=True)):
            readings = sensor.sample(concentration_true, dt_s, n)
            raw[i] = readings[-1]
            filtered[i] = fir.run(readings)[-1]
        return raw, filtered

    def combined(self, filtered: np.ndarray) -> float:
        """The one reading (0-100) the detection threshold is tested on."""
        return self._combine(np.asarray(filtered), self._sensitivity)


class IdealGasArray(GasArray):
    """The thesis' sensing (§4.3): SimTwo computed the concentration at the robot's position and
    handed it on as it was, so every sensor reads the true concentration with no lag, noise,
    quantisation or filtering. It judges a search strategy apart from the sensors it runs on."""

    def sample(self, concentration_true: float, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
        if dt_s <= 0:
            raise ValueError(f"dt_s must be > 0, got {dt_s}")
        level = np.full(len(self.sensors), float(concentration_true))
        return level, level.copy()


#: the sensing a run can choose: the MQ chain (the default) or the thesis' ideal readings
GAS_ARRAYS: dict[str, type[GasArray]] = {"realistic": GasArray, "ideal": IdealGasArray}


def sensing_problem(sensors: str) -> str | None:
    """What is wrong with a sensing name, or None."""
    if sensors in GAS_ARRAYS:
        return None
    return f"must be one of {', '.join(GAS_ARRAYS)}, got {sensors!r}"
