#include "core/faults.h"

#include <cmath>

#include "core/format.h"

namespace asmc {

Problem FaultOptions::Validate() const {
  auto probability = [](const char* key, double p) -> Problem {
    if (!(p >= 0.0 && p <= 1.0)) return {key, "must be a probability in [0, 1] (got " + FormatNumber(p) + ")"};
    return {};
  };
  if (Problem p = probability("loss", loss)) return p;
  if (Problem p = probability("stale", stale)) return p;
  auto seconds = [](const char* key, double s) -> Problem {
    if (!(s >= 0.0 && s <= 3600.0)) return {key, "must be a time in [0, 3600] s (got " + FormatNumber(s) + ")"};
    return {};
  };
  for (const auto& [key, value] : {std::pair<const char*, double>{"jitter", jitter},
                                   {"freeze_at", freeze_at},
                                   {"freeze_for", freeze_for},
                                   {"stick_at", stick_at},
                                   {"stick_for", stick_for},
                                   {"controller_stop", controller_stop},
                                   {"timeout", timeout}})
    if (Problem p = seconds(key, value)) return p;
  if (!(decay_time > 0.0 && decay_time <= 60.0))
    return {"decay_time", "must be a time constant in (0, 60] s (got " + FormatNumber(decay_time) + ")"};
  return {};
}

}  // namespace asmc
