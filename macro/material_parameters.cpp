#include "macro/material_parameters.h"

#include "fit/state_parameters.h"
#include "micro/input_error.h"

#include <algorithm>

namespace mhbs::macro
{
  void declare_material_constants(ParameterSet &prm)
  {
    prm.declare_choice("material/parameters", "surrogate", "surrogate|explicit",
                       "surrogate: E = E50 (Eq 12 at the in-situ minor in-plane sigma3'), c (Eq 14), "
                       "phi (Eq 16) from the state; explicit: the values below");
    prm.declare_real("material/E", 100e6, "Pa", RealRange::positive(), "Young's modulus (explicit)");
    prm.declare_real("material/c", 0.6e6, "Pa", RealRange::non_negative(), "cohesion (explicit)");
    prm.declare_real("material/phi", 20.0, "deg", RealRange::open(0.0, 90.0), "friction angle (explicit)");
    prm.declare_real("material/poisson_ratio", 0.3, "-", RealRange{0.0, 0.5, true, false}, "Poisson's ratio");
    prm.declare_choice("material/strength", "three_dimensional", "three_dimensional|in_plane",
                       "the principal stresses the Mohr-Coulomb criterion sees: all three (sigma_z of plane strain "
                       "included), or the two in-plane ones (a 2D RVE's strength, as mhbs calibrate measures it; "
                       "sigma_z elastic)");
    prm.declare_real("material/dilatancy_angle", 0.0, "deg", RealRange::closed(0.0, 90.0),
                     "dilatancy angle psi <= phi (psi = phi: associated flow)");
    prm.declare_real("material/softening_modulus", 0.0, "Pa", RealRange{-1e300, 0.0, true, true},
                     "dc/d(eps_p) of linear cohesion softening (0: off)");
    prm.declare_real("material/residual_cohesion", 0.0, "Pa", RealRange::non_negative(), "cohesion after softening");
    prm.declare_real("material/softening_length", 0.0, "m", RealRange::non_negative(),
                     "regularisation: softening_modulus holds for cells of this size, scaled by "
                     "length/h elsewhere (0: off)");
  }

  void declare_adaptive_parameters(ParameterSet &prm)
  {
    prm.declare_real("adaptive/switch_margin", macro::MaterialSpec{}.switch_margin, "-", RealRange::closed(0.0, 1.0),
                     "model adaptive: a Gauss point switches from the surrogate to a DEM RVE (section rve) when "
                     "its mobilised strength t/t_f reaches 1 - margin (1: every point at the first step)");
    prm.declare_bool("adaptive/switch_ahead", macro::MaterialSpec{}.switch_ahead,
                     "model adaptive: also switch, before a load step, the points that the last step's strain "
                     "increment (scaled to the coming load increment) would take past the margin; saves "
                     "recomputing the steps whose switches it predicts (false: switch after the step only)");
  }

  void read_adaptive_parameters(const ParameterSet &prm, MaterialSpec &m)
  {
    m.switch_margin = prm.real("adaptive/switch_margin");
    m.switch_ahead  = prm.boolean("adaptive/switch_ahead");
  }

  void declare_material_parameters(ParameterSet &prm, ParameterPart part)
  {
    if (part == ParameterPart::model)
      {
        prm.declare_choice("material/model", "mohr_coulomb", material_model_names(),
                           "constitutive model (the registry in macro/material_factory.cpp)");
        declare_material_constants(prm);
      }
    for (const auto &m : material_models())
      if (m.declare_parameters)
        m.declare_parameters(prm, part);
  }

  namespace
  {
    /// Section material: the surrogate's constants from the laws or given.
    void read_material_constants(const ParameterSet &prm, const InSituStress &in_situ, MaterialSpec &m,
                                 nlohmann::json *info)
    {
      m.constants.nu = prm.real("material/poisson_ratio");
      m.constants.strength =
          prm.string("material/strength") == "in_plane" ? StrengthPlanes::in_plane : StrengthPlanes::three_dimensional;
      m.constants.psi_deg           = prm.real("material/dilatancy_angle");
      m.constants.softening_modulus = prm.real("material/softening_modulus");
      m.softening_length            = prm.real("material/softening_length");
      m.constants.c_residual        = prm.real("material/residual_cohesion");
      if (prm.string("material/parameters") == "explicit")
        {
          m.constants.E       = prm.real("material/E");
          m.constants.c       = prm.real("material/c");
          m.constants.phi_deg = prm.real("material/phi");
          if (info)
            *info = {{"source", "explicit"}};
        }
      else
        {
          // σ3' of Eq 12: the minor in-plane principal effective stress in situ.
          fit::MacroState s = fit::read_state(prm, false);
          s.sigma3          = std::min(in_situ.sigma_H, in_situ.sigma_h) - in_situ.pore_pressure;
          const auto mc     = fit::surrogate_parameters(s, fit::read_law_constants(prm));
          m.constants.E = mc.E50, m.constants.c = mc.c, m.constants.phi_deg = mc.phi;
          if (info)
            *info = {{"source", "surrogate (Eqs 12, 14, 16)"}, {"sigma3", s.sigma3}};
        }
      if (m.constants.psi_deg > m.constants.phi_deg)
        throw InputError("material/dilatancy_angle", to_string_exact(m.constants.psi_deg),
                         "allowed: 0 <= psi <= phi = " + to_string_exact(m.constants.phi_deg) + " deg");
    }
  } // namespace

  void parse_material_parameters(const ParameterSet &prm, const InSituStress &in_situ, MaterialSpec &m,
                                 nlohmann::json *info)
  {
    m.model = prm.string("material/model");
    read_material_constants(prm, in_situ, m, info);
    parse_model_parameters({prm, in_situ, prm.string("material/parameters") == "explicit", info}, m);
  }

  void parse_model_parameters(const MaterialParameterContext &ctx, MaterialSpec &m)
  {
    if (const auto &model = material_model(m.model); model.parse_parameters)
      model.parse_parameters(ctx, m);
  }

  void check_in_situ_state(const MaterialSpec &m, const InSituStress &in_situ, bool explicit_material)
  {
    const MohrCoulombMaterial &mc = m.constants;
    // In-situ effective stress, tension positive; sigma_z from plane strain.
    const double sx = -(in_situ.sigma_H - in_situ.pore_pressure), sy = -(in_situ.sigma_h - in_situ.pore_pressure);
    Mandel6      s0 = Mandel6::Zero();
    s0[0] = sx, s0[1] = sy, s0[2] = m.constants.nu * (sx + sy);
    const double f = mohr_coulomb_yield(mc, s0, 0.0);
    if (!(f > 0))
      return;
    const std::string names = explicit_material ? "material/c, material/phi, material/poisson_ratio"
                                                : "c, phi (surrogate Eqs 14, 16), material/poisson_ratio";
    throw InputError(names,
                     to_string_exact(mc.c) + " Pa, " + to_string_exact(mc.phi_deg) + " deg, " + to_string_exact(mc.nu),
                     "the in-situ state is already outside the Mohr-Coulomb surface before any drawdown "
                     "(effective sigma_x' = " +
                         to_string_exact(-sx) + ", sigma_y' = " + to_string_exact(-sy) +
                         ", sigma_z' = nu (sigma_x' + sigma_y') = " + to_string_exact(-s0[2]) +
                         " Pa, f = " + to_string_exact(f) + " Pa > 0); allowed: a larger phi or c, or nu nearer 0.5");
  }
} // namespace mhbs::macro
