"""scripts/check_install.py: its table of Debian packages against what the repository imports,
runs and launches, against scripts/setup.sh's install list and dpkg; and the check itself
failing loudly on a missing module, command or file."""

import ast
import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import check_install as ci  # scripts/, put on sys.path by conftest.py
import pytest

ROOT = Path(__file__).resolve().parents[2]

DEBIAN_PYTHON = Path("/usr/bin/python3")
#: Commands of Debian's essential packages (always installed), not in the table.
ESSENTIAL = {"bash", "sh", "env", "dpkg-query"}
#: Functions whose first argument, a list, is a command line.
RUNNERS = {"run", "Popen", "call", "check_call", "check_output", "spawn", "run_to_end"}
#: pip name -> import name of tools/requirements.txt where they differ.
PIP_IMPORT_NAMES = {"pyyaml": "yaml"}


def repo_files(pattern: str) -> list:
    skip = ("build", ".venv", ".git", "out")
    return sorted(
        p
        for p in ROOT.rglob(pattern)
        if not any(part.startswith(skip) for part in p.relative_to(ROOT).parts)
    )


def table_modules(table=ci.TABLE) -> set:
    return {e.probe for e in table if e.kind == "module"}


def table_commands(table=ci.TABLE) -> set:
    return {e.probe for e in table if e.kind == "command"}


# ---- the check itself ------------------------------------------------------------------------

FAKE_MODULE = ci.Entry(
    "base",
    "module",
    "lpv_no_such_module_xyz",
    "python3-lpv-fake",
    "tests/python/test_check_install.py",
)


def test_a_missing_module_fails_naming_its_package(capsys):
    table = [ci.Entry("base", "module", "json", "libpython3-stdlib", "everything"), FAKE_MODULE]
    assert ci.main(["--python", sys.executable], table=table) == 1
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith(
        "missing: python3-lpv-fake (for Python module lpv_no_such_module_xyz, used by "
        "tests/python/test_check_install.py): ModuleNotFoundError: No module named "
        "'lpv_no_such_module_xyz'"
    )
    assert err[1].startswith(
        "check_install: 1 of 2 checks failed; install the Debian packages python3-lpv-fake "
    )
    assert len(err) == 2  # json was found: no line for it


def test_missing_command_file_and_package_are_each_named(capsys):
    table = [
        ci.Entry("base", "command", "lpv-no-such-command", "lpv-cmd-pkg", "a test"),
        ci.Entry("base", "file", "/nonexistent/lpv/*.cmake", "lpv-file-pkg", "a test"),
        ci.Entry("base", "package", "lpv-no-such-package", "lpv-no-such-package", "a test"),
        ci.Entry("base", "command", "sh", "dash", "a test"),
        ci.Entry("base", "file", "/", "base-files", "a test"),
    ]
    assert ci.main([], table=table) == 1
    err = capsys.readouterr().err
    assert "missing: lpv-cmd-pkg (for command lpv-no-such-command, used by a test)" in err
    assert "missing: lpv-file-pkg (for file /nonexistent/lpv/*.cmake, used by a test)" in err
    assert "missing: lpv-no-such-package (for package lpv-no-such-package" in err
    assert "dash" not in err and "base-files" not in err
    assert "3 of 5 checks failed" in err


def test_modules_are_imported_by_the_given_interpreter(capsys):
    table = [ci.Entry("base", "module", "json", "libpython3-stdlib", "everything")]
    assert ci.main(["--python", sys.executable], table=table) == 0
    assert "all 1 checks passed" in capsys.readouterr().out
    assert ci.main(["--python", "/nonexistent/python3"], table=table) == 1
    assert "no interpreter /nonexistent/python3" in capsys.readouterr().err


def test_the_script_exits_non_zero_on_a_fake_missing_module(tmp_path):
    # As setup.sh runs it, with the table extended by one module that does not exist.
    runner = tmp_path / "run.py"
    runner.write_text(
        "import sys\n"
        f"sys.path.insert(0, {str(ROOT / 'scripts')!r})\n"
        "import check_install as ci\n"
        f"fake = ci.Entry(*{tuple(FAKE_MODULE)!r})\n"
        "sys.exit(ci.main(['--python', sys.executable], table=[fake]))\n"
    )
    r = subprocess.run([sys.executable, str(runner)], capture_output=True, text=True)
    assert r.returncode == 1
    assert "missing: python3-lpv-fake (for Python module lpv_no_such_module_xyz" in r.stderr


