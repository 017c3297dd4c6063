/* -*- c++ -*- ----------------------------------------------------------
   viscocrack - fix nve/2d: velocity Verlet on x and y only, for 2D scenes
   (replaces fix nve + fix enforce2d in one pass); with predict yes the
   dashpots of bond style kelvin/break see the velocity predicted at the end
   of the step.  Documentation: fix_nve_2d.rst
------------------------------------------------------------------------- */

#ifndef VISCOCRACK_FIX_NVE_2D_H
#define VISCOCRACK_FIX_NVE_2D_H

#include "fix.h"

#include <vector>

namespace LAMMPS_NS {

class FixViscocrackNVE2D : public Fix {
 public:
  FixViscocrackNVE2D(class LAMMPS *, int, char **);
  ~FixViscocrackNVE2D() override;
  int setmask() override;
  void init() override;
  void initial_integrate(int) override;
  void pre_force(int) override;
  void final_integrate() override;
  void reset_dt() override;

  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  double memory_usage() override;

  // the prediction of this step's force evaluation for local and ghost atoms, four
  // doubles per atom: u = v(n+1/2) + dt/2 f(n)/m (x, y), then dd = dt/2 f(n)/m (x, y);
  // nullptr without predict or outside a step's evaluation (setup): then the dashpots
  // see atom->v
  double **predicted() const;
  int predicts() const { return predict; }
  // atom i was put at rest after the prediction (fix kelvin/break/window)
  void rest(int i);

 private:
  double dtv, dtf;
  std::vector<double> dtfm_type;    // dtf / mass by atom type (no per-atom division)
  int predict;
  double **pv;            // the predictions (predict yes): ux uy ddx ddy per atom
  bigint pv_step;         // the step whose evaluation they are for
  template <int RMASS, int DRIFT, int PREDICT> void kick();
};

}    // namespace LAMMPS_NS

#endif
