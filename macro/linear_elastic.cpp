#include "macro/linear_elastic.h"

#include "micro/input_error.h"

namespace mhbs::macro
{
  LinearElasticPoint::LinearElasticPoint(double E, double nu, const Mandel6 &initial_stress)
    : sigma_n_(initial_stress)
    , sigma_(initial_stress)
  {
    if (!(E > 0))
      throw InputError("E", to_string_exact(E), "must be > 0");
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
} // namespace mhbs::macro
