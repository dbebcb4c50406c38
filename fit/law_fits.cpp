#include "fit/law_fits.h"

#include "fit/least_squares.h"
#include "micro/input_error.h"
#include "micro/input_text.h"

#include <boost/math/distributions/fisher_f.hpp>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

namespace mhbs::fit
{
  namespace
  {
    /// Rows whose S_MH differ by less than this are one saturation (a campaign's
    /// measured S_MH scatter by ~1e-12 about its target): one state, one curve.
    constexpr double saturation_group_tolerance = 0.005;

    double quantity_of(const CampaignRecord &r, const std::string &q)
    {
      return q == "E50" ? r.E50 : q == "c" ? r.c : r.phi;
    }

    /// c and φ belong to a peak line over σ3': the rows of one line repeat them.
    bool same_strength_line(const CampaignRecord &a, const CampaignRecord &b, const std::string &q)
    {
      return q != "E50" && a.seed == b.seed && a.state.hydrate.sigma_w == b.state.hydrate.sigma_w &&
             a.state.hydrate.T == b.state.hydrate.T && a.state.hydrate.rho == b.state.hydrate.rho &&
             a.state.S_MH == b.state.S_MH && quantity_of(a, q) == quantity_of(b, q);
    }

    /// Rows of one state: the seeds are its replicates (E50 per σ3', c and φ per line).
    bool same_state(const CampaignRecord &a, const CampaignRecord &b, const std::string &q)
    {
      return a.state.hydrate.sigma_w == b.state.hydrate.sigma_w && a.state.hydrate.T == b.state.hydrate.T &&
             a.state.hydrate.rho == b.state.hydrate.rho &&
             std::abs(a.state.S_MH - b.state.S_MH) < saturation_group_tolerance &&
             (q != "E50" || a.state.sigma3 == b.state.sigma3);
    }

    /// The fit against the seed scatter (LawFit::states … lack_of_fit_p) from the
    /// points `y` and their residuals `e` = law − y.
    void seed_scatter_statistics(LawFit &f, const std::vector<const CampaignRecord *> &rows,
                                 const std::vector<double> &y, const std::vector<double> &e)
    {
      std::vector<int> state(rows.size());
      std::vector<int> first; // a row of each state
      for (std::size_t i = 0; i < rows.size(); ++i)
        {
          auto g   = std::find_if(first.begin(), first.end(),
                                  [&](int r) { return same_state(*rows[std::size_t(r)], *rows[i], f.quantity); });
          state[i] = int(g - first.begin());
          if (g == first.end())
            first.push_back(int(i));
        }
      const std::size_t   m = first.size(), n = rows.size(), p = f.names.size();
      std::vector<double> count(m), y_mean(m), e_mean(m);
      for (std::size_t i = 0; i < n; ++i)
        count[std::size_t(state[i])] += 1, y_mean[std::size_t(state[i])] += y[i], e_mean[std::size_t(state[i])] += e[i];
      for (std::size_t g = 0; g < m; ++g)
        y_mean[g] /= count[g], e_mean[g] /= count[g];
      double y_grand = 0;
      for (std::size_t g = 0; g < m; ++g)
        y_grand += y_mean[g] / m;
      // Pure error of the points (about their state's mean) and of the residuals;
      // SS_res = SS_pe(e) + SS_lof exactly, even where the law varies within a state.
      double ss_pe_y = 0, ss_tot_y = 0, ss_pe = 0, ss_lof = 0, mean_y = 0;
      for (std::size_t i = 0; i < n; ++i)
        mean_y += y[i] / n;
      for (std::size_t i = 0; i < n; ++i)
        {
          const std::size_t g = std::size_t(state[i]);
          ss_pe_y += (y[i] - y_mean[g]) * (y[i] - y_mean[g]), ss_tot_y += (y[i] - mean_y) * (y[i] - mean_y);
          ss_pe += (e[i] - e_mean[g]) * (e[i] - e_mean[g]);
        }
      double ss_means = 0, ss_res_means = 0, noise_means = 0;
      for (std::size_t g = 0; g < m; ++g)
        {
          ss_lof += count[g] * e_mean[g] * e_mean[g];
          ss_means += (y_mean[g] - y_grand) * (y_mean[g] - y_grand), ss_res_means += e_mean[g] * e_mean[g];
        }
      f.states = int(m);
      if (n <= m || m <= p || !(ss_tot_y > 0) || !(ss_means > 0))
        return;                                     // no replicates, or no more states than constants
      const double s2_pe = ss_pe_y / double(n - m); // pure-error variance of one point
      for (std::size_t g = 0; g < m; ++g)
        noise_means += s2_pe / count[g];
      f.r2_ceiling        = 1 - ss_pe_y / ss_tot_y;
      f.r2_means          = 1 - ss_res_means / ss_means;
      f.r2_means_expected = 1 - double(m - p) / double(m) * noise_means / ss_means;
      if (ss_pe > 0)
        {
          const double d1 = double(m - p), d2 = double(n - m);
          f.lack_of_fit_F = (ss_lof / d1) / (ss_pe / d2);
          f.lack_of_fit_p = boost::math::cdf(boost::math::complement(boost::math::fisher_f(d1, d2), f.lack_of_fit_F));
        }
    }
  } // namespace

