#pragma once
// contact_model<Normal, Parts...>: composes role policies into one ContactLaw.
//
// Parts are found by role tag (member `using role = roles::...`), not by position; a missing
// role gets its null part. Evaluation order is fixed: normal -> tangential (reads the Coulomb
// load from the normal result) -> rolling. Values pass explicitly between parts.
//
// ContactLaw concept, as the simulation sees it:
//   typename history_type;                      default-constructed = no history
//   double interaction_range(pair_parameters, r_i, r_j)  reach beyond touching (0 for Hertz;
//                                                        r_j = +inf for a wall)
//   contact_response operator()(const contact_kinematics&, const pair_parameters&, history_type&)
// and, optionally, the same in two stages (normal_stage, then finish), which the engine's pair
// loop then batches.
#include <concepts>
#include <tuple>
#include <type_traits>

#include "tilth/contact/none.hpp"
#include "tilth/contact/roles.hpp"
#include "tilth/core/inline.hpp"

namespace tilth {

namespace detail {

template <class Role, class Default, class... Parts>
struct find_role {
  using type = Default;
};
template <class Role, class Default, class Part, class... Parts>
struct find_role<Role, Default, Part, Parts...> {
  using type = std::conditional_t<std::is_same_v<typename Part::role, Role>, Part,
                                  typename find_role<Role, Default, Parts...>::type>;
};

template <class Role, class... Parts>
inline constexpr int role_count = (0 + ... + (std::is_same_v<typename Parts::role, Role> ? 1 : 0));

template <class T>
concept has_role = requires { typename T::role; typename T::history; };

}  // namespace detail

template <class Normal, class... Parts>
class contact_model {
  static_assert((detail::has_role<Normal> && ... && detail::has_role<Parts>),
                "every contact_model part needs `using role = roles::...;` and a `history` type");
  static_assert(std::is_same_v<typename Normal::role, roles::normal>,
                "the first contact_model part must be a normal law (role roles::normal)");
  static_assert(detail::role_count<roles::normal, Parts...> == 0, "contact_model: only one normal law");
  static_assert(detail::role_count<roles::tangential, Parts...> <= 1, "contact_model: at most one tangential part");
  static_assert(detail::role_count<roles::rolling, Parts...> <= 1, "contact_model: at most one rolling part");
  static_assert(sizeof...(Parts) == detail::role_count<roles::tangential, Parts...> +
                                        detail::role_count<roles::rolling, Parts...>,
                "contact_model: a part has a role this model does not know");

 public:
  using normal_type = Normal;
  using tangential_type = typename detail::find_role<roles::tangential, no_tangential, Parts...>::type;
  using rolling_type = typename detail::find_role<roles::rolling, no_rolling, Parts...>::type;

  /// True when a part reads contact_kinematics::spin_axis_i/j (the engine then keeps them).
  static constexpr bool needs_spin_axis =
      requires { normal_type::needs_spin_axis; } || requires { tangential_type::needs_spin_axis; } ||
      requires { rolling_type::needs_spin_axis; };
  /// Whether the parts as configured read them (a part may say so with reads_spin_axis()).
  [[nodiscard]] bool reads_spin_axis() const noexcept {
    return part_reads_spin_axis(normal_) || part_reads_spin_axis(tangential_) || part_reads_spin_axis(rolling_);
  }

  struct history_type {
    [[no_unique_address]] typename normal_type::history normal{};
    [[no_unique_address]] typename tangential_type::history tangential{};
    [[no_unique_address]] typename rolling_type::history rolling{};
  };

  contact_model() = default;
  explicit contact_model(Normal normal, Parts... parts) : normal_(normal) {
    ((assign(parts)), ...);
  }

  [[nodiscard]] TILTH_INLINE double interaction_range(const pair_parameters& p, double radius_i, double radius_j) const {
    return normal_.interaction_range(p, radius_i, radius_j);
  }

  TILTH_INLINE contact_response operator()(const contact_kinematics& k, const pair_parameters& p, history_type& h) const {
    return finish(k, p, normal_stage(k, p, h), h);
  }

  /// operator() in two stages, for engines that evaluate the normal stage of many contacts
  /// before finishing each (their square-root chains then overlap instead of queueing). The
  /// engine passes the same kinematics to both; between them it keeps only the normal, overlap,
  /// R*, m* and normal velocity (pair_geometry), and completes the rest again.
  TILTH_INLINE normal_result normal_stage(const contact_kinematics& k, const pair_parameters& p, history_type& h) const {
    return normal_(k, p, h.normal);
  }
  TILTH_INLINE contact_response finish(const contact_kinematics& k, const pair_parameters& p, const normal_result& n,
                                       history_type& h) const {
    const vec3 tangential_force = tangential_(k, p, n, h.tangential);
    const rolling_torques rolling = rolling_(k, p, n, h.rolling);
    contact_response r;
    r.force_on_i = n.force * k.normal + tangential_force;
    // T_i = -c_i n x F_t, T_j = -c_j n x F_t (physics.md §0).
    const vec3 arm = k.normal.cross(tangential_force);
    r.torque_on_i = -k.lever_i * arm + rolling.on_i;
    r.torque_on_j = -k.lever_j * arm + rolling.on_j;
    r.normal_force = n.force;
    return r;
  }

  [[nodiscard]] const normal_type& normal() const noexcept { return normal_; }
  [[nodiscard]] const tangential_type& tangential() const noexcept { return tangential_; }
  [[nodiscard]] const rolling_type& rolling() const noexcept { return rolling_; }
  normal_type& normal() noexcept { return normal_; }
  tangential_type& tangential() noexcept { return tangential_; }
  rolling_type& rolling() noexcept { return rolling_; }

 private:
  template <class P>
  static bool part_reads_spin_axis(const P& part) noexcept {
    if constexpr (requires { part.reads_spin_axis(); }) return part.reads_spin_axis();
    else return requires { P::needs_spin_axis; };
  }
  template <class P>
  void assign(const P& part) {
    if constexpr (std::is_same_v<typename P::role, roles::tangential>) tangential_ = part;
    else rolling_ = part;
  }

  [[no_unique_address]] normal_type normal_{};
  [[no_unique_address]] tangential_type tangential_{};
  [[no_unique_address]] rolling_type rolling_{};
};

}  // namespace tilth
