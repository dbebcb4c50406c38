#include "fit/law_fits.h"

#include "fit/least_squares.h"
#include "micro/input_error.h"
#include "micro/input_text.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

namespace mhbs::fit
{
  namespace
  {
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
  } // namespace

  std::vector<LawFit> fit_laws(const std::vector<CampaignRecord> &records, MacroLawConstants &k)
  {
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
        const int np = int(spec.constants.size());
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
            kk.*(spec.constants[j].second) = p[j];
          return spec.value(r.state, kk);
        };
        Eigen::VectorXd p0(np);
        for (int j = 0; j < np; ++j)
          p0[j] = k.*(spec.constants[j].second);
        const auto res = levenberg_marquardt(
            [&](const Eigen::VectorXd &p, int i) {
              return (model(p, *rows[i]) - quantity_of(*rows[i], spec.quantity)) / scale;
            },
            int(rows.size()), p0);

        LawFit f;
        f.law = spec.key, f.quantity = spec.quantity, f.points = int(rows.size()), f.converged = res.converged;
        f.paper     = spec.paper;
        double mean = 0, ss_res = 0, ss_tot = 0;
        for (const auto *r : rows)
          mean += quantity_of(*r, spec.quantity) / rows.size();
        for (const auto *r : rows)
          {
            const double y = quantity_of(*r, spec.quantity), e = model(res.params, *r) - y;
            ss_res += e * e, ss_tot += (y - mean) * (y - mean);
          }
        f.r2   = ss_tot > 0 ? 1 - ss_res / ss_tot : 1.0;
        f.rmse = std::sqrt(ss_res / rows.size());
        for (int j = 0; j < np; ++j)
          {
            f.names.push_back(spec.constants[j].first);
            f.values.push_back(res.params[j]);
            f.standard_errors.push_back(res.standard_error[j]);
            k.*(spec.constants[j].second) = res.params[j];
          }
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
        auto g = std::find_if(groups.begin(), groups.end(),
                              [&](const Group &q) { return std::abs(q.first - r.state.S_MH) < 0.005; });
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
      o << "#   " << f.law << " (" << f.quantity << "): R^2 = " << f.r2 << ", RMSE = " << f.rmse << ", " << f.points
        << " points" << (f.converged ? "" : ", NOT converged") << "\n";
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
        o << "  set " << name << " = " << k.*member << "   # given (" << f.law << ")\n";
    o << "end\n";
    return o.str();
  }
} // namespace mhbs::fit