def test_rviz_set_only_with_the_option_or_LPV_WITH_RVIZ(monkeypatch, capsys):
    base = ci.packages(ci.TABLE, rviz=False)
    full = ci.packages(ci.TABLE, rviz=True)
    assert {"rviz", "ros-robot-state-publisher"} <= set(full) - set(base)
    monkeypatch.setenv("LPV_WITH_RVIZ", "0")
    assert ci.main(["--packages"]) == 0
    assert capsys.readouterr().out.split() == base
    assert ci.main(["--packages", "--rviz"]) == 0
    assert capsys.readouterr().out.split() == full
    monkeypatch.setenv("LPV_WITH_RVIZ", "1")
    assert ci.main(["--packages"]) == 0
    assert capsys.readouterr().out.split() == full


# ---- the table against setup.sh and the repository -------------------------------------------


@pytest.mark.skipif(not DEBIAN_PYTHON.exists(), reason="no /usr/bin/python3 (setup.sh needs it)")
@pytest.mark.parametrize("rviz", [False, True])
def test_setup_installs_every_package_of_the_table(rviz):
    env = dict(os.environ, LPV_WITH_RVIZ="1" if rviz else "0")
    r = subprocess.run(
        ["bash", str(ROOT / "scripts/setup.sh"), "--print-packages"],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    )
    listed = r.stdout.split()
    assert len(listed) == len(set(listed)), "a package listed twice"
    assert listed == ci.packages(ci.TABLE, rviz)
    assert set(listed) >= {e.package for e in ci.selected(ci.TABLE, rviz)}


def test_setup_has_no_package_list_of_its_own():
    text = (ROOT / "scripts/setup.sh").read_text()
    assert "check_install.py" in text and "--packages" in text
    # every apt_install_missing call but python3's bootstrap installs the table's list
    calls = re.findall(r"apt_install_missing (.+)", text)
    assert sorted(calls) == sorted(['"${apt_packages[@]}"', "python3"])


def requirement_imports() -> set:
    names = set()
    for line in (ROOT / "tools/requirements.txt").read_text().splitlines():
        line = line.split("#")[0].strip()
        if line:
            pip = re.split(r"[<>=!~\[; ]", line)[0].lower()
            names.add(PIP_IMPORT_NAMES.get(pip, pip.replace("-", "_")))
    return names


def local_modules() -> set:
    """Modules of the repository itself (and lpv_tracker: the messages its build generates)."""
    names = {"lpv_tracker"}
    for p in repo_files("*.py"):
        names.add(p.parent.name if p.name == "__init__.py" else p.stem)
    return names


def imported_modules() -> dict:
    """{top-level module: [files]} of every import (and pytest.importorskip) in the repo."""
    found = {}
    for path in repo_files("*.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            elif (
                isinstance(node, ast.Call)
                and isinstance(node.func, ast.Attribute)
                and node.func.attr == "importorskip"
                and node.args
                and isinstance(node.args[0], ast.Constant)
            ):
                names = [node.args[0].value]
            for n in names:
                found.setdefault(n.split(".")[0], set()).add(str(path.relative_to(ROOT)))
    return found


def test_every_import_is_stdlib_local_a_requirement_or_in_the_table():
    known = (
        set(sys.stdlib_module_names)
        | local_modules()
        | requirement_imports()
        | table_modules()
        | {"__future__"}
    )
    unknown = {m: sorted(f) for m, f in imported_modules().items() if m not in known}
    assert not unknown, (
        "imported but neither in scripts/check_install.py's table nor in "
        f"tools/requirements.txt: {unknown}"
    )


def test_the_ros_modules_imported_are_in_the_table():
    # The ones that broke a fresh machine once, and the scan above must see them.
    imported = imported_modules()
    for m in (
        "rospy",
        "rosbag",
        "diagnostic_msgs",
        "geometry_msgs",
        "nav_msgs",
        "sensor_msgs",
        "std_msgs",
        "rosgraph_msgs",
        "visualization_msgs",
    ):
        assert m in imported, m
        assert m in table_modules(), m


