#include "macro/state_archive.h"
#include "macro/wellbore/problem.h"
#include "micro/durable_file.h"
#include "micro/hdf5_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>

namespace mhbs::macro::wellbore
{
  // ----- checkpoint / restart -----------------------------------------------
  //
  // A checkpoint is a set of files checkpoint.<step>.<rank>.h5, one per rank:
  // its displacement entries (in the order of its locally owned dofs), the
  // committed state of its Gauss points (in cell order), the load-step history,
  // the VTU steps written, and the run's identity and problem parameters. Each
  // file is written under a temporary name, checksummed, synced to disk and
  // renamed (the directory synced too); the sets before the previous one are
  // removed only once every rank holds the new one, so that a crash or a power
  // cut at any moment leaves at least one complete set, and a set found damaged
  // on restart has a predecessor to fall back to.

  namespace
  {
    constexpr int record_size = 7; // λ, mud pressure, closure mean/θ0/θ90, breakout width/depth
    constexpr int counts_size = 3; // Newton iterations, yielding points, DEM points
    // 8: DEM points' prepared intact-bond fraction; 7: counts, ids and flags as
    // integer datasets and attributes; 6: checksummed files, last-step breaks.
    constexpr std::int64_t checkpoint_format = 9; // 9: breakout width and depth per load step

    std::string checkpoint_name(const std::string &dir, unsigned step, unsigned rank)
    {
      return dir + "/checkpoint." + Utilities::int_to_string(step, 6) + "." + std::to_string(rank) + ".h5";
    }

    /// (step, rank) of a file name checkpoint.<step>.<rank>.h5; false for other names.
    bool parse_checkpoint_name(const std::string &name, unsigned &step, unsigned &rank)
    {
      unsigned long s = 0, r = 0;
      int           n = 0;
      if (std::sscanf(name.c_str(), "checkpoint.%lu.%lu.h5%n", &s, &r, &n) != 2 || std::size_t(n) != name.size())
        return false;
      step = unsigned(s), rank = unsigned(r);
      return true;
    }

    /// The steps of this rank's checkpoint files in `dir`.
    std::vector<unsigned> checkpoint_steps(const std::string &dir, unsigned rank)
    {
      std::vector<unsigned> steps;
      std::error_code       ec;
      for (const auto &e : std::filesystem::directory_iterator(dir, ec))
        if (unsigned s = 0, r = 0; parse_checkpoint_name(e.path().filename().string(), s, r) && r == rank)
          steps.push_back(s);
      return steps;
    }

    std::string vtu_stem(unsigned step) { return "wellbore_" + Utilities::int_to_string(step, 4); }

    std::string join_parameters(const std::vector<std::pair<std::string, std::string>> &p)
    {
      std::string s;
      for (const auto &[k, v] : p)
        s += k + "=" + v + "\n";
      return s;
    }
  } // namespace

