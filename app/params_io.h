#pragma once
/// Reading the identified-parameter file that `asmc identify --out
/// params.json` writes (app/params_document.h), wherever a plant is accepted
/// (`--plant`, `--nominal`). It needs no part of identification, so every
/// build reads it; tests/log_io_test.cc checks that what one writes the other
/// reads back.

#include <string>

#include "core/ensemble.h"
#include "core/platform.h"
#include "core/reference_demand.h"

namespace asmc::app {

inline constexpr const char* kParamsFormat = "asmc-params/1";

/// Sets the plant from the file: geometry, the parameters of its
/// parametrisation (base entries of H, or the physical masses and inertias:
/// the registry, core/plant_registry.h, says which is which), friction,
/// offsets and the Coulomb smoothing.
/// When `gaussian` is given and the file has a covariance, it receives the
/// estimate and its covariance over the free parameters. When `limits` is
/// given it receives the robot's torque and speed limits the file records
/// (0 where it records none). Throws InputError naming the file.
void ApplyParamsFile(const std::string& path, PlatformParams& plant, GaussianUncertainty* gaussian,
                     RobotLimits* limits = nullptr);

}  // namespace asmc::app
