// Which constitutive model a Gauss point gets, and its constants. The model
// registry is the one source of model names and of the models' parameters
// (macro/material_parameters.h); the FE code asks a MaterialFactory for points
// and never looks inside them.
#pragma once

#include "macro/dem_rve_point.h"
#include "macro/material_point.h"
#include "macro/mohr_coulomb.h"
#include "micro/rve.h"

#include <cstdint>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace mhbs
{
  class ParameterSet;
}

namespace mhbs::macro
{
  enum class ParameterPart;
  struct MaterialParameterContext;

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

    /// dem_rve: the RVE (sample, contact law, bonding, accuracy knobs) and the
    /// formation state it is switched to after bonding. Its isotropic σ is
    /// replaced by the Gauss point's in-situ stress.
    micro::RveSpec rve;
    /// dem_rve: one prepared RVE shared by every point of one in-situ stress
    /// (false), or an independent realisation per point, seeded from the
    /// point's global position in the mesh (true; never from the rank).
    bool independent_realisations = false;
    /// dem_rve, adaptive: the DEM point's knobs (tangent refresh, Newton path,
    /// largest update |Δε|); see DemRveSettings. Its ν is constants.nu.
    DemRveSettings dem_rve;
    /// adaptive: a point switches from the surrogate (`constants`) to a DEM RVE
    /// (`rve`) when its mobilised strength t/t_f reaches 1 − switch_margin (see
    /// macro/adaptive_point.h); 1: every point switches at the first load step.
    /// 0.9: the margin of the measured table (README) that keeps the closure
    /// error near 2 %; smaller margins trade error for speed.
    double switch_margin = 0.9;
    /// adaptive: also switch before a load step the points that the last step's
    /// strain increment, extrapolated, takes past the margin
    /// (MaterialPoint::refine_ahead()), so that fewer steps are recomputed.
    bool switch_ahead = true;
    /// dem_rve, adaptive: told the stage and fraction done while an RVE is
    /// prepared (progress lines of a large RVE); empty: silent.
    micro::PreparationProgress rve_progress;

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
    /// A point at the in-situ stress σ0 (tension positive) in a cell of size h;
    /// `realisation` seeds models with random microstructure (see MaterialFactory).
    std::function<std::unique_ptr<MaterialPoint>(const MaterialSpec &, const Mandel6 &sigma0, double h,
                                                 std::uint64_t realisation)>
        create;
    /// Whether a point depends on the cell size (so that prototypes are per size).
    bool depends_on_cell_size = false;
    /// Whether points may be independent realisations (MaterialSpec::independent_realisations).
    bool has_realisations = false;
    /// Declares the parameter sections of the model's own, of one part (as
    /// ASPECT's declare_parameters; section material is the registry's); may be empty.
    std::function<void(ParameterSet &, ParameterPart)> declare_parameters;
    /// Reads them into a spec whose section material is read, checks the spec
    /// against the in-situ state where the model needs it and fills the
    /// summary's material object (as ASPECT's parse_parameters); may be empty.
    std::function<void(const MaterialParameterContext &, MaterialSpec &)> parse_parameters;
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
  /// size where it matters, realisation where asked for) gets one prepared
  /// prototype, shared read-only; a point is a clone of it, so an expensive
  /// preparation (a DEM RVE) runs once per distinct key.
  class MaterialFactory
  {
  public:
    explicit MaterialFactory(MaterialSpec spec);
    /// `realisation`: an id of the point that does not depend on the partition
    /// (e.g. a hash of the global cell id and the quadrature index); used only
    /// by models with random microstructure when independent realisations are on.
    std::unique_ptr<MaterialPoint> create(const Mandel6 &initial_stress, double cell_size = 0.0,
                                          std::uint64_t realisation = 0) const;
    /// A model of another name (a checkpoint that recorded a model switch).
    std::unique_ptr<MaterialPoint> create(const std::string &model, const Mandel6 &initial_stress,
                                          double cell_size = 0.0, std::uint64_t realisation = 0) const;
    const MaterialSpec            &spec() const { return spec_; }
    std::size_t                    prototypes() const { return prototypes_.size(); }

  private:
    MaterialSpec spec_;
    using Key = std::pair<std::string, std::vector<double>>;
    mutable std::map<Key, std::shared_ptr<const MaterialPoint>> prototypes_;
    mutable std::map<Key, std::exception_ptr>                   failures_; ///< a prototype that could not be made
    mutable std::mutex                                          mutex_;
  };

  /// A single point without a factory (tests, the RVE tools).
  std::unique_ptr<MaterialPoint> make_material_point(const MaterialSpec &spec, const Mandel6 &initial_stress,
                                                     double cell_size = 0.0, std::uint64_t realisation = 0);
} // namespace mhbs::macro
