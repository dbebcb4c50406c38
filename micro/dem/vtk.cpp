#include "micro/dem/vtk.h"

#include <sstream>

namespace mhbs::micro::dem
{
  namespace
  {
    void header(std::ostringstream &o, std::size_t points, const char *cells, std::size_t ncells)
    {
      o.precision(9);
      o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
        << "<PolyData>\n<Piece NumberOfPoints=\"" << points << "\" NumberOfVerts=\""
        << (std::string(cells) == "Verts" ? ncells : 0) << "\" NumberOfLines=\""
        << (std::string(cells) == "Lines" ? ncells : 0) << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
    }
    // Disks are listed by their original number (Particles::id), whatever
    // order the engine keeps them in: `at[q]` is the current index of disk q.
    void points(std::ostringstream &o, const Particles &p, const std::vector<std::uint32_t> &at)
    {
      o << "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
      for (const std::uint32_t k : at)
        o << p.x[k] << ' ' << p.y[k] << " 0\n";
      o << "</DataArray></Points>\n";
    }
    void footer(std::ostringstream &o) { o << "</Piece>\n</PolyData>\n</VTKFile>\n"; }
  } // namespace

  template <class Cell>
  std::string particles_vtp(const System<Cell> &sys)
  {
    const Particles                 &p  = sys.particles;
    const std::vector<std::uint32_t> at = p.current_index();
    std::ostringstream               o;
    header(o, p.size(), "Verts", p.size());
    o << "<PointData Scalars=\"radius\">\n<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
    for (const std::uint32_t k : at)
      o << p.r[k] << '\n';
    o << "</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (const std::uint32_t k : at)
      o << p.vx[k] << ' ' << p.vy[k] << " 0\n";
    o << "</DataArray>\n<DataArray type=\"Float64\" Name=\"rotation\" format=\"ascii\">\n";
    for (const std::uint32_t k : at)
      o << p.theta[k] << '\n';
    o << "</DataArray>\n</PointData>\n";
    points(o, p, at);
    o << "<Verts><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < p.size(); ++k)
      o << k << '\n';
    o << "</DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < p.size(); ++k)
      o << k + 1 << '\n';
    o << "</DataArray></Verts>\n";
    footer(o);
    return o.str();
  }

  template <class Cell>
  std::string bonds_vtp(const System<Cell> &sys)
  {
    const Bonds       &b = sys.bonds;
    std::ostringstream o;
    const Particles   &p = sys.particles;
    header(o, p.size(), "Lines", b.size());
    points(o, p, p.current_index());
    o << "<CellData Scalars=\"state\">\n<DataArray type=\"Int32\" Name=\"state\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < b.size(); ++k)
      o << static_cast<int>(b.mode[k]) << '\n';
    o << "</DataArray>\n<DataArray type=\"Float64\" Name=\"Fn\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < b.size(); ++k)
      o << b.state[k].Fn << '\n';
    o << "</DataArray>\n</CellData>\n<Lines><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < b.size(); ++k)
      o << p.original_id(b.i[k]) << ' ' << p.original_id(b.j[k]) << '\n';
    o << "</DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < b.size(); ++k)
      o << 2 * (k + 1) << '\n';
    o << "</DataArray></Lines>\n";
    footer(o);
    return o.str();
  }

  template std::string particles_vtp(const DemSystem &);
  template std::string particles_vtp(const PeriodicSystem &);
  template std::string bonds_vtp(const DemSystem &);
  template std::string bonds_vtp(const PeriodicSystem &);
} // namespace mhbs::micro::dem
