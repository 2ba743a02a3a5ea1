# Excerpt of rosdep/python.yaml of the rosdistro repository (github.com/ros/rosdistro), commit
# 662921b91a9cc80a2a6af180a73e7bc28eea040b: only the keys package.xml uses, only their `debian`
# line (the other platforms' lines left out), entries otherwise as they are there.
# Licence: BSD 3-Clause, Copyright (c) Open Source Robotics Foundation (LICENSE.rosdistro here).
# tests/python/test_rosdep_keys.py points rosdep at this file (a local sources list).
python3-yaml:
  debian: [python3-yaml]
