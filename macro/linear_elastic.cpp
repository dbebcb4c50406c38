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

  MaterialResponse LinearElasticPoint::compute(const Mandel6 &d_strain, TangentRequest tangent)
  {
    sigma_ = sigma_n_ + C_ * d_strain;
    MaterialResponse r;
    r.stress = sigma_;
    if (tangent != TangentRequest::none)
      r.tangent = C_;
    return r;
  }

  std::unique_ptr<MaterialPoint> LinearElasticPoint::clone() const
  {
    return std::make_unique<LinearElasticPoint>(*this);
  }

  ModelState LinearElasticPoint::save_state() const
  {
    return {model_name(), std::vector<double>(sigma_n_.data(), sigma_n_.data() + 6), {}};
  }

  void LinearElasticPoint::restore_state(const ModelState &state)
  {
    check_state(state, 6);
    sigma_n_ = Eigen::Map<const Mandel6>(state.reals.data());
    sigma_   = sigma_n_;
  }
} // namespace mhbs::macro
