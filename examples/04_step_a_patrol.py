"""Step a patrol on its clock, stop at the alarm, and look at what the robot has mapped.

    python examples/04_step_a_patrol.py

A patrol is a model on one simpy clock: `step()` advances it 40 ms. The map the LIDAR built on
the working route is the map the search starts from; at the alarm it is drawn here as text
(`#` mapped obstacle, `R` the robot, `L` the leak), and the patrol then runs to its end.
"""

import numpy as np

import factory_sim as fs


def text_map(occupied: np.ndarray, frame, marks: dict[str, tuple[float, float]],
             columns: int = 50) -> str:
    """The occupancy grid shrunk to `columns` characters across, north up."""
    rows, cols = occupied.shape
    k = max(1, cols // columns)
    coarse = occupied[: rows - rows % k, : cols - cols % k].reshape(rows // k, k, cols // k, k)
    chars = np.where(coarse.any(axis=(1, 3)), "#", ".")
    for mark, xy in marks.items():
        r, c = frame.to_cell(*xy)
        chars[min(r // k, chars.shape[0] - 1), min(c // k, chars.shape[1] - 1)] = mark
    return "\n".join("".join(line) for line in chars[::-1])


def main() -> None:
    scenario, source = fs.load_scenario("thesis_gas_2.yaml")
    alarms: list[float] = []
    model = fs.PatrolModel(scenario, fs.load_amr(), seed=1, source=source,
                           on_alarm=lambda m: alarms.append(m.t_s))
    while not alarms and not model.finished:
        model.step()
    x, y, _ = model.pose
    print(f"alarm at {model.t_s:.2f} s at ({x:.2f}, {y:.2f}): reading {model.reading:.1f} "
          f"reached {model.threshold:g}")
    occupied = model.nav.occupied
    print(f"the map so far: {int(occupied.sum())} of {occupied.size} cells are obstacles")
    print(text_map(occupied, model.nav.frame, {"R": (x, y), "L": model.leak_xy}))

    model.run()
    result = model.result()
    print(f"{result.strategy}: declared {result.found}, {result.source_error_m:.2f} m from the "
          f"leak after {result.sim_time_s:.0f} s, {result.replans} replans, "
          f"{result.collisions} collisions")
    assert result.detection_time_s == alarms[0] and result.found


if __name__ == "__main__":
    main()
