// A periodic bonded DEM RVE behind the MaterialPoint interface: the FE² material
// point (SPEC §6–7). Each Gauss point owns a copy of a prepared RVE; the RVE
// gives the change of stress, σ = σ0 + (σ_RVE − σ_RVE,ref), so the in-situ stress
// σ0 of the FE model is reproduced exactly at zero strain. No deal.II.
#pragma once

#include "macro/material_point.h"
#include "micro/rve.h"

#include <cstdint>

namespace mhbs::macro
{
  class DemRvePoint final : public MaterialPoint
  {
  public:
    /// When the probed tangent is refreshed: only at construction (cheap: clones
    /// copy it), or at every commit (three more RVE increments per load step).
    enum class TangentRefresh
    {
      initial,
      committed
    };

    /// `prepared`: a PeriodicRve after prepare() (consolidated to the in-situ mean
    /// effective stress). `nu_zz`: the plane-strain out-of-plane stress change is
    /// ν (Δσxx + Δσyy), which a 2D RVE does not give.
    DemRvePoint(const micro::PeriodicRve &prepared, const Mandel6 &initial_stress, double nu_zz = 0.3,
                TangentRefresh refresh = TangentRefresh::committed);

    /// Commits the RVE and, with TangentRefresh::committed, probes its tangent again.
    void                           commit() override;
    void                           rollback() override;
    Mandel6                        committed_stress() const override { return sigma_n_; }
    bool                           yielding() const override { return breaks_last_ > 0; }
    const char                    *model_name() const override { return "dem_rve"; }
    std::unique_ptr<MaterialPoint> clone() const override;
    /// RVE states are not checkpointed yet (throws InputError).
    ModelState save_state() const override;
    void       restore_state(const ModelState &state) override;

    const micro::PeriodicRve &rve() const { return rve_; }
    /// The probed tangent in use (Mandel, tension positive).
    const Tangent6 &probed_tangent() const { return C_; }

  protected:
    /// Rolls the RVE back to the committed state and applies Δε as a homogeneous
    /// cell deformation (quasi-static, relaxed). The tangent (elastic and
    /// consistent requests alike) is the probed RVE tangent of the committed state:
    /// secant-like, so Newton converges linearly on DEM points. An RVE that did not
    /// relax to its tolerance reports `inaccurate`; one that threw, `failed`.
    MaterialResponse compute(const Mandel6 &d_strain, TangentRequest tangent) override;
    std::uint64_t    contact_updates() const override { return contact_updates_; }

  private:
    void refresh_tangent();

    micro::PeriodicRve rve_;
    micro::Matrix2     rve_reference_; ///< RVE stress at construction (compression +)
    Mandel6            sigma0_, sigma_n_, sigma_;
    Tangent6           C_;
    double             nu_zz_;
    TangentRefresh     refresh_;
    std::size_t        breaks_committed_ = 0, breaks_last_ = 0;
    std::uint64_t      contact_updates_ = 0;
  };
} // namespace mhbs::macro
