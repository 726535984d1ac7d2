#include "identification/parameters.h"

#include <stdexcept>

#include "core/plant_registry.h"

namespace asmc::ident {

int ParamIndex(const std::string& name) {
  for (int i = 0; i < kParamCount; ++i)
    if (name == kParamNames[i]) return i;
  return -1;
}

bool UsedBy(Parametrisation mode, int p) {
  if (p <= kMca) return mode == Parametrisation::kBase;
  if (p <= kA) return mode == Parametrisation::kPhysical;
  return true;
}

namespace {

struct Entry {
  const PlantParameter* parameter;
  int wheel;
};

/// The registry entry of each name, looked up once.
const std::array<Entry, kParamCount>& Entries() {
  static const std::array<Entry, kParamCount> table = [] {
    std::array<Entry, kParamCount> t{};
    for (int i = 0; i < kParamCount; ++i) {
      int wheel = 0;
      const PlantParameter* p = FindPlantParameter(kParamNames[i], &wheel);
      if (!p)
        throw std::logic_error(std::string("identification parameter '") + kParamNames[i] +
                               "' is not in the plant registry");
      t[static_cast<std::size_t>(i)] = {p, wheel};
    }
    return t;
  }();
  return table;
}

}  // namespace

const std::string& ParamUnit(int p) { return Entries()[static_cast<std::size_t>(p)].parameter->unit; }

std::array<double, kParamCount> ThetaOf(const PlatformParams& plant) {
  std::array<double, kParamCount> theta{};
  for (int i = 0; i < kParamCount; ++i) {
    const Entry& e = Entries()[static_cast<std::size_t>(i)];
    theta[static_cast<std::size_t>(i)] = e.parameter->get(plant, e.wheel);
  }
  return theta;
}

}  // namespace asmc::ident
