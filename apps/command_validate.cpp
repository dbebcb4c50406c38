// `mhbs validate`: parameters, the checkpoint (--resume), progress lines,
// validation.csv / runs.csv / curves.csv / summary.json and the pictures. The
// runs, their measures and the statistics are fit/validation; the parallel runs
// fit/work_queue.
//
// A finished run is recorded in checkpoint_validate.json, so an interrupted
// validation continues with `--resume` from the next run (as `mhbs campaign`).
#include "apps/command_validate.h"

#include "apps/checkpoint.h"
#include "apps/command_biaxial.h"
#include "fit/state_parameters.h"
#include "fit/validation.h"
#include "fit/work_queue.h"
#include "micro/input_error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

namespace mhbs::app
{
  namespace
  {
    const char *checkpoint_name = "checkpoint_validate.json";
    /// What may change between a validation and its --resume (besides output/*).
    const std::vector<std::string> free_parameters{"validate/stop_after_runs", "validate/parallel_runs"};

    // JSON has no NaN (ψ of a run without a drop after the peak): null stands for it.
    nlohmann::json number(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }
    double         number(const nlohmann::json &j) { return j.is_null() ? std::nan("") : j.get<double>(); }

    /// A run's measures and cost (the summary's `runs[]` item).
    nlohmann::json run_json(const fit::ValidationRun &r)
    {
      nlohmann::json j = {
          {"name", r.name}, {"sample", r.periodic ? "rve" : "walled"}, {"particles", r.particles}, {"seed", r.seed}};
      for (int m = 0; m < fit::measure_count; ++m)
        j[fit::measure_names()[m]] = number(r.values[m]);
      j["sigma3_mean"]          = r.sigma3_mean;
      j["sigma3_max_deviation"] = r.sigma3_max_deviation;
      j["contact_updates"]      = r.contact_updates;
      j["wall_time_s"]          = r.wall_time_s;
      return j;
    }

    /// The checkpoint's item of a run: its summary item and its curve.
    nlohmann::json checkpoint_json(const fit::ValidationRun &r)
    {
      nlohmann::json curve = nlohmann::json::array();
      for (const fit::PathPoint &p : r.curve)
        curve.push_back({p.eps_a, p.eps_lat, p.eps_v, p.sigma1, p.sigma3, p.intact_fraction});
      return {{"run", run_json(r)}, {"curve", curve}};
    }

    fit::ValidationRun run_from_json(const nlohmann::json &c)
    {
      const nlohmann::json &j = c.at("run");
      fit::ValidationRun    r;
      r.name = j.at("name").get<std::string>(), r.periodic = j.at("sample") == "rve";
      r.particles = j.at("particles").get<std::size_t>(), r.seed = j.at("seed").get<long>();
      for (int m = 0; m < fit::measure_count; ++m)
        r.values[m] = number(j.at(fit::measure_names()[m]));
      r.sigma3_mean          = j.at("sigma3_mean").get<double>();
      r.sigma3_max_deviation = j.at("sigma3_max_deviation").get<double>();
      r.contact_updates      = j.at("contact_updates").get<std::uint64_t>(),
      r.wall_time_s          = j.at("wall_time_s").get<double>();
      for (const auto &p : c.at("curve"))
        r.curve.push_back({p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>(), p.at(3).get<double>(),
                           p.at(4).get<double>(), p.at(5).get<double>()});
      r.done = true;
      return r;
    }

    /// The plan with the runs the interrupted validation finished (--resume).
    void resume_runs(const ParameterSet &prm, const RunContext &ctx, std::vector<fit::ValidationRun> &plan)
    {
      if (ctx.resume_from.empty())
        return;
      const std::string    path       = (std::filesystem::path(ctx.resume_from) / checkpoint_name).string();
      std::size_t          n          = 0;
      const nlohmann::json checkpoint = read_checkpoint(prm, path, free_parameters, "validation");
      for (const auto &c : checkpoint.at("runs")) // not on the temporary: it would end before the loop
        {
          fit::ValidationRun r = run_from_json(c);
          const auto it = std::find_if(plan.begin(), plan.end(), [&](const auto &p) { return p.name == r.name; });
          if (it == plan.end())
            throw InputError("--resume", r.name,
                             "the checkpoint holds a run this validation does not plan; allowed: run without --resume");
          *it = std::move(r), ++n;
        }
      std::cerr << "mhbs validate: resuming after " << n << " finished run(s)\n";
    }

    void write_checkpoint(const ParameterSet &prm, const RunContext &ctx, const std::vector<fit::ValidationRun> &plan)
    {
      nlohmann::json runs = nlohmann::json::array();
      for (const auto &r : plan)
        if (r.done)
          runs.push_back(checkpoint_json(r));
      write_file_atomically(
          ctx.output->file(checkpoint_name),
          nlohmann::json{{"parameters", defining_parameters(prm, free_parameters)}, {"runs", runs}}.dump(1) + "\n");
    }

