#pragma once
// contact_model<Normal, Parts...>: composes role policies into one ContactLaw.
//
// Parts are found by role tag (member `using role = ...`), not by position; a missing normal
// companion gets its null part. Three roles are known by name:
//   roles::normal      (first, exactly one)  normal_result operator()(k, pair, history&)
//   roles::tangential  (at most one)         vec3 operator()(k, pair, const normal_result&, history&)
//   roles::rolling     (at most one)         rolling_torques operator()(k, pair, const normal_result&, history&)
// and any other role tag (cohesion, for instance; a part declares its own tag) makes an
// *adjusting* part, any number of them, evaluated in their order right after the normal part:
//                                            void operator()(k, pair, normal_result&, history&)
// They change the normal result (add an attraction, change the friction load) before the
// tangential and rolling parts read it. Evaluation order: normal -> adjusting parts ->
// tangential -> rolling. Values pass explicitly between parts.
//
// Per-pair constants: a part that reads the material pair (pair_parameters) needs nothing;
// a part with constants of its own declares `pair_type` and `pair_type make_pair(const
// pair_parameters&) const`, and the model's pair_type then carries them beside the material
// pair (the engine builds one per material pair with make_pair, contact/law_traits.hpp).
// Time step: contact_duration() is the normal part's (law_traits.hpp's Hertz estimate for a
// part that has none) at the impact speed plus what each adjusting part's optional
// capture_speed(pair, R*, m*) adds.
//
// The ContactLaw concept the simulation checks is in concepts.hpp; the model meets it, and
// offers the law in two stages (normal_stage, then finish) and, when every part has one, in
// lane form (evaluate), which the engine's pair loops batch and vectorise.
#include <concepts>
#include <cstddef>
#include <tuple>
#include <type_traits>
#include <utility>

#include "tilth/contact/law_traits.hpp"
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
concept has_role = requires {
  typename T::role;
  typename T::history;
};

/// A part with a lane form: evaluate() on lane_kinematics and a lane_history it converts to
/// and from its history (hertz, mindlin, constant_torque and the null parts have one).
template <class T>
concept has_lane_form =
    requires(const typename T::history& h, typename T::history& out, const typename T::lane_history& l) {
      { T::to_lanes(h) } -> std::same_as<typename T::lane_history>;
      T::from_lanes(l, out);
      std::tuple_size<typename T::lane_history>::value;
      typename T::lane_settings;
    };

/// A part's number of lane history vectors, and its lane settings (empty without a lane form).
template <class T>
constexpr std::size_t lane_vector_count() {
  if constexpr (has_lane_form<T>)
    return std::tuple_size_v<typename T::lane_history>;
  else
    return 0;
}
struct no_lane_settings {};
template <class T>
struct lane_settings_of {
  using type = no_lane_settings;
};
template <has_lane_form T>
struct lane_settings_of<T> {
  using type = typename T::lane_settings;
};

/// A part of a role other than normal, tangential and rolling: an adjusting part.
template <class T>
inline constexpr bool is_adjusting_part =
    !std::is_same_v<typename T::role, roles::normal> && !std::is_same_v<typename T::role, roles::tangential> &&
    !std::is_same_v<typename T::role, roles::rolling>;
/// The adjusting parts of a pack, in order, as a tuple type.
template <class... Parts>
using adjusting_parts_of = decltype(std::tuple_cat(
    std::declval<std::conditional_t<is_adjusting_part<Parts>, std::tuple<Parts>, std::tuple<>>>()...));

/// A part with per-pair constants of its own (see the header).
template <class T>
concept has_own_pair = requires(const T& part, const pair_parameters& pp) {
  typename T::pair_type;
  { part.make_pair(pp) } -> std::same_as<typename T::pair_type>;
};
/// What a model's pair holds for one part: its own constants, or nothing (it reads the
/// material pair). The tag keeps the empty slots of different parts distinct types.
template <std::size_t Tag>
struct reads_material_pair {};
template <class T, std::size_t Tag>
struct pair_slot {
  using type = reads_material_pair<Tag>;
};
template <has_own_pair T, std::size_t Tag>
struct pair_slot<T, Tag> {
  using type = typename T::pair_type;
};
template <class T, std::size_t Tag>
using pair_slot_t = typename pair_slot<T, Tag>::type;

