/* -*- c++ -*- ----------------------------------------------------------
   viscocrack - fix kelvin/break/events

   Writes one line per broken kelvin/break bond to a text file: step, time,
   both atom IDs (lower first), bond midpoint and the stretch r - r0 at
   which it broke.  Rows are gathered to rank 0 every N steps and at the
   end of each run, sorted, written and flushed, so an interrupted run
   loses at most the last N steps of events and never writes a row twice.
   Documentation: fix_kelvin_break_events.rst
------------------------------------------------------------------------- */

#ifndef VISCOCRACK_FIX_KELVIN_BREAK_EVENTS_H
#define VISCOCRACK_FIX_KELVIN_BREAK_EVENTS_H

#include "fix.h"
#include "kelvin_break_listener.h"

#include <vector>

namespace LAMMPS_NS {

class FixKelvinBreakEvents : public Fix, public KelvinBreakListener {
 public:
  static constexpr int NFIELDS = 8;    // step time id1 id2 x y z stretch

  FixKelvinBreakEvents(class LAMMPS *, int, char **);
  ~FixKelvinBreakEvents() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void end_of_step() override;
  void post_run() override;
  double memory_usage() override;

  // the break hook: one row, on the rank that records the bond
  void bond_broken(const KelvinBreakRecord &) override;

 private:
  FILE *fp;
  std::vector<double> buffer;    // NFIELDS doubles per pending event
  bigint nwritten;
  void flush();
};

}    // namespace LAMMPS_NS

#endif
