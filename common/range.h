#pragma once
// The valid values of a numeric setting, declared where the setting is (a config's `visit`
// list, common/config.h, or a command-line option, experiments/commands.h), checked where it
// is read and printed where it is documented (the YAML a config writes, `--help`).

#include <cmath>
#include <cstdio>
#include <string>

namespace kart {

/// A closed interval [min, max], or (min, max] when `min_excluded` (a quantity that must be
/// above min, e.g. a positive length). NaN and infinities are never inside. The bounds are
/// tight enough that no value inside runs away in time or memory.
struct Range {
  double min = 0.0;
  double max = 0.0;
  bool min_excluded = false;

  /// (min, max].
  static constexpr Range above(double min, double max) { return {min, max, true}; }

  /// Whether `value` is inside (false for NaN).
  bool contains(double value) const {
    return (min_excluded ? value > min : value >= min) && value <= max;
  }

  /// "[0, 100]" or "(0, 1e+06]": whole numbers as written, others in 6 significant digits.
  std::string text() const {
    std::string out(min_excluded ? "(" : "[");
    out.append(number(min)).append(", ").append(number(max)).append("]");
    return out;
  }

  /// `value` as text(): whole numbers below 1e15 exactly, others in 6 significant digits (no
  /// 309-digit expansions).
  static std::string number(double value) {
    if (std::isfinite(value) && value == std::round(value) && std::abs(value) < 1e15) {
      return std::to_string(static_cast<long long>(value));
    }
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", value);
    return text;
  }

  /// The reason a value outside is refused: "must be in (0, 10], not 12".
  std::string refusal(double value) const {
    std::string out("must be in ");
    out.append(text()).append(", not ").append(number(value));
    return out;
  }
};

}  // namespace kart
