"""The project's layout and vocabulary, shared by every tool (one definition each).

``REPO`` is the source checkout these modules live in (``tools/lpv_tracker_tools/`` of it): the
tools read its config/ and tests/ trees, so the package is installed editable (scripts/setup.sh:
``pip install -e tools/``), never copied elsewhere.
"""

from __future__ import annotations

from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
#: lpv_sim --controller: the paper's LPV controller and its two baselines.
CONTROLLERS = ("lpv", "nonlinear", "linear")
#: lpv_sim --estimator: the pitch estimators (docs/design.md section 3.8).
ESTIMATORS = ("kf", "accel", "gyro", "truth")
#: The loaders of lpv_tracker_io: each has a malformed-file corpus tests/fuzz/corpus/<loader>/
#: (and a libFuzzer harness tests/fuzz/fuzz_<loader>_file.cpp, run by scripts/test.sh).
LOADERS = ("gain", "robot", "scenario", "calibration")