  std::vector<LawFit> fit_laws(const std::vector<CampaignRecord> &records, MacroLawConstants &k,
                               const std::vector<std::string> &also_free)
  {
    std::string allowed;
    for (const auto &spec : laws())
      for (const auto &g : spec.given)
        allowed += std::string(allowed.empty() ? "" : ", ") + g.first;
    for (const auto &name : also_free)
      if (std::none_of(laws().begin(), laws().end(), [&](const Law &l) {
            return std::any_of(l.given.begin(), l.given.end(), [&](const auto &g) { return name == g.first; });
          }))
        throw InputError("fit/free", "'" + name + "'", "allowed: constants a law takes as given (" + allowed + ")");
    for (const auto &r : records)
      if (!(r.state.S_MH > k.S_MH0))
        throw InputError("campaign S_MH", to_string_exact(r.state.S_MH),
                         "allowed: S_MH > S_MH0 = " + to_string_exact(k.S_MH0) + " on every row");
    std::vector<LawFit> fits;
    for (const auto &spec : laws())
      {
        std::vector<const CampaignRecord *> rows;
        // One point per strength line, so that the standard errors of the c and φ
        // laws count independent measurements, not the σ3' rows that repeat them.
        for (const auto &r : records)
          if (std::isfinite(quantity_of(r, spec.quantity)) &&
              std::none_of(rows.begin(), rows.end(),
                           [&](const CampaignRecord *o) { return same_strength_line(*o, r, spec.quantity); }))
            rows.push_back(&r);
        // The law's fitted constants, and those of its given ones asked for.
        auto free = spec.constants;
        for (const auto &g : spec.given)
          if (std::find(also_free.begin(), also_free.end(), g.first) != also_free.end())
            free.push_back(g);
        const int np = int(free.size());
        if (int(rows.size()) <= np)
          continue; // not enough data for this law
        // Residuals relative to the mean magnitude: constants of very different
        // size (A3 ~ 1e3, A4 ~ 0.3) then meet a well-scaled problem.
        double scale = 0;
        for (const auto *r : rows)
          scale += std::abs(quantity_of(*r, spec.quantity)) / rows.size();
        scale      = scale > 0 ? scale : 1.0;
        auto model = [&](const Eigen::VectorXd &p, const CampaignRecord &r) {
          MacroLawConstants kk = k;
          for (int j = 0; j < np; ++j)
            kk.*(free[j].second) = p[j];
          return spec.value(r.state, kk);
        };
        Eigen::VectorXd p0(np);
        for (int j = 0; j < np; ++j)
          p0[j] = k.*(free[j].second);
        const auto res = levenberg_marquardt(
            [&](const Eigen::VectorXd &p, int i) {
              return (model(p, *rows[i]) - quantity_of(*rows[i], spec.quantity)) / scale;
            },
            int(rows.size()), p0);

        LawFit f;
        f.law = spec.key, f.quantity = spec.quantity, f.points = int(rows.size()), f.converged = res.converged;
        f.paper                  = spec.paper;
        double              mean = 0, ss_res = 0, ss_tot = 0;
        std::vector<double> y, e;
        for (const auto *r : rows)
          mean += quantity_of(*r, spec.quantity) / rows.size();
        for (const auto *r : rows)
          {
            y.push_back(quantity_of(*r, spec.quantity)), e.push_back(model(res.params, *r) - y.back());
            ss_res += e.back() * e.back(), ss_tot += (y.back() - mean) * (y.back() - mean);
          }
        f.r2   = ss_tot > 0 ? 1 - ss_res / ss_tot : 1.0;
        f.rmse = std::sqrt(ss_res / rows.size());
        for (int j = 0; j < np; ++j)
          {
            f.names.push_back(free[j].first);
            f.values.push_back(res.params[j]);
            f.standard_errors.push_back(res.standard_error[j]);
            k.*(free[j].second) = res.params[j];
          }
        seed_scatter_statistics(f, rows, y, e);
        fits.push_back(f);
      }
    return fits;
  }