template <class T, class... E>
inline constexpr int count_of = (0 + ... + (std::is_same_v<T, E> ? 1 : 0));

template <class Tuple>
struct adjusting_traits;
template <class... E>
struct adjusting_traits<std::tuple<E...>> {
  using histories = std::tuple<typename E::history...>;
  using settings = std::tuple<typename lane_settings_of<E>::type...>;
  template <std::size_t First, class Sequence>
  struct slots_from;
  template <std::size_t First, std::size_t... I>
  struct slots_from<First, std::index_sequence<I...>> {
    using type = std::tuple<pair_slot_t<E, First + I>...>;
  };
  template <std::size_t First>
  using slots = typename slots_from<First, std::index_sequence_for<E...>>::type;
  static constexpr bool all_have_lanes = (true && ... && has_lane_form<E>);
  static constexpr bool any_own_pair = (false || ... || has_own_pair<E>);
  static constexpr bool any_needs_spin_axis = (false || ... || requires { E::needs_spin_axis; });
  static constexpr bool unique = (true && ... && (count_of<E, E...> == 1));
  static constexpr std::size_t lane_vectors = (std::size_t{0} + ... + lane_vector_count<E>());
};

}  // namespace detail

template <class Normal, class... Parts>
class contact_model {
  static_assert((detail::has_role<Normal> && ... && detail::has_role<Parts>),
                "every contact_model part needs `using role = ...;` (a role tag) and a `history` type");
  static_assert(std::is_same_v<typename Normal::role, roles::normal>,
                "the first contact_model part must be a normal law (role roles::normal)");
  static_assert(detail::role_count<roles::normal, Parts...> == 0, "contact_model: only one normal law");
  static_assert(detail::role_count<roles::tangential, Parts...> <= 1, "contact_model: at most one tangential part");
  static_assert(detail::role_count<roles::rolling, Parts...> <= 1, "contact_model: at most one rolling part");

  using adjusting_tuple = detail::adjusting_parts_of<Parts...>;
  using adjusting_info = detail::adjusting_traits<adjusting_tuple>;
  static constexpr std::size_t adjusting_count = std::tuple_size_v<adjusting_tuple>;
  static_assert(adjusting_info::unique,
                "contact_model: each adjusting part (a role other than normal, tangential, "
                "rolling) may appear once");

 public:
  using normal_type = Normal;
  using tangential_type = typename detail::find_role<roles::tangential, no_tangential, Parts...>::type;
  using rolling_type = typename detail::find_role<roles::rolling, no_rolling, Parts...>::type;
  /// The adjusting parts, in their order (std::tuple<...>).
  using adjusting_types = adjusting_tuple;

  /// Whether some part has per-pair constants of its own; pair_type is then the composed pair.
  static constexpr bool own_pairs = detail::has_own_pair<normal_type> || detail::has_own_pair<tangential_type> ||
                                    detail::has_own_pair<rolling_type> || adjusting_info::any_own_pair;
  /// The composed pair: the material pair and each part's own constants (empty where a part
  /// reads the material pair).
  struct composed_pair {
    pair_parameters materials;
    [[no_unique_address]] detail::pair_slot_t<normal_type, 0> normal;
    [[no_unique_address]] detail::pair_slot_t<tangential_type, 1> tangential;
    [[no_unique_address]] detail::pair_slot_t<rolling_type, 2> rolling;
    [[no_unique_address]] typename adjusting_info::template slots<3> adjusting;
  };
  /// What the law reads per material pair: the material pair itself unless a part has its own.
  using pair_type = std::conditional_t<own_pairs, composed_pair, pair_parameters>;

