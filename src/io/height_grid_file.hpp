// Height grids from the small files a scenario's terrain.heightfield.file names (CSV or PGM),
// parsed from their bytes with bounded work. Internal to src/io (scenario_file.cpp).
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace lpv_tracker {
namespace io {
namespace detail {

/// rows x cols values, row-major, in the file's order (first row first).
struct HeightGrid {
  std::size_t rows = 0;
  std::size_t cols = 0;
  std::vector<double> values;
};

/// At most this many samples in a grid (the heightfield is collided every physics step; the
/// shipped one has 6 000).
inline constexpr std::size_t kMaxHeightGridSamples = 250000;

/// Comma-separated numbers, one grid row a line, every row as long; blank lines and lines
/// starting with '#' are skipped. Throws std::invalid_argument("line L, column C: why").
HeightGrid parse_height_grid_csv(const std::string& text);

/// A netpbm grey map: "P2" (ASCII) or "P5" (binary, 1 byte a sample when maxval < 256, else 2
/// bytes big-endian), header "P? width height maxval" with '#' comments; values are the grey
/// levels 0..maxval, the image's first row first. Throws std::invalid_argument(why).
HeightGrid parse_height_grid_pgm(const std::string& bytes);

}  // namespace detail
}  // namespace io
}  // namespace lpv_tracker