  void WellboreProblem::write_checkpoint(double lambda, double d_lambda, unsigned step, const WellboreResult &res) const
  {
    if (prm.output_directory.empty())
      return;
    TimerOutput::Scope        scope(timer, "checkpoint");
    std::vector<double>       u, steps;
    std::vector<std::int64_t> counts;
    for (const auto i : locally_owned)
      u.push_back(u_committed_owned[i]);
    StateArchive states;
    for (const GaussPoint *gp : points)
      states.add(gp->model->save_state());
    for (const auto &r : res.steps)
      {
        steps.insert(steps.end(), {r.lambda, r.mud_pressure, r.wall_closure, r.wall_closure_x, r.wall_closure_y,
                                   r.breakout_width_deg, r.breakout_depth});
        counts.insert(counts.end(),
                      {std::int64_t(r.newton_iterations), std::int64_t(r.yielding_points), std::int64_t(r.dem_points)});
      }
    const std::string name = checkpoint_name(prm.output_directory, step, rank);
    collectively(comm, [&] {
      {
        Hdf5File f(name + ".part", Hdf5File::Mode::write);
        f.set_integer_attribute("format", checkpoint_format);
        f.set_text_attribute("run_id", run_id);
        f.set_text_attribute("parameters", join_parameters(prm.problem_parameters));
        f.set_integer_attribute("ranks", Utilities::MPI::n_mpi_processes(comm));
        f.set_integer_attribute("dofs", std::int64_t(dof_handler.n_dofs()));
        f.set_integer_attribute("cells", std::int64_t(triangulation.n_global_active_cells()));
        f.set_integer_attribute("step", step);
        f.set_attribute("lambda", lambda);
        f.set_attribute("d_lambda", d_lambda);
        f.set_integer_attribute("cutbacks", res.cutbacks);
        f.set_integer_attribute("switches", std::int64_t(res.switches));
        f.set_integer_attribute("switches_ahead", std::int64_t(res.switches_ahead));
        f.set_integer_attribute("recomputed_steps", std::int64_t(res.recomputed_steps));
        f.set_integer_attribute("newton_iterations", res.total_newton_iterations);
        f.write("displacement", u);
        f.set_text_attribute("gauss_point_models", states.models_text());
        f.write_integers("gauss_point_index", states.index);
        f.write("gauss_point_reals", states.reals);
        f.write_integers("gauss_point_integers", states.integers);
        f.write("load_steps", steps);
        f.write_integers("load_step_counts", counts);
        f.write("vtu_steps", vtu_steps);
        f.close(); // checksummed and on disk before the rename publishes it
      }
      rename_durably(name + ".part", name);
    });
    // Every rank holds the new set (collectively() synchronised): keep it and
    // the newest older one, drop the rest of this rank's files.
    const std::vector<unsigned> present  = checkpoint_steps(prm.output_directory, rank);
    unsigned                    previous = step;
    for (const unsigned s : present)
      if (s < step && (previous == step || s > previous))
        previous = s;
    std::error_code ec;
    for (const unsigned s : present)
      if (s != step && s != previous)
        std::filesystem::remove(checkpoint_name(prm.output_directory, s, rank), ec);
  }

  void WellboreProblem::keep_only_checkpoint(unsigned step) const
  {
    collectively(comm, [] {}); // every rank has written `step`
    std::error_code ec;
    for (const unsigned s : checkpoint_steps(prm.output_directory, rank))
      if (s != step)
        std::filesystem::remove(checkpoint_name(prm.output_directory, s, rank), ec);
  }

  std::vector<unsigned> WellboreProblem::complete_checkpoints() const
  {
    // Rank 0 lists the directory: the steps for which every rank's file exists, newest first.
    const unsigned        n_ranks = Utilities::MPI::n_mpi_processes(comm);
    std::vector<unsigned> complete;
    collectively(comm, [&] {
      if (rank != 0)
        return;
      std::error_code ec;
      if (!std::filesystem::is_directory(prm.restart_directory, ec))
        throw InputError("restart/directory", prm.restart_directory,
                         "is not a directory; allowed: an earlier wellbore output");
      std::map<unsigned, std::vector<unsigned>> ranks_of_step;
      for (const auto &e : std::filesystem::directory_iterator(prm.restart_directory, ec))
        {
          unsigned s = 0, r = 0;
          if (parse_checkpoint_name(e.path().filename().string(), s, r))
            ranks_of_step[s].push_back(r);
        }
      for (auto it = ranks_of_step.rbegin(); it != ranks_of_step.rend(); ++it)
        {
          std::vector<unsigned> &r = it->second;
          std::sort(r.begin(), r.end());
          if (r.size() == n_ranks && r.back() == n_ranks - 1)
            complete.push_back(it->first);
          else if (complete.empty() && !r.empty() && r.back() >= n_ranks)
            throw InputError("restart/directory", prm.restart_directory,
                             "its checkpoint was written by " + std::to_string(r.back() + 1) +
                                 " or more ranks; allowed: the same mpirun -np as the run that wrote it (" +
                                 std::to_string(n_ranks) + " now)");
        }
      if (complete.empty())
        throw InputError("restart/directory", prm.restart_directory,
                         ranks_of_step.empty()
                             ? "holds no checkpoint; allowed: an output written with output/checkpoint_interval > 0"
                             : "holds no complete checkpoint set for " + std::to_string(n_ranks) +
                                   " rank(s); allowed: the same mpirun -np as the run that wrote it");
    });
    return Utilities::MPI::broadcast(comm, complete, 0);
  }

