"""Shared setup of tests/python.

lpv_tracker_tools is imported as installed: scripts/setup.sh installs tools/ editable into .venv
(`.venv/bin/pip install -e tools/ --no-deps`). Without that install it is taken from tools/ of
this checkout. scripts/ is importable too (test_check_install imports check_install).
"""

import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

try:
    import lpv_tracker_tools  # noqa: F401
except ImportError:
    sys.path.insert(0, str(REPO / "tools"))
sys.path.insert(0, str(REPO / "scripts"))
