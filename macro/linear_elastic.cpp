#include "macro/linear_elastic.h"

#include "micro/input_error.h"

#include <cmath>

namespace mhbs::macro
{
  LinearElasticPoint::LinearElasticPoint(double E, double nu, const Mandel6 &initial_stress)
    : sigma_n_(initial_stress)
    , sigma_(initial_stress)
  {
    if (!(E > 0) || !std::isfinite(E))
      throw InputError("E", to_string_exact(E), "must be finite and > 0");
    if (!(nu >= 0 && nu < 0.5))
      throw InputError("nu", to_string_exact(nu), "must be in [0, 0.5)");
    C_ = isotropic_elastic_tangent(E, nu);
  }

  MaterialResponse LinearElasticPoint::update(const Mandel6 &d_strain)
  {
    sigma_ = sigma_n_ + C_ * d_strain;
    return {sigma_, C_};
  }

  std::unique_ptr<MaterialPoint> LinearElasticPoint::clone() const
  {
    return std::make_unique<LinearElasticPoint>(*this);
  }
  void LinearElasticPoint::save_state(std::vector<double> &out) const
  {
    out.insert(out.end(), sigma_n_.data(), sigma_n_.data() + 6);
  }

  const double *LinearElasticPoint::restore_state(const double *in)
  {
    sigma_n_ = Eigen::Map<const Mandel6>(in);
    sigma_   = sigma_n_;
    return in + 6;
  }
} // namespace mhbs::macro
