#pragma once
// Says when the body deforms beyond what its groups represent: the solver's rotation spread
// (GroupedSolver::rotation_spread_rad) crossing the scene's groups.rotation_tolerance_rad
// (docs/SOLVER.md, "Group count"), and when it is back within 90 % of it (the margin keeps a
// spread that hovers at the tolerance from writing a line per pass). Network thread.

#include <optional>
#include <string>

namespace hapfem::server {

class RotationSpreadWatch {
 public:
  struct Crossing {
    bool above;        // true: it rose above the tolerance (a warning); false: back within
    std::string line;  // for the log
  };
  /// @return the crossing when the spread crossed the tolerance either way, else nothing.
  std::optional<Crossing> Update(double spread_rad, double tolerance_rad, int groups);
  /// A new scene: its spread starts within the tolerance.
  void Reset() { above_ = false; }

 private:
  bool above_ = false;
};

}  // namespace hapfem::server