  /// Whether the rolling part, as configured, leaves its moments to the integrator
  /// (rolling_torques::moment_i/j; the engine then keeps particle_store::rolling_moment).
  [[nodiscard]] bool leaves_rolling_moments() const noexcept {
    if constexpr (requires { rolling_.leaves_moments(); })
      return rolling_.leaves_moments();
    else
      return false;
  }
  /// True when a part reads contact_kinematics::spin_axis_i/j (the engine then keeps them).
  static constexpr bool needs_spin_axis = requires { normal_type::needs_spin_axis; } || requires {
    tangential_type::needs_spin_axis;
  } || requires { rolling_type::needs_spin_axis; } || adjusting_info::any_needs_spin_axis;
  /// Whether the parts as configured read them (a part may say so with reads_spin_axis()).
  [[nodiscard]] bool reads_spin_axis() const noexcept {
    bool adjusting_reads = false;
    for_each_adjusting(
        [&](const auto& part, auto) { adjusting_reads = adjusting_reads || part_reads_spin_axis(part); });
    return part_reads_spin_axis(normal_) || part_reads_spin_axis(tangential_) || part_reads_spin_axis(rolling_) ||
           adjusting_reads;
  }

  /// Whether every part has a lane form: the engine then runs the pair loop with one contact
  /// per SIMD lane (evaluate), else in two stages (normal_stage, finish).
  static constexpr bool has_lanes = detail::has_lane_form<normal_type> && detail::has_lane_form<tangential_type> &&
                                    detail::has_lane_form<rolling_type> && adjusting_info::all_have_lanes;
  /// Whether a lane may decline a contact (normal_result::declined): the normal part says so.
  static constexpr bool lanes_may_decline = requires { requires normal_type::lanes_may_decline; };

  struct history_type {
    [[no_unique_address]] typename normal_type::history normal{};
    [[no_unique_address]] typename tangential_type::history tangential{};
    [[no_unique_address]] typename rolling_type::history rolling{};
    [[no_unique_address]] typename adjusting_info::histories adjusting{};

    template <class Archive>
    void checkpoint(Archive& a) {
      a(normal, tangential, rolling, adjusting);
    }
  };

  contact_model() = default;
  explicit contact_model(Normal normal, Parts... parts) : normal_(normal) { ((assign(parts)), ...); }

  /// The law's constants for one material pair (the engine keeps a table of them).
  [[nodiscard]] pair_type make_pair(const pair_parameters& materials) const {
    if constexpr (!own_pairs) {
      return materials;
    } else {
      pair_type p;
      p.materials = materials;
      if constexpr (detail::has_own_pair<normal_type>) p.normal = normal_.make_pair(materials);
      if constexpr (detail::has_own_pair<tangential_type>) p.tangential = tangential_.make_pair(materials);
      if constexpr (detail::has_own_pair<rolling_type>) p.rolling = rolling_.make_pair(materials);
      for_each_adjusting([&](const auto& part, auto index) {
        if constexpr (detail::has_own_pair<std::decay_t<decltype(part)>>)
          std::get<decltype(index)::value>(p.adjusting) = part.make_pair(materials);
      });
      return p;
    }
  }

  [[nodiscard]] TILTH_INLINE double interaction_range(const pair_type& p, double radius_i, double radius_j) const {
    return normal_.interaction_range(normal_pair(p), radius_i, radius_j);
  }
  /// Whether surfaces `gap` > 0 apart are beyond interaction_range(), answered by the normal part
  /// without a root (JKR); only where it has the test: the engine keeps the range test for the others.
  [[nodiscard]] TILTH_INLINE bool beyond_reach(const pair_type& p, double radius_i, double radius_j, double gap) const
    requires requires(const normal_type& n, const pair_parameters& q) { n.beyond_reach(q, 1.0, 1.0, 1.0); }
  {
    return normal_.beyond_reach(normal_pair(p), radius_i, radius_j, gap);
  }

