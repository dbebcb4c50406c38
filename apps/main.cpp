// mhbs <command> [file.prm ...] [--set section/key=value ...] [--output DIR] [--overwrite]
//      [--resume] [--json] [--print-parameters]
// Thin: parse, dispatch, report. Bad input → one line on stderr, exit code 2.
#include "apps/command.h"
#include "apps/command_biaxial.h"
#include "apps/command_calibrate.h"
#include "apps/command_campaign.h"
#include "apps/command_compare.h"
#include "apps/command_fit.h"
#include "apps/command_laws.h"
#include "apps/command_validate.h"
#include "apps/command_wellbore.h"
#include "apps/one_line.h"
#include "micro/input_error.h"
#include "micro/interrupt.h"
#include "micro/numerical_failure.h"

#include <deal.II/base/mpi.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <thread>
#include <unistd.h>

namespace mhbs::app
{
  const std::vector<Command> &commands()
  {
    static const std::vector<Command> list = {
        {"hydrate", "hydrate properties (Eq 5) and stability at a state", declare_hydrate, run_hydrate},
        {"surrogate", "Mohr-Coulomb surrogate E50, c, phi (Eqs 12/14/16) at a state", declare_surrogate, run_surrogate},
        {"biaxial", "bonded DEM biaxial test (paper section 4.1): curve, peak, E50, dilation", declare_biaxial,
         run_biaxial},
        {"wellbore",
         "plane-strain wellbore drawdown (deal.II): elastic, Mohr-Coulomb surrogate, DEM RVE per Gauss point (FE2) or "
         "adaptive",
         declare_wellbore, run_wellbore_command, true},
        {"campaign", "biaxial tests over S_MH x sigma_w x sigma3', then the fits of the laws -> surrogate.prm",
         declare_campaign, run_campaign, true},
        {"fit", "least-squares fits of Eqs 8, 10a, 10b, 12, 14, 16 to a campaign table -> surrogate.prm", declare_fit,
         run_fit},
        {"calibrate",
         "Mohr-Coulomb surrogate fitted to the FE2 RVE (biaxial paths at several sigma3') -> surrogate.prm",
         declare_calibrate, run_calibrate},
        {"compare", "wellbore variants (surrogates, adaptive, full DEM) against a reference: speed and error table",
         declare_compare, run_compare},
        {"validate",
         "RVE validation: the periodic RVE by size against the walled biaxial test over seeds (agreement, cost)",
         declare_validate, run_validate, true},
    };
    return list;
  }

  namespace
  {
    constexpr const char *options_usage =
        "[file.prm ...] [--set section/key=value ...] [--output DIR] [--overwrite] [--resume] [--json] "
        "[--print-parameters]";

    void print_usage(std::ostream &out)
    {
      out << "usage: mhbs <command> " << options_usage << "\ncommands (mhbs <command> --help for one):\n";
      for (const auto &c : commands())
        out << "  " << c.name << std::string(12 - std::strlen(c.name), ' ') << c.summary << "\n";
    }

    struct Arguments
    {
      const Command           *command = nullptr;
      std::vector<std::string> prm_files; ///< read in order: later files override earlier ones
      std::string              output;
      bool                     output_given = false;
      std::vector<std::string> assignments;
      bool                     json = false, print_parameters = false, help = false, overwrite = false, resume = false;
    };

