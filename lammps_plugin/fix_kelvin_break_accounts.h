/* -*- c++ -*- ----------------------------------------------------------
   viscocrack - internal fix KELVIN/BREAK/ACCOUNTS

   Per-atom running sums of the energy books of bond style kelvin/break:
   energy dissipated by the dashpots, elastic energy carried away by
   broken bonds, and the number of broken bonds of each atom.  The sums
   travel with their atoms and go into restart files, so totals survive
   migration, a change of rank count and a restart.  Created by the bond
   style; users read it through compute kelvin/break and kelvin/break/atom.
------------------------------------------------------------------------- */

#ifndef VISCOCRACK_FIX_KELVIN_BREAK_ACCOUNTS_H
#define VISCOCRACK_FIX_KELVIN_BREAK_ACCOUNTS_H

#include "fix.h"

namespace LAMMPS_NS {

class FixKelvinBreakAccounts : public Fix {
 public:
  // public columns first; HEAT_NEW holds the dashpot power times dt of the
  // evaluations since the last booking, HEAT_PENDING the part of the last
  // evaluation not yet on the books (velocity Verlet)
  enum { HEAT = 0, BROKEN_ENERGY = 1, BROKEN_COUNT = 2, NPUBLIC = 3, HEAT_NEW = 3,
         HEAT_PENDING = 4, NCOLS = 5 };

  FixKelvinBreakAccounts(class LAMMPS *, int, char **);
  ~FixKelvinBreakAccounts() override;
  int setmask() override;
  void init() override;
  void setup_post_neighbor() override;
  void post_neighbor() override;
  void setup_pre_force(int) override;
  void pre_force(int) override {}
  void setup(int) override;
  void post_force(int) override;
  void end_of_step() override;
  void min_setup(int) override;
  void min_post_force(int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;

  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
  double memory_usage() override;

  void totals(double *out);    // global sums of the public columns (collective)
  void collect_ghosts();       // newton_bond: sum ghost rows into their owners, clear them

  double **acc;     // [nmax][NCOLS]
  int heun_mode;    // set by fix heun: every evaluation is booked whole at the next post_force

 private:
  // Velocity Verlet evaluates the dashpots with v(n-1/2).  The setup evaluation of a
  // run that continues at step n (same process, or from a restart written at n) only
  // has v(n); the last half kick dv = v(n) - v(n-1/2), recorded on the last step of a
  // run and on restart steps, gives it back the velocities the run would have used.
  double **dvkick;    // [nmax][3], migrates and goes into restarts
  double **vtmp;      // [nmax][3], v(n-1/2) between post_force and end_of_step
  double **vsave;     // v(n) saved around the setup evaluation
  int nmax_tmp;
  bigint kick_step;    // step at which dvkick is valid, -1 if none
  int swapped, capture;
  void clear_ghosts();
  void book(int continuation);
  void grow_tmp();
};

}    // namespace LAMMPS_NS

#endif
