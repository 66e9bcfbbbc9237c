// SUNDIALS CVODE (v6 API) behind the narrow CvodeSolver interface of kinoplan/sim/cvode.hpp.

#include "kinoplan/sim/cvode.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <stdexcept>
#include <string>

namespace kinoplan {

namespace {
void require(int flag, const char* call) {
  if (flag < 0) throw std::runtime_error(std::string("CVODE: ") + call + " failed with flag " + std::to_string(flag));
}
}  // namespace

struct CvodeSolver::Impl {
  int dim = 0;
  SUNContext context = nullptr;
  N_Vector y = nullptr;
  SUNMatrix matrix = nullptr;
  SUNLinearSolver linear_solver = nullptr;
  void* memory = nullptr;
  bool initialised = false;
  Rhs rhs = nullptr;
  void* user = nullptr;

  static int evaluate(realtype, N_Vector y, N_Vector ydot, void* data) {
    auto* self = static_cast<Impl*>(data);
    self->rhs(N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), self->user);
    return 0;
  }

  ~Impl() {
    if (memory) CVodeFree(&memory);
    if (linear_solver) SUNLinSolFree(linear_solver);
    if (matrix) SUNMatDestroy(matrix);
    if (y) N_VDestroy(y);
    if (context) SUNContext_Free(&context);
  }
};

CvodeSolver::CvodeSolver(int dim, CvodeMethod method, double rtol, double atol) : impl_(std::make_unique<Impl>()) {
  if (dim <= 0) check::fail("Cvode", "state dimension must be positive, got " + std::to_string(dim));
  impl_->dim = dim;
  require(SUNContext_Create(nullptr, &impl_->context), "SUNContext_Create");
  impl_->y = N_VNew_Serial(dim, impl_->context);
  if (!impl_->y) throw std::runtime_error("CVODE: N_VNew_Serial failed");
  impl_->memory = CVodeCreate(method == CvodeMethod::bdf ? CV_BDF : CV_ADAMS, impl_->context);
  if (!impl_->memory) throw std::runtime_error("CVODE: CVodeCreate failed");
  N_VConst(0.0, impl_->y);
  require(CVodeInit(impl_->memory, &Impl::evaluate, 0.0, impl_->y), "CVodeInit");
  require(CVodeSetUserData(impl_->memory, impl_.get()), "CVodeSetUserData");
  require(CVodeSStolerances(impl_->memory, rtol, atol), "CVodeSStolerances");
  require(CVodeSetMaxNumSteps(impl_->memory, 1'000'000), "CVodeSetMaxNumSteps");
  impl_->matrix = SUNDenseMatrix(dim, dim, impl_->context);
  impl_->linear_solver = SUNLinSol_Dense(impl_->y, impl_->matrix, impl_->context);
  if (!impl_->matrix || !impl_->linear_solver) throw std::runtime_error("CVODE: dense solver creation failed");
  require(CVodeSetLinearSolver(impl_->memory, impl_->linear_solver, impl_->matrix), "CVodeSetLinearSolver");
}

CvodeSolver::~CvodeSolver() = default;

int CvodeSolver::dim() const { return impl_->dim; }

void CvodeSolver::start(const double* x0, double stop_time, Rhs rhs, void* user) {
  impl_->rhs = rhs;
  impl_->user = user;
  double* y = N_VGetArrayPointer(impl_->y);
  for (int i = 0; i < impl_->dim; ++i) y[i] = x0[i];
  require(CVodeReInit(impl_->memory, 0.0, impl_->y), "CVodeReInit");
  require(CVodeSetStopTime(impl_->memory, stop_time), "CVodeSetStopTime");
}

void CvodeSolver::advance_to(double t, double* x) {
  realtype reached = 0.0;
  require(CVode(impl_->memory, t, impl_->y, &reached, CV_NORMAL), "CVode");
  const double* y = N_VGetArrayPointer(impl_->y);
  for (int i = 0; i < impl_->dim; ++i) x[i] = y[i];
}

}  // namespace kinoplan