    /// validate/rve_particles: distinct disk counts 16 ... 1 000 000.
    std::vector<std::size_t> rve_sizes(const ParameterSet &prm)
    {
      std::vector<std::size_t> sizes;
      for (long n : prm.distinct_integer_list("validate/rve_particles", 16, 1000000))
        sizes.push_back(std::size_t(n));
      if (sizes.empty())
        throw InputError("validate/rve_particles", "''", "allowed: at least one RVE size (16 ... 1000000 disks)");
      return sizes;
    }

    /// The walled test, the state and the RVE increment, every value checked
    /// before the (long) runs.
    fit::ValidationSpec validation_spec(const ParameterSet &prm)
    {
      for (const char *list : {"test/sigma_w_values", "test/sigma3_values"})
        if (!prm.string(list).empty())
          throw InputError(list, "'" + prm.string(list) + "'",
                           "mhbs validate runs at state/sigma_w and state/sigma3; allowed: empty");
      fit::ValidationSpec spec;
      spec.state     = fit::read_hydrate_state(prm);
      spec.biaxial   = read_biaxial_spec(prm, spec.state);
      spec.sigma3    = prm.real("state/sigma3");
      spec.increment = prm.real("validate/strain_increment");
      if (spec.biaxial.bonded)
        micro::checked_hydrate_properties(spec.state, {"state/sigma_w", "state/T", "state/rho"});
      micro::check_resolvable_stress(spec.sigma3, spec.biaxial.contact.kn, "state/sigma3", "contact/kn");
      if (!(spec.increment < spec.biaxial.max_strain))
        throw InputError("validate/strain_increment", to_string_exact(spec.increment),
                         "allowed: < test/max_strain = " + to_string_exact(spec.biaxial.max_strain));
      const micro::BiaxialTest check(spec.biaxial); // checks the walled test's (and the shared) fields
      return spec;
    }

    std::string run_label(const fit::ValidationRun &r)
    {
      return r.periodic ? "rve " + std::to_string(r.particles) + " disks seed " + std::to_string(r.seed)
                        : "walled " + std::to_string(r.particles) + " disks seed " + std::to_string(r.seed);
    }

    void print_run_line(const fit::ValidationRun &r, std::size_t done, std::size_t count)
    {
      char line[320];
      std::snprintf(line, sizeof line,
                    "mhbs validate: %zu/%zu %s: peak t %.4g MPa at %.3g %%, E50 %.4g GPa, psi %.3g deg, residual t "
                    "%.4g MPa, sigma3 %.4g MPa; %.3g contact updates, %.1f s",
                    done, count, run_label(r).c_str(), r.values[fit::Measure::peak_t] / 1e6,
                    100 * r.values[fit::Measure::axial_strain_at_peak], r.values[fit::Measure::E50] / 1e9,
                    r.values[fit::Measure::dilatancy_angle], r.values[fit::Measure::residual_t] / 1e6,
                    r.sigma3_mean / 1e6, double(r.contact_updates), r.wall_time_s);
      std::cerr << line << std::endl;
    }

    /// The smallest RVE size from which on every larger size agrees with the
    /// walled test, per measure (null: the largest does not, or no verdict).
    nlohmann::json agrees_from(const std::vector<fit::ValidationGroup> &groups)
    {
      nlohmann::json j = nlohmann::json::object();
      for (int m = 0; m < fit::measure_count; ++m)
        {
          nlohmann::json from = nullptr;
          for (auto g = groups.rbegin(); g != groups.rend() && g->periodic && g->against_walled[m].agrees; ++g)
            from = g->particles;
          j[fit::measure_names()[m]] = from;
        }
      return j;
    }

    /// The summary's `groups[]`: per kind and size each measure's estimate and,
    /// for the RVE sizes, its agreement with the walled test.
    nlohmann::json groups_json(const std::vector<fit::ValidationGroup> &groups)
    {
      nlohmann::json out = nlohmann::json::array();
      for (const fit::ValidationGroup &g : groups)
        {
          nlohmann::json j = {{"sample", g.periodic ? "rve" : "walled"},
                              {"particles", g.particles},
                              {"seeds", g.n},
                              {"contact_updates_mean", g.contact_updates_mean},
                              {"wall_time_mean_s", g.wall_time_mean_s}};
          for (int m = 0; m < fit::measure_count; ++m)
            {
              const fit::Estimate &e     = g.measures[m];
              j[fit::measure_names()[m]] = {{"mean", number(e.scatter.mean)},
                                            {"sd", number(e.scatter.sd)},
                                            {"standard_error", number(e.standard_error)}};
              const fit::Agreement &a    = g.against_walled[m];
              if (g.periodic)
                j["agreement"][fit::measure_names()[m]] = {{"difference", number(a.difference)},
                                                           {"standard_error", number(a.standard_error)},
                                                           {"agrees", a.defined ? nlohmann::json(a.agrees) : nullptr}};
            }
          out.push_back(j);
        }
      return out;
    }