  unsigned WellboreProblem::newest_intact_checkpoint() const
  {
    // Each rank checks its own files (they may be rank-local): the newest set
    // whose every file has a matching checksum. Damaged sets before it are
    // named in one line each; if none is intact, the refusal is the only line.
    const std::vector<unsigned> candidates = complete_checkpoints();
    std::vector<std::string>    damage(candidates.size());
    for (std::size_t k = 0; k < candidates.size(); ++k)
      {
        const std::string name = checkpoint_name(prm.restart_directory, candidates[k], rank);
        const std::string why  = Hdf5File::damage(name);
        for (const auto &w : Utilities::MPI::all_gather(comm, why.empty() ? std::string() : name + ": " + why))
          if (damage[k].empty() && !w.empty())
            damage[k] = w;
      }
    for (std::size_t k = 0; k < candidates.size(); ++k)
      if (damage[k].empty())
        {
          for (std::size_t j = 0; j < k && rank == 0; ++j)
            std::cerr << "wellbore: the checkpoint of step " << candidates[j] << " is refused (" << damage[j]
                      << "); continuing from step " << candidates[k] << "\n";
          return candidates[k];
        }
    throw InputError("restart/directory", prm.restart_directory,
                     "no intact checkpoint set: " + damage.front() +
                         "; allowed: an output whose checkpoint files are as mhbs wrote them");
  }

  void WellboreProblem::check_checkpoint_identity(const Hdf5File &f, unsigned chosen) const
  {
    const std::string dir    = prm.restart_directory;
    auto              refuse = [&](const std::string &why) { throw InputError("restart/directory", dir, why); };
    // Read as a double: older formats stored it so.
    if (!f.has_attribute("format") || f.attribute("format") != double(checkpoint_format))
      refuse("its checkpoint is of an older format; allowed: a checkpoint of this mhbs version");
    const std::int64_t ranks = f.integer_attribute("ranks"), dofs = f.integer_attribute("dofs");
    if (ranks != Utilities::MPI::n_mpi_processes(comm) || dofs != std::int64_t(dof_handler.n_dofs()))
      refuse("its checkpoint has " + std::to_string(dofs) + " dofs on " + std::to_string(ranks) +
             " ranks; allowed: the same mesh parameters and mpirun -np as the run that wrote it");
    if (f.integer_attribute("step") != std::int64_t(chosen))
      refuse("the checkpoint file " + checkpoint_name(dir, chosen, rank) +
             " holds another step; allowed: files written by mhbs");
    // The problem must be the one the checkpoint belongs to.
    std::map<std::string, std::string> theirs;
    std::istringstream                 lines(f.text_attribute("parameters"));
    for (std::string line; std::getline(lines, line);)
      if (const auto eq = line.find('='); eq != std::string::npos)
        theirs[line.substr(0, eq)] = line.substr(eq + 1);
    for (const auto &[key, value] : prm.problem_parameters)
      {
        const auto it = theirs.find(key);
        if (it == theirs.end() || it->second != value)
          throw InputError(key, value,
                           "the checkpoint in " + dir + " was written with " + key + " = " +
                               (it == theirs.end() ? "(not set)" : it->second) +
                               "; a restart continues the same problem: allowed to change are " +
                               prm.restart_may_change);
      }
  }