  /// The elastic duration of a head-on impact at impact_speed (law_traits.hpp), for the
  /// engine's stable time step: the normal part's, at the speed the adjusting parts' pull adds.
  [[nodiscard]] double contact_duration(const pair_type& p, double effective_radius, double effective_mass,
                                        double impact_speed) const {
    double speed = impact_speed;
    for_each_adjusting([&](const auto& part, auto index) {
      if constexpr (requires { part.capture_speed(adjusting_pair<decltype(index)::value>(p), 1.0, 1.0); })
        speed += part.capture_speed(adjusting_pair<decltype(index)::value>(p), effective_radius, effective_mass);
    });
    return contact_duration_of(normal_, normal_pair(p), effective_radius, effective_mass, speed);
  }

  TILTH_INLINE contact_response operator()(const contact_kinematics& k, const pair_type& p, history_type& h) const {
    return finish(k, p, normal_stage(k, p, h), h);
  }

  /// operator() in two stages, for engines that evaluate the normal stage of many contacts
  /// before finishing each (their square-root chains then overlap instead of queueing). The
  /// engine passes the same kinematics to both; between them it keeps only the normal, overlap,
  /// R*, m* and normal velocity (pair_geometry), and completes the rest again. The adjusting
  /// parts belong to the normal stage.
  TILTH_INLINE normal_result normal_stage(const contact_kinematics& k, const pair_type& p, history_type& h) const {
    normal_result n = normal_(k, normal_pair(p), h.normal);
    for_each_adjusting([&](const auto& part, auto index) {
      constexpr std::size_t at = decltype(index)::value;
      part(k, adjusting_pair<at>(p), n, std::get<at>(h.adjusting));
    });
    return n;
  }
  TILTH_INLINE contact_response finish(const contact_kinematics& k, const pair_type& p, const normal_result& n,
                                       history_type& h) const {
    const vec3 tangential_force = tangential_(k, tangential_pair(p), n, h.tangential);
    const rolling_torques rolling = rolling_(k, rolling_pair(p), n, h.rolling);
    const lane_response r = combine(to_lane(k.normal), k.lever_i, k.lever_j, n, to_lane(tangential_force),
                                    {to_lane(rolling.on_i), to_lane(rolling.on_j), rolling.moment_i, rolling.moment_j});
    return {to_vec3(r.force_on_i), to_vec3(r.torque_on_i), to_vec3(r.torque_on_j),
            r.normal_force,        r.rolling_moment_i,     r.rolling_moment_j};
  }

