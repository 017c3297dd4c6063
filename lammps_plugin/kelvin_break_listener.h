/* -*- c++ -*- ----------------------------------------------------------
   viscocrack - the one break hook of bond style kelvin/break

   Every bond that breaks (by itself or cut by fix kelvin/break/seed) goes
   through BondKelvinBreak::process_broken(), which hands one record to each
   listener: the energy books, the event file, the seed's tip tracker.
   Data flows one way, from the bond to its listeners; a listener never
   calls back into the bond.  A fix becomes a listener by deriving from
   KelvinBreakListener; the bond finds its listeners in init_style, in the
   order of the input script (the books first).
------------------------------------------------------------------------- */

#ifndef VISCOCRACK_KELVIN_BREAK_LISTENER_H
#define VISCOCRACK_KELVIN_BREAK_LISTENER_H

#include "lmptype.h"

namespace LAMMPS_NS {

struct KelvinBreakRecord {
  int i1, i2;             // local indices of the two atoms (either may be a ghost)
  tagint lo, hi;          // their atom IDs, lower first
  int lo_local;           // 1 if the lower-ID atom is owned by this rank
  int record;             // 1 on exactly one rank: the one that records the bond
  int type;               // bond type before the break
  int cut;                // 1: cut by the seed, 0: broke at its threshold
  double xmid[3];         // bond midpoint
  double dr;              // stretch r - r0 at the break
  double energy;          // elastic energy that leaves with the bond (books)
  double heat;            // dashpot work of its last evaluation not booked yet (books)
  double delay;           // time since it crossed its threshold (substep yes), else 0
  double flo[3];          // force its last (weighted) evaluation put on atom lo, -flo on
                          // atom hi: nonzero only when it breaks at the crossing
};

class KelvinBreakListener {
 public:
  virtual void bond_broken(const KelvinBreakRecord &) = 0;

 protected:
  // listeners are fixes, deleted as fixes: never through this interface
  ~KelvinBreakListener() = default;
};

}    // namespace LAMMPS_NS

#endif
