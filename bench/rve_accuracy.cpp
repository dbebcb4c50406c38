// Accuracy against cost of the periodic bonded RVE as a material point (not a
// test; issue 9 §1). One prepared RVE (400 disks, S_MH = 0.4, σw = 10 MPa,
// consolidated to 1 MPa and relaxed to an unbalanced-force ratio of 1e-6)
// takes a strain path of ten axial increments Δεyy = 1e-4 with εxx = εxy = 0
// (compression positive). Every setting starts from the same prepared state.
//
// Reference: slow loading (ε̇ = 0.01 /s) and tight relaxation (ufr < 1e-7);
// it is shown converged by two further runs, one slower (0.003 /s) and one
// tighter (ufr < 1e-9). Errors of a setting against the reference, over the
// path k = 1..10 (norms: Frobenius of the 2×2 tensor):
//   e_dsig = max_k ‖Δσ_k − Δσ_k,ref‖ / ‖Δσ_10,ref‖,  Δσ_k = σ_k − σ_0 (what FE sees)
//   e_end  =       ‖Δσ_10 − Δσ_10,ref‖ / ‖Δσ_10,ref‖
//   e_sig  = max_k ‖σ_k − σ_k,ref‖ / ‖σ_k,ref‖
//   elastic part: e_dsig over the increments before the reference's first bond
//   break, relative to the stress change over that part
// and the cost: wall time per increment, best and median of --repeat runs.
//
//   rve_accuracy [--particles 400] [--seeds 1] [--repeat 3] [--only default]
//                [--no-reference-check] [--detail]   (--detail: error per increment)
//                [--formation laboratory|in_situ]   (laboratory: the formation of the recorded tables)
//                [--increment_solver explicit|static|both] (static: every setting's increments by Newton,
//                 handing over to the setting's explicit DEM on a bond break, labelled [static];
//                 both: each setting twice; the reference stays explicit)
#include "micro/rve.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

using namespace mhbs::micro;

namespace
{
  constexpr int    increments = 10;
  constexpr double d_eps      = 1e-4;

  struct Path
  {
    std::vector<Matrix2>             sigma; // σ_0 .. σ_10
    std::size_t                      intact  = 0;
    int                              elastic = increments; // increments before the first bond break
    std::vector<double>              ms;                   // per increment, one value per repeat
    std::vector<std::vector<double>> each_ms;              // per repeat, the wall time of each increment
    double                           steps     = 0;
    bool                             converged = true;
    std::vector<std::size_t>         breaks;                      // per increment
    int                              answered = 0, fallbacks = 0; // static solver: increments it answered, handed over
    double                           newton = 0;                  // Newton iterations per static increment
  };

