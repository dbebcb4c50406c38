// The parameters of the material models, declared and read by the registry
// (macro/material_factory.cpp) as ASPECT's plugins do: section material holds
// material/model and the constants every model starts from (E and ν; c, φ, ψ and
// softening of the Mohr–Coulomb surrogate, given or from the laws of section
// laws), and each registered model declares and reads the sections of its own
// (dem_rve: rve; adaptive: adaptive). A command declares them all and reads the
// chosen model's, without naming a model.
#pragma once

#include "macro/material_factory.h"
#include "micro/parameter_set.h"

#include <nlohmann/json.hpp>

namespace mhbs::macro
{
  /// The in-situ total stresses and the pore pressure of the formation [Pa]:
  /// σ3' of the surrogate laws (Eq 12) and the in-situ check of a Mohr–Coulomb surrogate.
  struct InSituStress
  {
    double sigma_H = 0, sigma_h = 0, pore_pressure = 0;
  };

  /// Which parameters a command declares where (its --print-parameters order):
  /// `formation` what a model's material is made of, beside sections state and
  /// laws (rve); `model` material/model, the constants and the switches
  /// (sections material and adaptive).
  enum class ParameterPart
  {
    formation,
    model
  };
  /// Every registered model's parameters of `part`.
  void declare_material_parameters(ParameterSet &prm, ParameterPart part);

  /// What a model's parse_parameters reads against (MaterialModel).
  struct MaterialParameterContext
  {
    const ParameterSet &prm;
    InSituStress        in_situ;
    /// Whether the constants were given (material/parameters = explicit, or a
    /// fitted surrogate.prm) rather than taken from the laws: the names an error gives.
    bool            explicit_constants = false;
    nlohmann::json *info               = nullptr; ///< the summary's material object; may be null
  };

  /// material/model, section material and the chosen model's own sections into
  /// `m`, checked (InputError naming the parameter); `info`: the summary's
  /// material object (may be null).
  void parse_material_parameters(const ParameterSet &prm, const InSituStress &in_situ, MaterialSpec &m,
                                 nlohmann::json *info);
  /// The own sections of model m.model, for a spec whose constants are set (a
  /// variant of `mhbs compare` with another model or constants).
  void parse_model_parameters(const MaterialParameterContext &ctx, MaterialSpec &m);

  /// Throws InputError if the in-situ effective stress (σz = ν(σx + σy)) lies
  /// outside the Mohr–Coulomb surface of m.constants before any drawdown.
  void check_in_situ_state(const MaterialSpec &m, const InSituStress &in_situ, bool explicit_constants);

  /// The registry's parts (macro/material_factory.cpp): sections material and adaptive.
  void declare_material_constants(ParameterSet &prm);
  void declare_adaptive_parameters(ParameterSet &prm);
  void read_adaptive_parameters(const ParameterSet &prm, MaterialSpec &m);
} // namespace mhbs::macro