  /// The law in lane form, for models whose parts all have one (has_lanes): straight code
  /// over plain doubles, which the engine's pair loop vectorises across contacts.
  static constexpr std::size_t normal_lane_vectors = detail::lane_vector_count<normal_type>();
  static constexpr std::size_t tangential_lane_vectors = detail::lane_vector_count<tangential_type>();
  static constexpr std::size_t rolling_lane_vectors = detail::lane_vector_count<rolling_type>();
  static constexpr std::size_t adjusting_lane_vectors = adjusting_info::lane_vectors;
  /// The parts' lane histories end to end: normal, tangential, rolling, then the adjusting parts.
  using lane_history_type =
      lane_vectors<normal_lane_vectors + tangential_lane_vectors + rolling_lane_vectors + adjusting_lane_vectors>;
  static lane_history_type to_lanes(const history_type& h)
    requires has_lanes
  {
    lane_history_type l;
    put(l, 0, normal_type::to_lanes(h.normal));
    put(l, normal_lane_vectors, tangential_type::to_lanes(h.tangential));
    put(l, normal_lane_vectors + tangential_lane_vectors, rolling_type::to_lanes(h.rolling));
    for_each_adjusting_type([&]<class Part, std::size_t At>() {
      put(l, adjusting_lane_offset<At>(), Part::to_lanes(std::get<At>(h.adjusting)));
    });
    return l;
  }
  static void from_lanes(const lane_history_type& l, history_type& h)
    requires has_lanes
  {
    normal_type::from_lanes(take<normal_lane_vectors>(l, 0), h.normal);
    tangential_type::from_lanes(take<tangential_lane_vectors>(l, normal_lane_vectors), h.tangential);
    rolling_type::from_lanes(take<rolling_lane_vectors>(l, normal_lane_vectors + tangential_lane_vectors), h.rolling);
    for_each_adjusting_type([&]<class Part, std::size_t At>() {
      Part::from_lanes(take<detail::lane_vector_count<Part>()>(l, adjusting_lane_offset<At>()),
                       std::get<At>(h.adjusting));
    });
  }
  /// The parts' settings as numbers (each part's lane_settings), for evaluate().
  struct lane_settings_type {
    [[no_unique_address]] typename detail::lane_settings_of<normal_type>::type normal;
    [[no_unique_address]] typename detail::lane_settings_of<tangential_type>::type tangential;
    [[no_unique_address]] typename detail::lane_settings_of<rolling_type>::type rolling;
    [[no_unique_address]] typename adjusting_info::settings adjusting;
  };
  [[nodiscard]] lane_settings_type settings_for_lanes() const
    requires has_lanes
  {
    lane_settings_type s{
        normal_.settings_for_lanes(), tangential_.settings_for_lanes(), rolling_.settings_for_lanes(), {}};
    for_each_adjusting([&](const auto& part, auto index) {
      std::get<decltype(index)::value>(s.adjusting) = part.settings_for_lanes();
    });
    return s;
  }
  TILTH_INLINE lane_response evaluate(const lane_kinematics& k, const pair_type& p, lane_history_type& h,
                                      const lane_settings_type& s) const
    requires has_lanes
  {
    constexpr std::size_t tangential_at = normal_lane_vectors, rolling_at = tangential_at + tangential_lane_vectors;
    auto normal_history = take<normal_lane_vectors>(h, 0);
    auto tangential_history = take<tangential_lane_vectors>(h, tangential_at);
    auto rolling_history = take<rolling_lane_vectors>(h, rolling_at);
    normal_result n = normal_.evaluate(k, normal_pair(p), normal_history, s.normal);
    for_each_adjusting([&](const auto& part, auto index) {
      constexpr std::size_t at = decltype(index)::value;
      using part_type = std::decay_t<decltype(part)>;
      auto history = take<detail::lane_vector_count<part_type>()>(h, adjusting_lane_offset<at>());
      part.evaluate(k, adjusting_pair<at>(p), n, history, std::get<at>(s.adjusting));
      put(h, adjusting_lane_offset<at>(), history);
    });
    const lane_response r = combine(k.normal, k.lever_i, k.lever_j, n,
                                    tangential_.evaluate(k, tangential_pair(p), n, tangential_history, s.tangential),
                                    rolling_.evaluate(k, rolling_pair(p), n, rolling_history, s.rolling));
    put(h, 0, normal_history);
    put(h, tangential_at, tangential_history);
    put(h, rolling_at, rolling_history);
    return r;
  }

  [[nodiscard]] const normal_type& normal() const noexcept { return normal_; }
  [[nodiscard]] const tangential_type& tangential() const noexcept { return tangential_; }
  [[nodiscard]] const rolling_type& rolling() const noexcept { return rolling_; }
  normal_type& normal() noexcept { return normal_; }
  tangential_type& tangential() noexcept { return tangential_; }
  rolling_type& rolling() noexcept { return rolling_; }
  /// An adjusting part, by type.
  template <class Part>
  [[nodiscard]] const Part& part() const noexcept {
    return std::get<Part>(adjusting_);
  }
  template <class Part>
  Part& part() noexcept {
    return std::get<Part>(adjusting_);
  }

 private:
  template <std::size_t N, std::size_t M>
  TILTH_INLINE static void put(lane_vectors<M>& to, std::size_t at, const lane_vectors<N>& from) {
    for (std::size_t v = 0; v < N; ++v) to[at + v] = from[v];
  }
  template <std::size_t N, std::size_t M>
  TILTH_INLINE static lane_vectors<N> take(const lane_vectors<M>& from, std::size_t at) {
    lane_vectors<N> to;
    for (std::size_t v = 0; v < N; ++v) to[v] = from[at + v];
    return to;
  }

