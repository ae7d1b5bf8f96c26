// The test plant is the library's: the model's own dynamics with its armature (seaic/sim/exact_plant.hpp).
#pragma once

#include "seaic/sim/exact_plant.hpp"

namespace seaic_test {
using ExactPlant = seaic::ExactPlant;
}  // namespace seaic_test
