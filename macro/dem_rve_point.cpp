#include "macro/dem_rve_point.h"

#include "macro/mandel.h"

#include "micro/consolidation.h"
#include "micro/dem/vtk.h"
#include "micro/input_error.h"
#include "micro/interrupt.h"
#include "micro/numerical_failure.h"

#include <algorithm>
#include <cmath>
#include <fstream>

namespace mhbs::macro
{
  namespace
  {
    /// Intact bonds over the bonds formed (0 without bonds).
    double intact_fraction(const micro::dem::PeriodicSystem &sys)
    {
      return sys.bonds.i.empty() ? 0.0 : double(sys.bonds.intact) / double(sys.bonds.i.size());
    }
  } // namespace

  DemRvePoint::DemRvePoint(const micro::PeriodicRve &prepared, const Mandel6 &initial_stress,
                           const DemRveSettings &settings, double nu_zz)
    : rve_(prepared)
    , sigma0_(initial_stress)
    , sigma_n_(initial_stress)
    , sigma_(initial_stress)
    , settings_(settings)
    , nu_zz_(nu_zz)
  {
    rve_.commit();
    rve_reference_    = rve_.stress();
    breaks_committed_ = rve_.system().bonds.breaks.size();
    prepared_intact_  = intact_fraction(rve_.system());
    refresh_tangent();
  }

  void DemRvePoint::refresh_tangent()
  {
    // The RVE's 3×3 (xx, yy, √2 xy) tangent relates compression-positive stress to
    // compression-positive strain: the same matrix in the tension-positive convention.
    const micro::Tangent3 c = rve_.tangent();
    // A probe that breaks bonds or loses contacts can measure a softening or
    // indefinite response, and Newton then diverges (measured on the wellbore):
    // after the first probe, keep the previous tangent unless the new one is
    // clearly positive definite (condition number of its symmetric part < 20).
    const Eigen::Vector3d eig = Eigen::SelfAdjointEigenSolver<micro::Tangent3>(0.5 * (c + c.transpose())).eigenvalues();
    if (C_(0, 0) != 0 && !(eig.minCoeff() > 0.05 * eig.maxCoeff()))
      return;
    if (C_(0, 0) == 0)
      C_prepared_ = c;
    set_tangent(c);
  }

  void DemRvePoint::set_tangent(const Eigen::Matrix3d &c) { C_ = plane_strain_tangent(c); }

  Tangent6 DemRvePoint::plane_strain_tangent(const Eigen::Matrix3d &c) const
  {
    Tangent6 C = Tangent6::Zero();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        C(plane_index[i], plane_index[j]) = c(i, j);
    for (int j = 0; j < 3; ++j)
      C(2, plane_index[j]) = nu_zz_ * (c(0, j) + c(1, j));
    // Out-of-plane responses (εzz, γyz, γxz) never occur in plane strain; keep the
    // matrix regular with the in-plane shear stiffness.
    C(2, 2) = C(3, 3) = C(4, 4) = c(2, 2);
    return C;
  }

  Eigen::Matrix3d secant_tangent(const Eigen::Matrix3d &C0, const Eigen::Vector3d &s, const Eigen::Vector3d &y,
                                 double floor)
  {
    const Eigen::Vector3d C0s = C0 * s;
    const double          sCs = s.dot(C0s);
    if (!(sCs > 0))
      return C0;
    Eigen::Vector3d yd = y;
    if (const double ys = y.dot(s); ys < floor * sCs) // Powell: θ so that ŷᵀs = floor · sᵀC0s
      {
        const double theta = (1 - floor) * sCs / (sCs - ys);
        yd                 = theta * y + (1 - theta) * C0s;
      }
    return C0 - C0s * C0s.transpose() / sCs + yd * yd.transpose() / yd.dot(s);
  }

