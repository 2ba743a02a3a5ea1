#!/usr/bin/python3
"""The terrain strips of a scenario file as rviz markers, and the reference path draped on them
(sim.launch with rviz:=true).

    rosrun lpv_tracker terrain_markers.py _scenario:=config/scenarios/paper_ramps.yaml

A latched visualization_msgs/MarkerArray on `terrain_markers` in `~frame_id` (odom): one
triangle list of the section surfaces (plateaus grey, ramps sand-coloured, darker when steeper)
and one of their side walls down to the ground plane z = 0, translucent. The controller's
`reference_path` lies on z = 0; `reference_path_draped` (latched) is the same path with each
pose lifted onto the surface, so that in a 3D view it runs where the robot drives.
The geometry is the plant's (include/lpv_tracker/sim/terrain.hpp): a strip starts at `start`
(centre of its entry edge) and runs along `heading_deg`; each section continues where the
previous one ended, rising `length * tan(slope)`; the highest section at (x, y) is the surface.
A bad scenario file stops the node (exit status 2) with a message naming the file and key.
"""

from __future__ import annotations

import math
import sys
from typing import Dict, List, NamedTuple, Optional, Sequence, Tuple

Point = Tuple[float, float, float]
Rgba = Tuple[float, float, float, float]

ALPHA = 0.6  # opacity of every face [-]
DRAPE_LIFT = 0.01  # reference_path_draped above the surface, so that it is drawn on top [m]


class ScenarioError(ValueError):
    """A scenario key is missing or malformed; the message names the file and the key."""


