// anydim::precompiled: the stencil evaluations of the 15 connection terms the builder makes (the
// library's other TUs and its consumers declare them extern).
#define ANYDIM_PRECOMPILED_BUILDING
#define ANYDIM_PRECOMPILED_BUILDING_CONNECTIONS
#include <anydim/precompiled/elastic.hpp>

#include <type_traits>

namespace anydim::detail {
template <class...>
struct term_list {};
template <class Kinds>
struct precompiled_terms_of;
template <class... K>
struct precompiled_terms_of<ConnectionKinds<K...>> {
  using type = term_list<void, typename connection_term_of<IncrementalI, K>::type...>;
};
#define ANYDIM_LISTED_CONNECTION(Term, A, B) , Term<A, B>
// The macro's list is exactly the builder's kinds, in order: a kind added to AllConnectionKinds
// without an entry here fails to compile.
static_assert(std::is_same_v<typename precompiled_terms_of<AllConnectionKinds>::type,
                             term_list<void ANYDIM_PRECOMPILED_CONNECTIONS(ANYDIM_LISTED_CONNECTION)>>);
#undef ANYDIM_LISTED_CONNECTION
} // namespace anydim::detail

#define ANYDIM_DEFINE_CONNECTION(Term, A, B) ANYDIM_INSTANTIATE_CONNECTION(, Term, A, B)
ANYDIM_PRECOMPILED_CONNECTIONS(ANYDIM_DEFINE_CONNECTION)
#undef ANYDIM_DEFINE_CONNECTION
