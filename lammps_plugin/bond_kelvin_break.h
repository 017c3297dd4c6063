/* -*- c++ -*- ----------------------------------------------------------
   viscocrack - bond style kelvin/break

   Harmonic spring with a dashpot along the bond (a Kelvin-Voigt element)
   that breaks irreversibly once |r - r0| exceeds a threshold.
   Documentation: bond_kelvin_break.rst
------------------------------------------------------------------------- */

#ifndef VISCOCRACK_BOND_KELVIN_BREAK_H
#define VISCOCRACK_BOND_KELVIN_BREAK_H

#include "bond.h"

namespace LAMMPS_NS {

class FixKelvinBreakAccounts;
class FixKelvinBreakEvents;

class BondKelvinBreak : public Bond {
 public:
  enum { BREAK_OFF = 0, BREAK_BOTH = 1, BREAK_TENSION = 2 };
  // which force evaluation of which integrator is running (books of a breaking bond)
  enum { VERLET = 0, HEUN_PREDICTOR = 1, HEUN_FINAL = 2 };

  BondKelvinBreak(class LAMMPS *);
  ~BondKelvinBreak() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double equilibrium_distance(int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_data(FILE *) override;
  double single(int, double, int, int, double &) override;
  void *extract(const char *, int &) override;
  double memory_usage() override;

  // read by the companion computes and integrators of this plugin
  int break_mode;        // BREAK_OFF, BREAK_BOTH or BREAK_TENSION
  int virial_elastic;    // 1: virial/stress from the spring force only
  double dissipation_weight;    // weight of one force evaluation in the
                                // dissipation sum (1 for Verlet, 1/2 per Heun stage)
  int integrator_mode;          // VERLET, HEUN_PREDICTOR or HEUN_FINAL (set by fix heun)
  int damp_virial_request;      // set by compute kelvin/break/atom
  double **vdamp;               // per-atom damping virial (xx yy zz xy xz yz)
  int nmax_vdamp;
  int vdamp_valid;              // 1 if vdamp holds this step's values

  static const char *const accounts_id;

  // break bond n of the neighbor bond list now (also used by fix kelvin/break/seed)
  void break_bond(int n, int i1, int i2, double r, double dr);
  class FixKelvinBreakSeed *seed;    // told of every break (it tracks the crack tip)

 protected:
  double *k, *r0, *eta0, *uth;
  FixKelvinBreakAccounts *accounts;
  FixKelvinBreakEvents *events;

  void allocate();
  template <int EVFLAG, int NEWTON_BOND, int VDAMP, int TWO_D> void eval();
};

}    // namespace LAMMPS_NS

#endif
