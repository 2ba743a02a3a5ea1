# Excerpt of rosdep/base.yaml of the rosdistro repository (github.com/ros/rosdistro), commit
# 8f8e55cd3a6f055e591c8911156d447c3fcc5595: only the keys package.xml uses, only their `debian`
# line (the other platforms' lines left out), entries otherwise as they are there.
# Licence: BSD 3-Clause, Copyright (c) Open Source Robotics Foundation (LICENSE.rosdistro here).
# tests/python/test_rosdep_keys.py points rosdep at this file (a local sources list).
cli11:
  debian: [libcli11-dev]
cmake:
  debian: [cmake]
eigen:
  debian: [libeigen3-dev]
gtest:
  debian: [libgtest-dev]
libboost-dev:
  debian: [libboost-dev]
libceres-dev:
  debian: [libceres-dev]
nlohmann-json-dev:
  debian:
    '*': [nlohmann-json3-dev]
    stretch: [nlohmann-json-dev]
opende:
  debian: [libode-dev]
pkg-config:
  debian: [pkg-config]
yaml-cpp:
  debian: [libyaml-cpp-dev]
