// Many tagged model states (one per Gauss point) in flat arrays for an HDF5
// checkpoint: the model names once, and per state its name's index and sizes.
// A state of any model fits (an RVE's integer arrays included), and the tag lets
// a restart recreate the right model at each point (a model switch). No deal.II.
#pragma once

#include "macro/material_point.h"

#include <cstdint>
#include <string>
#include <vector>

namespace mhbs::macro
{
  struct StateArchive
  {
    std::vector<std::string>  models;   ///< distinct model names
    std::vector<std::int64_t> index;    ///< per state: model index, reals, integers
    std::vector<double>       reals;    ///< all states' reals, in order
    std::vector<std::int64_t> integers; ///< all states' integers, in order

    void        add(const ModelState &state);
    std::size_t size() const { return index.size() / 3; }
    /// The model names as one text ("a\nb"), and back.
    std::string models_text() const;
    void        set_models_text(const std::string &text);

    /// Reads the states back in order; InputError when the arrays do not add up.
    class Reader
    {
    public:
      explicit Reader(const StateArchive &a)
        : a_(a)
      {}
      ModelState next();
      bool       at_end() const { return state_ == a_.size(); }

    private:
      const StateArchive &a_;
      std::size_t         state_ = 0, real_ = 0, integer_ = 0;
    };
  };
} // namespace mhbs::macro
