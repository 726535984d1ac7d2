#pragma once
/// The identified-parameter file `asmc identify --out params.json` writes,
/// read back wherever a plant is accepted (`--plant`, `--nominal`).

#include <nlohmann/json.hpp>
#include <string>

#include "core/ensemble.h"
#include "core/platform.h"

namespace asmc::app {

inline constexpr const char* kParamsFormat = "asmc-params/1";

/// Sets the plant from the file: geometry, the parameters of its
/// parametrisation (base entries of H, or the physical masses and
/// inertias), friction, offsets and the Coulomb smoothing. When `gaussian`
/// is given and the file has a covariance, it receives the estimate and its
/// covariance over the free parameters. Throws InputError naming the file.
void ApplyParamsFile(const std::string& path, PlatformParams& plant, GaussianUncertainty* gaussian);

}  // namespace asmc::app