  namespace
  {
    const char *columns[] = {"sigma_w", "T", "rho", "S_MH", "sigma3", "E50", "c", "phi"};
    const char *units[]   = {"Pa", "degC", "kg/m^3", "-", "Pa", "Pa", "Pa", "deg"};
  } // namespace

  std::string campaign_table_header()
  {
    std::string h;
    for (int i = 0; i < 8; ++i)
      h += std::string(i ? "," : "") + columns[i] + "[" + units[i] + "]";
    return h + ",seed[-]\n";
  }

  std::string campaign_table_row(const CampaignRecord &r)
  {
    std::ostringstream o;
    o << std::setprecision(17) << r.state.hydrate.sigma_w << ',' << r.state.hydrate.T << ',' << r.state.hydrate.rho
      << ',' << r.state.S_MH << ',' << r.state.sigma3 << ',' << r.E50 << ',' << r.c << ',' << r.phi << ',' << r.seed
      << '\n';
    return o.str();
  }

  std::vector<CampaignRecord> read_campaign_table(const std::string &path)
  {
    int                         lineno = 0;
    std::map<std::string, int>  col;
    std::vector<CampaignRecord> out;
    auto                        where = [&]() { return path + ":" + std::to_string(lineno) + ": "; };
    for (const std::string &line : read_text_lines(path, "campaign table"))
      {
        ++lineno;
        if (line.empty() || line[0] == '#')
          continue;
        std::vector<std::string> cells;
        std::stringstream        ls(line);
        std::string              cell;
        while (std::getline(ls, cell, ','))
          cells.push_back(cell);
        if (col.empty())
          {
            for (std::size_t i = 0; i < cells.size(); ++i)
              col[cells[i].substr(0, cells[i].find('['))] = int(i);
            for (const char *c : columns)
              if (!col.count(c))
                {
                  const std::string header = campaign_table_header();
                  throw InputError(where() + "missing column '" + c +
                                   "'; allowed header: " + header.substr(0, header.size() - 1));
                }
            continue;
          }
        // State columns: numbers; measured quantities: numbers, or nan/empty where
        // the row does not carry them (c, phi of a single test).
        double v[8];
        for (int i = 0; i < 8; ++i)
          {
            const std::size_t  k       = std::size_t(col[columns[i]]);
            const std::string &s       = k < cells.size() ? cells[k] : std::string();
            const bool         state   = i < 5;
            const bool         missing = s.empty() || s == "nan" || s == "NaN";
            if (missing && !state)
              v[i] = NAN;
            else if (missing || !parse_decimal(s, v[i]))
              throw InputError(where() + "column " + columns[i] + " = '" + s + "': allowed: a decimal number" +
                               (state ? "" : ", nan or empty"));
          }
        CampaignRecord r;
        r.state.hydrate = {v[0], v[1], v[2]};
        r.state.S_MH    = v[3];
        r.state.sigma3  = v[4];
        r.E50 = v[5], r.c = v[6], r.phi = v[7];
        if (const auto it = col.find("seed"); it != col.end())
          {
            const std::string &s = std::size_t(it->second) < cells.size() ? cells[std::size_t(it->second)] : "";
            double             seed;
            if (!parse_decimal(s, seed) || !(seed >= 0 && seed < 2147483648.0) || seed != std::floor(seed))
              throw InputError(where() + "column seed = '" + s + "': allowed: an integer 0 ... 2147483647");
            r.seed = long(seed);
          }
        micro::checked_hydrate_properties(r.state.hydrate,
                                          {where() + "column sigma_w", where() + "column T", where() + "column rho"});
        if (!(r.state.S_MH > 0 && r.state.S_MH < 1))
          throw InputError(where() + "column S_MH", to_string_exact(r.state.S_MH), "allowed: 0 < S_MH < 1");
        if (!(r.state.sigma3 >= 0))
          throw InputError(where() + "column sigma3", to_string_exact(r.state.sigma3), "allowed: sigma3 >= 0 Pa");
        out.push_back(r);
      }
    if (out.empty())
      throw InputError("campaign table '" + path + "' has no data rows");
    return out;
  }

