#pragma once
// A CLI11 check for floating-point options: a finite number in [lo, hi]. CLI::Range lets NaN
// through (every comparison with NaN is false) and CLI::NonNegativeNumber prints DBL_MAX as
// its bound; this names the option's range compactly and refuses NaN and ±∞.

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <string>

namespace fg::cli {

inline CLI::Validator FiniteRange(double lo, double hi) {
  auto fmt = [](double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%g", v);
    return std::string(buffer);
  };
  const std::string range = "[" + fmt(lo) + ", " + fmt(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& input) -> std::string {
        double v = 0.0;
        if (!CLI::detail::lexical_cast(input, v) || !std::isfinite(v)) {
          return "'" + input + "' is not a finite number";
        }
        if (v < lo || v > hi) return input + " is outside " + range;
        return std::string();
      },
      "FLOAT in " + range);
}

/// A finite number in (0, hi]: for options whose 0 on the wire means "the service's default"
/// (a 0 given would silently be that default, not 0).
inline CLI::Validator PositiveUpTo(double hi, const std::string& zero_means) {
  auto fmt = [](double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%g", v);
    return std::string(buffer);
  };
  const std::string range = "(0, " + fmt(hi) + "]";
  return CLI::Validator(
      [hi, range, zero_means](std::string& input) -> std::string {
        double v = 0.0;
        if (!CLI::detail::lexical_cast(input, v) || !std::isfinite(v)) {
          return "'" + input + "' is not a finite number";
        }
        if (v == 0.0) return "0 is not allowed (a request's 0 means " + zero_means + "); give a small value instead, e.g. 1e-12";
        if (v < 0.0 || v > hi) return input + " is outside " + range;
        return std::string();
      },
      "FLOAT in " + range);
}

}  // namespace fg::cli