  void WellboreProblem::restore_from(const Hdf5File &f, double &lambda, double &d_lambda, unsigned &step,
                                     WellboreResult &res)
  {
    auto refuse  = [&](const std::string &why) { throw InputError("restart/directory", prm.restart_directory, why); };
    step         = unsigned(f.integer_attribute("step"));
    lambda       = f.attribute("lambda");
    d_lambda     = f.attribute("d_lambda");
    res.cutbacks = unsigned(f.integer_attribute("cutbacks"));
    res.switches = static_cast<unsigned long>(f.integer_attribute("switches"));
    res.switches_ahead          = static_cast<unsigned long>(f.integer_attribute("switches_ahead"));
    res.recomputed_steps        = static_cast<unsigned long>(f.integer_attribute("recomputed_steps"));
    res.total_newton_iterations = unsigned(f.integer_attribute("newton_iterations"));
    const auto u = f.read("displacement"), steps = f.read("load_steps");
    const auto counts = f.read_integers("load_step_counts");
    vtu_steps         = f.read("vtu_steps");
    if (u.size() != locally_owned.n_elements())
      refuse("its checkpoint does not match this rank's mesh part; allowed: the same mesh and -np");
    std::size_t k = 0;
    for (const auto i : locally_owned)
      u_owned[i] = u[k++];
    StateArchive states;
    states.set_models_text(f.text_attribute("gauss_point_models"));
    states.index    = f.read_integers("gauss_point_index");
    states.reals    = f.read("gauss_point_reals");
    states.integers = f.read_integers("gauss_point_integers");
    // Each state names its model: a point whose model switched since the
    // start (an adaptive run) gets that model back.
    StateArchive::Reader reader(states);
    for (GaussPoint *gp : points)
      {
        const ModelState st = reader.next();
        if (st.model != gp->model->model_name())
          gp->model = factory.create(st.model, sigma0, gp->cell_size);
        gp->model->restore_state(st);
      }
    if (!reader.at_end())
      refuse("its Gauss-point states outnumber the Gauss points; allowed: the same mesh and -np");
    if (steps.size() / record_size != counts.size() / counts_size)
      refuse("its checkpoint's load-step records are inconsistent; allowed: files written by mhbs");
    for (std::size_t i = 0, c = 0; i + record_size <= steps.size(); i += record_size, c += counts_size)
      {
        LoadStepRecord r;
        r.lambda = steps[i], r.mud_pressure = steps[i + 1], r.wall_closure = steps[i + 2];
        r.wall_closure_x = steps[i + 3], r.wall_closure_y = steps[i + 4];
        r.breakout_width_deg = steps[i + 5], r.breakout_depth = steps[i + 6];
        r.newton_iterations = unsigned(counts[c]), r.yielding_points = unsigned(counts[c + 1]);
        r.dem_points = static_cast<unsigned long>(counts[c + 2]);
        res.steps.push_back(r);
      }
  }

  void WellboreProblem::read_checkpoint(double &lambda, double &d_lambda, unsigned &step, WellboreResult &res)
  {
    const unsigned chosen = newest_intact_checkpoint();
    std::string    their_run;
    collectively(comm, [&] {
      const Hdf5File f(checkpoint_name(prm.restart_directory, chosen, rank), Hdf5File::Mode::read);
      check_checkpoint_identity(f, chosen);
      their_run = f.text_attribute("run_id");
      restore_from(f, lambda, d_lambda, step, res);
    });
    // A set is one run's: every rank's file must carry the same run identity.
    for (const auto &id : Utilities::MPI::all_gather(comm, their_run))
      if (id != their_run)
        throw InputError("restart/directory", prm.restart_directory,
                         "its checkpoint files of step " + std::to_string(chosen) +
                             " come from different runs; allowed: one run's complete set");
    u_owned.compress(VectorOperation::insert);
    u_committed_owned = u_owned;
    adopt_earlier_vtu_files(res);
  }

  void WellboreProblem::adopt_earlier_vtu_files(WellboreResult &res)
  {
    // The output is whole: the restarted run lists (and, from another directory,
    // copies) the VTU files of the steps before the checkpoint.
    const std::string dir = prm.restart_directory;
    pvd_records.clear();
    for (std::size_t i = 0; i + 1 < vtu_steps.size(); i += 2)
      pvd_records.emplace_back(vtu_steps[i + 1], vtu_stem(unsigned(vtu_steps[i])) + ".pvtu");
    namespace fs = std::filesystem;
    std::error_code ec;
    collectively(comm, [&] {
      if (rank != 0 || prm.output_directory.empty() || fs::equivalent(dir, prm.output_directory, ec))
        return;
      for (const auto &e : fs::directory_iterator(dir, ec))
        {
          const std::string n = e.path().filename().string();
          for (const auto &rec : pvd_records)
            if (n.rfind(rec.second.substr(0, rec.second.size() - 4), 0) == 0) // "wellbore_NNNN."
              {
                fs::copy_file(e.path(), prm.output_directory + "/" + n, fs::copy_options::overwrite_existing, ec);
                if (ec)
                  throw InputError("cannot copy " + e.path().string() + " into the output: " + ec.message());
              }
        }
    });
    write_pvd();
    if (rank == 0)
      for (const auto &rec : pvd_records)
        res.files.push_back(rec.second);
  }
} // namespace mhbs::macro::wellbore
