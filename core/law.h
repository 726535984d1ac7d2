#pragma once
/// Control laws as types. Every law computes the switching term `us` of
/// the sliding-mode torque
///
///     tau = H0 J^-1 (u0 + us) + C0(omega) [+ tau_f_hat(omega)]
///
/// (docs/equations.md section 4) from the sliding variable s = e_dot + Lambda e and
/// the switching function sw(s). A law is an immutable parameter struct with
/// a state struct templated on the value type V (double for one run, Lanes
/// for lock-step members), and it declares its parameters (name, unit,
/// allowed sign, search range, scale, ordering) in `kParameters`: the
/// scenario keys, the gain file, validation and tuning are all generated
/// from that table, so a new law is one header and a line in core/laws.h.
///
/// The members a law provides (see AsmcLaw for a full example):
///   static constexpr std::array<const char*, N> kNames   -- names of its variants
///   static constexpr const char* kContains                -- the law it contains as a special
///                                                            case (tuning/candidates.h), or nullptr
///   static constexpr std::array<bool, N> kCompared        -- variants `tune --controller auto` tunes
///   static constexpr const char* kFamily                  -- with kContains: the family's name (its
///                                                            names against the contained law) in
///                                                            adaptation-map; else nullptr
///   void Embed(const Inner&, double gap)                  -- with kContains: become the contained law
///                                                            (its loop, to rounding; tuning/candidates.h)
///   static constexpr LawParameter<Law> kParameters[]     -- its parameters
///   void SetVariant(int index)                            -- which name was chosen
///   template <V> struct State                             -- what it keeps between steps
///   template <V> void Reset(State<V>&) const
///   template <V> void Gain(const State<V>&, V k[2]) const -- the gain this step (logged)
///   template <V> void Term(const State<V>&, const V k[2], const V s[2], const V sw[2], V us[2]) const
///   template <V, T> void Advance(State<V>&, const V s[2], const V sw[2], const T& ts) const
///   bool Adapts() const                                   -- the gain moves between bounds
///   double GainFloor(int i) const, GainCeiling(int i) const  -- those bounds
///   double LayerGain(int i, double width) const           -- the largest slope gain (layer slope)

#include <array>
#include <cmath>
#include <sstream>
#include <string>

#include "core/problem.h"

namespace asmc {

/// Values a parameter may take.
enum class ParamSign { kAny, kNonNegative, kPositive };
/// How a tuning job searches a parameter.
enum class ParamScale { kLinear, kLog };
/// An ordering that holds for every candidate by construction (tuning) and
/// is checked on every config: kAbove, value >= `other` (+ a gap in
/// tuning); kBetween, `other` <= value <= `other2`.
enum class ParamOrder { kNone, kAbove, kBetween };

/// One per-channel parameter of a law.
template <typename Law>
struct LawParameter {
  const char* name;  ///< scenario key controller.NAME, gain-file key, tuning variables NAME1, NAME2
  const char* unit;
  std::array<double, 2> Law::*value;
  ParamSign sign;
  double lo, hi;  ///< default search range (unused for kBetween)
  ParamScale scale;
  ParamOrder order = ParamOrder::kNone;
  const char* other = nullptr;   ///< kAbove: the parameter below it; kBetween: the low end
  const char* other2 = nullptr;  ///< kBetween: the high end
  unsigned variants = ~0u;       ///< bit v: variant kNames[v] uses it (tuned, written to gain files)
};

/// Whether the variant of Law that `type` names uses parameter p (a type
/// that names no variant of Law uses none).
template <typename Law>
bool UsesParameter(const LawParameter<Law>& p, const std::string& type) {
  for (std::size_t v = 0; v < Law::kNames.size(); ++v)
    if (type == Law::kNames[v]) return (p.variants >> v) & 1u;
  return false;
}

/// The entry of a law's table with this name, or nullptr.
template <typename Law>
const LawParameter<Law>* FindParameter(const std::string& name) {
  for (const auto& p : Law::kParameters)
    if (name == p.name) return &p;
  return nullptr;
}

/// Empty when every declared parameter of the law holds a finite value of
/// its sign and the declared orderings hold, else the problem, keyed NAME[i].
template <typename Law>
Problem ValidateLaw(const Law& law) {
  for (const auto& p : Law::kParameters) {
    for (int i = 0; i < 2; ++i) {
      const double v = (law.*p.value)[i];
      const std::string key = std::string(p.name) + "[" + std::to_string(i) + "]";
      std::ostringstream os;
      const char* need = p.sign == ParamSign::kPositive      ? "must be a finite number > 0"
                         : p.sign == ParamSign::kNonNegative ? "must be a finite number >= 0"
                                                             : "must be a finite number";
      const bool ok = std::isfinite(v) && (p.sign == ParamSign::kAny || v > 0.0 ||
                                           (p.sign == ParamSign::kNonNegative && v == 0.0));
      if (!ok) {
        os << need << " (got " << v << ")";
        return {key, os.str()};
      }
      if (p.order == ParamOrder::kAbove) {
        // Named by the lower one, as a user who raised it would look for it.
        const double below = (law.*FindParameter<Law>(p.other)->value)[i];
        if (v < below) {
          os << "must not exceed " << p.name << "[" << i << "] (got " << p.other << " " << below << " > " << p.name
             << " " << v << ")";
          return {std::string(p.other) + "[" + std::to_string(i) + "]", os.str()};
        }
      }
      if (p.order == ParamOrder::kBetween) {
        const double lo = (law.*FindParameter<Law>(p.other)->value)[i];
        const double hi = (law.*FindParameter<Law>(p.other2)->value)[i];
        if (v < lo || v > hi) {
          os << "must lie in [" << p.other << ", " << p.other2 << "] = [" << lo << ", " << hi << "] (got " << v
             << ")";
          return {key, os.str()};
        }
      }
    }
  }
  return {};
}

}  // namespace asmc
