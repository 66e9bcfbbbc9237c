// Python binding of the chains of integrators (Example 13.4). One Python type; inside, a
// fixed-size instantiation for orders 1-3 in 1-3 dimensions, a run-time-sized one otherwise.
#include "bind_system.hpp"

#include <variant>

namespace kinoplan::python {
namespace {

using systems::IntegratorChain;

template <std::size_t I = 0>
AnyChain make_chain(int order, int dim, double u_max) {
  if constexpr (I + 1 < std::variant_size_v<AnyChain>) {
    using Chain = std::variant_alternative_t<I, AnyChain>;
    // Chain(Order, Dim) with its compile-time sizes; the dynamic one is last.
    constexpr int n = Chain::N;
    if (n != Eigen::Dynamic && order * dim == n && order == (n / Chain::Action::RowsAtCompileTime) &&
        dim == Chain::Action::RowsAtCompileTime)
      return Chain(order, dim, u_max);
    return make_chain<I + 1>(order, dim, u_max);
  } else {
    return IntegratorChain<>(order, dim, u_max);
  }
}

struct VariantAccess {
  template <class F>
  decltype(auto) operator()(const Integrators& bound, F&& f) const {
    return std::visit([&](const auto& s) -> decltype(auto) { return f(s); }, bound.chain);
  }
};

}  // namespace

void bind_integrator_chains(py::module_& m) {
  py::class_<Integrators> cls(m, "Integrators", R"doc(
Chain of integrators q^(order) = u with q, u in R^dim (Example 13.4), a linear system x' = Ax + Bu.

The state is x = (q, q', ..., q^(order-1)) laid out derivative by derivative (13.36); the action
bounds are |u_i| <= u_max. The "exact" integrator applies to it.)doc");
  cls.def(py::init([](int order, int dim, double u_max) { return Integrators{make_chain(order, dim, u_max)}; }),
          py::arg("order"), py::arg("dim") = 1, py::arg("u_max") = 1.0);
  bind_system_interface(cls, VariantAccess{});
  cls.def_property_readonly("order", [](const Integrators& c) { return VariantAccess{}(c, [](const auto& s) { return s.order(); }); });
  cls.def_property_readonly("dim", [](const Integrators& c) { return VariantAccess{}(c, [](const auto& s) { return s.dim(); }); });
  cls.def_property_readonly("A", [](const Integrators& c) { return VariantAccess{}(c, [](const auto& s) { return Eigen::MatrixXd(s.A()); }); },
                            "The matrix A of x' = Ax + Bu.");
  cls.def_property_readonly("B", [](const Integrators& c) { return VariantAccess{}(c, [](const auto& s) { return Eigen::MatrixXd(s.B()); }); },
                            "The matrix B of x' = Ax + Bu.");
  cls.def("__repr__", [](const Integrators& c) {
    return VariantAccess{}(c, [](const auto& s) {
      return "Integrators(order=" + std::to_string(s.order()) + ", dim=" + std::to_string(s.dim()) + ")";
    });
  });
}

}  // namespace kinoplan::python
