// Disk particles in structure-of-arrays storage. Plain vectors only, so a whole
// sample is copied, saved and restored by copying this struct.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mhbs::micro::dem
{
  struct Particles
  {
    // Kinematics (SI: m, m/s, rad, rad/s).
    std::vector<double> x, y, vx, vy, theta, omega;
    // Resultant force [N/m] and torque [N] of the current step.
    std::vector<double> fx, fy, torque;
    // Radius, mass per unit thickness [kg/m] (after density scaling), inverses.
    std::vector<double> r, mass, inv_mass, inv_inertia;
    /// Original number of each disk (its order of add()): permute() reorders the
    /// arrays for memory locality, outputs list the disks by this number. Empty
    /// (e.g. arrays filled by hand) means the identity.
    std::vector<std::uint32_t> id;

    std::size_t size() const { return x.size(); }

    /// Adds a disk of radius r and (scaled) density rho [kg/m³] at rest.
    void add(double px, double py, double radius, double rho)
    {
      x.push_back(px), y.push_back(py);
      vx.push_back(0), vy.push_back(0), theta.push_back(0), omega.push_back(0);
      fx.push_back(0), fy.push_back(0), torque.push_back(0);
      r.push_back(radius);
      const double m = rho * M_PI * radius * radius;
      mass.push_back(m), inv_mass.push_back(1.0 / m);
      inv_inertia.push_back(2.0 / (m * radius * radius)); // I = m r²/2
      if (id.size() + 1 == x.size())
        id.push_back(static_cast<std::uint32_t>(id.size()));
    }

    /// Original number of particle k.
    std::uint32_t original_id(std::size_t k) const
    {
      return id.size() == size() ? id[k] : static_cast<std::uint32_t>(k);
    }

    /// Current index of every original number: where[original_id(k)] = k.
    std::vector<std::uint32_t> current_index() const
    {
      std::vector<std::uint32_t> where(size());
      for (std::size_t k = 0; k < size(); ++k)
        where[original_id(k)] = static_cast<std::uint32_t>(k);
      return where;
    }

    /// Rescales every mass by `factor` (density scaling for quasi-static runs).
    void scale_density(double factor)
    {
      for (std::size_t i = 0; i < size(); ++i)
        {
          mass[i] *= factor;
          inv_mass[i] /= factor;
          inv_inertia[i] /= factor;
        }
    }

    /// Reorders the particles: new particle k is old particle order[k] (every
    /// array, the original numbers `id` included).
    void permute(const std::vector<std::uint32_t> &order)
    {
      if (id.size() != size())
        {
          id.resize(size());
          for (std::size_t k = 0; k < size(); ++k)
            id[k] = static_cast<std::uint32_t>(k);
        }
      std::vector<double> b(order.size());
      for (std::vector<double> *a :
           {&x, &y, &vx, &vy, &theta, &omega, &fx, &fy, &torque, &r, &mass, &inv_mass, &inv_inertia})
        {
          for (std::size_t k = 0; k < order.size(); ++k)
            b[k] = (*a)[order[k]];
          a->swap(b);
        }
      std::vector<std::uint32_t> c(order.size());
      for (std::size_t k = 0; k < order.size(); ++k)
        c[k] = id[order[k]];
      id.swap(c);
    }
  };
} // namespace mhbs::micro::dem
