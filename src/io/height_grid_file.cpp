// CSV and PGM height grids (see height_grid_file.hpp).
#include "height_grid_file.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace lpv_tracker {
namespace io {
namespace detail {
namespace {

std::string trim(const std::string& s) {
  std::size_t a = 0;
  std::size_t b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

void check_size(std::size_t rows, std::size_t cols) {
  if (rows < 2 || cols < 2)
    throw std::invalid_argument("needs at least 2 rows and 2 columns, got " +
                                std::to_string(rows) + " x " + std::to_string(cols));
  if (rows > kMaxHeightGridSamples / cols)
    throw std::invalid_argument(std::to_string(rows) + " x " + std::to_string(cols) +
                                " samples, more than the " +
                                std::to_string(kMaxHeightGridSamples) + " allowed");
}

/// The next whitespace-separated header token of a PGM, skipping '#' comments to the line end.
std::string pgm_token(const std::string& b, std::size_t& at) {
  while (at < b.size()) {
    if (b[at] == '#') {
      while (at < b.size() && b[at] != '\n') ++at;
    } else if (std::isspace(static_cast<unsigned char>(b[at]))) {
      ++at;
    } else {
      break;
    }
  }
  const std::size_t start = at;
  while (at < b.size() && !std::isspace(static_cast<unsigned char>(b[at])) && b[at] != '#') ++at;
  return b.substr(start, at - start);
}

std::size_t pgm_number(const std::string& b, std::size_t& at, const char* what,
                       std::size_t max) {
  const std::string t = pgm_token(b, at);
  if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos)
    throw std::invalid_argument(std::string("header: ") + what + " must be a whole number, got '" +
                                t.substr(0, 20) + "'");
  const std::size_t v = std::stoul(t);
  if (v > max)
    throw std::invalid_argument(std::string("header: ") + what + " " + t + " is more than " +
                                std::to_string(max));
  return v;
}

}  // namespace

HeightGrid parse_height_grid_csv(const std::string& text) {
  HeightGrid g;
  std::size_t line_no = 0;
  std::size_t at = 0;
  while (at < text.size()) {
    std::size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    const std::string line = trim(text.substr(at, end - at));
    at = end + 1;
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::size_t count = 0;
    std::size_t from = 0;
    while (true) {
      const std::size_t comma = line.find(',', from);
      const std::string field =
          trim(line.substr(from, comma == std::string::npos ? std::string::npos : comma - from));
      ++count;
      const std::string where = "line " + std::to_string(line_no) + ", column " +
                                std::to_string(count) + ": ";
      char* stop = nullptr;
      errno = 0;
      const double v = std::strtod(field.c_str(), &stop);
      if (field.empty() || stop != field.c_str() + field.size())
        throw std::invalid_argument(where + "not a number: '" + field.substr(0, 20) + "'");
      if (!std::isfinite(v) || errno == ERANGE)
        throw std::invalid_argument(where + "must be a finite number, got '" + field + "'");
      if (g.values.size() >= kMaxHeightGridSamples)
        throw std::invalid_argument(where + "more than the " +
                                    std::to_string(kMaxHeightGridSamples) + " samples allowed");
      g.values.push_back(v);
      if (comma == std::string::npos) break;
      from = comma + 1;
    }
    if (g.rows == 0) g.cols = count;
    if (count != g.cols)
      throw std::invalid_argument("line " + std::to_string(line_no) + ": " +
                                  std::to_string(count) + " values, the first row has " +
                                  std::to_string(g.cols));
    ++g.rows;
  }
  check_size(g.rows, g.cols);
  return g;
}

HeightGrid parse_height_grid_pgm(const std::string& b) {
  std::size_t at = 0;
  const std::string magic = pgm_token(b, at);
  if (magic != "P2" && magic != "P5")
    throw std::invalid_argument("not a PGM grey map: starts with '" + magic.substr(0, 8) +
                                "', not P2 or P5");
  HeightGrid g;
  g.cols = pgm_number(b, at, "width", kMaxHeightGridSamples);
  g.rows = pgm_number(b, at, "height", kMaxHeightGridSamples);
  const std::size_t maxval = pgm_number(b, at, "maxval", 65535);
  if (maxval == 0) throw std::invalid_argument("header: maxval must be in [1, 65535], got 0");
  check_size(g.rows, g.cols);
  const std::size_t n = g.rows * g.cols;
  g.values.reserve(n);
  if (magic == "P2") {
    for (std::size_t i = 0; i < n; ++i) {
      const std::string t = pgm_token(b, at);
      if (t.empty())
        throw std::invalid_argument("holds " + std::to_string(i) +
                                    " samples, not width * height = " + std::to_string(n));
      if (t.size() > 5 || t.find_first_not_of("0123456789") != std::string::npos ||
          std::stoul(t) > maxval)
        throw std::invalid_argument("sample " + std::to_string(i) + ": '" + t.substr(0, 20) +
                                    "' is not a grey level in [0, maxval]");
      g.values.push_back(static_cast<double>(std::stoul(t)));
    }
    if (!pgm_token(b, at).empty())
      throw std::invalid_argument("more samples than width * height = " + std::to_string(n));
  } else {
    ++at;  // the single whitespace after maxval
    const std::size_t bytes = maxval < 256 ? 1 : 2;
    const std::size_t have = at > b.size() ? 0 : b.size() - at;
    if (have != n * bytes)
      throw std::invalid_argument("binary data is " + std::to_string(have) +
                                  " bytes, not width * height * " + std::to_string(bytes) + " = " +
                                  std::to_string(n * bytes));
    for (std::size_t i = 0; i < n; ++i) {
      const auto* p = reinterpret_cast<const unsigned char*>(b.data() + at + i * bytes);
      const std::size_t v = bytes == 1 ? p[0] : (std::size_t(p[0]) << 8 | p[1]);
      if (v > maxval)
        throw std::invalid_argument("sample " + std::to_string(i) + ": " + std::to_string(v) +
                                    " is more than maxval " + std::to_string(maxval));
      g.values.push_back(static_cast<double>(v));
    }
  }
  return g;
}

}  // namespace detail
}  // namespace io
}  // namespace lpv_tracker
