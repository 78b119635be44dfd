"""Behaviour of the gas leak: plume models, the MQ sensors, the FIR filter and their config."""

from __future__ import annotations

import dataclasses
import math
import typing
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal

from factory_sim.config import ConfigError, build, load_config
from factory_sim.config.gas import (
    FilterConfig,
    GasArrayConfig,
    GasSensorConfig,
    PlumeConfig,
    PlumeModelName,
)
from factory_sim.robot.gas import FirFilter, GasArray, GasSensor, adc_counts, counts_to_pct
from factory_sim.world.plume import PLUME_MODELS, Leak, field_at, make_plume

YAML = Path(__file__).resolve().parents[1] / "robots" / "gas_sensors.yaml"
WIND = (0.1, 0.0)
# Each model as configured for the shape tests: the steady plume needs a wind to exist.
STILL = {name: PlumeConfig(model=name) for name in ("thesis", "thesis_time", "point2d")}
WINDY = {name: PlumeConfig(model=name, wind_mps=WIND) for name in ("point2d", "steady_wind")}
ALL = {**STILL, "steady_wind": WINDY["steady_wind"]}


def ray(direction_rad: float, radii_m: np.ndarray) -> np.ndarray:
    return np.column_stack((radii_m * math.cos(direction_rad), radii_m * math.sin(direction_rad)))


def test_registry_offers_exactly_the_names_the_schema_accepts():
    """Every model name the config accepts has a registered model, and no other is registered."""
    assert set(PLUME_MODELS) == set(typing.get_args(PlumeModelName))


@pytest.mark.parametrize("name", sorted(ALL))
def test_plume_is_zero_before_the_leak(name):
    """Before the leak starts every model reads zero everywhere, the source included."""
    pts = np.array([[8.0, 5.0], [8.5, 5.0], [11.0, 3.0]])
    leak = Leak((8.0, 5.0), start_s=30.0, model=make_plume(ALL[name]))
    assert np.all(field_at(leak, pts, 29.9) == 0.0)
    assert np.any(field_at(leak, pts, 130.0) > 0.0)


@pytest.mark.parametrize("name", sorted(ALL))
def test_plume_peaks_at_the_source(name):
    """With the source at (8, 5), no point of a surrounding grid reads more than the source."""
    leak = Leak((8.0, 5.0), start_s=0.0, model=make_plume(ALL[name]))
    g = np.linspace(-4.0, 4.0, 81)
    grid = np.stack(np.meshgrid(g + 8.0, g + 5.0), axis=-1).reshape(-1, 2)
    at_source = field_at(leak, np.array([[8.0, 5.0]]), 100.0)[0]
    assert at_source > 0.0
    assert np.all(field_at(leak, grid, 100.0) <= at_source)


@pytest.mark.parametrize("name", ["thesis", "thesis_time", "point2d", "steady_wind"])
def test_plume_decreases_with_distance_from_the_source(name):
    """Along rays in several directions the reading falls with distance wherever it is unclipped."""
    model = make_plume(ALL[name])
    radii = np.linspace(0.0, 6.0, 61)
    for direction in np.linspace(0.0, 2 * math.pi, 8, endpoint=False):
        values = model.concentration(ray(direction, radii), 100.0)
        assert np.all(np.diff(values) <= 0.0)
        inside = (values > 0.0) & (values < 100.0)
        assert np.all(np.diff(values)[inside[1:] & inside[:-1]] < 0.0)
        assert values[-1] < values[0]


@pytest.mark.parametrize("name", sorted(STILL))
def test_still_air_plume_is_radially_symmetric(name):
    """Without wind, points at the same distance read the same whatever their direction."""
    model = make_plume(STILL[name])
    radii = np.array([0.3, 1.0, 2.5, 4.0])
    readings = np.array([model.concentration(ray(a, radii), 60.0)
                         for a in np.linspace(0.0, 2 * math.pi, 12, endpoint=False)])
    np.testing.assert_allclose(readings, np.tile(readings[0], (12, 1)), rtol=1e-12)


@pytest.mark.parametrize("name", sorted(WINDY))
def test_wind_skews_the_plume_downwind(name):
    """With a wind along +x, a point downwind reads more than the mirror point upwind."""
    model = make_plume(WINDY[name])
    for d in (1.0, 2.0, 3.0):
        down, up, across = model.concentration(np.array([[d, 0.0], [-d, 0.0], [0.0, d]]), 60.0)
        assert down > across > up >= 0.0


@pytest.mark.parametrize("t_s", [20.0, 100.0, 400.0])
@pytest.mark.parametrize("wind", [(0.0, 0.0), (0.02, -0.01)])
def test_point2d_integrates_to_the_released_amount(t_s, wind):
    """The 2-D point source holds M over the plane at every time, drifting with the wind or not."""
    cfg = PlumeConfig(model="point2d", wind_mps=wind)
    sigma_m = math.sqrt(2 * cfg.diffusion_m2ps * t_s)
    centre = np.asarray(wind) * t_s
    g = np.linspace(-7 * sigma_m, 7 * sigma_m, 701)
    pts = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2) + centre
    values = make_plume(cfg).concentration(pts, t_s)
    assert values.max() < 100.0  # unclipped, so the scale reading is the physical value
    total = values.sum() * (g[1] - g[0]) ** 2 / cfg.scale_per_unit
    assert total == pytest.approx(cfg.amount, rel=1e-6)


