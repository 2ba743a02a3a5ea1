#!/usr/bin/env python3
"""tools/lpv_campaign.py: the command lpv-campaign (lpv_tracker_tools.campaign), kept at this
path."""

import sys

from lpv_tracker_tools.campaign import main

if __name__ == "__main__":
    sys.exit(main())
