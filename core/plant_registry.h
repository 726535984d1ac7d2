#pragma once
/// Every named parameter of a platform, in one table: its key (as scenario
/// files, --set, parameter files, uncertainty boxes and identification call
/// it), unit, allowed range and accessor. Per-wheel parameters have one key
/// (`F_v`, a pair in scenario files) and per-wheel names (`F_v1`, `F_v2`).
/// The parameters of the friction models (core/friction.h) join the table
/// from their own declarations.

#include <functional>
#include <string>
#include <vector>

#include "core/platform.h"

namespace asmc {

struct PlantParameter {
  std::string key;  ///< plant.KEY / nominal.KEY; the box key ensemble.KEY
  std::string unit;
  bool per_wheel = false;
  double lo = 0.0, hi = 0.0;  ///< allowed range
  bool lo_open = false;       ///< lo excluded (> instead of >=)
  std::function<double(const PlatformParams&, int wheel)> get;
  std::function<void(PlatformParams&, int wheel, double)> set;
  std::string model;          ///< the friction model it belongs to; empty for every plant
  bool physical_inertia = false;  ///< m_c, I_zzc, I_yy, m_w, I_zzw, a: H from the masses
  bool base_inertia = false;      ///< h11, h12, mca, H_sum, H_diff: H given directly
  bool derived = false;       ///< H_sum, H_diff: set through h11 and h12, not a key of its own
  bool in_box = false;        ///< may be drawn in an uncertainty box
  /// contact.*: the ground contact (core/contact.h), a key of the plant
  /// only (not of the controller's nominal model), left out of documents
  /// at its default.
  bool contact = false;
  /// The name of one wheel's value: F_v1, F_v2; the key itself for a number.
  std::string Name(int wheel) const { return per_wheel ? key + std::to_string(wheel + 1) : key; }
  /// "must be a finite number > 0, at most 1e+06 (got -1)" or empty.
  std::string Check(double value) const;
};

/// The table, in the order uncertainty boxes draw (m_c, I_zzc, I_yy, F_v,
/// F_s first).
const std::vector<PlantParameter>& PlantParameters();
/// The entry of a key (m_c, F_v) or of a per-wheel name (F_v2, with
/// `wheel` set), or nullptr.
const PlantParameter* FindPlantParameter(const std::string& key_or_name, int* wheel = nullptr);

}  // namespace asmc
