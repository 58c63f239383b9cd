// TetGen .node / .ele reader (https://wias-berlin.de/software/tetgen/fformats.html).
// .node: "<#points> <dimension=3> <#attributes> <#boundary markers 0|1>", then
//        "<index> <x> <y> <z> [attributes] [marker]"; .ele: "<#tets> <nodes per tet 4|10>
// <#attributes>", then "<index> <n1> <n2> <n3> <n4> [...]". '#' starts a comment. Indices start
// at 0 or 1, as the first point of the .node file says.

#include "solver/io/mesh_file.h"
#include "solver/io/text_reader.h"

namespace hapfem::io {

MeshFileData ReadTetgen(const std::filesystem::path& path) {
  std::filesystem::path node_path = path, ele_path = path;
  node_path.replace_extension(".node");
  ele_path.replace_extension(".ele");

  MeshFileData data;
  TextReader nodes = TextReader::Open(node_path, '#');
  nodes.RequireLine("the header '<#points> <dimension> <#attributes> <#markers>'", 2);
  const long long num_points = nodes.Integer(0, "the number of points");
  if (num_points < 1) nodes.Fail("a positive number of points");
  if (nodes.Integer(1, "the dimension") != 3) nodes.Fail("dimension 3");
  long long first_index = 0;
  for (long long i = 0; i < num_points; ++i) {
    nodes.RequireLine("a point line '<index> <x> <y> <z>'", 4);
    const long long index = nodes.Integer(0, "point index");
    if (i == 0) first_index = index;
    if (index != first_index + i || (first_index != 0 && first_index != 1)) {
      nodes.FailWith("point index " + std::to_string(index) + ": expected " +
                     std::to_string(i == 0 ? 0 : first_index + i) +
                     " (points are numbered consecutively from 0 or 1)");
    }
    data.positions.emplace_back(nodes.Real(1, "x coordinate"), nodes.Real(2, "y coordinate"),
                                nodes.Real(3, "z coordinate"));
    data.node_lines.push_back(nodes.line_number());
  }

  TextReader ele = TextReader::Open(ele_path, '#');
  ele.RequireLine("the header '<#tetrahedra> <nodes per tetrahedron> <#attributes>'", 2);
  const long long num_tets = ele.Integer(0, "the number of tetrahedra");
  const long long per_tet = ele.Integer(1, "nodes per tetrahedron");
  if (per_tet != 4 && per_tet != 10) ele.Fail("4 or 10 nodes per tetrahedron");
  for (long long t = 0; t < num_tets; ++t) {
    ele.RequireLine("a tetrahedron line '<index> <n1> <n2> <n3> <n4>'");
    ele.RequireTokens(1 + per_tet, std::to_string(per_tet) + " node indices after the index");
    Tet tet;
    for (int k = 0; k < 4; ++k) {
      const long long v = ele.Integer(1 + k, "node index");
      if (v < first_index || v >= first_index + num_points) {
        ele.FailWith("node index " + std::to_string(v) + " out of range [" +
                     std::to_string(first_index) + ", " + std::to_string(first_index + num_points) +
                     ")");
      }
      tet[k] = static_cast<int32_t>(v - first_index);
    }
    data.tets.push_back(tet);
    data.tet_lines.push_back(ele.line_number());
  }
  data.node_source = nodes.source();
  data.tet_source = ele.source();
  return data;
}

}  // namespace hapfem::io