def test_thesis_eq_4_14_matches_a_hand_computed_value():
    """Eq. 4.14 with M = 790, D·t = 0.05 m²/s x 100 s = 5 m² at h = 2 m gives 81.598."""
    # Z = 790 / (2·sqrt(5·pi)) · exp(-2² / (4·5)) = 790 / 7.926655 · exp(-0.2)
    #   = 99.66373 · 0.8187308 = 81.59776
    model = make_plume(PlumeConfig())
    z = model.concentration(np.array([[1.2, 1.6], [0.0, 0.0]]), 5.0)
    assert z[0] == pytest.approx(81.59776, abs=1e-5)
    assert z[1] == pytest.approx(99.66373, abs=1e-5)


def test_thesis_time_is_the_thesis_model_when_its_clock_reaches_the_constant_t():
    """Appendix C's time-dependent form equals the default one at t = thesis_time_s only."""
    pts = ray(0.7, np.linspace(0.0, 5.0, 11))
    thesis = make_plume(PlumeConfig()).concentration(pts, 1.0)
    timed = make_plume(PlumeConfig(model="thesis_time"))
    np.testing.assert_allclose(timed.concentration(pts, 100.0), thesis, rtol=1e-12)
    assert not np.allclose(timed.concentration(pts, 300.0), thesis)


@settings(max_examples=60, deadline=None)
@given(name=st.sampled_from(sorted(ALL)),
       xy=st.lists(st.tuples(st.floats(-50, 50), st.floats(-50, 50)), min_size=1, max_size=20),
       t_s=st.floats(-100.0, 1e5))
def test_plume_scale_stays_within_0_and_100(name, xy, t_s):
    """Every model reads a finite value on the 0-100 scale, at any place and time."""
    values = make_plume(ALL[name]).concentration(np.array(xy), t_s)
    assert np.all(np.isfinite(values))
    assert np.all((values >= 0.0) & (values <= 100.0))


def test_steady_wind_in_still_air_is_refused():
    """A steady continuous plume needs a wind, from a file and when built in code alike."""
    with pytest.raises(ConfigError, match="wind_mps"):
        build(PlumeConfig, {"model": "steady_wind"})
    with pytest.raises(ValueError, match="wind"):
        make_plume(PlumeConfig(model="steady_wind"))


# --- sensors ---------------------------------------------------------------------------------

def quiet_sensor(**changes) -> GasSensor:
    cfg = GasSensorConfig(name="test", sensitivity=1.0, rise_tau_s=4.0, decay_tau_s=12.0)
    return GasSensor(dataclasses.replace(cfg, **changes), np.random.default_rng(0))


def test_sensor_rises_to_63_percent_after_its_rise_time_constant():
    """A step from clean air to 80 reads 63.2 % of the sensitivity-scaled step after tau_rise."""
    sensor = quiet_sensor(sensitivity=0.5)
    level = sensor.respond(80.0, 4.0)[-1]
    assert level == pytest.approx(40.0 * (1 - math.exp(-1)), rel=1e-12)
    assert sensor.read(np.array([level]))[0] == pytest.approx(level, abs=100 / 1024 / 2)


def test_sensor_decays_with_its_own_time_constant():
    """After a plateau at 60, clean air leaves 36.8 % after tau_decay, not after tau_rise."""
    sensor = quiet_sensor()
    sensor.respond(60.0, 1000.0)
    assert sensor.respond(0.0, 4.0)[-1] > 60.0 * math.exp(-1) * 1.5
    sensor.respond(60.0, 1000.0)
    assert sensor.respond(0.0, 12.0)[-1] == pytest.approx(60.0 * math.exp(-1), rel=1e-9)


def test_sensor_response_does_not_depend_on_the_step_size():
    """Exact discretisation: a hundred steps of tau/100 land where one step of tau does."""
    one, many = quiet_sensor(), quiet_sensor()
    one.respond(50.0, 4.0)
    for _ in range(100):
        many.respond(50.0, 0.04)
    assert many.level_pct == pytest.approx(one.level_pct, rel=1e-12)


def test_adc_gives_at_most_1024_values_one_lsb_apart():
    """A 10-bit ADC reports at most 1024 distinct readings, on a grid of 100/1024 per code."""
    sensor = quiet_sensor(noise_std_pct=3.0)
    readings = sensor.read(np.linspace(-10.0, 110.0, 50_001))
    distinct = np.unique(readings)
    assert len(distinct) <= 1024
    assert distinct.min() == 0.0 and distinct.max() == pytest.approx(1023 * 100 / 1024)
    np.testing.assert_allclose(np.diff(distinct), 100 / 1024)
    counts = adc_counts(np.array([0.0, 0.048, 0.05, 100.0, 250.0]), 10, 100.0)
    assert counts.tolist() == [0, 0, 1, 1023, 1023]  # rounds at half an LSB, clips at the top
    assert counts_to_pct(np.array([1]), 10, 100.0)[0] == pytest.approx(0.09765625)