    /// scripts/plot_validate.py on the output (output/plot).
    void plot(const RunContext &ctx)
    {
      const std::string script = std::string(MHBS_SOURCE_DIR) + "/scripts/plot_validate.py";
      const std::string cmd    = "python3 '" + script + "' '" + ctx.output->work_path() + "' >&2";
      if (std::filesystem::exists(script) && std::system(cmd.c_str()) != 0)
        std::cerr << "mhbs validate: plotting skipped (scripts/plot_validate.py failed)\n";
    }

    void write_files(const RunContext &ctx, const std::vector<fit::ValidationRun> &plan,
                     const std::vector<fit::ValidationGroup> &groups)
    {
      write_file_atomically(ctx.output->file("validation.csv"), fit::validation_csv(groups));
      write_file_atomically(ctx.output->file("runs.csv"), fit::runs_csv(plan));
      write_file_atomically(ctx.output->file("curves.csv"), fit::curves_csv(plan));
    }
  } // namespace

  void declare_validate(ParameterSet &prm)
  {
    declare_biaxial(prm);
    prm.declare_string("validate/seeds", "1, 2, 3",
                       "generation seeds of the walled test and of every RVE size: the scatter over them is the "
                       "error bar (at least one; two or more for a verdict)");
    prm.declare_string("validate/rve_particles", "200, 400, 1000",
                       "disks of the periodic RVE, one size per entry (distinct, 16 ... 1000000)");
    prm.declare_real("validate/strain_increment", fit::ValidationSpec{}.increment, "-", RealRange::open(0, 0.05),
                     "axial strain of one RVE mixed increment (loaded at test/strain_rate, then relaxed); it must "
                     "resolve the strain at half the peak, or E50 is the secant of the first increment");
    declare_work_queue_parameters(prm, "validate/parallel_runs", "validate/stop_after_runs", "runs");
  }

  nlohmann::json run_validate(const ParameterSet &prm, RunContext &ctx)
  {
    const fit::ValidationSpec      spec  = validation_spec(prm);
    const std::vector<std::size_t> sizes = rve_sizes(prm);
    const std::vector<long>        seeds = prm.distinct_integer_list("validate/seeds", 0, 2147483647);
    if (seeds.empty())
      throw InputError("validate/seeds", "''", "allowed: at least one seed (two or more for a verdict)");
    std::vector<fit::ValidationRun> plan = fit::plan_validation(spec.biaxial.sample.particles, sizes, seeds);
    resume_runs(prm, ctx, plan);
    std::vector<bool> finished(plan.size());
    for (std::size_t i = 0; i < plan.size(); ++i)
      finished[i] = plan[i].done;
    std::size_t done = std::size_t(std::count(finished.begin(), finished.end(), true));
    const auto  run  = [&](const fit::ValidationRun &r) {
      std::cerr << ("mhbs validate: start " + run_label(r) + "\n") << std::flush;
      return fit::run_validation(spec, r);
    };
    const auto after_each = [&](std::size_t i) {
      print_run_line(plan[i], ++done, plan.size());
      write_checkpoint(prm, ctx, plan);
    };
    std::cerr << "mhbs validate: " << plan.size() << " runs (walled " << spec.biaxial.sample.particles
              << " disks and RVE sizes, " << seeds.size() << " seed(s)) at sigma3' = " << spec.sigma3 / 1e6
              << " MPa to " << 100 * spec.biaxial.max_strain << " % axial strain\n";
    fit::run_work_queue<fit::ValidationRun>(plan, finished, prm.integer("validate/parallel_runs"),
                                            std::size_t(prm.integer("validate/stop_after_runs")), run, after_each);
    const std::vector<fit::ValidationGroup> groups = fit::validation_groups(plan);
    write_files(ctx, plan, groups);
    if (prm.boolean("output/plot"))
      plot(ctx);
    nlohmann::json runs    = nlohmann::json::array();
    std::uint64_t  updates = 0;
    double         wall    = 0;
    for (const auto &r : plan)
      if (r.done)
        runs.push_back(run_json(r)), updates += r.contact_updates, wall += r.wall_time_s;
    return {{"sigma_w", spec.state.sigma_w},
            {"sigma3", spec.sigma3},
            {"walled_particles", spec.biaxial.sample.particles},
            {"rve_particles", sizes},
            {"seeds", seeds},
            {"runs_planned", plan.size()},
            {"complete", runs.size() == plan.size()},
            {"groups", groups_json(groups)},
            {"agrees_from", agrees_from(groups)},
            {"runs", runs},
            {"contact_updates", updates},
            {"wall_time_s", wall},
            {"files", {"validation.csv", "runs.csv", "curves.csv"}}};
  }
} // namespace mhbs::app
