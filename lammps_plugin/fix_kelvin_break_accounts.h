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
  // public columns first; HEAT_NEW holds this evaluation's dashpot power times dt,
  // HEAT_PENDING the part of the last evaluation not yet on the books
  enum { HEAT = 0, BROKEN_ENERGY = 1, BROKEN_COUNT = 2, NPUBLIC = 3, HEAT_NEW = 3,
         HEAT_PENDING = 4, NCOLS = 5 };

  FixKelvinBreakAccounts(class LAMMPS *, int, char **);
  ~FixKelvinBreakAccounts() override;
  int setmask() override;
  void init() override;
  void setup_pre_force(int) override;
  void setup(int) override;
  void pre_force(int) override;
  void post_force(int) override;
  void post_run() override;
  void end_of_step_books(int continuation);
  void write_restart(FILE *) override;
  void restart(char *) override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;

  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
  double memory_usage() override;

  // global sums over all atoms (collective)
  void totals(double *out);

  double **acc;    // [nmax][NCOLS]; ghost rows collect newton_bond contributions
  int halfstep_restore;    // 0 disables the half-step velocity restore (integrators
                           // whose force evaluation uses full-step velocities)

 private:
  // Velocity Verlet evaluates the dashpots with v(n-1/2).  The setup force
  // evaluation of a new run (or after read_restart) only has v(n); to continue
  // exactly, the last half kick dv = dt f/(2m) is kept and v(n) - dv used there.
  double **dvkick;    // [nmax][3]
  double **vsave;     // full-step velocities saved around the setup evaluation
  int nmax_vsave;
  bigint kick_step;    // step at which dvkick is valid, -1 if none
  int swapped;
  void clear_ghosts();
  void store_kick(double **dst, int nlocal);
};

}    // namespace LAMMPS_NS

#endif
