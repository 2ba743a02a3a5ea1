"""ros/scripts/terrain_markers.py: the terrain geometry of a scenario (no ROS needed)."""

import importlib.util
import math
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location(
    "terrain_markers", ROOT / "ros" / "scripts" / "terrain_markers.py"
)
tm = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(tm)

HEIGHT_TOL = 1e-9  # [m]
FILE_ROUNDING = 1e-8  # digits of the plateau height in paper_ramps.yaml [m]
T15, T30 = math.tan(math.radians(15.0)), math.tan(math.radians(30.0))


@pytest.fixture(scope="module")
def ramps():
    return tm.terrain_patches(tm.load_scenario(str(ROOT / "config/scenarios/paper_ramps.yaml")))


def test_paper_ramps_heights_are_the_chained_sections(ramps):
    # climb: 0.4 m at 15 deg, 1.0 m at 30 deg, 0.4 m at 15 deg from x = 1.0 on y = 0
    top = 0.8 * T15 + T30
    assert len(ramps) == 7
    assert tm.surface_height(ramps, 0.5, 0.0) == 0.0
    assert tm.surface_height(ramps, 1.2, 0.0) == pytest.approx(0.2 * T15, abs=HEIGHT_TOL)
    assert tm.surface_height(ramps, 1.9, 0.0) == pytest.approx(
        0.4 * T15 + 0.5 * T30, abs=HEIGHT_TOL
    )
    # the plateau's z in the scenario file is the climb's end height (written to 1e-8 m)
    assert tm.surface_height(ramps, 3.4, 0.5) == pytest.approx(top, abs=FILE_ROUNDING)
    # descent northwards on x = 3.9 from y = 1.1: halfway down the 30 deg section
    assert tm.surface_height(ramps, 3.9, 2.0) == pytest.approx(
        top - 0.4 * T15 - 0.5 * T30, abs=FILE_ROUNDING
    )
    # beside a strip (|lateral| > width / 2 = 0.6 m) is the ground
    assert tm.surface_height(ramps, 1.9, 0.61) == 0.0
    assert tm.surface_height(ramps, 1.9, 0.59) > 0.3


def test_faces_are_closed_triangle_lists_on_the_surface(ramps):
    surf, colours, walls = tm.terrain_faces(ramps)
    assert len(surf) == 6 * len(ramps) and len(colours) == len(surf)
    assert len(walls) == 4 * 6 * len(ramps)
    for i, p in enumerate(ramps):  # each section's two triangles span it, on its plane
        c, s = math.cos(p.heading), math.sin(p.heading)
        local = [
            ((x - p.x) * c + (y - p.y) * s, -(x - p.x) * s + (y - p.y) * c, z)
            for x, y, z in surf[6 * i : 6 * i + 6]
        ]
        assert {round(a, 9) for a, _, _ in local} == {0.0, round(p.length, 9)}
        assert {round(b, 9) for _, b, _ in local} == {
            round(0.5 * p.width, 9),
            round(-0.5 * p.width, 9),
        }
        for a, _, z in local:
            assert z == pytest.approx(p.z0 + a * math.tan(p.slope), abs=HEIGHT_TOL)
    # walls reach the ground; the descent ends on it (to the file's rounding)
    assert min(v[2] for v in walls) == pytest.approx(0.0, abs=FILE_ROUNDING)
    last = ramps[-1]
    assert last.z0 + last.length * math.tan(last.slope) == pytest.approx(0.0, abs=FILE_ROUNDING)
    flat, steep = tm.surface_colour(0.0), tm.surface_colour(math.radians(30.0))
    assert flat != steep and all(0.0 <= c <= 1.0 for c in flat + steep)


def test_no_terrain_gives_no_faces():
    assert tm.terrain_patches({"duration": 1.0}) == []
    assert tm.terrain_faces([]) == ([], [], [])


@pytest.mark.parametrize(
    "terrain, key",
    [
        ({"strips": "x"}, "terrain.strips"),
        (
            {"strips": [{"start": [0, 0], "heading_deg": 0, "width": 1, "sections": []}]},
            "terrain.strips[0].start",
        ),
        (
            {
                "strips": [
                    {
                        "start": [0, 0, 0],
                        "heading_deg": 0,
                        "width": 0,
                        "sections": [{"length": 1, "slope_deg": 0}],
                    }
                ]
            },
            "terrain.strips[0].width",
        ),
        (
            {"strips": [{"start": [0, 0, 0], "heading_deg": 0, "width": 1, "sections": []}]},
            "terrain.strips[0].sections",
        ),
        (
            {
                "strips": [
                    {
                        "start": [0, 0, 0],
                        "heading_deg": 0,
                        "width": 1,
                        "sections": [{"length": 1, "slope_deg": 75}],
                    }
                ]
            },
            "terrain.strips[0].sections[0].slope_deg",
        ),
        (
            {
                "strips": [
                    {
                        "start": [0, 0, 0],
                        "heading_deg": float("nan"),
                        "width": 1,
                        "sections": [{"length": 1, "slope_deg": 0}],
                    }
                ]
            },
            "terrain.strips[0].heading_deg",
        ),
    ],
)
def test_bad_terrain_names_the_key(terrain, key):
    with pytest.raises(
        tm.ScenarioError,
        match=r"^my\.yaml: "
        + key.replace("[", r"\[").replace("]", r"\]").replace(".", r"\.")
        + ":",
    ):
        tm.terrain_patches({"terrain": terrain}, "my.yaml")


def test_unreadable_file_names_it(tmp_path):
    with pytest.raises(tm.ScenarioError, match="nope.yaml: cannot read"):
        tm.load_scenario(str(tmp_path / "nope.yaml"))
    bad = tmp_path / "bad.yaml"
    bad.write_text("terrain: [unclosed\n")
    with pytest.raises(tm.ScenarioError, match="bad.yaml: not valid YAML"):
        tm.load_scenario(str(bad))
