/* -*- c++ -*- ----------------------------------------------------------
   viscocrack - fix kelvin/break/seed

   Cuts a seed crack at a fixed speed: kelvin/break bonds that cross a line
   and whose midpoint lies behind a front moving along that line are broken
   (through the bond style, so they enter the energy books and the event
   file).  Cutting stops ("release") once the crack runs ahead of the front
   by a margin, or when the cut reaches a given length.
   Documentation: fix_kelvin_break_seed.rst
------------------------------------------------------------------------- */

#ifndef VISCOCRACK_FIX_KELVIN_BREAK_SEED_H
#define VISCOCRACK_FIX_KELVIN_BREAK_SEED_H

#include "fix.h"
#include "kelvin_break_listener.h"

namespace LAMMPS_NS {

class BondKelvinBreak;

class FixKelvinBreakSeed : public Fix, public KelvinBreakListener {
 public:
  FixKelvinBreakSeed(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void setup_pre_force(int) override;
  void pre_force(int) override;
  double compute_vector(int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;

  // the break hook: a bond broke (the tip is the front-most break near the line)
  void bond_broken(const KelvinBreakRecord &) override;

 private:
  int axis, perp;         // crack grows along axis; the cut line is perp = line
  double line, start, speed, margin, length;
  double elapsed;         // time the cut has been running (its own clock)
  int released;           // 0 cutting, 1 released by the crack, 2 cut reached its length
  double t_release;       // time of release, -1 before
  double front;           // current position of the cut front
  double tip_known;       // largest crack tip reduced so far (replicated)
  double tip_local;       // largest midpoint along axis of breaks seen on this rank
  double band;            // breaks farther than this from the line do not move the tip
  bigint ncut;            // bonds cut by this fix (global)
  int substep;            // cut at the time the front passes a bond (bond style's substep)
  BondKelvinBreak *bond;

  double now() const;
  double tip();           // crack tip: largest broken-bond midpoint along axis (collective)
  void cut();
};

}    // namespace LAMMPS_NS

#endif