  std::string law_curves_csv(const MacroLawConstants &k, const std::vector<LawFit> &fits,
                             const std::vector<CampaignRecord> &records, int points)
  {
    struct Group
    {
      double first, sum = 0;
      int    n = 0;
    };
    std::vector<Group>  groups;
    std::vector<double> sigma3;
    double              sigma_w_min = INFINITY, sigma_w_max = -INFINITY;
    for (const auto &r : records)
      {
        auto g = std::find_if(groups.begin(), groups.end(), [&](const Group &q) {
          return std::abs(q.first - r.state.S_MH) < saturation_group_tolerance;
        });
        if (g == groups.end())
          g = groups.insert(groups.end(), Group{r.state.S_MH});
        g->sum += r.state.S_MH, ++g->n;
        if (std::find(sigma3.begin(), sigma3.end(), r.state.sigma3) == sigma3.end())
          sigma3.push_back(r.state.sigma3);
        sigma_w_min = std::min(sigma_w_min, r.state.hydrate.sigma_w);
        sigma_w_max = std::max(sigma_w_max, r.state.hydrate.sigma_w);
      }
    std::sort(sigma3.begin(), sigma3.end());
    std::vector<MacroState> at; // none without records: the header alone
    for (const auto &g : groups)
      for (double s3 : sigma3)
        {
          MacroState st;
          st.hydrate = records.front().state.hydrate, st.S_MH = g.sum / g.n, st.sigma3 = s3;
          at.push_back(st);
        }
    std::ostringstream o;
    o << std::setprecision(10) << "law,quantity[Pa or deg],S_MH[-],sigma_w[Pa],sigma3[Pa],value\n";
    for (const auto &f : fits)
      for (MacroState s : at)
        for (int i = 0; i < points; ++i)
          {
            s.hydrate.sigma_w = sigma_w_min + (sigma_w_max - sigma_w_min) * i / std::max(points - 1, 1);
            o << f.law << ',' << f.quantity << ',' << s.S_MH << ',' << s.hydrate.sigma_w << ',' << s.sigma3 << ','
              << law(f.law).value(s, k) << '\n';
          }
    return o.str();
  }

  std::string surrogate_prm(const MacroLawConstants &k, const std::vector<LawFit> &fits, const std::string &source)
  {
    std::ostringstream o;
    o << std::setprecision(10) << "# Macroscopic-law constants fitted by `mhbs fit` from " << source << "\n";
    for (const auto &f : fits)
      {
        o << "#   " << f.law << " (" << f.quantity << "): R^2 = " << f.r2 << ", RMSE = " << f.rmse << ", " << f.points
          << " points" << (f.converged ? "" : ", NOT converged");
        if (std::isfinite(f.r2_means))
          o << "; R^2 of the " << f.states << " state means = " << f.r2_means
            << ", lack of fit p = " << f.lack_of_fit_p;
        o << "\n";
      }
    o << "# Use: mhbs surrogate "
      << "this.prm ... or mhbs wellbore case.prm this.prm\n";
    o << "subsection laws\n  set S_MH0 = " << k.S_MH0 << "\n";
    // The surrogate's law per quantity: the best converged fit (highest R²) of
    // the laws that carry the state's T and ρ (Eqs 12, 14, 16 and the
    // alternatives; Eqs 8, 10a, 10b hold at the paper's T and ρ only).
    for (const auto &[key, quantity] : {std::pair{"E50_law", "E50"}, {"c_law", "c"}, {"phi_law", "phi"}})
      {
        const LawFit *best = nullptr;
        for (const auto &f : fits)
          if (f.quantity == quantity && f.converged && f.law != "eq8" && f.law != "eq10a" && f.law != "eq10b" &&
              (!best || f.r2 > best->r2))
            best = &f;
        if (best)
          o << "  set " << key << " = " << best->law << "   # R^2 = " << best->r2 << "\n";
      }
    for (const auto &f : fits)
      for (std::size_t j = 0; j < f.names.size(); ++j)
        o << "  set " << f.names[j] << " = " << f.values[j] << "   # ± " << f.standard_errors[j] << " (" << f.law
          << ")\n";
    for (const auto &f : fits)
      for (const auto &[name, member] : law(f.law).given)
        if (std::find(f.names.begin(), f.names.end(), name) == f.names.end()) // not freed (fit/free)
          o << "  set " << name << " = " << k.*member << "   # given (" << f.law << ")\n";
    o << "end\n";
    return o.str();
  }
} // namespace mhbs::fit
