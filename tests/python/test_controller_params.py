"""The controller node's private parameters (ros/src/controller_node.cpp, Params::read, and the
groups it reads through ros/src/*_params.hpp) against their use and their documentation: every
parameter of Params is used outside Params (none is read and ignored); every parameter read by
a literal name is documented in docs/ros.md's controller table, and the table (names without a
`/`) and the launch files name no other."""

import fnmatch
import re
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
NODE = ROOT / "ros/src/controller_node.cpp"
DOC = ROOT / "docs/ros.md"


def params_struct(text: str) -> str:
    start = text.index("struct Params {")
    return text[start : text.index("\n};\n", start)]


def read_params() -> dict:
    """{parameter name: Params field} of every r.get / r.get_choice in Params::read."""
    found = re.findall(r'r\.get(?:_choice)?\("(\w+)", p\.(\w+)', params_struct(NODE.read_text()))
    assert found, "no r.get(...) found: the scan is broken"
    return dict(found)


def group_params() -> set:
    """Names read by the parameter groups (ros/src/*_params.hpp but ros_params.hpp): literal
    ones, and PREFIX/NAME for r.get(prefix + "/NAME", ...) with the prefixes the file passes
    (read(r, "linear/x"))."""
    names = set()
    for path in sorted((ROOT / "ros/src").glob("*_params.hpp")):
        if path.name == "ros_params.hpp":
            continue
        text = path.read_text()
        names |= set(re.findall(r'r\.get(?:_choice)?\("(\w+)"', text))
        prefixes = re.findall(r'read\(r, "(\w+(?:/\w+)*)"\)', text)
        names |= {f"{p}/{n}" for p in prefixes for n in re.findall(r'\+ "/(\w+)"', text)}
    return names


def documented_params() -> set:
    """The names in the first column of docs/ros.md's controller parameter table."""
    text = DOC.read_text()
    start = text.index("## Controller parameters")
    section = text[start : text.index("\n## ", start + 1)]
    names = set()
    for line in section.splitlines():
        if line.startswith("| `"):
            names |= set(re.findall(r"`([\w/*]+)`", line.split("|")[1]))
    return names


def test_each_parameter_is_read_into_its_namesake_field():
    assert {k: v for k, v in read_params().items() if k != v} == {}


def test_every_parameter_read_is_used():
    text = NODE.read_text()
    struct = params_struct(text)
    outside = text.replace(struct, "")
    unused = [f for f in read_params().values() if not re.search(rf"\bp_?\.{f}\b", outside)]
    assert not unused, f"read by Params::read but never used: {unused}"


def test_the_documented_parameters_are_the_ones_read():
    read, doc = set(read_params()) | group_params(), documented_params()
    assert {"odom_frame", "base_frame", "imu_frame", "accel_range", "gyro_range"} <= read
    undocumented = {n for n in read if not any(fnmatch.fnmatchcase(n, d) for d in doc)}
    assert undocumented == set(), "read but not in docs/ros.md's controller table"
    plain = {d for d in doc if "/" not in d and "*" not in d}  # not a prefixed group's
    assert plain - read == set(), "in docs/ros.md's controller table but not read"


def test_the_launch_files_set_only_parameters_that_are_read():
    read = set(read_params()) | group_params()
    for launch in sorted((ROOT / "ros/launch").glob("*.launch")):
        for node in ET.parse(launch).getroot().iter("node"):
            if node.get("type") != "lpv_tracker_controller":
                continue
            names = {p.get("name") for p in node.iter("param")}
            assert names and names <= read, (launch.name, names - read)


def tuning_section() -> str:
    text = DOC.read_text()
    start = text.index("## Runtime tuning (`~tuning`)")
    return text[start : text.index("\n## ", start + 1)]


def test_the_tuning_fields_are_the_documented_ones():
    """ros/cfg/Controller.cfg's fields = the first column of docs/ros.md's tuning table."""
    cfg = re.findall(r'gen\.add\("(\w+)"', (ROOT / "ros/cfg/Controller.cfg").read_text())
    assert len(cfg) >= 15, "no gen.add(...) found: the scan is broken"
    doc = set()
    for line in tuning_section().splitlines():
        if line.startswith("| `"):
            doc |= set(re.findall(r"`(\w+)`", line.split("|")[1]))
    assert set(cfg) == doc
    node = NODE.read_text()
    for name in cfg:  # each read or written by the node's adapter
        assert re.search(rf"c\.{name}\b", node), name
