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
    void points(std::ostringstream &o, const Particles &p)
    {
      o << "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
      for (std::size_t k = 0; k < p.size(); ++k)
        o << p.x[k] << ' ' << p.y[k] << " 0\n";
      o << "</DataArray></Points>\n";
    }
    void footer(std::ostringstream &o) { o << "</Piece>\n</PolyData>\n</VTKFile>\n"; }
  } // namespace

  std::string particles_vtp(const DemSystem &sys)
  {
    const Particles   &p = sys.particles;
    std::ostringstream o;
    header(o, p.size(), "Verts", p.size());
    o << "<PointData Scalars=\"radius\">\n<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
    for (double r : p.r)
      o << r << '\n';
    o << "</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < p.size(); ++k)
      o << p.vx[k] << ' ' << p.vy[k] << " 0\n";
    o << "</DataArray>\n<DataArray type=\"Float64\" Name=\"rotation\" format=\"ascii\">\n";
    for (double t : p.theta)
      o << t << '\n';
    o << "</DataArray>\n</PointData>\n";
    points(o, p);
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

  std::string bonds_vtp(const DemSystem &sys)
  {
    const Bonds       &b = sys.bonds;
    std::ostringstream o;
    header(o, sys.particles.size(), "Lines", b.size());
    points(o, sys.particles);
    o << "<CellData Scalars=\"state\">\n<DataArray type=\"Int32\" Name=\"state\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < b.size(); ++k)
      o << static_cast<int>(b.mode[k]) << '\n';
    o << "</DataArray>\n<DataArray type=\"Float64\" Name=\"Fn\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < b.size(); ++k)
      o << b.state[k].Fn << '\n';
    o << "</DataArray>\n</CellData>\n<Lines><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < b.size(); ++k)
      o << b.i[k] << ' ' << b.j[k] << '\n';
    o << "</DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < b.size(); ++k)
      o << 2 * (k + 1) << '\n';
    o << "</DataArray></Lines>\n";
    footer(o);
    return o.str();
  }
} // namespace mhbs::micro::dem