  /// Each part's view of the pair: its own constants, or the material pair.
  template <class Part, class Slot>
  TILTH_INLINE static const auto& part_pair(const pair_type& p, const Slot& slot) {
    if constexpr (!own_pairs)
      return p;
    else if constexpr (detail::has_own_pair<Part>)
      return slot;
    else
      return p.materials;
  }
  TILTH_INLINE static const auto& normal_pair(const pair_type& p) {
    if constexpr (!own_pairs)
      return p;
    else
      return part_pair<normal_type>(p, p.normal);
  }
  TILTH_INLINE static const auto& tangential_pair(const pair_type& p) {
    if constexpr (!own_pairs)
      return p;
    else
      return part_pair<tangential_type>(p, p.tangential);
  }
  TILTH_INLINE static const auto& rolling_pair(const pair_type& p) {
    if constexpr (!own_pairs)
      return p;
    else
      return part_pair<rolling_type>(p, p.rolling);
  }
  template <std::size_t At>
  TILTH_INLINE static const auto& adjusting_pair(const pair_type& p) {
    if constexpr (!own_pairs)
      return p;
    else
      return part_pair<std::tuple_element_t<At, adjusting_tuple>>(p, std::get<At>(p.adjusting));
  }

  /// f(part, std::integral_constant<size_t, index>) for each adjusting part, in order.
  template <class F>
  TILTH_INLINE void for_each_adjusting(F&& f) const {
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      (f(std::get<I>(adjusting_), std::integral_constant<std::size_t, I>{}), ...);
    }(std::make_index_sequence<adjusting_count>{});
  }
  template <class F>
  TILTH_INLINE static void for_each_adjusting_type(F&& f) {
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      (f.template operator()<std::tuple_element_t<I, adjusting_tuple>, I>(), ...);
    }(std::make_index_sequence<adjusting_count>{});
  }
  /// Where adjusting part At's lane history starts in lane_history_type.
  template <std::size_t At>
  static constexpr std::size_t adjusting_lane_offset() {
    return [&]<std::size_t... I>(std::index_sequence<I...>) {
      return normal_lane_vectors + tangential_lane_vectors + rolling_lane_vectors +
             (std::size_t{0} + ... + detail::lane_vector_count<std::tuple_element_t<I, adjusting_tuple>>());
    }(std::make_index_sequence<At>{});
  }
  /// The parts' results into one response: F = F_n n + F_t; T_i = -c_i n x F_t, T_j = -c_j n x F_t,
  /// plus the rolling torques (docs/physics.md §0).
  TILTH_INLINE static lane_response combine(const lane_vec3& normal, double lever_i, double lever_j,
                                            const normal_result& n, const lane_vec3& tangential_force,
                                            const lane_torques& rolling) {
    const lane_vec3 arm = cross(normal, tangential_force);
    return {n.force * normal + tangential_force,
            -lever_i * arm + rolling.on_i,
            -lever_j * arm + rolling.on_j,
            n.force,
            rolling.moment_i,
            rolling.moment_j,
            n.declined};
  }

  template <class P>
  static bool part_reads_spin_axis(const P& part) noexcept {
    if constexpr (requires { part.reads_spin_axis(); })
      return part.reads_spin_axis();
    else
      return requires { P::needs_spin_axis; };
  }
  template <class P>
  void assign(const P& part) {
    if constexpr (std::is_same_v<typename P::role, roles::tangential>)
      tangential_ = part;
    else if constexpr (std::is_same_v<typename P::role, roles::rolling>)
      rolling_ = part;
    else
      std::get<P>(adjusting_) = part;
  }

  [[no_unique_address]] normal_type normal_{};
  [[no_unique_address]] tangential_type tangential_{};
  [[no_unique_address]] rolling_type rolling_{};
  [[no_unique_address]] adjusting_tuple adjusting_{};
};

}  // namespace tilth