    Arguments parse_arguments(int argc, char **argv)
    {
      Arguments a;
      if (argc < 2)
        throw InputError("no command given; allowed: hydrate, surrogate, ... (see mhbs --help)");
      const std::string name = argv[1];
      for (const auto &c : commands())
        if (name == c.name)
          a.command = &c;
      if (!a.command)
        {
          std::string allowed;
          for (const auto &c : commands())
            allowed += (allowed.empty() ? "" : ", ") + std::string(c.name);
          throw InputError("command", "'" + name + "'", "allowed: " + allowed);
        }
      for (int i = 2; i < argc; ++i)
        {
          const std::string arg  = argv[i];
          auto              next = [&](const char *what) -> std::string {
            if (i + 1 >= argc)
              throw InputError(arg + " needs " + what);
            return argv[++i];
          };
          if (arg == "--set")
            a.assignments.push_back(next("section/key=value"));
          else if (arg.rfind("--set=", 0) == 0)
            a.assignments.push_back(arg.substr(6));
          else if (arg == "--output" || arg == "-o")
            a.output = next("a directory"), a.output_given = true;
          else if (arg.rfind("--output=", 0) == 0)
            a.output = arg.substr(9), a.output_given = true;
          else if (arg == "--json")
            a.json = true;
          else if (arg == "--print-parameters")
            a.print_parameters = true;
          else if (arg == "--help" || arg == "-h")
            a.help = true;
          else if (arg == "--overwrite")
            a.overwrite = true;
          else if (arg == "--resume")
            a.resume = true;
          else if (!arg.empty() && arg[0] != '-')
            a.prm_files.push_back(arg);
          else
            throw InputError("argument", "'" + arg + "'", std::string("allowed: ") + options_usage);
        }
      if (a.output_given && a.output.empty()) // an unset shell variable, not a wish for the default
        throw InputError("--output", "''",
                         std::string("allowed: a directory name (omit --output for out/") + a.command->name + ")");
      if (a.output.empty())
        a.output = std::string("out/") + a.command->name;
      else if (a.output.find('\0') != std::string::npos || a.output.find_first_of("\n\r") != std::string::npos)
        throw InputError("--output", "'" + a.output + "'", "allowed: a path without line breaks");
      return a;
    }

    /// Rank 0's value of `s` on every rank.
    std::string broadcast(std::string s)
    {
      unsigned long n = s.size();
      MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG, 0, MPI_COMM_WORLD);
      s.resize(n);
      MPI_Bcast(s.data(), int(n), MPI_CHAR, 0, MPI_COMM_WORLD);
      return s;
    }

    /// Runs `f` on rank 0 only; an InputError there becomes the same error on every rank.
    template <class F>
    void on_rank0_collectively(int rank, F &&f)
    {
      std::string error;
      if (rank == 0)
        try
          {
            f();
          }
        catch (const InputError &e)
          {
            error = e.what();
            if (error.empty())
              error = "error";
          }
      error = broadcast(error);
      if (!error.empty())
        throw InputError(error);
    }

    /// What the run reads: .prm files and every free-text parameter naming an
    /// existing file or directory (a table, a restart directory, ...).
    std::vector<std::string> input_paths(const Arguments &a, const ParameterSet &prm)
    {
      std::vector<std::string> in = a.prm_files;
      std::error_code          ec;
      for (const auto &[path, value] : prm.values(true))
        if (const std::string name = prm.file_name(path, value); !name.empty() && std::filesystem::exists(name, ec))
          in.push_back(name);
      return in;
    }