def _number(value, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ScenarioError(f"{key}: must be a finite number (got {value!r})")
    return float(value)


def surface_colour(slope: float) -> Rgba:
    """Plateaus grey, ramps sand, darker with |slope| [rad] (60 deg = darkest)."""
    if abs(slope) < 1e-9:
        return (0.62, 0.64, 0.68, ALPHA)
    k = min(abs(slope) / math.radians(60.0), 1.0)
    return (0.85 - 0.35 * k, 0.70 - 0.35 * k, 0.40 - 0.25 * k, ALPHA)


WALL_COLOUR: Rgba = (0.35, 0.36, 0.40, ALPHA)


def _quad(a: Point, b: Point, c: Point, d: Point) -> List[Point]:
    """Two triangles of the quad a-b-c-d (corners in order around it)."""
    return [a, b, c, a, c, d]


class Patch(NamedTuple):
    """One section placed in the world, as sim::TerrainPatch."""

    x: float  # centre of the entry edge [m]
    y: float
    z0: float  # surface height at the entry edge [m]
    heading: float  # [rad]
    length: float  # horizontal run [m]
    width: float  # [m]
    slope: float  # [rad], + = rising along the heading

    def height_at(self, px: float, py: float) -> Optional[float]:
        """Surface height [m] at (px, py), None outside the patch."""
        c, s = math.cos(self.heading), math.sin(self.heading)
        along = (px - self.x) * c + (py - self.y) * s
        across = -(px - self.x) * s + (py - self.y) * c
        if 0.0 <= along <= self.length and abs(across) <= 0.5 * self.width:
            return self.z0 + along * math.tan(self.slope)
        return None


def terrain_patches(scenario: Dict, where: str = "scenario") -> List[Patch]:
    """The sections of `terrain.strips` of a parsed scenario, each placed where the previous one
    ended. Raises ScenarioError naming `where` and the key."""
    terrain = scenario.get("terrain") or {}
    if not isinstance(terrain, dict):
        raise ScenarioError(f"{where}: terrain: must be a mapping")
    strips = terrain.get("strips") or []
    if not isinstance(strips, list):
        raise ScenarioError(f"{where}: terrain.strips: must be a list")
    patches: List[Patch] = []
    for i, strip in enumerate(strips):
        key = f"{where}: terrain.strips[{i}]"
        if not isinstance(strip, dict):
            raise ScenarioError(f"{key}: must be a mapping")
        start = strip.get("start")
        if not isinstance(start, list) or len(start) != 3:
            raise ScenarioError(f"{key}.start: must be [x, y, z] [m]")
        x, y, z = (_number(v, f"{key}.start") for v in start)
        heading = math.radians(_number(strip.get("heading_deg"), f"{key}.heading_deg"))
        width = _number(strip.get("width"), f"{key}.width")
        if width <= 0.0:
            raise ScenarioError(f"{key}.width: must be > 0 [m]")
        sections = strip.get("sections")
        if not isinstance(sections, list) or not sections:
            raise ScenarioError(f"{key}.sections: must be a non-empty list")
        for k, sec in enumerate(sections):
            skey = f"{key}.sections[{k}]"
            if not isinstance(sec, dict):
                raise ScenarioError(f"{skey}: must be a mapping")
            length = _number(sec.get("length"), f"{skey}.length")
            if length <= 0.0:
                raise ScenarioError(f"{skey}.length: must be > 0 [m]")
            slope = math.radians(_number(sec.get("slope_deg"), f"{skey}.slope_deg"))
            if abs(slope) >= math.radians(60.0):
                raise ScenarioError(f"{skey}.slope_deg: must be within (-60, 60) [deg]")
            patches.append(Patch(x, y, z, heading, length, width, slope))
            x += length * math.cos(heading)
            y += length * math.sin(heading)
            z += length * math.tan(slope)
    return patches


def surface_height(patches: Sequence[Patch], x: float, y: float) -> float:
    """Height [m] of the surface at (x, y): the highest patch there, else the ground z = 0."""
    return max([0.0] + [h for h in (p.height_at(x, y) for p in patches) if h is not None])


def terrain_faces(patches: Sequence[Patch]) -> Tuple[List[Point], List[Rgba], List[Point]]:
    """(surface vertices, one colour per surface vertex, wall vertices): triangle lists of the
    section tops and of their four sides down to z = 0."""
    surf: List[Point] = []
    colours: List[Rgba] = []
    walls: List[Point] = []
    for p in patches:
        dx, dy = math.cos(p.heading), math.sin(p.heading)
        lx, ly = -0.5 * p.width * dy, 0.5 * p.width * dx  # half width to the left
        x1, y1, z1 = p.x + p.length * dx, p.y + p.length * dy, p.z0 + p.length * math.tan(p.slope)
        el, er = (p.x + lx, p.y + ly, p.z0), (p.x - lx, p.y - ly, p.z0)  # entry left / right
        xl, xr = (x1 + lx, y1 + ly, z1), (x1 - lx, y1 - ly, z1)  # exit left / right
        top = _quad(er, xr, xl, el)
        surf += top
        colours += [surface_colour(p.slope)] * len(top)
        g = [(v[0], v[1], 0.0) for v in (el, er, xl, xr)]
        walls += _quad(g[0], g[2], xl, el)  # left side
        walls += _quad(g[1], er, xr, g[3])  # right side
        walls += _quad(g[1], g[0], el, er)  # entry edge
        walls += _quad(g[3], xr, xl, g[2])  # exit edge
    return surf, colours, walls


def load_scenario(path: str) -> Dict:
    import yaml

    try:
        with open(path, encoding="utf-8") as f:
            data = yaml.safe_load(f)
    except OSError as e:
        raise ScenarioError(f"{path}: cannot read ({e.strerror})") from e
    except yaml.YAMLError as e:
        raise ScenarioError(f"{path}: not valid YAML ({e})") from e
    if not isinstance(data, dict):
        raise ScenarioError(f"{path}: must be a YAML mapping")
    return data


def main() -> int:
    import rospy
    from geometry_msgs.msg import Point as PointMsg
    from nav_msgs.msg import Path
    from std_msgs.msg import ColorRGBA

    try:
        from visualization_msgs.msg import Marker, MarkerArray
    except ImportError:
        print("terrain_markers: needs the Debian package python3-visualization-msgs",
              file=sys.stderr)
        return 2

    rospy.init_node("terrain_markers")
    path = rospy.get_param("~scenario", "")
    frame = rospy.get_param("~frame_id", "odom")
    if not path:
        rospy.logfatal("terrain_markers: ~scenario: required (a scenario file)")
        return 2
    try:
        patches = terrain_patches(load_scenario(path), path)
    except ScenarioError as e:
        rospy.logfatal(f"terrain_markers: {e}")
        return 2
    surf, colours, walls = terrain_faces(patches)

    markers = MarkerArray()
    for ident, (vertices, rgba) in enumerate(((surf, None), (walls, WALL_COLOUR))):
        m = Marker()
        m.header.frame_id = frame
        m.ns, m.id = "terrain", ident
        m.type, m.action = Marker.TRIANGLE_LIST, Marker.ADD
        m.pose.orientation.w = 1.0
        m.scale.x = m.scale.y = m.scale.z = 1.0
        m.points = [PointMsg(x=v[0], y=v[1], z=v[2]) for v in vertices]
        if rgba is None:
            m.colors = [ColorRGBA(*c) for c in colours]
            m.color = ColorRGBA(1.0, 1.0, 1.0, ALPHA)
        else:
            m.color = ColorRGBA(*rgba)
        if m.points:
            markers.markers.append(m)
    marker_pub = rospy.Publisher("terrain_markers", MarkerArray, queue_size=1, latch=True)
    marker_pub.publish(markers)

    # The reference (a 2D path on z = 0) draped on the surface, DRAPE_LIFT above it.
    draped_pub = rospy.Publisher("reference_path_draped", Path, queue_size=1, latch=True)

    def drape(msg: Path) -> None:
        for ps in msg.poses:
            p = ps.pose.position
            p.z = surface_height(patches, p.x, p.y) + DRAPE_LIFT
        draped_pub.publish(msg)

    rospy.Subscriber("reference_path", Path, drape, queue_size=1)
    rospy.loginfo(f"terrain_markers: {len(patches)} terrain sections of {path} on "
                  f"{marker_pub.resolved_name} ({frame}); {draped_pub.resolved_name}")
    rospy.spin()
    return 0


if __name__ == "__main__":
    sys.exit(main())
