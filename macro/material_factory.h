// Which constitutive model a Gauss point gets, and its constants. The model
// registry is the one source of model names; the FE code asks a MaterialFactory
// for points and never looks inside them.
#pragma once

#include "macro/material_point.h"
#include "macro/mohr_coulomb.h"

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace mhbs::macro
{
  struct MaterialSpec
  {
    std::string model = "mohr_coulomb"; ///< a registry name (material_models())
    /// E and ν (every model), c, φ, ψ, softening and the apex stiffness fraction
    /// (Mohr–Coulomb): the model's own constants, validated by it.
    MohrCoulombMaterial constants = default_constants();
    /// Mesh regularisation of softening: constants.softening_modulus holds for
    /// cells of this size and is scaled by l/h in a cell of size h, so that the
    /// energy dissipated in a localisation band of one cell width does not depend
    /// on the mesh (0: no scaling).
    double softening_length = 0.0; ///< [m]

    static MohrCoulombMaterial default_constants()
    {
      MohrCoulombMaterial m;
      m.E = 100e6, m.nu = 0.3, m.c = 0.6e6, m.phi_deg = 20.0, m.psi_deg = 0.0;
      // A fraction of the elastic stiffness kept in the apex tangent (exactly 0
      // there): keeps the global matrix regular when points reach the apex.
      m.apex_stiffness_fraction = 1e-6;
      return m;
    }
  };

  /// One constitutive model of the registry.
  struct MaterialModel
  {
    std::string name;        ///< as in material/model and in VTU output
    int         id;          ///< the material_model field of the VTU files
    std::string description; ///< one line for --help
    /// A point at the in-situ stress σ0 (tension positive) in a cell of size h.
    std::function<std::unique_ptr<MaterialPoint>(const MaterialSpec &, const Mandel6 &sigma0, double h)> create;
    /// Whether a point depends on the cell size (so that prototypes are per size).
    bool depends_on_cell_size = false;
  };

  /// Every model that the FE code can be given, in id order.
  const std::vector<MaterialModel> &material_models();
  /// The model of this name; InputError naming the allowed names otherwise.
  const MaterialModel &material_model(const std::string &name);
  /// "elastic|mohr_coulomb|...": the choice list of material/model.
  std::string material_model_names();
  /// Registry id of a model name (VTU output); −1 if the name is not registered.
  int model_id(const std::string &name);

  /// Makes the Gauss points of one problem. Each distinct (in-situ stress, cell
  /// size where it matters) gets one prepared prototype, shared read-only; a
  /// point is a clone of it, so an expensive preparation (a DEM RVE) runs once.
  class MaterialFactory
  {
  public:
    explicit MaterialFactory(MaterialSpec spec);
    std::unique_ptr<MaterialPoint> create(const Mandel6 &initial_stress, double cell_size = 0.0) const;
    /// A model of another name (a checkpoint that recorded a model switch).
    std::unique_ptr<MaterialPoint> create(const std::string &model, const Mandel6 &initial_stress,
                                          double cell_size = 0.0) const;
    const MaterialSpec            &spec() const { return spec_; }
    std::size_t                    prototypes() const { return prototypes_.size(); }

  private:
    MaterialSpec spec_;
    using Key = std::pair<std::string, std::vector<double>>;
    mutable std::map<Key, std::shared_ptr<const MaterialPoint>> prototypes_;
  };

  /// A single point without a factory (tests, the RVE tools).
  std::unique_ptr<MaterialPoint> make_material_point(const MaterialSpec &spec, const Mandel6 &initial_stress,
                                                     double cell_size = 0.0);
} // namespace mhbs::macro
