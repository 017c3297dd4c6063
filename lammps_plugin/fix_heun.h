/* -*- c++ -*- ----------------------------------------------------------
   viscocrack - fix heun: Heun's method (explicit trapezoid, RK2), the
   integrator of the paper, in place of fix nve.
   Documentation: fix_heun.rst
------------------------------------------------------------------------- */

#ifndef VISCOCRACK_FIX_HEUN_H
#define VISCOCRACK_FIX_HEUN_H

#include "fix.h"

#include <vector>

namespace LAMMPS_NS {

class FixViscocrackHeun : public Fix {
 public:
  FixViscocrackHeun(class LAMMPS *, int, char **);
  ~FixViscocrackHeun() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void initial_integrate(int) override;
  void final_integrate() override;
  void post_run() override;
  void reset_dt() override;

  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  double memory_usage() override;

  // velocity at the start of the step in progress of local atom i (v_n)
  const double *step_start_velocity(int i) const { return store[i]; }
  // which of the two force evaluations of a step runs (KelvinScheme::HEUN_PREDICTOR, or
  // HEUN_END: the evaluation at the end of a step, which is the next step's first)
  int stage() const { return stage_; }

 private:
  double dtv, dtf;
  double **store;    // v_n, f_n of the step in progress: [nmax][6]
  std::vector<Fix *> force_fixes;    // fixes with post_force, re-applied at the 2nd evaluation
  int stage_;
  void evaluate_forces();
};

}    // namespace LAMMPS_NS

#endif
