// Isotropic linear elasticity around an initial (in-situ) stress: σ = σ0 + C:ε.
// The reference MaterialPoint (deal.II-free); tension positive, Mandel notation.
#pragma once

#include "macro/material_point.h"

#include <memory>

namespace mhbs::macro
{
  class LinearElasticPoint final : public MaterialPoint
  {
  public:
    /// Throws mhbs::InputError unless E > 0 and 0 ≤ ν < 0.5.
    LinearElasticPoint(double E, double nu, const Mandel6 &initial_stress = Mandel6::Zero());

    void                           commit() override { sigma_n_ = sigma_; }
    void                           rollback() override { sigma_ = sigma_n_; }
    Mandel6                        committed_stress() const override { return sigma_n_; }
    const char                    *model_name() const override { return "elastic"; }
    std::unique_ptr<MaterialPoint> clone() const override;
    /// Committed σ: 6 reals.
    ModelState save_state() const override;
    void       restore_state(const ModelState &state) override;

    const Mandel6  &trial_stress() const { return sigma_; }
    const Tangent6 &stiffness() const { return C_; }
    Tangent6        elastic_tangent() const override { return C_; }

  protected:
    /// σ = σ_n + C:Δε, tangent C (elastic and consistent alike).
    MaterialResponse compute(const Mandel6 &d_strain, TangentRequest tangent) override;

  private:
    Tangent6 C_;
    Mandel6  sigma_n_, sigma_;
  };
} // namespace mhbs::macro