    int run(int argc, char **argv, int rank, int size)
    {
      if (argc >= 2 && (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")))
        {
          if (rank == 0)
            print_usage(std::cout);
          return 0;
        }
      const Arguments a = parse_arguments(argc, argv);
      ParameterSet    prm;
      a.command->declare_parameters(prm);
      if (a.help)
        {
          if (rank == 0)
            {
              std::cout << "usage: mhbs " << a.command->name << " " << options_usage << "\n"
                        << a.command->summary << "\n\nparameters (section/key, default, allowed):\n\n";
              prm.print(std::cout);
            }
          return 0;
        }
      for (const auto &f : a.prm_files)
        prm.parse_file(f);
      for (const auto &s : a.assignments)
        prm.set_assignment(s);
      if (a.print_parameters)
        {
          if (rank == 0)
            prm.print(std::cout);
          return 0;
        }
      if (a.resume && !a.command->checkpoints)
        throw InputError("--resume", a.command->name,
                         "this command writes no checkpoints; allowed: --resume with wellbore, campaign or validate");

      // Rank 0 checks the output policy and makes the working directory; every
      // rank writes into it.
      OutputDirectory out(a.output, a.command->name, {a.overwrite, a.resume}, rank == 0);
      on_rank0_collectively(rank, [&] { out.open(input_paths(a, prm)); });
      const std::string work = broadcast(out.work_path()), resume_from = broadcast(out.resume_from());
      if (rank != 0)
        out.set_work_path(work, resume_from);
      RunContext     ctx{&out, a.json, rank, size, resume_from, ""};
      nlohmann::json summary;
      try
        {
          summary = a.command->run(prm, ctx);
        }
      catch (const Interrupted &e)
        {
          // A checkpoint makes the interrupted run worth keeping for --resume.
          const bool kept = out.keep_if_resumable();
          throw InputError(std::string(e.what()) + (kept ? "; its checkpoint is kept in " + out.work_path() +
                                                               ": the same command with --resume continues it"
                                                         : "; nothing was written to " + out.final_path()));
        }
      summary["command"] = a.command->name;
      MPI_Barrier(MPI_COMM_WORLD); // all pieces written before the swap
      on_rank0_collectively(rank, [&] {
        write_file_atomically(out.file("summary.json"), summary.dump(2) + "\n");
        out.commit();
      });
      if (rank == 0)
        {
          if (a.json)
            std::cout << summary.dump(2) << std::endl;
          else if (ctx.error_after_commit.empty())
            std::cerr << "mhbs " << a.command->name << ": results in " << out.final_path() << "/\n";
        }
      if (!ctx.error_after_commit.empty()) // collective: every rank has the same results
        throw InputError(ctx.error_after_commit + "; the results of what ran are in " + out.final_path() + "/");
      return 0;
    }

    /// Reports a failure as one line and returns the exit code. Under MPI the
    /// failure may be one rank's alone while the others wait in a collective
    /// call: if every rank arrives here within a few seconds the error was
    /// collective and rank 0 prints it; otherwise this rank prints it and aborts
    /// the job, so that nothing hangs.
    int fail(int code, const std::string &line, int rank, int size, MPI_Comm error_comm)
    {
      if (size == 1)
        {
          std::cerr << line << std::endl;
          return code;
        }
      MPI_Request request;
      MPI_Ibarrier(error_comm, &request);
      int        done  = 0;
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
      while (!done && std::chrono::steady_clock::now() < until)
        {
          MPI_Test(&request, &done, MPI_STATUS_IGNORE);
          if (!done)
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
      if (done)
        {
          if (rank == 0)
            std::cerr << line << std::endl;
          return code;
        }
      std::cerr << line << " (MPI rank " << rank << ")" << std::endl;
      MPI_Abort(MPI_COMM_WORLD, code);
      return code;
    }
  } // namespace
} // namespace mhbs::app

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const int                                rank = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD);
  const int                                size = dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD);
  MPI_Comm                                 error_comm; // for fail() only, so it never matches another collective
  MPI_Comm_dup(MPI_COMM_WORLD, &error_comm);
  mhbs::install_interrupt_handlers();
  using mhbs::app::fail, mhbs::app::one_line;
  try
    {
      return mhbs::app::run(argc, argv, rank, size);
    }
  catch (const mhbs::InputError &e)
    {
      const int s = mhbs::interrupt_signal();
      return fail(s ? 128 + s : 2, "mhbs: error: " + one_line(e.what()), rank, size, error_comm);
    }
  catch (const mhbs::NumericalFailure &e) // no equilibrium: the user is told, as of a bad input
    {
      const int s = mhbs::interrupt_signal();
      return fail(s ? 128 + s : 2, "mhbs: error: " + one_line(e.what()), rank, size, error_comm);
    }
  catch (const mhbs::Interrupted &e)
    {
      return fail(128 + e.signal(), "mhbs: " + one_line(e.what()), rank, size, error_comm);
    }
  catch (const std::exception &e)
    {
      return fail(1, "mhbs: internal error: " + one_line(e.what()), rank, size, error_comm);
    }
}
