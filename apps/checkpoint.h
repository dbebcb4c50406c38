// The checkpoint of a command that --resume continues item by item (`campaign`,
// `validate`): the parameters that define its results, and the check that a
// resumed run has the same ones.
#pragma once

#include "micro/parameter_set.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace mhbs::app
{
  /// Declares the two parameters of a resumable command's work queue: `parallel`
  /// (items at once, one thread each) and `stop_after` (stop after that many
  /// finished `items`, keeping the checkpoint for --resume).
  void declare_work_queue_parameters(ParameterSet &prm, const std::string &parallel, const std::string &stop_after,
                                     const std::string &items);

  /// Every parameter value but output/* and the `free` ones (which may change
  /// between a run and its --resume).
  nlohmann::json defining_parameters(const ParameterSet &prm, const std::vector<std::string> &free);

  /// The checkpoint file at `path`, after checking that it ran the same problem
  /// (InputError naming the first changed parameter; `what` names the run in the
  /// messages: "campaign", "validation").
  nlohmann::json read_checkpoint(const ParameterSet &prm, const std::string &path, const std::vector<std::string> &free,
                                 const std::string &what);
} // namespace mhbs::app
