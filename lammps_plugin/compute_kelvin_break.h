/* -*- c++ -*- ----------------------------------------------------------
   viscocrack - compute kelvin/break (global) and kelvin/break/atom (per atom)
   Documentation: compute_kelvin_break.rst
------------------------------------------------------------------------- */

#ifndef VISCOCRACK_COMPUTE_KELVIN_BREAK_H
#define VISCOCRACK_COMPUTE_KELVIN_BREAK_H

#include "compute.h"

namespace LAMMPS_NS {

class BondKelvinBreak;
class FixKelvinBreakAccounts;

// global vector: dissipated energy, energy carried away by broken bonds, broken bonds
class ComputeKelvinBreak : public Compute {
 public:
  ComputeKelvinBreak(class LAMMPS *, int, char **);
  ~ComputeKelvinBreak() override;
  void init() override;
  void compute_vector() override;

 protected:
  BondKelvinBreak *bond;
};

// per-atom array: heat, broken energy, broken count, dashpot stress*volume xx yy xy
class ComputeKelvinBreakAtom : public Compute {
 public:
  enum { NCOLS = 6 };
  ComputeKelvinBreakAtom(class LAMMPS *, int, char **);
  ~ComputeKelvinBreakAtom() override;
  void init() override;
  void compute_peratom() override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
  double memory_usage() override;

 protected:
  BondKelvinBreak *bond;
  int nmax;
  double **out;
};

// global array, one row per bond type: the largest stretch of the intact bonds of that
// type since the compute was last invoked (|r - r0| with its midpoint x y and step,
// then r - r0 in tension with its midpoint and step)
class ComputeKelvinBreakStretch : public Compute {
 public:
  enum { NCOLS = 8 };
  ComputeKelvinBreakStretch(class LAMMPS *, int, char **);
  ~ComputeKelvinBreakStretch() override;
  void init() override;
  void compute_array() override;

 protected:
  BondKelvinBreak *bond;
  int nrows;
  double **out;
};

}    // namespace LAMMPS_NS

#endif
