"""A dispatch policy of one's own, passed to a competition round as an object.

    python examples/01_custom_dispatch.py

A policy ranks the jobs an idle AGV could take and the free destinations of a part; this one
takes the part that has waited longest and sends it to the last free destination.
"""

import factory_sim as fs


class OldestFirst:
    """Jobs in the order the plant offers them (oldest first), destinations last first."""

    def __init__(self):
        self.choices = 0

    def pick_job(self, at, jobs):
        self.choices += 1
        return 0

    def pick_destination(self, at, dests):
        return dests[-1]


def main() -> None:
    policy = OldestFirst()
    mine = fs.run_round(round=3, boxes="RGBB", agvs=2, dispatch=policy)
    nearest = fs.run_round(round=3, boxes="RGBB", agvs=2, dispatch="nearest")
    print(f"oldest first: {mine.time_s:.1f} s, score {mine.score}/{mine.max_score}, "
          f"{policy.choices} choices; nearest: {nearest.time_s:.1f} s")
    assert mine.finished and mine.collisions == 0


if __name__ == "__main__":
    main()
