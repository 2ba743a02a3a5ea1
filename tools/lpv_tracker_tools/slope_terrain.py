"""The strips of a scenario file as closed-form geometry (include/lpv_tracker/sim/terrain.hpp:
section `length` is the horizontal run; flat ground elsewhere), and the window "near a crease" of
docs/experiments.md "Creases" (as tests/sim/test_crease_compensation.cpp)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import yaml

#: "near a crease": the slope along the heading changes by more than SLOPE_CHANGE [rad]
#: somewhere from BEHIND [m] behind the axle to BEYOND [m] beyond the caster (CASTER ahead)
SLOPE_CHANGE = math.radians(0.5)
BEHIND, BEYOND, CASTER = 0.1, 0.1, 0.33


class StripTerrain:
    """The slope along a heading of a scenario's strips."""

    def __init__(self, scenario: Path):
        sc = yaml.safe_load(Path(scenario).read_text())
        self.strips = []
        for st in sc["terrain"].get("strips", []):
            heading = math.radians(st.get("heading_deg", 0.0))
            a, z, secs = 0.0, float(st["start"][2]), []
            for s in st["sections"]:
                tan = math.tan(math.radians(s["slope_deg"]))
                secs.append((a, a + s["length"], tan, z))
                z += s["length"] * tan
                a += s["length"]
            self.strips.append((np.array(st["start"][:2], float), heading, st["width"], secs))

    def slope_along(self, x: np.ndarray, y: np.ndarray, psi: np.ndarray) -> np.ndarray:
        """atan(gradient . heading) of the highest surface at each point [rad] (0 off strips)."""
        height = np.zeros_like(x)
        slope = np.zeros_like(x)
        for start, heading, width, secs in self.strips:
            dx, dy = x - start[0], y - start[1]
            along = dx * math.cos(heading) + dy * math.sin(heading)
            across = -dx * math.sin(heading) + dy * math.cos(heading)
            inside = np.abs(across) <= 0.5 * width
            for a0, a1, tan, z0 in secs:
                on = inside & (along >= a0) & (along <= a1)
                higher = on & (z0 + (along - a0) * tan > height)
                height = np.where(higher, z0 + (along - a0) * tan, height)
                slope = np.where(higher, np.arctan(tan * np.cos(psi - heading)), slope)
        return slope


def near_creases(terrain: StripTerrain, x: np.ndarray, y: np.ndarray, psi: np.ndarray):
    """Per sample: the slope changes somewhere from BEHIND behind the axle to BEYOND beyond the
    caster."""
    wheels = terrain.slope_along(x, y, psi)
    near = np.zeros(len(x), bool)
    for d in np.arange(-BEHIND, CASTER + BEYOND + 1e-9, 0.01):
        other = terrain.slope_along(x + d * np.cos(psi), y + d * np.sin(psi), psi)
        near |= np.abs(other - wheels) > SLOPE_CHANGE
    return near
