#pragma once
/// \file
/// The ForceTerm concept: what a term must provide to take part in a stepping policy.

#include <concepts>

namespace sphmix {

/// What a force or rate term must provide to take part in a stepping policy over M.
template <class Term, class M>
concept ForceTerm = requires(const Term& t, M& m) {
  { t.accumulate(m) };
  { Term::name } -> std::convertible_to<const char*>;
};

}  // namespace sphmix
