/* -*- c++ -*- ----------------------------------------------------------
   viscocrack - fix kelvin/noise: the paper's random force per node
   Documentation: fix_kelvin_noise.rst
------------------------------------------------------------------------- */

#ifndef VISCOCRACK_FIX_KELVIN_NOISE_H
#define VISCOCRACK_FIX_KELVIN_NOISE_H

#include "fix.h"

#include <cstdint>

namespace LAMMPS_NS {

class FixKelvinNoise : public Fix {
 public:
  FixKelvinNoise(class LAMMPS *, int, char **);
  ~FixKelvinNoise() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_force(int) override;
  void end_of_step() override;
  double compute_scalar() override;
  void write_restart(FILE *) override;
  void restart(char *) override;
  void grow_arrays(int) override;
  double memory_usage() override;

  // Gaussian number of zero mean and unit variance for (seed, atom, step, component)
  static double gauss(uint64_t seed, uint64_t tag, uint64_t step, uint64_t comp);

 private:
  double xi, temperature, sigma;
  uint64_t seed;
  int white;        // 1: variance xi T / dt per step (white noise), 0: xi T per step
  class FixViscocrackHeun *heun;    // non-null under fix heun
  double work;      // work done by the noise on the group (global)
  double **gamma;   // this step's force per atom (the one whose work is booked)
  int nmax;
};

}    // namespace LAMMPS_NS

#endif
