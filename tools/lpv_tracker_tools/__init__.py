"""The Python tools of lpv_tracker (tools/pyproject.toml; commands lpv-synth, lpv-reproduce,
lpv-report, lpv-campaign, lpv-bag-metrics, lpv-bag-to-imu-csv; tools/*.py call the same mains).

Gain design:
- ``model``: the linearised error model of eq. (10)/(12) and the D-region of section 3.1.
- ``synthesis``: the polytopic D-stability LMIs (eqs. 15-19, docs/design.md section 3), cvxpy.
- ``verification``: eigenvalue re-verification on a dense (p, omega_r) grid, ZOH check.
- ``gain_file``: strict reading and atomic writing of gain files (docs/design.md section 6).
- ``synth_cli``: the command lpv-synth (tools/lpv_synth.py).

The paper's reproduction (lpv-reproduce, tools/reproduce.py):
- ``project``: the checkout (REPO) and the vocabulary: controllers, estimators, loaders.
- ``runs``: the run-name grammar and design, the one trace.csv reader, loading run directories.
- ``simulation``: one lpv_sim run (spec, command, execution).
- ``paper_stage``: the matrix, the pitch-filter calibration and OUT/runs/manifest.json.
- ``robustness_stage``: fault scenarios, the campaign, the malformed-file corpus test.
- ``reproduce``: the command line and the order of the stages.

The report (lpv-report, tools/plot_report.py):
- ``claims``: the paper's claims and their decision rules; ``calibration``: default vs
  calibrated pitch filter; ``robustness`` / ``robustness_report``: the robustness results and
  their section; ``figures``: the PNGs; ``markdown``: tables and captions; ``report``: report.md.

Campaigns and ROS bags:
- ``campaign`` (lpv-campaign, tools/lpv_campaign.py) and ``campaign_stats`` (its summary).
- ``bag_metrics`` (lpv-bag-metrics) and ``bag_to_imu_csv`` (lpv-bag-to-imu-csv): Debian's
  rosbag, and importable by /usr/bin/python3 without numpy (tools/bag_metrics.py, ROS tests).
- ``atomic_file``: every output written atomically.
"""
