#!/usr/bin/env python3
"""tools/broad_eval.py: the command lpv-broad-eval (lpv_tracker_tools.broad_eval)."""

import sys

from lpv_tracker_tools.broad_eval import main

if __name__ == "__main__":
    sys.exit(main())