  MaterialResponse DemRvePoint::compute(const Mandel6 &d_strain, TangentRequest tangent)
  {
    MaterialResponse r;
    auto             fail = [&](double ratio) {
      rve_.rollback();
      applied_ = Mandel6::Zero();
      r.stress = sigma_ = sigma_n_;
      r.status          = UpdateStatus::failed;
      r.step_ratio      = ratio;
      return r;
    };
    // An increment far beyond what one load step of a quasi-static analysis
    // needs (a wild Newton iterate) would cost steps in proportion: cut back.
    const double size = to_compression_2d(d_strain).norm();
    if (!(size <= settings_.max_increment))
      return fail(std::isfinite(size) ? std::max(0.1, 0.5 * settings_.max_increment / size) : 0.5);
    if (settings_.path == NewtonPath::rollback)
      {
        rve_.rollback();
        applied_ = Mandel6::Zero();
      }
    micro::Matrix2 s;
    try
      {
        s        = rve_.apply_strain_increment(to_compression_2d(d_strain - applied_));
        applied_ = d_strain;
      }
    catch (const NumericalFailure &)
      {
        return fail(0.5); // e.g. a shear beyond the cell's minimum-image reach: a smaller step may pass
      }
    catch (const Interrupted &)
      {
        return fail(0.5); // a signal: the update pass rethrows it on every rank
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
    // The secant tangent answers consistent requests; an elastic request (Newton's
    // fallback when the secant iterates drift) gets the stiff prepared one.
    if (tangent == TangentRequest::elastic && settings_.tangent == TangentRefresh::secant)
      r.tangent = plane_strain_tangent(C_prepared_);
    else if (tangent != TangentRequest::none)
      r.tangent = C_;
    if (!rve_.last_increment().converged)
      r.status = UpdateStatus::inaccurate;
    return r;
  }

  void DemRvePoint::commit()
  {
    if (settings_.tangent == TangentRefresh::secant)
      {
        // The step's strain and stress change (in plane, Mandel, tension positive).
        Eigen::Vector3d ds, dsigma;
        for (int i = 0; i < 3; ++i)
          ds[i] = applied_[plane_index[i]], dsigma[i] = sigma_[plane_index[i]] - sigma_n_[plane_index[i]];
        if (ds.norm() > 0)
          set_tangent(secant_tangent(C_prepared_, ds, dsigma));
      }
    rve_.commit();
    applied_               = Mandel6::Zero();
    sigma_n_               = sigma_;
    breaks_committed_      = rve_.system().bonds.breaks.size();
    breaks_committed_step_ = breaks_last_;
    if (settings_.tangent == TangentRefresh::committed)
      refresh_tangent();
  }

  void DemRvePoint::rollback()
  {
    rve_.rollback();
    applied_     = Mandel6::Zero();
    sigma_       = sigma_n_;
    breaks_last_ = 0;
  }

  std::unique_ptr<MaterialPoint> DemRvePoint::clone() const { return std::make_unique<DemRvePoint>(*this); }

  std::vector<std::string> DemRvePoint::write_snapshot(const std::string &stem) const
  {
    std::vector<std::string> files;
    for (const auto &[suffix, text] :
         {std::pair<const char *, std::string>{"_particles.vtp", micro::dem::particles_vtp(rve_.system())},
          std::pair<const char *, std::string>{"_bonds.vtp", micro::dem::bonds_vtp(rve_.system())}})
      {
        const std::string path = stem + suffix;
        std::ofstream     f(path);
        f << text;
        f.close();
        if (!f)
          throw InputError("cannot write " + path + " (disk full or not writable?)");
        files.push_back(path);
      }
    return files;
  }

  MaterialDiagnostics DemRvePoint::diagnostics() const
  {
    const auto         &sys = rve_.system();
    MaterialDiagnostics d;
    d.intact_bond_fraction          = intact_fraction(sys);
    d.prepared_intact_bond_fraction = prepared_intact_;
    d.coordination_number           = sys.coordination_number();
    return d;
  }

  namespace
  {
    std::vector<double> values(const double *p, std::size_t n) { return std::vector<double>(p, p + n); }
    template <class M>
    void assign(M &m, const std::vector<double> &v)
    {
      if (v.size() != std::size_t(m.size()))
        throw InputError("dem_rve state: an array of the wrong size");
      std::copy(v.begin(), v.end(), m.data());
    }
  } // namespace

  ModelState DemRvePoint::save_state() const
  {
    micro::PeriodicRve committed(rve_);
    committed.rollback();
    micro::FlatState f;
    committed.save(f);
    f.write("point_sigma0", values(sigma0_.data(), 6));
    f.write("point_sigma_n", values(sigma_n_.data(), 6));
    f.write("point_tangent", values(C_.data(), 36));
    f.write("point_tangent_prepared", values(C_prepared_.data(), 9));
    f.write("point_reference", values(rve_reference_.data(), 4));
    f.set_attribute("point_nu_zz", nu_zz_);
    f.set_integer_attribute("point_breaks_committed", std::int64_t(breaks_committed_));
    f.set_integer_attribute("point_breaks_committed_step", std::int64_t(breaks_committed_step_));
    f.set_integer_attribute("point_contact_updates", std::int64_t(contact_updates_));
    f.set_attribute("point_prepared_intact", prepared_intact_);
    return {model_name(), f.reals(), f.integers()};
  }

  void DemRvePoint::restore_state(const ModelState &state)
  {
    if (state.model != model_name())
      throw InputError("checkpoint", state.model, "is not a state of model " + std::string(model_name()));
    const micro::FlatState f(state.reals, state.integers);
    rve_.load(f);
    assign(sigma0_, f.read("point_sigma0"));
    assign(sigma_n_, f.read("point_sigma_n"));
    assign(C_, f.read("point_tangent"));
    assign(C_prepared_, f.read("point_tangent_prepared"));
    assign(rve_reference_, f.read("point_reference"));
    nu_zz_                 = f.attribute("point_nu_zz");
    breaks_committed_      = std::size_t(f.integer_attribute("point_breaks_committed"));
    breaks_committed_step_ = std::size_t(f.integer_attribute("point_breaks_committed_step"));
    contact_updates_       = std::uint64_t(f.integer_attribute("point_contact_updates"));
    prepared_intact_       = f.attribute("point_prepared_intact");
    sigma_                 = sigma_n_;
    applied_               = Mandel6::Zero();
    breaks_last_           = breaks_committed_step_; // yielding() is the committed step's, as before the save
  }

  bool consolidate_rve_to(micro::PeriodicRve &rve, const micro::Matrix2 &target)
  {
    const micro::RveSpec &spec = rve.spec();
    const double          mean = 0.5 * (target(0, 0) + target(1, 1));
    if ((target - rve.stress()).norm() <= 0.5 * spec.stress_tolerance * mean)
      return true;
    const std::uint64_t n =
        micro::consolidate_cell(rve.system(), target, spec.servo_gain, spec.servo_max_rate, spec.stress_tolerance,
                                spec.ufr_tolerance * 10, spec.max_relax_steps);
    if (n >= spec.max_relax_steps)
      return false;
    rve.apply_strain_increment(micro::Matrix2::Zero()); // relaxes to the equilibrium tolerance
    rve.commit();
    return true;
  }

  std::unique_ptr<DemRvePoint> DemRvePoint::at_stress(const Mandel6 &sigma) const
  {
    const micro::Matrix2 target = to_compression_2d(sigma);
    if (!(target(0, 0) > 0) || !(target(1, 1) > 0))
      throw InputError("dem_rve: an RVE cannot start at the non-compressive in-plane stress (" +
                       to_string_exact(-sigma[0]) + ", " + to_string_exact(-sigma[1]) +
                       ") Pa (compression positive); allowed: compressive normal stresses");
    micro::PeriodicRve rve(rve_);
    rve.rollback();
    const std::uint64_t updates0 = rve.system().contact_updates;
    // The RVE stress that this point maps to σ (σ = σ0 + σ_RVE − σ_RVE,ref):
    // σ = σ0 asks for the committed RVE unchanged.
    const micro::Matrix2 rve_target = rve_reference_ + (target - to_compression_2d(sigma0_));
    if (!consolidate_rve_to(rve, rve_target))
      throw InputError("dem_rve: the RVE's cell servo cannot reach the stress (" + to_string_exact(target(0, 0)) +
                       ", " + to_string_exact(target(1, 1)) + ", " + to_string_exact(target(0, 1)) +
                       ") Pa (xx, yy, xy, compression positive) within rve max_relax_steps: it lies beyond the "
                       "RVE's strength");
    auto p              = std::make_unique<DemRvePoint>(rve, sigma, settings_, nu_zz_);
    p->contact_updates_ = rve.system().contact_updates - updates0;
    return p;
  }

  micro::PeriodicRve prepare_rve_at(micro::RveSpec spec, const Mandel6 &sigma0,
                                    const micro::PreparationProgress &progress)
  {
    const micro::Matrix2 target = to_compression_2d(sigma0); // compression positive, in plane
    spec.sigma                  = 0.5 * (target(0, 0) + target(1, 1));
    require(target(0, 0) > 0 && target(1, 1) > 0, "in_situ/sigma_H, in_situ/sigma_h", spec.sigma,
            "allowed: compressive in-plane effective stresses for a DEM RVE");
    const double kn = spec.base.contact.kn;
    micro::check_resolvable_stress(target(0, 0), kn, "in_situ/sigma_H (effective)", "rve/kn");
    micro::check_resolvable_stress(target(1, 1), kn, "in_situ/sigma_h (effective)", "rve/kn");
    micro::PeriodicRve rve(spec);
    if (spec.formation == micro::Formation::in_situ)
      {
        // The host sand is unbonded while it is consolidated: a stress it cannot
        // carry ends the preparation naming that stress.
        auto refuse = [&](const std::exception &e) {
          throw InputError("in_situ/sigma_H, in_situ/sigma_h",
                           to_string_exact(target(0, 0)) + ", " + to_string_exact(target(1, 1)) + " Pa (effective)",
                           "rve/formation = in_situ consolidates the unbonded host sand to this stress before the "
                           "bonds form, and it did not get there (" +
                               std::string(e.what()) +
                               "); allowed: a stress ratio the host sand carries, or rve/formation = laboratory");
        };
        try
          {
            rve.prepare_in_situ(target, progress); // at the tensor itself: no servo afterwards
          }
        catch (const InputError &e)
          {
            refuse(e);
          }
        catch (const NumericalFailure &e) // the cell collapsed under the deviator
          {
            refuse(e);
          }
        return rve;
      }
    rve.prepare(progress);
    const double deviation = (target - spec.sigma * micro::Matrix2::Identity()).norm();
    if (deviation > spec.stress_tolerance * spec.sigma)
      {
        if (progress)
          progress("consolidate to the in-situ tensor", 0.0);
        // A servo that cannot reach the tensor is an error, never a silently isotropic RVE.
        if (!consolidate_rve_to(rve, target))
          throw InputError("in_situ/sigma_H, in_situ/sigma_h",
                           to_string_exact(target(0, 0)) + ", " + to_string_exact(target(1, 1)) + " Pa (effective)",
                           "the RVE's cell servo cannot reach this in-situ stress within " +
                               std::to_string(spec.max_relax_steps) +
                               " DEM steps: the deviator lies beyond the RVE's strength; allowed: a stress ratio "
                               "the bonded RVE carries");
      }
    return rve;
  }
} // namespace mhbs::macro
