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
#include "kelvin_break_listener.h"

#include <vector>

namespace LAMMPS_NS {

class FixViscocrackHeun;
class FixViscocrackNVE2D;

class FixKelvinBreakAccounts : public Fix, public KelvinBreakListener {
 public:
  enum { HEAT = 0, BROKEN_ENERGY = 1, BROKEN_COUNT = 2, NPUBLIC = 3 };

  FixKelvinBreakAccounts(class LAMMPS *, int, char **);
  ~FixKelvinBreakAccounts() override;
  int setmask() override;
  void init() override;
  void setup_pre_exchange() override;
  void pre_exchange() override;
  void min_pre_exchange() override;
  void setup_post_neighbor() override;
  void post_neighbor() override;
  void setup_pre_neighbor() override;
  void pre_neighbor() override;    // LAMMPS before 4 May 2022 only (viscocrack_compat.h)
  void min_pre_neighbor() override;
  void setup_pre_force(int) override;
  void pre_force(int) override;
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
  // public column c of local atom i (call collect_ghosts() first)
  double value(int i, int c) const
  {
    return c == HEAT ? heat[i] - pending_weight * heat_last[i] : broken[i][c - 1];
  }

  // the integrator stage of the force evaluation that runs (KelvinScheme::Stage)
  int stage() const;
  // fix nve/2d's predictions for the current evaluation (FixViscocrackNVE2D::predicted:
  // ux uy ddx ddy per atom), or nullptr: the dashpots see atom->v
  double **prediction() const;
  // that fix, if it predicts (fix kelvin/break/window puts the rows it moves at rest in it)
  FixViscocrackNVE2D *predictor() const;
  // 1 in the first step's evaluation after the setup of a fresh run (not a continuation)
  int first_after_fresh_setup() const;
  // the bond style's force loop books every evaluation's dashpot work through this:
  // into heat_last (cleared by begin_evaluation), which end_evaluation adds whole to
  // heat, in one pass (one scattered update per bond end instead of two); the part of
  // heat_last not booked yet (pending_weight) is subtracted when the books are read
  struct HeatSink {
    double *last;
    void add(int i, double q) const { last[i] += q; }
  };
  HeatSink heat_sink() const { return {heat_last}; }
  void begin_evaluation();    // called by the bond before each force evaluation
  void end_evaluation();      // ... and after it
  // local atom i leaves the strip (fix kelvin/break/window): its books go into the
  // totals of atoms gone, and its rows start empty
  void retire(int i);
  void bond_broken(const KelvinBreakRecord &) override;    // the break hook

 private:
  double *heat;        // [nmax]
  double *heat_last;   // [nmax]
  double **broken;     // [nmax][2]: elastic energy carried away by broken bonds, their number
  FixViscocrackHeun *heun;    // the integrator, if it is fix heun (every evaluation whole)
  FixViscocrackNVE2D *verlet;    // or if it is fix nve/2d (which may predict velocities)
  int fresh_setup;                // the last setup was of a fresh run; cleared by a step
  double pending_weight;    // 1/4 after a Verlet evaluation, 1 under Heun, 0 in minimization
  double retired[NPUBLIC];  // the books of atoms that left the strip (this rank's share)
  double **dvkick;    // [nmax][3], migrates and goes into restarts
  double **vtmp;      // [nmax][3], v(n-1/2) between post_force and end_of_step
  double **vsave;     // v(n) saved around the setup evaluation
  int nmax_tmp;
  bigint kick_step;    // step at which dvkick is valid, -1 if none
  // the bonds that broke at their crossing in step kicks_step, NKICK values each (IDs lo,
  // hi, the force on lo): their weighted last force is in f of that step, but a setup
  // evaluation at that step (a resumed or continued run) no longer sees them
  std::vector<double> kicks;
  bigint kicks_step;
  int kicks_global;    // kicks holds every rank's breaks (read from a restart, or shared)
  void share_kicks();    // make kicks global (collective)
  void add_kicks();      // ... so they are added to the setup evaluation's forces
  int swapped, capture, continuation;
  int ghosts_dirty;    // ghost rows may hold values not yet summed into their owners
  int broke_here;      // a bond broke on this rank since init (LAMMPS before 4 May 2022)
  int partial_topology;    // ... and the partial bond topology builder was switched on
  void switch_topology();
  void clear_ghosts();
  void clear_last();    // heat_last = 0 on local and ghost atoms
  void grow_tmp();
};

}    // namespace LAMMPS_NS

#endif
