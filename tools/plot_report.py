#!/usr/bin/env python3
"""tools/plot_report.py: the command lpv-report (lpv_tracker_tools.report), kept at this path."""

import sys

from lpv_tracker_tools.report import main

if __name__ == "__main__":
    sys.exit(main())
