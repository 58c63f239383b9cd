// Gmsh .msh reader, ASCII formats 2.2 and 4.1 (https://gmsh.info/doc/texinfo/gmsh.html,
// "MSH file format"). Keeps 4-node tetrahedra (type 4) and the corners of 10-node ones
// (type 11) with their physical group; skips every other element type and section.

#include <cstdint>
#include <unordered_map>

#include "solver/io/mesh_file.h"
#include "solver/io/text_reader.h"

namespace hapfem::io {
namespace {

constexpr int kTet4 = 4;
constexpr int kTet10 = 11;

enum class Version { k2, k41 };

struct GmshContent {
  std::vector<Vec3> positions;
  std::vector<long long> node_tags;
  std::vector<int> node_lines;
  std::vector<std::array<long long, 4>> tet_tags;  // node tags, resolved at the end
  std::vector<int> tet_lines;
  std::vector<int> tet_physical_groups;
  std::unordered_map<long long, int> volume_physical_group;  // 4.1 $Entities: volume -> group
  bool has_nodes = false;
  bool has_elements = false;
};

void ExpectLine(TextReader& r, const std::string& word) {
  r.RequireLine(word);
  if (r.token(0) != word) r.Fail(word);
}

Version ReadFormat(TextReader& r) {
  ExpectLine(r, "$MeshFormat");
  r.RequireLine("the format line 'version file-type data-size'", 3);
  const std::string_view version = r.token(0);
  if (r.Integer(1, "file-type") != 0) {
    r.FailWith("binary .msh is not supported: save the mesh as ASCII (gmsh option -bin 0)");
  }
  Version v;
  if (version.substr(0, 2) == "2.") {
    v = Version::k2;
  } else if (version == "4.1") {
    v = Version::k41;
  } else {
    r.FailWith("unsupported .msh version " + std::string(version) + ": expected 2.2 or 4.1");
  }
  ExpectLine(r, "$EndMeshFormat");
  return v;
}

// Records the node coordinates x y z found at tokens first.. of the current line.
void AddPosition(TextReader& r, GmshContent* c, size_t first) {
  c->positions.emplace_back(r.Real(first, "node x coordinate"),
                            r.Real(first + 1, "node y coordinate"),
                            r.Real(first + 2, "node z coordinate"));
  c->node_lines.push_back(r.line_number());
}

// Records a tet from the element line's node tags starting at token `first`, if it is one.
void AddElement(TextReader& r, GmshContent* c, long long type, size_t first, int physical_group) {
  if (type != kTet4 && type != kTet10) return;
  c->tet_physical_groups.push_back(physical_group);
  const size_t count = type == kTet4 ? 4 : 10;
  r.RequireTokens(first + count, std::to_string(count) + " node tags of a tetrahedron");
  std::array<long long, 4> tags;
  for (int k = 0; k < 4; ++k) tags[k] = r.Integer(first + k, "node tag");
  c->tet_tags.push_back(tags);
  c->tet_lines.push_back(r.line_number());
}

void ReadNodes2(TextReader& r, GmshContent* c) {
  r.RequireLine("the number of nodes");
  const long long n = r.Integer(0, "the number of nodes");
  for (long long i = 0; i < n; ++i) {
    r.RequireLine("a node line 'tag x y z'", 4);
    c->node_tags.push_back(r.Integer(0, "node tag"));
    AddPosition(r, c, 1);
  }
  ExpectLine(r, "$EndNodes");
}

void ReadElements2(TextReader& r, GmshContent* c) {
  r.RequireLine("the number of elements");
  const long long n = r.Integer(0, "the number of elements");
  for (long long i = 0; i < n; ++i) {
    r.RequireLine("an element line 'tag type num-tags tags... nodes...'", 3);
    const long long num_tags = r.Integer(2, "number of tags");
    if (num_tags < 0) r.Fail("a non-negative number of tags");
    // The first tag is the physical group.
    const long long group = num_tags > 0 ? r.Integer(3, "physical tag") : 0;
    if (group < 0 || group > INT32_MAX) r.Fail("a physical tag in [0, 2^31)");
    AddElement(r, c, r.Integer(1, "element type"), 3 + static_cast<size_t>(num_tags),
               static_cast<int>(group));
  }
  ExpectLine(r, "$EndElements");
}

void ReadNodes41(TextReader& r, GmshContent* c) {
  r.RequireLine("'num-entity-blocks num-nodes min-tag max-tag'", 4);
  const long long blocks = r.Integer(0, "the number of entity blocks");
  for (long long b = 0; b < blocks; ++b) {
    r.RequireLine("a node block header 'entity-dim entity-tag parametric num-nodes'", 4);
    const long long count = r.Integer(3, "the number of nodes in the block");
    for (long long i = 0; i < count; ++i) {
      r.RequireLine("a node tag");
      c->node_tags.push_back(r.Integer(0, "node tag"));
    }
    for (long long i = 0; i < count; ++i) {
      r.RequireLine("node coordinates 'x y z'", 3);
      AddPosition(r, c, 0);
    }
  }
  ExpectLine(r, "$EndNodes");
}

void ReadElements41(TextReader& r, GmshContent* c) {
  r.RequireLine("'num-entity-blocks num-elements min-tag max-tag'", 4);
  const long long blocks = r.Integer(0, "the number of entity blocks");
  for (long long b = 0; b < blocks; ++b) {
    r.RequireLine("an element block header 'entity-dim entity-tag type num-elements'", 4);
    const auto group = c->volume_physical_group.find(r.Integer(1, "entity tag"));
    const int physical_group = group == c->volume_physical_group.end() ? 0 : group->second;
    const long long type = r.Integer(2, "element type");
    const long long count = r.Integer(3, "the number of elements in the block");
    for (long long i = 0; i < count; ++i) {
      r.RequireLine("an element line 'tag nodes...'");
      AddElement(r, c, type, 1, physical_group);
    }
  }
  ExpectLine(r, "$EndElements");
}

// 4.1 $Entities: the first physical group of each volume (its line: tag, 6 bounds, the number
// of physical groups, the groups, ...); points, curves and surfaces are skipped.
void ReadEntities41(TextReader& r, GmshContent* c) {
  r.RequireLine("'num-points num-curves num-surfaces num-volumes'", 4);
  const long long lower = r.Integer(0, "the number of points") +
                          r.Integer(1, "the number of curves") +
                          r.Integer(2, "the number of surfaces");
  const long long volumes = r.Integer(3, "the number of volumes");
  if (lower < 0 || volumes < 0) r.Fail("non-negative entity counts");
  for (long long i = 0; i < lower; ++i) r.RequireLine("an entity line");
  for (long long i = 0; i < volumes; ++i) {
    r.RequireLine("a volume line 'tag min-x min-y min-z max-x max-y max-z num-physical ...'", 8);
    const long long count = r.Integer(7, "the number of physical tags");
    if (count < 0) r.Fail("a non-negative number of physical tags");
    if (count == 0) continue;
    r.RequireTokens(9, "a physical tag");
    const long long group = r.Integer(8, "physical tag");
    if (group < 0 || group > INT32_MAX) r.Fail("a physical tag in [0, 2^31)");
    c->volume_physical_group[r.Integer(0, "volume tag")] = static_cast<int>(group);
  }
  ExpectLine(r, "$EndEntities");
}

void SkipSection(TextReader& r) {
  const std::string end = "$End" + std::string(r.token(0).substr(1));
  const int start = r.line_number();
  while (r.NextLine()) {
    if (r.token(0) == end) return;
  }
  ThrowInputError(r.source(), start, "section is not closed: expected " + end);
}

}  // namespace

MeshFileData ReadGmsh(const std::filesystem::path& path) {
  TextReader r = TextReader::Open(path);
  const Version version = ReadFormat(r);
  GmshContent c;
  while (r.NextLine()) {
    const std::string_view word = r.token(0);
    if (word == "$Nodes") {
      if (c.has_nodes) r.FailWith("second $Nodes section");
      c.has_nodes = true;
      version == Version::k2 ? ReadNodes2(r, &c) : ReadNodes41(r, &c);
    } else if (word == "$Elements") {
      if (c.has_elements) r.FailWith("second $Elements section");
      c.has_elements = true;
      version == Version::k2 ? ReadElements2(r, &c) : ReadElements41(r, &c);
    } else if (word == "$Entities" && version == Version::k41) {
      if (c.has_nodes) r.FailWith("$Entities after $Nodes");
      ReadEntities41(r, &c);
    } else if (word.size() > 1 && word[0] == '$') {
      SkipSection(r);
    } else {
      r.Fail("a section such as $Nodes or $Elements");
    }
  }
  if (!c.has_nodes) ThrowInputError(r.source(), 0, "no $Nodes section");
  if (c.tet_tags.empty()) {
    ThrowInputError(r.source(), 0, "no tetrahedra (element type 4 or 11) in $Elements");
  }

  // Node tags are arbitrary positive integers: map them to indices.
  std::unordered_map<long long, int> index_of;
  index_of.reserve(c.node_tags.size());
  for (size_t i = 0; i < c.node_tags.size(); ++i) {
    if (!index_of.emplace(c.node_tags[i], static_cast<int>(i)).second) {
      ThrowInputError(r.source(), c.node_lines[i],
                      "node tag " + std::to_string(c.node_tags[i]) + " defined twice");
    }
  }
  MeshFileData data;
  data.tets.reserve(c.tet_tags.size());
  for (size_t t = 0; t < c.tet_tags.size(); ++t) {
    Tet tet;
    for (int k = 0; k < 4; ++k) {
      const auto it = index_of.find(c.tet_tags[t][k]);
      if (it == index_of.end()) {
        ThrowInputError(r.source(), c.tet_lines[t],
                        "tetrahedron uses node tag " + std::to_string(c.tet_tags[t][k]) +
                            ", which $Nodes does not define");
      }
      tet[k] = it->second;
    }
    data.tets.push_back(tet);
  }
  data.positions = std::move(c.positions);
  data.node_lines = std::move(c.node_lines);
  data.tet_lines = std::move(c.tet_lines);
  data.tet_physical_groups = std::move(c.tet_physical_groups);
  data.node_source = data.tet_source = r.source();
  return data;
}

}  // namespace hapfem::io
