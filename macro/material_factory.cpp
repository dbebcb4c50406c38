#include "macro/material_factory.h"

#include "macro/adaptive_point.h"
#include "macro/dem_rve_point.h"
#include "macro/linear_elastic.h"
#include "macro/material_parameters.h"
#include "macro/mohr_coulomb.h"
#include "macro/rve_parameters.h"
#include "micro/input_error.h"

namespace mhbs::macro
{
  namespace
  {
    std::unique_ptr<MaterialPoint> make_elastic(const MaterialSpec &spec, const Mandel6 &sigma0, double, std::uint64_t)
    {
      return std::make_unique<LinearElasticPoint>(spec.constants.E, spec.constants.nu, sigma0);
    }

    std::unique_ptr<MohrCoulombPoint> mohr_coulomb_point(const MaterialSpec &spec, const Mandel6 &sigma0, double h)
    {
      MohrCoulombMaterial m = spec.constants;
      if (spec.softening_length > 0 && h > 0)
        m.softening_modulus *= spec.softening_length / h;
      return std::make_unique<MohrCoulombPoint>(m, sigma0);
    }

    std::unique_ptr<MaterialPoint> make_mohr_coulomb(const MaterialSpec &spec, const Mandel6 &sigma0, double h,
                                                     std::uint64_t)
    {
      return mohr_coulomb_point(spec, sigma0, h);
    }

    std::unique_ptr<DemRvePoint> dem_rve_point(const MaterialSpec &spec, const Mandel6 &sigma0,
                                               std::uint64_t realisation)
    {
      micro::RveSpec rve = spec.rve;
      if (spec.independent_realisations)
        rve.base.sample.seed = rve.base.sample.seed * 0x9E3779B97F4A7C15ull + realisation;
      return std::make_unique<DemRvePoint>(prepare_rve_at(rve, sigma0, spec.rve_progress), sigma0, spec.dem_rve,
                                           spec.constants.nu);
    }

    std::unique_ptr<MaterialPoint> make_dem_rve(const MaterialSpec &spec, const Mandel6 &sigma0, double,
                                                std::uint64_t realisation)
    {
      return dem_rve_point(spec, sigma0, realisation);
    }

    // The RVE is prepared only when the first point of this prototype switches.
    std::unique_ptr<MaterialPoint> make_adaptive(const MaterialSpec &spec, const Mandel6 &sigma0, double h,
                                                 std::uint64_t realisation)
    {
      auto dem = std::make_shared<DemPrototypeSource>(
          [spec, sigma0, realisation] { return dem_rve_point(spec, sigma0, realisation); });
      auto surrogate = mohr_coulomb_point(spec, sigma0, h);
      return std::make_unique<AdaptivePoint>(std::move(surrogate), std::move(dem),
                                             std::make_shared<MobilisedStrengthCriterion>(spec.switch_margin),
                                             spec.switch_ahead);
    }
    // ----- the models' parameters: section material is read before these

    void constants_info(const MaterialSpec &m, nlohmann::json *info)
    {
      if (!info)
        return;
      (*info)["E"]   = m.constants.E;
      (*info)["c"]   = m.constants.c;
      (*info)["phi"] = m.constants.phi_deg;
      (*info)["psi"] = m.constants.psi_deg;
      (*info)["nu"]  = m.constants.nu;
    }

    void parse_elastic(const MaterialParameterContext &ctx, MaterialSpec &m) { constants_info(m, ctx.info); }

    void parse_mohr_coulomb(const MaterialParameterContext &ctx, MaterialSpec &m)
    {
      check_in_situ_state(m, ctx.in_situ, ctx.explicit_constants);
      constants_info(m, ctx.info);
    }

    void declare_dem_rve(ParameterSet &prm, ParameterPart part)
    {
      if (part == ParameterPart::formation)
        declare_rve_parameters(prm);
    }

    void parse_dem_rve(const MaterialParameterContext &ctx, MaterialSpec &m)
    {
      read_rve_parameters(ctx.prm, m);
      if (ctx.info)
        *ctx.info = {{"source", "dem_rve (section rve)"},
                     {"rve_particles", m.rve.base.sample.particles},
                     {"S_MH", m.rve.base.S_MH},
                     {"realisations", m.independent_realisations ? "independent" : "shared"},
                     {"newton_path", newton_path_name(m.dem_rve.path)},
                     {"nu_zz", m.constants.nu}};
    }

