// Python bindings of the wheeled systems of Section 13.1.2: SimpleCar (13.15), DifferentialDrive
// (13.16)/(13.17) and TrailerCar (13.19).
#include "bind_system.hpp"

namespace kinoplan::python {

void bind_wheeled(py::module_& m) {
  using systems::DifferentialDrive;
  using systems::SimpleCar;
  using systems::TrailerCar;
  using check::format_number;

  py::class_<SimpleCar> car(m, "SimpleCar", R"doc(
The simple car (13.15): state (x, y, theta) at the centre of the rear axle, action (u_s, u_phi),

    x' = u_s cos theta,  y' = u_s sin theta,  theta' = (u_s / L) tan u_phi,

with |u_phi| <= max_steer (closed) and the speeds of Section 13.1.2:

- "continuous": u_s in [-max_speed, max_speed] (the book's "simple car"),
- "tricycle": front-wheel drive, max_steer may be pi/2 (rotation in place),
- "reeds_shepp": u_s in {-max_speed, 0, max_speed},
- "dubins": u_s in {0, max_speed}.

The minimum turning radius is wheelbase / tan(max_steer).)doc");
  car.def(py::init([](double wheelbase, double max_steer, const std::string& speeds, double max_speed) {
            return SimpleCar({wheelbase, max_steer, systems::car_speeds(speeds), max_speed});
          }),
          py::arg("wheelbase") = 1.0, py::arg("max_steer") = 0.6, py::arg("speeds") = "continuous",
          py::arg("max_speed") = 1.0);
  bind_system_interface(car, DirectAccess{});
  car.def_property_readonly("wheelbase", [](const SimpleCar& c) { return c.parameters().wheelbase; })
      .def_property_readonly("max_steer", [](const SimpleCar& c) { return c.parameters().max_steer; })
      .def_property_readonly("speeds", [](const SimpleCar& c) { return std::string(to_string(c.parameters().speeds)); })
      .def_property_readonly("minimum_turning_radius", &SimpleCar::minimum_turning_radius,
                             "rho_min = L / tan(max_steer) (0 for a tricycle at max_steer = pi/2).")
      .def("__repr__", [](const SimpleCar& c) {
        const auto& p = c.parameters();
        return "SimpleCar(wheelbase=" + format_number(p.wheelbase) + ", max_steer=" + format_number(p.max_steer) +
               ", speeds='" + to_string(p.speeds) + "', max_speed=" + format_number(p.max_speed) + ")";
      });

  py::class_<DifferentialDrive> drive(m, "DifferentialDrive", R"doc(
The differential drive: state (x, y, theta) at the centre of the axle.

form "wheels" (13.16), action (u_l, u_r) in [-max_wheel_speed, max_wheel_speed]^2:
    x' = (r/2)(u_l + u_r) cos theta,  y' = (r/2)(u_l + u_r) sin theta,  theta' = (r/L)(u_r - u_l).
form "translate_rotate" (13.17), action (u_omega, u_psi) = ((u_r + u_l)/2, u_r - u_l):
    x' = r u_omega cos theta,  y' = r u_omega sin theta,  theta' = (r/L) u_psi.)doc");
  drive.def(py::init([](double wheel_radius, double axle_length, const std::string& form, double max_wheel_speed) {
              return DifferentialDrive({wheel_radius, axle_length, systems::drive_form(form), max_wheel_speed});
            }),
            py::arg("wheel_radius") = 1.0, py::arg("axle_length") = 1.0, py::arg("form") = "wheels",
            py::arg("max_wheel_speed") = 1.0);
  bind_system_interface(drive, DirectAccess{});
  drive.def_property_readonly("form", [](const DifferentialDrive& d) {
         return std::string(d.parameters().form == systems::DriveForm::wheels ? "wheels" : "translate_rotate");
       })
      .def("__repr__", [](const DifferentialDrive& d) {
        const auto& p = d.parameters();
        return "DifferentialDrive(wheel_radius=" + format_number(p.wheel_radius) + ", axle_length=" +
               format_number(p.axle_length) + ", form='" +
               (p.form == systems::DriveForm::wheels ? "wheels" : "translate_rotate") + "')";
      });

  py::class_<TrailerCar> trailers(m, "TrailerCar", R"doc(
A simple car pulling k trailers (13.19): state (x, y, theta_0, theta_1, ..., theta_k), action
(u_s, u_phi); trailer i is hitched at the centre of the rear axle of the body in front of it,
hitch_lengths[i-1] = d_i from its own axle centre, all angles in the world frame:

    theta_i' = (s / d_i) (prod_{j=1}^{i-1} cos(theta_{j-1} - theta_j)) sin(theta_{i-1} - theta_i).

At most 32 trailers.)doc");
  trailers.def(py::init([](double wheelbase, double max_steer, const std::vector<double>& hitch_lengths,
                           double max_speed) { return TrailerCar({wheelbase, max_steer, max_speed, hitch_lengths}); }),
               py::arg("wheelbase") = 1.0, py::arg("max_steer") = 0.6,
               py::arg("hitch_lengths") = std::vector<double>{1.0}, py::arg("max_speed") = 1.0);
  bind_system_interface(trailers, DirectAccess{});
  trailers.def_property_readonly("trailers", &TrailerCar::trailers, "Number k of trailers.")
      .def_property_readonly("hitch_lengths", [](const TrailerCar& t) { return t.parameters().hitch_lengths; })
      .def("__repr__", [](const TrailerCar& t) {
        const auto& p = t.parameters();
        std::string hitches;
        for (const double d : p.hitch_lengths) hitches += (hitches.empty() ? "" : ", ") + format_number(d);
        return "TrailerCar(wheelbase=" + format_number(p.wheelbase) + ", max_steer=" + format_number(p.max_steer) +
               ", hitch_lengths=[" + hitches + "])";
      });
}

}  // namespace kinoplan::python
