"""How well the AMR knows where it is on the default working route: UWB alone and the EKF.

    python benchmarks/bench_localization.py [--seeds 10] [--sigma 0.10]

`factory-sim route`'s default loop on the open floor, driven on each estimate with the Pozyx
ranging of `robots/pozyx_uwb.yaml` (its `sigma_m` replaced by `--sigma`): in line of sight,
and with a machine between the route and one anchor (non-line-of-sight). The EKF runs gated
(the chi-square gate and the per-anchor innovation mean of `pozyx_uwb.yaml`), with the
chi-square gate only, and ungated. Prints Markdown tables of the estimate's position and
heading RMSE against the true pose, the cross-track error of the path driven, the end error,
the share of ranges that were blocked, and the estimator's wall time per 40 ms step (its
`update` alone: the ranging is the sensor's cost). Then the thesis' 2 x 2 m real test (§6.6,
`layouts/thesis_real_test.yaml`) at sigma 0.10 and 0.20 m. The issue's targets: EKF position
RMSE < 0.05 m and heading < 2 deg at sigma 0.10 m; the gated EKF's RMSE growing < 50 % under
NLOS; < 0.1 ms per step.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time

from factory_sim.config.scenario import ObstacleConfig
from factory_sim.config.shipped import load_amr, load_scenario, load_uwb
from factory_sim.missions.working_route import DEFAULT_WAYPOINTS, drive_route
from factory_sim.robot.localization import make_estimator

#: a machine between the route's north-east and the anchor at (7.8, 5.8)
MACHINE = ObstacleConfig("machine", min=(6.2, 4.2), max=(7.2, 5.2))


class Timed:
    """An estimator whose `update` calls are timed; `blocked` counts the NLOS ranges seen."""

    def __init__(self, inner) -> None:
        self.inner, self.seconds, self.steps, self.ranges, self.blocked = inner, 0.0, 0, 0, 0
        self.uses_ranges = inner.uses_ranges

    def begin(self, body) -> None:
        self.inner.begin(body)

    @property
    def pose(self):
        return self.inner.pose

    @property
    def covariance(self):
        return self.inner.covariance

    def update(self, increment, ranges, t0_s, t1_s):
        self.ranges += len(ranges)
        self.blocked += sum(r.nlos for r in ranges)
        t0 = time.perf_counter()
        out = self.inner.update(increment, ranges, t0_s, t1_s)
        self.seconds += time.perf_counter() - t0
        self.steps += 1
        return out


def run(scenario, amr, waypoints, name: str, uwb, seeds: int) -> dict:
    rows = []
    for seed in range(seeds):
        est = Timed(make_estimator(name, uwb))
        r = drive_route(scenario, amr, waypoints, seed=seed, localization=est, uwb=uwb)
        d = r.drive.to_dict()
        rows.append((d["localization_rmse"]["position_m"], d["localization_rmse"]["heading_deg"],
                     d["cross_track"]["mean"], d["cross_track"]["max"], d["final_error_m"],
                     est.blocked / max(est.ranges, 1), est.seconds / max(est.steps, 1)))
    cols = list(zip(*rows, strict=True))
    keys = ("position_m", "heading_deg", "cross_mean_m", "cross_max_m", "end_m", "nlos",
            "cost_s")
    return {k: statistics.mean(c) for k, c in zip(keys, cols, strict=True)}


def row(label: str, m: dict) -> str:
    return (f"| {label} | {m['position_m'] * 100:.1f} cm | {m['heading_deg']:.2f} deg | "
            f"{m['cross_mean_m'] * 100:.1f} / {m['cross_max_m'] * 100:.1f} cm | "
            f"{m['end_m'] * 100:.1f} cm | {m['nlos'] * 100:.0f} % | "
            f"{m['cost_s'] * 1e6:.0f} us |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--sigma", type=float, default=0.10, help="UWB range noise, m")
    args = ap.parse_args()
    amr = load_amr()
    floor, _ = load_scenario("open_floor.yaml")
    blocked = dataclasses.replace(floor, obstacles=(MACHINE,))
    base = dataclasses.replace(load_uwb(), sigma_m=args.sigma)
    gate_only = dataclasses.replace(base, ekf=dataclasses.replace(base.ekf,
                                                                  nlos_innovation_limit=None))
    ungated = dataclasses.replace(gate_only, ekf=dataclasses.replace(gate_only.ekf,
                                                                     gate_chi2=None))
    head = ["| estimator | position RMSE | heading RMSE | cross-track mean / max | end error | "
            "ranges NLOS | cost per step |", "| --- | --- | --- | --- | --- | --- | --- |"]
    print(f"Default working route, sigma {args.sigma:g} m, {args.seeds} seeds (means)\n")
    print("\n".join(head))
    results = {}
    for label, scenario in (("LOS", floor), ("NLOS", blocked)):
        for name, uwb, tag in (("odometry", base, "odometry"), ("uwb", base, "uwb"),
                               ("ekf", base, "ekf gated"), ("ekf", gate_only, "ekf chi2 only"),
                               ("ekf", ungated, "ekf ungated")):
            m = run(scenario, amr, DEFAULT_WAYPOINTS, name, uwb, args.seeds)
            results[label, tag] = m
            print(row(f"{tag}, {label}", m))
    for tag in ("ekf gated", "ekf chi2 only", "ekf ungated"):
        grow = results["NLOS", tag]["position_m"] / results["LOS", tag]["position_m"] - 1
        print(f"\n{tag}: position RMSE {100 * grow:+.0f} % under NLOS", end="")
    print("\n\nThesis real test (section 6.6), 2 x 2 m, EKF\n")
    real, _ = load_scenario("thesis_real_test.yaml")
    print("\n".join(head))
    for sigma in (0.10, 0.20):
        uwb = dataclasses.replace(load_uwb(), sigma_m=sigma)
        for name in ("uwb", "ekf"):
            m = run(real, amr, real.route, name, uwb, args.seeds)
            print(row(f"{name}, sigma {sigma:g} m", m))


if __name__ == "__main__":
    main()
