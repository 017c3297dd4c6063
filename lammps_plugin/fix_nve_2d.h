/* -*- c++ -*- ----------------------------------------------------------
   viscocrack - fix nve/2d: velocity Verlet on x and y only, for 2D scenes
   (replaces fix nve + fix enforce2d in one pass).  Documentation: fix_nve_2d.rst
------------------------------------------------------------------------- */

#ifndef VISCOCRACK_FIX_NVE_2D_H
#define VISCOCRACK_FIX_NVE_2D_H

#include "fix.h"

#include <vector>

namespace LAMMPS_NS {

class FixViscocrackNVE2D : public Fix {
 public:
  FixViscocrackNVE2D(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void initial_integrate(int) override;
  void final_integrate() override;
  void reset_dt() override;

 private:
  double dtv, dtf;
  std::vector<double> dtfm_type;    // dtf / mass by atom type (no per-atom division)
  template <int RMASS, int DRIFT> void kick();
};

}    // namespace LAMMPS_NS

#endif