    void declare_adaptive(ParameterSet &prm, ParameterPart part)
    {
      if (part == ParameterPart::model)
        declare_adaptive_parameters(prm);
    }

    // The surrogate's sections and its own; the DEM RVE's section rve.
    void parse_adaptive(const MaterialParameterContext &ctx, MaterialSpec &m)
    {
      check_in_situ_state(m, ctx.in_situ, ctx.explicit_constants);
      read_adaptive_parameters(ctx.prm, m);
      read_rve_parameters(ctx.prm, m);
      constants_info(m, ctx.info);
      if (ctx.info)
        {
          (*ctx.info)["switch_margin"] = m.switch_margin;
          (*ctx.info)["switch_ahead"]  = m.switch_ahead;
        }
    }
  } // namespace

  const std::vector<MaterialModel> &material_models()
  {
    static const std::vector<MaterialModel> models = {
        {"elastic", 0, "isotropic linear elasticity (E, nu)", make_elastic, false, false, nullptr, parse_elastic},
        {"mohr_coulomb", 1, "Mohr-Coulomb with non-associated flow and optional cohesion softening", make_mohr_coulomb,
         true, false, nullptr, parse_mohr_coulomb},
        {"dem_rve", 2, "a periodic bonded DEM RVE at every Gauss point (FE2; section rve)", make_dem_rve, false, true,
         declare_dem_rve, parse_dem_rve},
        {"adaptive", 3,
         "Mohr-Coulomb surrogate, switched to a DEM RVE where its mobilised strength exceeds 1 - "
         "adaptive/switch_margin",
         make_adaptive, true, true, declare_adaptive, parse_adaptive},
    };
    return models;
  }

  const MaterialModel &material_model(const std::string &name)
  {
    for (const auto &m : material_models())
      if (m.name == name)
        return m;
    throw InputError("material/model", name, "allowed: " + material_model_names());
  }

  std::string material_model_names()
  {
    std::string s;
    for (const auto &m : material_models())
      s += (s.empty() ? "" : "|") + m.name;
    return s;
  }

  int model_id(const std::string &name)
  {
    for (const auto &m : material_models())
      if (m.name == name)
        return m.id;
    return -1;
  }

  MaterialFactory::MaterialFactory(MaterialSpec spec)
    : spec_(std::move(spec))
  {
    material_model(spec_.model); // validates the name
  }

  std::unique_ptr<MaterialPoint> MaterialFactory::create(const Mandel6 &sigma0, double h,
                                                         std::uint64_t realisation) const
  {
    return create(spec_.model, sigma0, h, realisation);
  }

  std::unique_ptr<MaterialPoint> MaterialFactory::create(const std::string &model, const Mandel6 &sigma0, double h,
                                                         std::uint64_t realisation) const
  {
    const MaterialModel &m       = material_model(model);
    const bool           by_size = m.depends_on_cell_size && spec_.softening_length > 0;
    const bool           by_seed = m.has_realisations && spec_.independent_realisations;
    if (by_seed) // one realisation per point: nothing to share
      return m.create(spec_, sigma0, by_size ? h : 0.0, realisation);
    Key key{model, std::vector<double>(sigma0.data(), sigma0.data() + 6)};
    if (by_size)
      key.second.push_back(h);
    std::shared_ptr<const MaterialPoint> proto;
    {
      // Callable from threads: the first caller of a key prepares it, the others wait for it.
      std::lock_guard<std::mutex> lock(mutex_);
      // A preparation that failed fails again at once for every point of its key.
      if (const auto f = failures_.find(key); f != failures_.end())
        std::rethrow_exception(f->second); // with its type: a bug stays an internal error
      auto &slot = prototypes_[key];
      if (!slot)
        try
          {
            slot = m.create(spec_, sigma0, by_size ? h : 0.0, 0);
          }
        catch (...)
          {
            prototypes_.erase(key);
            failures_[key] = std::current_exception();
            throw;
          }
      proto = slot;
    }
    return proto->clone();
  }

  std::unique_ptr<MaterialPoint> make_material_point(const MaterialSpec &spec, const Mandel6 &sigma0, double h,
                                                     std::uint64_t realisation)
  {
    return material_model(spec.model).create(spec, sigma0, h, realisation);
  }
} // namespace mhbs::macro
