#include "micro/strength_envelope.h"

#include "micro/input_error.h"

#include <algorithm>
#include <cmath>

namespace mhbs::micro
{
  StrengthLine fit_strength_line(const std::vector<double> &s, const std::vector<double> &t)
  {
    const double n  = double(s.size());
    double       sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
      sx += s[i], sy += t[i], sxx += s[i] * s[i], sxy += s[i] * t[i];
    const double det = n * sxx - sx * sx;
    if (s.size() != t.size() || s.size() < 2 || !(det > 0))
      throw InputError("a strength line needs the peaks of at least two tests at different confining stresses");
    // slope = sin φ, intercept = c cos φ.
    const double slope = (n * sxy - sx * sy) / det, intercept = (sy - slope * sx) / n;
    const double phi = std::asin(std::clamp(slope, -1.0, 1.0));
    return {phi * 180 / M_PI, intercept / std::cos(phi)};
  }

  double fit_secant_angle(const std::vector<double> &s, const std::vector<double> &t)
  {
    double sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < s.size() && i < t.size(); ++i)
      sxx += s[i] * s[i], sxy += s[i] * t[i];
    if (s.size() != t.size() || s.empty() || !(sxx > 0))
      throw InputError("a secant friction angle needs the peak of at least one test at s > 0");
    return std::asin(std::clamp(sxy / sxx, -1.0, 1.0)) * 180 / M_PI;
  }
} // namespace mhbs::micro
