// Umbrella header of mmca::robots: the Puma 560, the XR4000 and their 9-DOF coupling.
#pragma once

#include "mmca/robots/arm_model.hpp"
#include "mmca/robots/dynamics.hpp"
#include "mmca/robots/ik.hpp"
#include "mmca/robots/kinematics.hpp"
#include "mmca/robots/platform.hpp"
#include "mmca/robots/types.hpp"
#include "mmca/robots/xr4000.hpp"
