#!/usr/bin/python3
"""tools/bag_metrics.py: the command lpv-bag-metrics (lpv_tracker_tools.bag_metrics), kept at
this path with the same functions for the commands and tests that run or import it from tools/."""

import sys

from lpv_tracker_tools.bag_metrics import (  # noqa: F401  (the module's interface)
    SUMMARY_TOPIC,
    Row,
    compare,
    compute_metrics,
    control_period,
    expected_counts,
    main,
    missing_rows,
    read_rows,
    record,
    recording_problems,
    reproduce_check,
)

if __name__ == "__main__":
    sys.exit(main())
