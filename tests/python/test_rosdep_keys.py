"""package.xml's rosdep keys resolve, offline.

Each key is either a key of ros/rosdistro's rosdep base files (the committed excerpt
tests/packaging/rosdep/{base,python}.yaml, which names its source commit and licence) or a ROS
package that Debian's rosdep (python3-rosdep2) maps to Debian's own packages in
/usr/share/python3-rosdep2/debian.yaml (roscpp -> libroscpp-dev, ...; Debian's ROS 1 is
noetic's). Each key's Debian packages are installed by scripts/setup.sh (scripts/check_install.py's
table) or already here. And the real `rosdep check --from-paths PKG --ignore-src` runs against a
local sources list made of exactly these files (`rosdep update` reads file:// sources only, the
rosdistro index is an empty local one), so it needs no network.
"""

import os
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import check_install as ci  # scripts/, put on sys.path by conftest.py
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
EXCERPTS = [ROOT / "tests/packaging/rosdep/base.yaml", ROOT / "tests/packaging/rosdep/python.yaml"]
DEBIAN_ROS = Path("/usr/share/python3-rosdep2/debian.yaml")
ROSDEP = shutil.which("rosdep", path=ci.COMMAND_PATH)
OS = ("debian", "bookworm")
#: Keys only sim.launch rviz:=true needs (the table's rviz set, LPV_WITH_RVIZ=1).
OPTIONAL_KEYS = ("rviz", "robot_state_publisher")

needs_rosdep = pytest.mark.skipif(
    ROSDEP is None or not DEBIAN_ROS.exists(),
    reason="no rosdep here (Debian python3-rosdep2, installed by scripts/setup.sh)",
)


def package_keys(package_xml: Path = ROOT / "package.xml") -> set:
    """Every dependency key of a package.xml (format 3: *_depend and depend tags)."""
    root = ET.parse(package_xml).getroot()
    return {e.text.strip() for e in root if e.tag == "depend" or e.tag.endswith("_depend")}


def load(path: Path) -> dict:
    return yaml.safe_load(path.read_text()) or {}


def debian_packages(rule) -> list:
    """The Debian packages of one key's rule for OS: a list, or a {codename | '*': list}."""
    debian = rule.get(OS[0]) if isinstance(rule, dict) else None
    if isinstance(debian, dict):
        debian = debian.get(OS[1], debian.get("*"))
    assert isinstance(debian, list), f"no Debian {OS[1]} packages in {rule!r}"
    return debian


def rosdistro_keys() -> dict:
    keys = {}
    for path in EXCERPTS:
        keys.update(load(path))
    return keys


def test_every_key_is_a_rosdistro_key_or_a_ros_package():
    keys = package_keys()
    system = rosdistro_keys()
    assert {"opende", "yaml-cpp", "eigen", "python3-yaml"} <= keys & set(system)  # parsed
    assert "libode-dev" not in keys  # not a rosdep key: the ODE key is `opende`
    ros = set(load(DEBIAN_ROS)) if DEBIAN_ROS.exists() else None
    unknown = sorted(k for k in keys - set(system) if ros is None or k not in ros)
    if ros is None:
        pytest.skip(f"no {DEBIAN_ROS} to check the ROS package keys {unknown} against")
    assert not unknown, f"neither a rosdistro rosdep key nor a ROS package: {unknown}"
    unused = sorted(set(system) - keys)
    assert not unused, f"tests/packaging/rosdep/ holds keys package.xml does not use: {unused}"


def test_the_excerpts_name_their_source_and_licence():
    for path in EXCERPTS:
        head = path.read_text().split("\n", 5)[:4]
        text = " ".join(head)
        assert "github.com/ros/rosdistro" in text and f"rosdep/{path.name}" in text
        assert "commit" in text and "BSD 3-Clause" in text, path
    assert (
        "Open Source Robotics Foundation" in (EXCERPTS[0].parent / "LICENSE.rosdistro").read_text()
    )


@needs_rosdep
def test_each_keys_debian_packages_are_in_the_table_or_installed():
    rules = {**load(DEBIAN_ROS), **rosdistro_keys()}
    table = set(ci.packages(ci.TABLE, rviz=True))
    checked, missing = 0, {}
    for key in sorted(package_keys()):
        for pkg in debian_packages(rules[key]):
            checked += 1
            if pkg not in table and not ci.dpkg_installed(pkg):
                missing.setdefault(key, []).append(pkg)
    assert checked >= len(package_keys())
    assert not missing, f"not in scripts/check_install.py's table nor installed: {missing}"


