#!/usr/bin/python3
"""tools/bag_to_imu_csv.py: the command lpv-bag-to-imu-csv (lpv_tracker_tools.bag_to_imu_csv),
kept at this path."""

import sys

from lpv_tracker_tools.bag_to_imu_csv import main

if __name__ == "__main__":
    sys.exit(main())
