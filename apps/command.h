// A command of the `mhbs` program: declares its parameters, runs, returns its
// summary. main() only parses, dispatches and reports.
#pragma once

#include "apps/output_directory.h"
#include "micro/parameter_set.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace mhbs::app
{
  /// What a running command may use besides its parameters.
  struct RunContext
  {
    OutputDirectory *output   = nullptr; ///< write files via output->file(name)
    bool             json     = false;   ///< --json given
    int              mpi_rank = 0;
    int              mpi_size = 1;
    /// --resume: the directory with the checkpoint to continue from ("" otherwise).
    std::string resume_from;
    /// Set by a command whose results are worth keeping although it failed (compare
    /// without its reference): main() commits them, then reports this one line, exit 2.
    std::string error_after_commit;
  };

  struct Command
  {
    const char *name;
    const char *summary; ///< one line for `mhbs --help`
    void (*declare_parameters)(ParameterSet &);
    /// Returns the summary.json object. Throws InputError on bad input.
    nlohmann::json (*run)(const ParameterSet &, RunContext &);
    /// Writes checkpoints that --resume can continue from.
    bool checkpoints = false;
  };

  /// Every command, in the order `mhbs --help` lists them.
  const std::vector<Command> &commands();
} // namespace mhbs::app
