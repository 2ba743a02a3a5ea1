#!/usr/bin/env python3
"""tools/reproduce.py: the command lpv-reproduce (lpv_tracker_tools.reproduce), kept at this
path."""

import sys

from lpv_tracker_tools.reproduce import main

if __name__ == "__main__":
    sys.exit(main())
