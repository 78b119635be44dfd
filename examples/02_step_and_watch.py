"""Build the floor-level model by hand, step it, and watch its KPIs while it runs.

    python examples/02_step_and_watch.py

Two kit AGVs enter the field by both start areas; a DataCollector samples deliveries and busy
AGVs every 10 s of simulated time, without changing the run.
"""

import factory_sim as fs


def main() -> None:
    floor = fs.Floor(*fs.load_layout())
    kit = fs.load_agv()
    model = fs.FloorModel(floor, [fs.AgvSpec(kit, "sw"), fs.AgvSpec(kit, "ne")], seed=1)
    for place in floor.places_of_kind("incoming"):
        model.plant.add_part(fs.PartType.PROCESSED, place.name)
    kpis = fs.DataCollector(model, {"delivered": lambda m: m.plant.in_outgoing,
                                    "busy": lambda m: sum(not a.idle for a in m.agvs)},
                            every_s=10.0)
    for _ in range(20):   # the first events, one at a time
        model.step()
    print(f"after 20 events the clock reads {model.env.now:.2f} s")
    model.run(until=model.plant.when_delivered(4))
    result = model.result()
    print(f"4 parts delivered at {result.time_s:.1f} s, body overlaps {result.collisions}")
    for row in kpis.rows:
        print(f"  t={row['t']:5.1f} s  delivered {row['delivered']}  busy AGVs {row['busy']}")
    assert result.delivered == 4 and result.collisions == 0


if __name__ == "__main__":
    main()
