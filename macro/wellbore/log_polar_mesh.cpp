// The quarter annulus a ≤ r ≤ R, 0 ≤ θ ≤ 90°: a rectangle in (ln r, θ) mapped to
// the annulus and refined on a log-polar manifold, so that radial grading is
// geometric toward the wall, cells stay square-ish and circles are exact.
#include "macro/wellbore/problem.h"

#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>

namespace mhbs::macro::wellbore
{
  Point<dim> LogPolarManifold::pull_back(const Point<dim> &x) const
  {
    return Point<dim>(std::log(x.norm()), std::atan2(x[1], x[0]));
  }

  Point<dim> LogPolarManifold::push_forward(const Point<dim> &c) const
  {
    const double r = std::exp(c[0]);
    return Point<dim>(r * std::cos(c[1]), r * std::sin(c[1]));
  }

  DerivativeForm<1, dim, dim> LogPolarManifold::push_forward_gradient(const Point<dim> &c) const
  {
    const double                r = std::exp(c[0]), ct = std::cos(c[1]), st = std::sin(c[1]);
    DerivativeForm<1, dim, dim> d;
    d[0][0] = r * ct, d[0][1] = -r * st;
    d[1][0] = r * st, d[1][1] = r * ct;
    return d;
  }

  std::unique_ptr<Manifold<dim, dim>> LogPolarManifold::clone() const { return std::make_unique<LogPolarManifold>(); }

  void make_quarter_annulus(parallel::distributed::Triangulation<dim> &tria, const LogPolarManifold &manifold, double a,
                            double R, unsigned angular_cells, unsigned refinements)
  {
    // Cells of aspect ratio ~1 in (ln r, θ): as many radial cells as ln(R/a)/Δθ.
    const double       dtheta = 0.5 * M_PI / angular_cells;
    const unsigned     n_r    = std::max(1u, unsigned(std::lround(std::log(R / a) / dtheta)));
    Triangulation<dim> coarse;
    GridGenerator::subdivided_hyper_rectangle(coarse, {n_r, angular_cells}, Point<dim>(std::log(a), 0.0),
                                              Point<dim>(std::log(R), 0.5 * M_PI), true);
    GridTools::transform([&manifold](const Point<dim> &c) { return manifold.push_forward(c); }, coarse);
    tria.copy_triangulation(coarse);
    tria.set_all_manifold_ids(0);
    tria.set_manifold(0, manifold);
    tria.refine_global(refinements);
  }
} // namespace mhbs::macro::wellbore
