#include "solver/body_state.h"

#include "solver/fem_model.h"

namespace hapfem {

BodyState RestState(const FemModel& model) {
  return {model.rest_positions_m(), Eigen::VectorXd::Zero(model.num_dofs())};
}

}  // namespace hapfem
