/* -*- c++ -*- ----------------------------------------------------------
   viscocrack - fix kelvin/break/window: a moving window for long cracks

   Keeps only a window of the strip around the crack tip: when the tip
   comes within a distance of the window's front, the rows farthest behind
   are taken out and put back in front as intact, pre-strained lattice
   (the same atoms: a conveyor, so LAMMPS keeps its atom count and IDs),
   with their bonds to the old front, in one reneighboring step.  The
   energy that leaves with the dropped rows and the energy the new rows
   bring are kept in a ledger.  Documentation: fix_kelvin_break_window.rst
------------------------------------------------------------------------- */

#ifndef VISCOCRACK_FIX_KELVIN_BREAK_WINDOW_H
#define VISCOCRACK_FIX_KELVIN_BREAK_WINDOW_H

#include "fix.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixKelvinBreakAccounts;

class FixKelvinBreakWindow : public Fix {
 public:
  FixKelvinBreakWindow(class LAMMPS *, int, char **);
  ~FixKelvinBreakWindow() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void pre_exchange() override;
  void post_force(int) override;
  void end_of_step() override;
  double compute_vector(int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;

 private:
  enum { MAXB = 8 };    // bonds per site and direction in the template
  std::string tipvar;   // name of the equal-style variable that gives the tip [length]
  int ivar;
  double ahead;         // keep at least this much intact strip ahead of the tip
  int shift;            // rows moved per shift
  int hold;             // rows at the front held at the affine state
  bigint pending;       // step of a shift asked for, -1 if none
  int shift_rows;       // rows that shift moves

  // the strip's layout, read from the data file at the first run (restart keeps it):
  // atom ID = 1 + i + W j (column i, row j), rows a apart, row j at col_y0[i] + j a
  int have_template;
  int W, nrows;
  double a;
  std::vector<double> col_x, col_y0;
  std::vector<int> type_bottom, type_mid, type_top;    // atom types by column
  std::vector<int> bonds_up;     // [W][MAXB][3]: di dj type of the bonds a site owns
  std::vector<int> nbonds_up;    // [W]
  std::vector<int> mask_of_type;    // [ntypes+1]

  bigint jlo;           // row index of the back row (rows jlo .. jlo + nrows - 1)
  bigint rows_moved;
  double e_in, e_out, ke_out;    // the ledger (global sums)

  FixKelvinBreakAccounts *books;

  void learn_template();
  void check_layout();
  int column(tagint t) const { return (int) ((t - 1) % W); }
  bigint row(tagint t) const
  {
    const bigint slot = (t - 1) / W;
    bigint r = (slot - jlo) % nrows;
    if (r < 0) r += nrows;
    return jlo + r;
  }
  double site_y(int i, bigint j) const { return col_y0[i] + (double) j * a; }
  double front_y() const;
  tagint tag_of(int i, bigint j) const
  {
    bigint slot = j % nrows;
    if (slot < 0) slot += nrows;
    return (tagint) (1 + i + (bigint) W * slot);
  }
  void do_shift(int nshift);
  void add_bond(int i, int type, tagint partner);
};

}    // namespace LAMMPS_NS

#endif
