#pragma once
// The four policies of simulation<ContactLaw, BondModel, Integrator, NeighbourSearch> as C++20
// concepts. Each lists its valid expressions (the required ones are checked; the optional ones
// change what the engine does when present). simulation.hpp checks each with a static_assert
// whose message names what is missing. The fifth concept, Surface (the wall shapes other
// than planes), is in geometry/surface.hpp, beside the shapes that meet it; this header
// includes it so that all five are found from here.
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "tilth/contact/law_traits.hpp"
#include "tilth/contact/roles.hpp"
#include "tilth/core/contact_kinematics.hpp"
#include "tilth/core/particle_store.hpp"
#include "tilth/core/vec3.hpp"
#include "tilth/geometry/surface.hpp"
#include "tilth/material/pair_parameters.hpp"
#include "tilth/neighbour/pair_list.hpp"

namespace tilth {

/// ContactLaw: turns the contact geometry the engine computes into forces and torques.
///
/// Required, for a law `law` (const), k a contact_kinematics, pp the pair's constants (a
/// law_pair_t<L>: L::pair_type, or pair_parameters when L declares none), h a `history_type&`,
/// r_i and r_j radii (r_j = +inf for a wall):
///   typename L::history_type            per-contact state; value-initialised = a new contact
///   law(k, pp, h) -> contact_response   force on i, torques on i and j, normal force
///   law.interaction_range(pp, r_i, r_j) -> double   reach beyond touching (0 for Hertz, the
///                                       capture gap for JKR); the engine adds it to the list
/// Required when L declares its own pair_type, optional otherwise (contact/law_traits.hpp):
///   law.make_pair(const pair_parameters&) -> pair_type   its constants for a material pair
///   law.contact_duration(pp, R*, m*, v) -> double        the elastic duration of a head-on
///                                       impact at speed v (+inf if none), for the stable step;
///                                       without it, the Hertz estimate on pp's E*
/// Optional:
///   L::has_lanes, L::evaluate, lane_history_type, to_lanes/from_lanes   the vectorised pair loop
///   law.normal_stage(k, pp, h), law.finish(k, pp, n, h)                the staged pair loop
///   L::needs_spin_axis, law.reads_spin_axis()     the engine keeps w/|w| per sphere
///   law.leaves_rolling_moments()                  implicit rolling moments (an Integrator with
///                                                 resisted kicks applies them)
///   h.checkpoint(archive)                         the history through a checkpoint archive
///                                                 (io/checkpoint.hpp; needed to save a simulation)
/// contact_model<Normal, Parts...> builds one from parts by role (contact/contact_model.hpp).
template <class L>
concept ContactLaw = std::default_initializable<typename L::history_type> &&
                     requires(const L& law, const contact_kinematics& k, const law_pair_t<L>& pp,
                              typename L::history_type& h, double r) {
                       { law(k, pp, h) } -> std::same_as<contact_response>;
                       { law.interaction_range(pp, r, r) } -> std::convertible_to<double>;
                     };

/// Integrator: advances the free spheres' state over the step, as static functions on the
/// motion arrays (so that the engine's sphere pass inlines them).
///
/// Required, for s a motion_arrays, i an index, g the gravity, dt the step:
///   I::order                          the order of accuracy (int)
///   I::kick(s, i, g, dt)              the closing half kick, after the forces at t + dt
///   I::kick_drift(s, i, g, dt)        the opening half kick and the drift over dt
/// Optional:
///   I::kick_drift_after_kick(s, i, g, dt)   both half kicks and the drift at once (leapfrog)
///   I::kick_resisted, kick_drift_resisted, kick_drift_after_kick_resisted
///                                     the same, applying s.rolling_moment against the spin
///                                     (needed by laws that leave rolling moments)
template <class I>
concept Integrator = requires(const motion_arrays& s, std::size_t i, const vec3& g, double dt) {
  { I::order } -> std::convertible_to<int>;
  I::kick(s, i, g, dt);
  I::kick_drift(s, i, g, dt);
};

/// NeighbourSearch: the half pair list of spheres that may touch before the next rebuild.
///
/// Required, for a search `n`, p a particle_store, margin the reach added to R_i + R_j:
///   n.update(p, margin) -> bool               rebuild if needed; true when it did
///   n.update(p, margin, d2) -> bool           the same, with the largest squared displacement
///                                             since the last build measured by the caller
///   n.pairs() -> const pair_list&             every pair within R_i + R_j + margin (at least)
///   n.previous_pairs() -> const pair_list&    the list before the last rebuild (history carry)
///   n.reference_positions() -> const vec3*    positions at the last build, or null
///   n.skin() -> double                        how far beyond reach the list looks
/// Optional:
///   n.checkpoint(archive)                     its state through a checkpoint archive
///                                             (io/checkpoint.hpp; needed to save a simulation)
template <class N>
concept NeighbourSearch = requires(N& n, const N& cn, const particle_store& p, double margin) {
  { n.update(p, margin) } -> std::convertible_to<bool>;
  { n.update(p, margin, margin) } -> std::convertible_to<bool>;
  { cn.pairs() } -> std::convertible_to<const pair_list&>;
  { cn.previous_pairs() } -> std::convertible_to<const pair_list&>;
  { cn.reference_positions() } -> std::convertible_to<const vec3*>;
  { cn.skin() } -> std::convertible_to<double>;
};

/// BondModel: forces and torques of the bonds between spheres, added after the contacts.
///
/// Required, for a model `b` and the simulation `sim` that holds it:
///   b.add_forces(sim)                 adds bond forces and torques to the particles, every
///                                     force evaluation (no_bonds: nothing)
/// Optional:
///   b.renumber(new_index)             follows the engine's spatial reordering
///                                     (std::vector<std::uint32_t>: old index -> new)
///   b.shortest_period(), b.settings().min_steps_per_period   enter the stable time step
///   b.checkpoint(archive)             its state through a checkpoint archive (io/checkpoint.hpp;
///                                     needed to save a simulation)
template <class B, class Simulation>
concept BondModel = requires(B& b, Simulation& sim) { b.add_forces(sim); };

}  // namespace tilth