  Path run_path(const PeriodicRve &prepared, const RveSpec &spec, int repeats)
  {
    Path path;
    for (int r = 0; r < std::max(1, repeats); ++r)
      {
        PeriodicRve rve(spec, prepared);
        Matrix2     e = Matrix2::Zero();
        e(1, 1)       = d_eps;
        std::vector<Matrix2>     sig{rve.stress()};
        std::vector<std::size_t> breaks;
        double                   steps   = 0;
        bool                     conv    = true;
        int                      elastic = increments, answered = 0, fallbacks = 0;
        double                   newton = 0;
        std::vector<double>      each;
        const auto               t0 = std::chrono::steady_clock::now();
        for (int k = 0; k < increments; ++k)
          {
            const auto ti = std::chrono::steady_clock::now();
            sig.push_back(rve.apply_strain_increment(e));
            each.push_back(1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - ti).count());
            const auto &c = rve.last_increment();
            steps += c.loading_steps + c.relax_steps;
            conv = conv && c.converged;
            answered += c.solved_static, fallbacks += c.fallback != StaticFallback::none;
            newton += c.newton_iterations;
            breaks.push_back(c.breaks);
            if (c.breaks > 0 && elastic == increments)
              elastic = k;
          }
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        path.ms.push_back(1e3 * s / increments);
        path.each_ms.push_back(each);
        path.sigma = sig, path.intact = rve.system().bonds.intact, path.steps = steps / increments;
        path.converged = conv, path.elastic = elastic;
        path.answered = answered, path.fallbacks = fallbacks, path.breaks = breaks;
        path.newton = answered + fallbacks > 0 ? newton / (answered + fallbacks) : 0;
      }
    std::sort(path.ms.begin(), path.ms.end());
    return path;
  }

  /// Best and median over the repeats of the mean wall time of increments 1..n.
  std::pair<double, double> part_ms(const Path &p, int n)
  {
    std::vector<double> m;
    for (const auto &each : p.each_ms)
      {
        double s = 0;
        for (int k = 0; k < n; ++k)
          s += each[k];
        m.push_back(n > 0 ? s / n : 0.0);
      }
    std::sort(m.begin(), m.end());
    return {m.front(), m[m.size() / 2]};
  }

  struct Errors
  {
    double              dsig = 0, end = 0, sig = 0, elastic = 0;
    std::vector<double> per; // ‖Δσ_k − Δσ_k,ref‖ / ‖Δσ_10,ref‖, k = 1..10
  };

  Errors errors(const Path &p, const Path &ref)
  {
    Errors       e;
    const double scale = (ref.sigma[increments] - ref.sigma[0]).norm();
    for (int k = 1; k <= increments; ++k)
      {
        const Matrix2 d = (p.sigma[k] - p.sigma[0]) - (ref.sigma[k] - ref.sigma[0]);
        e.dsig          = std::max(e.dsig, d.norm() / scale);
        e.per.push_back(d.norm() / scale);
        e.sig = std::max(e.sig, (p.sigma[k] - ref.sigma[k]).norm() / ref.sigma[k].norm());
      }
    // The part before the reference's first bond break, against its own change.
    for (int k = 1; k <= ref.elastic; ++k)
      {
        const Matrix2 d = (p.sigma[k] - p.sigma[0]) - (ref.sigma[k] - ref.sigma[0]);
        e.elastic       = std::max(e.elastic, d.norm() / (ref.sigma[ref.elastic] - ref.sigma[0]).norm());
      }
    e.end = ((p.sigma[increments] - p.sigma[0]) - (ref.sigma[increments] - ref.sigma[0])).norm() / scale;
    return e;
  }

  struct Row
  {
    std::string                    label;
    std::function<void(RveSpec &)> set;
  };

  void stress_rule(RveSpec &s, double tol)
  {
    s.relax_rule              = RelaxRule::stress_change;
    s.stress_change_tolerance = tol;
  }
  void ufr_rule(RveSpec &s, double tol)
  {
    s.relax_rule    = RelaxRule::unbalanced_force;
    s.ufr_tolerance = tol;
  }

  std::vector<Row> rows()
  {
    std::vector<Row> r;
    // Every row but "default" states all its increment settings: it starts from
    // no pause on breaks, then sets what it names.
    auto add = [&](std::string l, std::function<void(RveSpec &)> f) {
      r.push_back({std::move(l), [f](RveSpec &s) {
                     s.pause_on_break = false;
                     f(s);
                   }});
    };
    // The old defaults and the rate / ufr sweep.
    add("rate 1, ufr 2e-4 (old default)", [](RveSpec &s) { ufr_rule(s, 2e-4), s.strain_rate = 1; });
    for (double rate : {0.3, 0.1, 0.03})
      add("rate " + std::to_string(rate).substr(0, 4) + ", ufr 2e-4",
          [rate](RveSpec &s) { ufr_rule(s, 2e-4), s.strain_rate = rate; });
    for (double tol : {2e-5, 2e-6})
      add("rate 1, ufr " + std::to_string(tol).substr(0, 8),
          [tol](RveSpec &s) { ufr_rule(s, tol), s.strain_rate = 1; });
    // Stop rule on the stress change.
    for (double tol : {3e-2, 1e-2, 3e-3, 1e-3})
      add("rate 1, stress rule " + std::to_string(tol).substr(0, 5),
          [tol](RveSpec &s) { stress_rule(s, tol), s.strain_rate = 1; });
    // Loading merged with relaxation: slow loading, one check window after it.
    for (double rate : {0.1, 0.03})
      add("merged: rate " + std::to_string(rate).substr(0, 4) + ", stress rule 0.5",
          [rate](RveSpec &s) { stress_rule(s, 0.5), s.strain_rate = rate; });
    // Pause on bond breaks (the cascade at fixed strain).
    for (double rate : {1.0, 0.5, 0.3, 0.1})
      for (double tol : {3e-2, 1e-2, 1e-3})
        add("pause, rate " + std::to_string(rate).substr(0, 4) + ", stress rule " + std::to_string(tol).substr(0, 5),
            [rate, tol](RveSpec &s) { stress_rule(s, tol), s.strain_rate = rate, s.pause_on_break = true; });
    add("pause, rate 0.3, ufr 2e-5",
        [](RveSpec &s) { ufr_rule(s, 2e-5), s.strain_rate = 0.3, s.pause_on_break = true; });
    // Damping and time step around the rate-0.3 stress-rule setting.
    for (double d : {0.5, 0.9})
      add("rate 0.3, stress rule 0.001, damping " + std::to_string(d).substr(0, 3),
          [d](RveSpec &s) { stress_rule(s, 1e-3), s.strain_rate = 0.3, s.base.damping = d; });
    for (double f : {0.3, 0.8})
      add("rate 0.3, stress rule 0.001, dt_safety " + std::to_string(f).substr(0, 3),
          [f](RveSpec &s) { stress_rule(s, 1e-3), s.strain_rate = 0.3, s.base.dt_safety = f; });
    r.push_back({"default", [](RveSpec &) {}});
    return r;
  }

  /// Each setting once per increment solver (static rows labelled [static]).
  std::vector<Row> with_solvers(const std::vector<Row> &rows, const std::vector<IncrementSolver> &solvers)
  {
    std::vector<Row> r;
    for (const Row &row : rows)
      for (IncrementSolver solver : solvers)
        {
          const bool st = solver == IncrementSolver::static_equilibrium;
          r.push_back({row.label + (st ? " [static]" : ""), [set = row.set, solver](RveSpec &s) {
                         set(s);
                         s.increment_solver = solver;
                       }});
        }
    return r;
  }

  std::vector<long> list(const char *a)
  {
    std::string t(a);
    for (char &c : t)
      c = c == ',' ? ' ' : c;
    std::istringstream in(t);
    std::vector<long>  v;
    for (long x; in >> x;)
      v.push_back(x);
    return v;
  }

  RveSpec base_spec(long particles, long seed)
  {
    RveSpec s;
    s.base.sample.particles = particles;
    s.base.sample.seed      = seed;
    s.test_state            = {10e6, 1.0, 900.0};
    s.sigma                 = 1e6;
    return s;
  }

  void print_path(const char *name, const Path &p)
  {
    std::printf("%-34s", name);
    for (int k = 1; k <= increments; ++k)
      std::printf(" %7.4f", 1e-6 * (p.sigma[k](1, 1) - p.sigma[0](1, 1)));
    std::printf("  intact %zu\n", p.intact);
  }
} // namespace

