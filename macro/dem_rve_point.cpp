#include "macro/dem_rve_point.h"

#include "macro/mandel.h"

#include "micro/input_error.h"

#include <cmath>

namespace mhbs::macro
{

  DemRvePoint::DemRvePoint(const micro::PeriodicRve &prepared, const Mandel6 &initial_stress, double nu_zz,
                           TangentRefresh refresh)
    : rve_(prepared)
    , sigma0_(initial_stress)
    , sigma_n_(initial_stress)
    , sigma_(initial_stress)
    , nu_zz_(nu_zz)
    , refresh_(refresh)
  {
    rve_.commit();
    rve_reference_    = rve_.stress();
    breaks_committed_ = rve_.system().bonds.breaks.size();
    refresh_tangent();
  }

  void DemRvePoint::refresh_tangent()
  {
    // The RVE's 3×3 (xx, yy, √2 xy) tangent relates compression-positive stress to
    // compression-positive strain: the same matrix in the tension-positive convention.
    const micro::Tangent3 c = rve_.tangent();
    C_.setZero();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        C_(plane_index[i], plane_index[j]) = c(i, j);
    for (int j = 0; j < 3; ++j)
      C_(2, plane_index[j]) = nu_zz_ * (c(0, j) + c(1, j));
    // Out-of-plane responses (εzz, γyz, γxz) never occur in plane strain; keep the
    // matrix regular with the in-plane shear stiffness.
    C_(2, 2) = C_(3, 3) = C_(4, 4) = c(2, 2);
  }

  MaterialResponse DemRvePoint::compute(const Mandel6 &d_strain, TangentRequest tangent)
  {
    MaterialResponse r;
    rve_.rollback();
    micro::Matrix2 s;
    try
      {
        s = rve_.apply_strain_increment(to_compression_2d(d_strain));
      }
    catch (const std::exception &)
      {
        // E.g. a shear beyond the cell's minimum-image reach: a smaller step may pass.
        rve_.rollback();
        r.stress = sigma_ = sigma_n_;
        r.status          = UpdateStatus::failed;
        r.step_ratio      = 0.5;
        return r;
      }
    contact_updates_ += rve_.last_increment().contact_updates;
    breaks_last_            = rve_.system().bonds.breaks.size() - breaks_committed_;
    const micro::Matrix2 ds = s - rve_reference_; // compression positive
    sigma_                  = sigma0_;
    sigma_[0] -= ds(0, 0);
    sigma_[1] -= ds(1, 1);
    sigma_[5] -= sqrt2 * 0.5 * (ds(0, 1) + ds(1, 0));
    sigma_[2] -= nu_zz_ * (ds(0, 0) + ds(1, 1));
    r.stress = sigma_;
    if (tangent != TangentRequest::none)
      r.tangent = C_;
    if (!rve_.last_increment().converged)
      r.status = UpdateStatus::inaccurate;
    return r;
  }

  void DemRvePoint::commit()
  {
    rve_.commit();
    sigma_n_          = sigma_;
    breaks_committed_ = rve_.system().bonds.breaks.size();
    if (refresh_ == TangentRefresh::committed)
      refresh_tangent();
  }

  void DemRvePoint::rollback()
  {
    rve_.rollback();
    sigma_       = sigma_n_;
    breaks_last_ = 0;
  }

  std::unique_ptr<MaterialPoint> DemRvePoint::clone() const { return std::make_unique<DemRvePoint>(*this); }

  namespace
  {
    [[noreturn]] void no_checkpoint()
    {
      throw InputError("output/checkpoint_interval", "> 0",
                       "checkpoints of dem_rve material points are not supported yet; allowed: 0");
    }
  } // namespace

  ModelState DemRvePoint::save_state() const { no_checkpoint(); }

  void DemRvePoint::restore_state(const ModelState &) { no_checkpoint(); }
} // namespace mhbs::macro
