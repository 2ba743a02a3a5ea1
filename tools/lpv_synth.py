#!/usr/bin/env python3
"""tools/lpv_synth.py: the command lpv-synth (lpv_tracker_tools.synth_cli), kept at this path."""

import sys

from lpv_tracker_tools.synth_cli import main

if __name__ == "__main__":
    sys.exit(main())