def rosdep_env(home: Path, sources: list) -> dict:
    """An environment in which rosdep reads only `sources` (local files) and keeps its cache
    under `home`; `rosdep update` has been run in it."""
    lists = home / "sources.list.d"
    lists.mkdir(parents=True)
    lines = [f"yaml file://{p}" for p in sources]
    (lists / "10-lpv-tracker.list").write_text("\n".join(lines) + "\n")
    index = home / "index.yaml"
    index.write_text("%YAML 1.1\n---\ntype: index\nversion: 4\ndistributions: {}\n")
    env = {
        "PATH": ci.COMMAND_PATH,
        "HOME": str(home),
        "ROS_HOME": str(home / "ros"),
        "ROSDEP_SOURCE_PATH": str(lists),
        "ROSDISTRO_INDEX_URL": f"file://{index}",
        "ROS_DISTRO": "noetic",
        "ROS_PYTHON_VERSION": "3",
    }
    r = subprocess.run([ROSDEP, "update"], env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    return env


def rosdep_run(env: dict, package_xml_text: str, work: Path, *args: str):
    """`rosdep ARGS --from-paths PKG --ignore-src` on a package holding `package_xml_text`."""
    pkg = work / "pkg"
    pkg.mkdir(exist_ok=True)
    (pkg / "package.xml").write_text(package_xml_text)
    return subprocess.run(
        [ROSDEP, *args, "--from-paths", str(pkg), "--ignore-src", f"--os={OS[0]}:{OS[1]}"],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )


def rosdep_verdict(env: dict, package_xml_text: str, work: Path, *extra: str) -> str:
    """ "" when `rosdep check` and `rosdep install --simulate` are both clean, else what they
    said. rosdep check (0.22) exits 0 on a key it cannot resolve, with only an ERROR on stderr:
    its stderr counts too; install --simulate exits 1 then, and lists what it would install."""
    check = rosdep_run(env, package_xml_text, work, "check", *extra)
    install = rosdep_run(env, package_xml_text, work, "install", "--simulate", *extra)
    clean = (
        check.returncode == 0
        and "All system dependencies have been satisfied" in check.stdout
        and not check.stderr.strip()
        and install.returncode == 0
        and not install.stdout.strip()
    )
    return "" if clean else "\n".join([check.stdout, check.stderr, install.stdout, install.stderr])


#: A key of the negative test, mapped to a Debian package that does not exist.
FAKE_KEY = "lpv-probe-key:\n  debian: [lpv-no-such-debian-package]\n"


@pytest.fixture(scope="module")
def project_env(tmp_path_factory):
    """The excerpts, Debian's ROS mapping and one fake key (FAKE_KEY), updated once."""
    home = tmp_path_factory.mktemp("rosdep")
    fake = home / "fake.yaml"
    fake.write_text(FAKE_KEY)
    env = rosdep_env(home / "home", [*EXCERPTS, DEBIAN_ROS, fake])
    assert os.path.isdir(home / "home/ros/rosdep")  # the cache went where it was told
    return env


@needs_rosdep
def test_rosdep_check_is_clean(project_env, tmp_path):
    skip = [
        k
        for k in OPTIONAL_KEYS
        if not all(ci.dpkg_installed(p) for p in debian_packages(load(DEBIAN_ROS)[k]))
    ]
    extra = [f"--skip-keys={' '.join(skip)}"] if skip else []
    verdict = rosdep_verdict(project_env, (ROOT / "package.xml").read_text(), tmp_path, *extra)
    assert verdict == "", verdict


@needs_rosdep
def test_the_optional_keys_resolve(project_env):
    r = subprocess.run(
        [ROSDEP, "resolve", *OPTIONAL_KEYS, f"--os={OS[0]}:{OS[1]}"],
        env=project_env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    for key in OPTIONAL_KEYS:
        assert set(debian_packages(load(DEBIAN_ROS)[key])) <= set(r.stdout.split()), key


MINIMAL = """<?xml version="1.0"?>
<package format="3"><name>lpv_probe</name><version>0.0.0</version><description>x</description>
<maintainer email="probe@example.org">x</maintainer><license>BSD</license>
<buildtool_depend>catkin</buildtool_depend>{deps}</package>
"""


@needs_rosdep
def test_rosdep_check_fails_on_an_unknown_key_and_a_package_not_installed(project_env, tmp_path):
    # libode-dev: the failure (a Debian package, not a rosdep key: the key is opende);
    # lpv-probe-key: a key whose Debian package is not installed.
    deps = "<depend>libode-dev</depend><depend>lpv-probe-key</depend><depend>eigen</depend>"
    verdict = rosdep_verdict(project_env, MINIMAL.format(deps=deps), tmp_path)
    assert "Cannot locate rosdep definition for [libode-dev]" in verdict
    assert "lpv-no-such-debian-package" in verdict
    assert "libeigen3-dev" not in verdict  # installed: not named