def commands_run() -> dict:
    """{command: [files]}: the first word of a command list passed to subprocess and the test
    harness, and every list literal starting with a ros* word (a command built for later)."""
    found = {}
    for path in repo_files("*.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
        for node in ast.walk(tree):
            lst = None
            if isinstance(node, ast.Call) and node.args:
                fn = (
                    node.func.attr
                    if isinstance(node.func, ast.Attribute)
                    else getattr(node.func, "id", None)
                )
                if fn in RUNNERS and isinstance(node.args[0], (ast.List, ast.Tuple)):
                    lst = node.args[0]
            elif isinstance(node, ast.List):
                first = node.elts[0] if node.elts else None
                if isinstance(first, ast.Constant) and re.fullmatch(r"ros[a-z]+", str(first.value)):
                    lst = node
            if lst is None or not lst.elts:
                continue
            first = lst.elts[0]
            if (
                isinstance(first, ast.Constant)
                and isinstance(first.value, str)
                and "/" not in first.value
            ):
                found.setdefault(first.value, set()).add(str(path.relative_to(ROOT)))
    return found


def test_every_command_run_is_in_the_table():
    cmds = commands_run()
    assert {"roscore", "roslaunch", "rosparam", "rosnode"} <= set(cmds)  # the scan works
    unknown = {
        c: sorted(f) for c, f in cmds.items() if c not in table_commands() and c not in ESSENTIAL
    }
    assert not unknown, f"commands run but not in scripts/check_install.py's table: {unknown}"


def test_every_package_a_launch_file_starts_a_node_of_is_in_the_table():
    probes = [e.probe for e in ci.TABLE if e.kind == "file"]
    pkgs = {}
    for launch in repo_files("*.launch"):
        for node in ET.parse(launch).getroot().iter("node"):
            if node.get("pkg") != "lpv_tracker":
                pkgs.setdefault(node.get("pkg"), launch.name)
    assert {"rviz", "robot_state_publisher"} <= set(pkgs)  # the scan works
    missing = [p for p in pkgs if not any(f"/{p}/" in probe for probe in probes)]
    assert not missing, f"launched but not in scripts/check_install.py's table: {missing}"


#: C++ include directories named otherwise than their ROS package.
HEADER_PACKAGES = {"ros": "roscpp"}


def ros_packages_included() -> dict:
    """{ROS package: [files]} of the <dir/...> includes of ros/src whose directory is a ROS
    package installed here (/usr/share/PACKAGE/package.xml)."""
    found = {}
    for path in sorted((ROOT / "ros/src").glob("*.[ch]pp")):
        for d in re.findall(r"^#include <([A-Za-z0-9_]+)/", path.read_text(), re.M):
            pkg = HEADER_PACKAGES.get(d, d)
            if Path(f"/usr/share/{pkg}/package.xml").exists():
                found.setdefault(pkg, set()).add(str(path.relative_to(ROOT)))
    return found


@pytest.mark.skipif(not Path("/usr/share/roscpp/package.xml").exists(), reason="no ROS 1 here")
def test_every_ros_package_the_nodes_include_is_in_the_table():
    pkgs = ros_packages_included()
    assert {"roscpp", "tf2", "tf2_ros", "nav_msgs", "diagnostic_updater"} <= set(pkgs)  # scan works
    probes = [e.probe for e in ci.TABLE if e.kind == "file"]
    missing = {
        p: sorted(f) for p, f in pkgs.items() if not any(f"/{p}/" in probe for probe in probes)
    }
    assert not missing, f"included but not in scripts/check_install.py's table: {missing}"


# ---- the table against dpkg: each probe is shipped by the package it names ---------------------


def dpkg_owners(path: str) -> set:
    """The packages owning `path` (or, for a symlink, the file it points to)."""
    owners = set()
    for p in dict.fromkeys([path, os.path.realpath(path)]):
        r = subprocess.run(["dpkg-query", "-S", p], capture_output=True, text=True)
        for line in r.stdout.splitlines():
            pkgs, _, _ = line.partition(": ")
            owners |= {x.strip().split(":")[0] for x in pkgs.split(",")}
    return owners


@pytest.mark.skipif(
    shutil.which("dpkg-query") is None or not DEBIAN_PYTHON.exists(), reason="not a Debian system"
)
def test_each_installed_probe_belongs_to_its_package():
    modules = sorted(table_modules())
    r = subprocess.run(
        [
            str(DEBIAN_PYTHON),
            "-c",
            "import importlib, sys\nfor m in sys.argv[1:]:\n    try:\n"
            "        print(m, importlib.import_module(m).__file__)\n    except Exception:\n"
            "        pass\n",
            *modules,
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    paths = dict(line.split(" ", 1) for line in r.stdout.splitlines())
    checked, wrong = 0, []
    for e in ci.TABLE:
        if e.kind == "module":
            path = paths.get(e.probe)
        elif e.kind == "command":
            path = shutil.which(e.probe, path=ci.COMMAND_PATH)
        elif e.kind == "file":
            hits = sorted(ci.glob.glob(e.probe))
            path = hits[0] if hits else None
        else:
            continue
        if path is None:
            continue  # not installed here (the rviz set); check_install reports it
        checked += 1
        owners = dpkg_owners(path)
        if e.package not in owners:
            wrong.append(
                f"{e.probe} ({path}) is shipped by {sorted(owners) or 'no package'}, "
                f"not {e.package}"
            )
    assert checked >= 30  # most of the base set is installed where this test runs
    assert not wrong, wrong
