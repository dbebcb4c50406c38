#include "macro/material_factory.h"

#include "macro/linear_elastic.h"
#include "macro/mohr_coulomb.h"
#include "micro/input_error.h"

namespace mhbs::macro
{
  namespace
  {
    std::unique_ptr<MaterialPoint> make_elastic(const MaterialSpec &spec, const Mandel6 &sigma0, double)
    {
      return std::make_unique<LinearElasticPoint>(spec.constants.E, spec.constants.nu, sigma0);
    }

    std::unique_ptr<MaterialPoint> make_mohr_coulomb(const MaterialSpec &spec, const Mandel6 &sigma0, double h)
    {
      MohrCoulombMaterial m = spec.constants;
      if (spec.softening_length > 0 && h > 0)
        m.softening_modulus *= spec.softening_length / h;
      return std::make_unique<MohrCoulombPoint>(m, sigma0);
    }
  } // namespace

  const std::vector<MaterialModel> &material_models()
  {
    static const std::vector<MaterialModel> models = {
        {"elastic", 0, "isotropic linear elasticity (E, nu)", make_elastic, false},
        {"mohr_coulomb", 1, "Mohr-Coulomb with non-associated flow and optional cohesion softening", make_mohr_coulomb,
         true},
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
    return name == "dem_rve" ? 2 : -1; // the FE² point, not yet a wellbore material
  }

  MaterialFactory::MaterialFactory(MaterialSpec spec)
    : spec_(std::move(spec))
  {
    material_model(spec_.model); // validates the name
  }

  std::unique_ptr<MaterialPoint> MaterialFactory::create(const Mandel6 &sigma0, double h) const
  {
    return create(spec_.model, sigma0, h);
  }

  std::unique_ptr<MaterialPoint> MaterialFactory::create(const std::string &model, const Mandel6 &sigma0,
                                                         double h) const
  {
    const MaterialModel &m       = material_model(model);
    const bool           by_size = m.depends_on_cell_size && spec_.softening_length > 0;
    Key                  key{model, std::vector<double>(sigma0.data(), sigma0.data() + 6)};
    if (by_size)
      key.second.push_back(h);
    auto &proto = prototypes_[key];
    if (!proto)
      proto = m.create(spec_, sigma0, by_size ? h : 0.0);
    return proto->clone();
  }

  std::unique_ptr<MaterialPoint> make_material_point(const MaterialSpec &spec, const Mandel6 &sigma0, double h)
  {
    return material_model(spec.model).create(spec, sigma0, h);
  }
} // namespace mhbs::macro