int main(int argc, char **argv)
{
  long                         particles = 400;
  std::vector<long>            seeds{1};
  int                          repeats = 3;
  std::string                  only;
  bool                         check = true, detail = false;
  Formation                    formation = Formation::laboratory; // the formation the recorded tables used
  std::vector<IncrementSolver> solvers{IncrementSolver::explicit_dem};
  for (int a = 1; a < argc; ++a)
    {
      const bool more = a + 1 < argc;
      if (!std::strcmp(argv[a], "--particles") && more)
        particles = std::atol(argv[++a]);
      else if (!std::strcmp(argv[a], "--seeds") && more)
        seeds = list(argv[++a]);
      else if (!std::strcmp(argv[a], "--repeat") && more)
        repeats = std::atoi(argv[++a]);
      else if (!std::strcmp(argv[a], "--only") && more)
        only = argv[++a];
      else if (!std::strcmp(argv[a], "--no-reference-check"))
        check = false;
      else if (!std::strcmp(argv[a], "--detail"))
        detail = true;
      else if (!std::strcmp(argv[a], "--formation") && more)
        formation = !std::strcmp(argv[++a], "in_situ") ? Formation::in_situ : Formation::laboratory;
      else if (!std::strcmp(argv[a], "--increment_solver") && more)
        {
          const std::string v = argv[++a];
          solvers.clear();
          if (v == "explicit" || v == "both")
            solvers.push_back(IncrementSolver::explicit_dem);
          if (v == "static" || v == "both")
            solvers.push_back(IncrementSolver::static_equilibrium);
        }
      else
        {
          std::fprintf(stderr, "usage: rve_accuracy [--particles N] [--seeds 1,2] [--repeat R] [--only LABEL] "
                               "[--no-reference-check] [--detail] [--formation laboratory|in_situ] "
                               "[--increment_solver explicit|static|both]\n");
          return 2;
        }
    }
  // Per seed: the prepared RVE, the reference and its check; then every setting.
  struct Result
  {
    std::vector<Errors> e;                                       // per seed
    std::vector<double> steps, best, median, el_best, el_median; // el: the elastic part
    std::size_t         intact = 0, ref_intact = 0;
    bool                converged = true;
    int                 answered = 0, fallbacks = 0, same_breaks = 0;
    double              newton = 0;
  };
  const std::vector<Row> all = with_solvers(rows(), solvers);
  std::vector<Result>    results(all.size());
  for (long seed : seeds)
    {
      RveSpec spec   = base_spec(particles, seed);
      spec.formation = formation;
      PeriodicRve prepared(spec);
      prepared.prepare();
      std::printf("# %ld disks, seed %ld, %zu bonds, beta %.3f, dt %.3e s, sigma0 = (%.4f, %.4f, %.4f) MPa\n",
                  particles, seed, prepared.system().bonds.size(), prepared.beta(), prepared.system().dt,
                  1e-6 * prepared.stress()(0, 0), 1e-6 * prepared.stress()(1, 1), 1e-6 * prepared.stress()(0, 1));
      RveSpec r = spec;
      ufr_rule(r, 1e-7), r.strain_rate = 0.01, r.max_relax_steps = 2000000;
      const Path ref = run_path(prepared, r, 1);
      std::printf("# d sigma_yy [MPa] after increments 1..10\n");
      print_path("reference (rate 0.01, ufr 1e-7)", ref);
      if (check)
        {
          RveSpec slower = r, tighter = r;
          slower.strain_rate    = 0.003;
          tighter.ufr_tolerance = 1e-9;
          const Path   a = run_path(prepared, slower, 1), b = run_path(prepared, tighter, 1);
          const Errors ea = errors(a, ref), eb = errors(b, ref);
          print_path("slower (rate 0.003, ufr 1e-7)", a);
          print_path("tighter (rate 0.01, ufr 1e-9)", b);
          std::printf("# reference check (elastic part: increments 1..%d): slower e_dsig %.2e (elastic %.2e) e_sig "
                      "%.2e; tighter e_dsig %.2e (elastic %.2e) e_sig %.2e\n",
                      ref.elastic, ea.dsig, ea.elastic, ea.sig, eb.dsig, eb.elastic, eb.sig);
        }
      for (std::size_t k = 0; k < all.size(); ++k)
        {
          if (!only.empty() && all[k].label.find(only) == std::string::npos)
            continue;
          RveSpec s = spec;
          all[k].set(s);
          const Path   p   = run_path(prepared, s, repeats);
          const Errors e   = errors(p, ref);
          Result      &res = results[k];
          res.e.push_back(e), res.steps.push_back(p.steps);
          res.best.push_back(p.ms.front()), res.median.push_back(p.ms[p.ms.size() / 2]);
          const auto el = part_ms(p, ref.elastic);
          res.el_best.push_back(el.first), res.el_median.push_back(el.second);
          res.intact = p.intact, res.ref_intact = ref.intact, res.converged = res.converged && p.converged;
          res.answered += p.answered, res.fallbacks += p.fallbacks, res.newton += p.newton / seeds.size();
          res.same_breaks += p.breaks == ref.breaks;
          if (detail)
            {
              std::printf("#   %-48s seed %ld per increment [%%]:", all[k].label.c_str(), seed);
              for (double x : e.per)
                std::printf(" %.4f", 100 * x);
              std::printf("; breaks per increment (reference):");
              for (std::size_t i = 0; i < p.breaks.size(); ++i)
                std::printf(" %zu(%zu)", p.breaks[i], ref.breaks[i]);
              std::printf("; static %d, handed over %d\n", p.answered, p.fallbacks);
              std::fflush(stdout);
            }
        }
    }
  // The table: the errors of each seed, their maximum, and the cost (means over seeds).
  std::printf("\n| setting | e_dsig [%%] per seed | e_dsig max [%%] | e_end max [%%] | e_sig max [%%] | elastic part "
              "e_dsig max [%%] | steps/incr | ms/incr best | median | elastic part ms/incr best | median | static / "
              "handed over | Newton/incr | seeds with the reference's breaks |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  auto mean = [](const std::vector<double> &v) {
    double s = 0;
    for (double x : v)
      s += x;
    return v.empty() ? 0.0 : s / v.size();
  };
  for (std::size_t k = 0; k < all.size(); ++k)
    {
      const Result &res = results[k];
      if (res.e.empty())
        continue;
      std::string per;
      double      dmax = 0, emax = 0, smax = 0, elmax = 0;
      for (const Errors &e : res.e)
        {
          char b[32];
          std::snprintf(b, sizeof b, "%s%.2f", per.empty() ? "" : " / ", 100 * e.dsig);
          per += b;
          dmax = std::max(dmax, e.dsig), emax = std::max(emax, e.end), smax = std::max(smax, e.sig);
          elmax = std::max(elmax, e.elastic);
        }
      std::printf("| %s | %s | %.2f | %.2f | %.2f | %.1e | %.0f%s | %.2f | %.2f | %.2f | %.2f | %d / %d | %.1f | %d of "
                  "%zu |\n",
                  all[k].label.c_str(), per.c_str(), 100 * dmax, 100 * emax, 100 * smax, 100 * elmax, mean(res.steps),
                  res.converged ? "" : " (cap)", mean(res.best), mean(res.median), mean(res.el_best),
                  mean(res.el_median), res.answered, res.fallbacks, res.newton, res.same_breaks, res.e.size());
    }
}
