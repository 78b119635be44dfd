"""The field the kit robot touches: walls and parts as pymunk shapes, and the front tools.

Parts rest against the warehouse and machine walls, so a robot that drives into one stops
there. The microswitch closes when the robot's front meets a part or a wall; while the magnet
carries a part it closes when the part's front meets something (the part is pushed back onto
it). The magnet takes a part its face touches and holds it rigidly; released, the part is placed
at the place it lies on, or lies on the floor. The RFID reader gives the type of a part within
its reach. Placing and taking go through the plant, which keeps the parts' types and machines.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import pymunk

from factory_sim.floor import Floor
from factory_sim.plant import Part, Plant
from factory_sim.robot.drive import Pose, wrap_angle
from factory_sim.world.space import space_from_boxes

from .kit_robot import KitRobot

PART_DEPTH_M, PART_WIDTH_M = 0.060, 0.090   # footprint [RAF_LITE_FACTS]
RFID_REACH_M = 0.05                         # RC522 [RAF_LITE_FACTS]
GRIP_M = 0.005                              # the magnet takes a part this close to its face
SWITCH_TRAVEL_M = 0.002                     # the microswitch lever closes this far from contact
PLACE_TOLERANCE_M = 0.03                    # a part within this of a place is at it (SimTwo)
BACKOFF_M = 0.0005                          # a blocked robot stops this short of contact
AGV_ID = 0

WALLS, PARTS, HELD = 1, 2, 4
_TOUCHABLE = pymunk.ShapeFilter(mask=WALLS | PARTS)
_PARTS = pymunk.ShapeFilter(mask=PARTS)


@dataclass
class PartBody:
    """A plant part with a body on the field; `place` is where the plant last had it."""

    part: Part
    body: pymunk.Body
    shape: pymunk.Poly
    place: str | None


class Shop:
    """Walls and parts on the field, with the robot's contacts to them."""

    def __init__(self, floor: Floor, plant: Plant):
        self.floor, self.plant = floor, plant
        self.space = space_from_boxes(floor.layout.walls)
        for shape in self.space.shapes:
            shape.filter = pymunk.ShapeFilter(categories=WALLS)
        self.bodies: list[PartBody] = []
        self.held: PartBody | None = None
        self.held_offset: Pose = (0.0, 0.0, 0.0)   # the part's pose in the robot's frame
        self.lost: list[str] = []                  # parts released off every place

    def add(self, part: Part) -> None:
        body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        shape = pymunk.Poly.create_box(body, (PART_DEPTH_M, PART_WIDTH_M))
        shape.filter = pymunk.ShapeFilter(categories=PARTS)
        self.space.add(body, shape)
        pb = PartBody(part, body, shape, None)
        self.bodies.append(pb)
        self.sync()

    def _put_body(self, pb: PartBody, pose: Pose) -> None:
        pb.body.position = pose[:2]
        pb.body.angle = pose[2]
        self.space.reindex_shapes_for_body(pb.body)

    def sync(self) -> None:
        """Move parts the plant has moved (a machine's output) to where it put them."""
        for pb in self.bodies:
            if pb is not self.held and pb.part.place != pb.place:
                pb.place = pb.part.place
                if pb.place is not None:
                    p = self.floor.places[pb.place]
                    self._put_body(pb, (*p.part_at, math.radians(p.approach_deg)))

    # --- contacts --------------------------------------------------------------------------
    def _front(self, robot: KitRobot, pose: Pose) -> list[tuple[float, float]]:
        """The points of the robot's front that meet things: the tools, or a carried part's face."""
        if self.held is None:
            return [robot.tool_point(pose)]
        x, y, theta = pose
        c, s = math.cos(theta), math.sin(theta)
        fx = self.held_offset[0] + PART_DEPTH_M / 2
        # just inside the corners, so that a part grazing a fin side-on does not stick to it
        ys = [self.held_offset[1] + k * PART_WIDTH_M / 2 for k in (-0.9, 0.0, 0.9)]
        return [(x + c * fx - s * fy, y + s * fx + c * fy) for fy in ys]

    def move(self, robot: KitRobot, pose: Pose) -> None:
        """Move the robot towards `pose`, stopping it where its front meets a wall or a part."""
        old = robot.pose
        alpha = 1.0
        for a, b in zip(self._front(robot, old), self._front(robot, pose), strict=True):
            hit = self.space.segment_query_first(a, b, 0.0, _TOUCHABLE)
            # a point already in contact (or pressed into it) may leave it freely
            toward = hit is not None and hit.shape.point_query(a).distance >= 0 and (
                hit.normal.x * (b[0] - a[0]) + hit.normal.y * (b[1] - a[1])) < 0
            if toward:
                travel = math.dist(a, b)
                alpha = min(alpha, max(0.0, hit.alpha - BACKOFF_M / travel) if travel else 0.0)
        if alpha < 1.0:
            dtheta = wrap_angle(pose[2] - old[2])
            pose = (old[0] + alpha * (pose[0] - old[0]), old[1] + alpha * (pose[1] - old[1]),
                    wrap_angle(old[2] + alpha * dtheta))
        robot.move_to(pose)
        if self.held is not None:
            self._put_body(self.held, _compose(pose, self.held_offset))

    def touch(self, robot: KitRobot) -> bool:
        """Whether the microswitch is closed."""
        theta = robot.pose[2]
        ahead = (SWITCH_TRAVEL_M * math.cos(theta), SWITCH_TRAVEL_M * math.sin(theta))
        return any(self.space.segment_query_first(p, (p[0] + ahead[0], p[1] + ahead[1]), 0.0,
                                                  _TOUCHABLE) is not None
                   for p in self._front(robot, robot.pose))

    def tag(self, robot: KitRobot) -> int:
        """The part type the RFID reader sees (0 when no part is in reach)."""
        pb = self._nearest_part(robot, RFID_REACH_M)
        if pb is None:
            return 0
        if not pb.part.known:
            self.plant.read(pb.part, AGV_ID)
        return int(pb.part.type)

    def _nearest_part(self, robot: KitRobot, reach_m: float) -> PartBody | None:
        q = self.space.point_query_nearest(robot.tool_point(), reach_m, _PARTS)
        return None if q is None else next(pb for pb in self.bodies if pb.shape is q.shape)

    # --- the magnet --------------------------------------------------------------------------
    def magnet(self, robot: KitRobot, on: bool) -> None:
        """Take a touching part when the magnet is on; let go of it when it is off."""
        if on and self.held is None:
            pb = self._nearest_part(robot, GRIP_M)
            if pb is not None and (pb.place is None or pb.place in self.plant.waiting):
                self._take(robot, pb)   # a part inside a machine is held by the machine
        elif not on and self.held is not None:
            self._release()

    def _take(self, robot: KitRobot, pb: PartBody) -> None:
        if pb.place is not None:
            self.plant.take(pb.place, AGV_ID)
            pb.place = None
        x, y, theta = robot.pose
        dx, dy = pb.body.position.x - x, pb.body.position.y - y
        c, s = math.cos(theta), math.sin(theta)
        self.held_offset = (c * dx + s * dy, -s * dx + c * dy, wrap_angle(pb.body.angle - theta))
        pb.shape.filter = pymunk.ShapeFilter(categories=HELD)
        self.held = pb

    def _release(self) -> None:
        pb, self.held = self.held, None
        pb.shape.filter = pymunk.ShapeFilter(categories=PARTS)
        at = (pb.body.position.x, pb.body.position.y)
        place = min(self.floor.places.values(), key=lambda p: math.dist(p.part_at, at))
        if math.dist(place.part_at, at) <= PLACE_TOLERANCE_M and \
                self.plant.contents[place.name] is None:
            self.plant.put(pb.part, place.name, AGV_ID)
            pb.place = place.name
        else:
            self.lost.append(f"part {pb.part.id} left on the floor at ({at[0]:.3f}, {at[1]:.3f})")

    def where(self) -> dict[int, str | None]:
        """Each part's place; None while carried or on the floor."""
        return {pb.part.id: pb.place for pb in self.bodies}


def _compose(pose: Pose, offset: Pose) -> Pose:
    """A pose given in the frame of `pose`, in the floor frame."""
    x, y, theta = pose
    c, s = math.cos(theta), math.sin(theta)
    return (x + c * offset[0] - s * offset[1], y + s * offset[0] + c * offset[1],
            wrap_angle(theta + offset[2]))
