// The columns of a body's particles, or of a ForceOperator's work columns, in the order of the
// unknowns (ux, uy, theta on the square lattice; ux, uy, uz, tx, ty, tz on the cubic one): the
// state, the internal force and torque, and the dead load. Code written once over both lattices
// loops over these instead of naming each lattice's columns.
#pragma once

#include <array>
#include <type_traits>

#include "engine/model/particles.h"

namespace mpstopo {

namespace detail {
template <class Columns, class Member>
using ColumnPointer = std::conditional_t<std::is_const_v<Columns>, const std::remove_cvref_t<Member>*,
                                         std::remove_cvref_t<Member>*>;
}  // namespace detail

template <class Columns>
auto state_columns(Columns& p) {
  using Pointer = detail::ColumnPointer<Columns, decltype(p.ux)>;
  if constexpr (requires { p.uz; })
    return std::array<Pointer, 6>{&p.ux, &p.uy, &p.uz, &p.tx, &p.ty, &p.tz};
  else
    return std::array<Pointer, 3>{&p.ux, &p.uy, &p.theta};
}

template <class Columns>
auto force_columns(Columns& p) {
  using Pointer = detail::ColumnPointer<Columns, decltype(p.fx)>;
  if constexpr (requires { p.fz; })
    return std::array<Pointer, 6>{&p.fx, &p.fy, &p.fz, &p.mx, &p.my, &p.mz};
  else
    return std::array<Pointer, 3>{&p.fx, &p.fy, &p.torque};
}

// The dead load's components, one a direction of the lattice's space (particles only).
template <class Columns>
auto load_columns(Columns& p) {
  using Pointer = detail::ColumnPointer<Columns, decltype(p.load_x)>;
  if constexpr (requires { p.load_z; })
    return std::array<Pointer, 3>{&p.load_x, &p.load_y, &p.load_z};
  else
    return std::array<Pointer, 2>{&p.load_x, &p.load_y};
}

}  // namespace mpstopo
