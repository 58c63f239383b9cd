#include "solver/io/vtu_writer.h"

#include <fstream>

#include "solver/io/input_error.h"

namespace hapfem::io {
namespace {

constexpr int kVtkTetra = 10;  // VTK cell type of a linear tetrahedron

void WriteVectors(std::ofstream& out, const Eigen::VectorXd& v) {
  for (Eigen::Index i = 0; i < v.size(); i += 3) {
    out << v[i] << ' ' << v[i + 1] << ' ' << v[i + 2] << '\n';
  }
}

}  // namespace

void WriteVtu(const std::filesystem::path& path, const TetMesh& mesh,
              const Eigen::VectorXd& positions_m, const std::vector<VtuPointField>& fields) {
  std::ofstream out(path);
  if (!out) ThrowInputError(path.string(), 0, "cannot open for writing");
  out.precision(9);
  out << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
      << "<UnstructuredGrid>\n"
      << "<Piece NumberOfPoints=\"" << mesh.num_nodes() << "\" NumberOfCells=\"" << mesh.num_tets()
      << "\">\n";
  out << "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  WriteVectors(out, positions_m);
  out << "</DataArray>\n</Points>\n";
  out << "<Cells>\n<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const Tet& t : mesh.tets()) out << t[0] << ' ' << t[1] << ' ' << t[2] << ' ' << t[3] << '\n';
  out << "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n";
  for (int t = 1; t <= mesh.num_tets(); ++t) out << 4 * t << '\n';
  out << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (int t = 0; t < mesh.num_tets(); ++t) out << kVtkTetra << '\n';
  out << "</DataArray>\n</Cells>\n";
  if (!fields.empty()) {
    out << "<PointData Vectors=\"" << fields.front().name << "\">\n";
    for (const VtuPointField& f : fields) {
      out << "<DataArray type=\"Float64\" Name=\"" << f.name
          << "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
      WriteVectors(out, *f.values);
      out << "</DataArray>\n";
    }
    out << "</PointData>\n";
  }
  out << "</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  if (!out) ThrowInputError(path.string(), 0, "write failed");
}

}  // namespace hapfem::io
