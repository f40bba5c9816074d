#include "crf/newton_trainer.hpp"

#include <stdexcept>

namespace explica::crf {

QuasiNewtonResult minimize_newton(ChainObjective&, std::vector<double>&, const NewtonOptions&,
                                  const std::function<bool(const IterationInfo&)>&) {
  throw std::logic_error("the Newton trainer is not built yet");
}

}  // namespace explica::crf