# --- filter ----------------------------------------------------------------------------------

def test_fir_taps_are_scipy_firwin_with_three_taps_and_unity_dc_gain():
    """Order 2 gives 3 taps, exactly those scipy's firwin designs, summing to one (DC gain 1)."""
    cfg = FilterConfig()
    fir = FirFilter.design(cfg)
    assert fir.taps.shape == (3,)
    np.testing.assert_array_equal(fir.taps, signal.firwin(3, 342.96, fs=2000.0))
    assert fir.taps.sum() == pytest.approx(1.0, abs=1e-12)


def test_fir_attenuates_above_its_cut_off():
    """At 2 kHz, every frequency above 342.96 Hz passes less than the cut-off, less still higher."""
    fir = FirFilter.design(FilterConfig())
    _, response = signal.freqz(fir.taps, worN=np.linspace(342.96, 1000.0, 200), fs=2000.0)
    gain = np.abs(response)
    assert np.all(gain < 1.0)
    assert np.all(np.diff(gain) < 0.0)
    assert gain[-1] < 0.8 < gain[0]


def test_fir_streams_one_sample_at_a_time_like_a_block():
    """Feeding samples one by one gives what feeding them as one block gives."""
    xs = np.random.default_rng(3).normal(size=50)
    one, block = FirFilter.design(FilterConfig()), FirFilter.design(FilterConfig())
    stepped = [one.step(x) for x in xs]
    np.testing.assert_allclose(np.concatenate((block.run(xs[:7]), block.run(xs[7:]))), stepped)


def test_filtering_reduces_noise_variance_on_a_constant_signal():
    """On a constant 50 with noise, the filtered readings vary less than the raw ones."""
    xs = 50.0 + np.random.default_rng(4).normal(0.0, 1.0, 20_000)
    ys = FirFilter.design(FilterConfig()).run(xs)[10:]
    assert ys.mean() == pytest.approx(50.0, abs=0.05)
    assert ys.var() < 0.85 * xs[10:].var()

    array = GasArray(load_config(GasArrayConfig, YAML), np.random.default_rng(5))
    array.sample(50.0, 200.0)  # settle on the plateau
    raw, filtered = np.array([array.sample(50.0, 0.04) for _ in range(2000)]).transpose(1, 0, 2)
    assert np.all(filtered.var(axis=0) < 0.9 * raw.var(axis=0))


# --- the array and its config ----------------------------------------------------------------

def readings(seed: int) -> np.ndarray:
    array = GasArray(load_config(GasArrayConfig, YAML), np.random.default_rng(seed))
    return np.array([np.concatenate(array.sample(30.0, 0.04)) for _ in range(25)])


def test_same_seed_gives_identical_readings_and_other_seeds_differ():
    """Two arrays on the same seed read identically; on another seed they do not."""
    np.testing.assert_array_equal(readings(11), readings(11))
    assert not np.array_equal(readings(11), readings(12))


def test_array_reports_four_sensors_and_a_combined_reading():
    """The shipped array samples its four MQ sensors; "max" combines to the highest filtered."""
    cfg = load_config(GasArrayConfig, YAML)
    array = GasArray(cfg, np.random.default_rng(0))
    assert array.names == ("MQ-2", "MQ-5", "MQ-7", "MQ-135")
    raw, filtered = array.sample(40.0, 60.0)
    assert raw.shape == filtered.shape == (4,)
    assert array.combined(filtered) == filtered.max()
    assert filtered[1] == pytest.approx(40.0, abs=2.0)  # the MQ-5 reads the true concentration
    sensitive = GasArray(dataclasses.replace(cfg, combine="most_sensitive"),
                         np.random.default_rng(0))
    assert sensitive.combined(filtered) == filtered[1]


def test_gas_sensors_yaml_loads_with_the_thesis_filter():
    """The shipped file loads: four sensors on a 10-bit ADC and the 2 kHz, 342.96 Hz FIR."""
    cfg = load_config(GasArrayConfig, YAML)
    assert [s.adc_bits for s in cfg.sensors] == [10] * 4
    assert cfg.filter == FilterConfig(order=2, cutoff_hz=342.96, sample_rate_hz=2000.0)


def test_negative_time_constant_is_refused_naming_the_field(tmp_path):
    """A copy of the file with a negative decay time is refused with a ConfigError on that field."""
    tree = yaml.safe_load(YAML.read_text(encoding="utf-8"))
    tree["sensors"][2]["decay_tau_s"] = -13.0
    bad = tmp_path / "gas_sensors.yaml"
    bad.write_text(yaml.safe_dump(tree, sort_keys=False), encoding="utf-8")
    with pytest.raises(ConfigError,
                       match=r"sensors\[2\]\.decay_tau_s: must be >= 0.001 s, got -13.0 s") as info:
        load_config(GasArrayConfig, bad)
    assert info.value.field == "sensors[2].decay_tau_s"
