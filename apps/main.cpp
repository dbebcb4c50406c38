// mhbs <command> [file.prm] [--set section/key=value ...] [--output DIR] [--json]
//      [--print-parameters]
// Thin: parse, dispatch, report. Bad input → one line on stderr, exit code 2.
#include "apps/command.h"
#include "apps/command_biaxial.h"
#include "apps/command_campaign.h"
#include "apps/command_compare.h"
#include "apps/command_fit.h"
#include "apps/command_laws.h"
#include "apps/command_wellbore.h"
#include "micro/input_error.h"

#include <deal.II/base/mpi.h>

#include <cstring>
#include <unistd.h>
#include <iostream>

namespace mhbs::app
{
  const std::vector<Command> &commands()
  {
    static const std::vector<Command> list = {
      {"hydrate", "hydrate properties (Eq 5) and stability at a state", declare_hydrate, run_hydrate},
      {"surrogate", "Mohr-Coulomb surrogate E50, c, phi (Eqs 12/14/16) at a state",
       declare_surrogate, run_surrogate},
      {"biaxial", "bonded DEM biaxial test (paper section 4.1): curve, peak, E50, dilation", declare_biaxial, run_biaxial},
      {"wellbore", "plane-strain wellbore drawdown (deal.II), Mohr-Coulomb surrogate or elastic",
       declare_wellbore, run_wellbore_command},
      {"campaign", "biaxial tests over S_MH x sigma_w x sigma3', then the fits of the laws -> surrogate.prm",
       declare_campaign, run_campaign},
      {"fit", "least-squares fits of Eqs 8, 10a, 10b, 12, 14, 16 to a campaign table -> surrogate.prm",
       declare_fit, run_fit},
      {"compare", "wellbore variants against the closed form (later: full DEM): speed and error table",
       declare_compare, run_compare},
    };
    return list;
  }

  namespace
  {
    void print_usage(std::ostream &out)
    {
      out << "usage: mhbs <command> [file.prm ...] [--set section/key=value ...] [--output DIR] "
             "[--json] [--print-parameters]\ncommands:\n";
      for (const auto &c : commands())
        out << "  " << c.name << std::string(12 - std::strlen(c.name), ' ') << c.summary << "\n";
    }

    struct Arguments
    {
      const Command           *command = nullptr;
      std::vector<std::string> prm_files; ///< read in order: later files override earlier ones
      std::string              output;
      std::vector<std::string> assignments;
      bool                     json = false, print_parameters = false;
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
          const std::string arg = argv[i];
          auto next = [&](const char *what) -> std::string {
            if (i + 1 >= argc)
              throw InputError(arg + " needs " + what);
            return argv[++i];
          };
          if (arg == "--set")
            a.assignments.push_back(next("section/key=value"));
          else if (arg.rfind("--set=", 0) == 0)
            a.assignments.push_back(arg.substr(6));
          else if (arg == "--output" || arg == "-o")
            a.output = next("a directory");
          else if (arg.rfind("--output=", 0) == 0)
            a.output = arg.substr(9);
          else if (arg == "--json")
            a.json = true;
          else if (arg == "--print-parameters")
            a.print_parameters = true;
          else if (!arg.empty() && arg[0] != '-')
            a.prm_files.push_back(arg);
          else
            throw InputError("argument", "'" + arg + "'",
                             "allowed: .prm files, --set k=v, --output DIR, --json, "
                             "--print-parameters");
        }
      if (a.output.empty())
        a.output = std::string("out/") + a.command->name;
      return a;
    }

    int run(int argc, char **argv, int rank, int size)
    {
      if (argc >= 2 && (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")))
        {
          print_usage(std::cout);
          return 0;
        }
      const Arguments a = parse_arguments(argc, argv);
      ParameterSet    prm;
      a.command->declare_parameters(prm);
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

      // Every rank writes into rank 0's temporary directory.
      long pid = ::getpid();
      MPI_Bcast(&pid, 1, MPI_LONG, 0, MPI_COMM_WORLD);
      OutputDirectory out(a.output, std::to_string(pid), rank == 0);
      if (rank == 0)
        out.open();
      MPI_Barrier(MPI_COMM_WORLD);
      RunContext     ctx{&out, a.json, rank, size};
      nlohmann::json summary = a.command->run(prm, ctx);
      summary["command"]     = a.command->name;
      MPI_Barrier(MPI_COMM_WORLD); // all pieces written before the rename
      if (rank == 0)
        {
          write_file_atomically(out.file("summary.json"), summary.dump(2) + "\n");
          out.commit();
          if (a.json)
            std::cout << summary.dump(2) << std::endl;
          else
            std::cerr << "mhbs " << a.command->name << ": results in " << out.final_path() << "/\n";
        }
      return 0;
    }
  } // namespace
} // namespace mhbs::app

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const int rank = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD);
  const int size = dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD);
  try
    {
      return mhbs::app::run(argc, argv, rank, size);
    }
  catch (const mhbs::InputError &e)
    {
      if (rank == 0)
        std::cerr << "mhbs: error: " << e.what() << std::endl;
      return 2;
    }
  catch (const std::exception &e)
    {
      // Keep it to one line: deal.II exceptions carry multi-line traces.
      std::string msg = e.what();
      for (char &ch : msg)
        if (ch == '\n')
          ch = ' ';
      std::cerr << "mhbs: internal error: " << msg << std::endl;
      if (size > 1) // the other ranks may be waiting in a collective call
        MPI_Abort(MPI_COMM_WORLD, 1);
      return 1;
    }
}
