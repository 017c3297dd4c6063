/* ----------------------------------------------------------------------
   viscocrack - plugin entry point: registers every style of the plugin.

   LAMMPS checks nothing about a plugin's binary interface, so the plugin
   compares, through the C library interface (whose layout does not depend
   on the LAMMPS version), the version it was compiled against with the
   one that loads it, and registers nothing on a mismatch: LAMMPS then
   stops with "Unrecognized bond style" after our message instead of
   running code built for another class layout.
------------------------------------------------------------------------- */

#include "lammpsplugin_abi.h"

#include "bond_kelvin_break.h"
#include "compute_kelvin_break.h"
#include "fix_kelvin_break_accounts.h"
#include "fix_kelvin_break_events.h"
#include "fix_kelvin_break_seed.h"
#include "fix_kelvin_break_window.h"
#include "fix_heun.h"
#include "fix_kelvin_noise.h"
#include "fix_nve_2d.h"

#include "library.h"

#include <cstdio>

#ifndef VISCOCRACK_LAMMPS_VERSION_INT
#error "VISCOCRACK_LAMMPS_VERSION_INT (e.g. 20250722) must be defined by the build"
#endif
#ifndef VISCOCRACK_LAMMPS_VERSION_STR
#error "VISCOCRACK_LAMMPS_VERSION_STR (e.g. \"22 Jul 2025\") must be defined by the build"
#endif

using namespace LAMMPS_NS;

// the LAMMPS this file was compiled for, readable in the file without loading it
// (viscocrack.workflows.launch.plugin_build_version: `viscocrack info`, and the check
// before a run with VISCOCRACK_LMP and VISCOCRACK_PLUGIN)
#define VISCOCRACK_STR2(x) #x
#define VISCOCRACK_STR(x) VISCOCRACK_STR2(x)
extern "C" {
extern const char viscocrack_plugin_build[];
const char viscocrack_plugin_build[] =
    "viscocrack-plugin-build: lammps " VISCOCRACK_STR(VISCOCRACK_LAMMPS_VERSION_INT) " (" VISCOCRACK_LAMMPS_VERSION_STR ")";
}

// package/install_package.sh reads the style, name and class of every registration below
// to write the style headers of the compiled-in package: keep one creator<Class> each
template <class T> static void *bond_creator(void *lmp)
{
  return (void *) new T((LAMMPS *) lmp);
}

template <class T> static void *fix_creator(void *lmp, int narg, char **arg)
{
  return (void *) new T((LAMMPS *) lmp, narg, arg);
}

template <class T> static void *compute_creator(void *lmp, int narg, char **arg)
{
  return (void *) new T((LAMMPS *) lmp, narg, arg);
}

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  const int running = lammps_version(lmp);
  if (running != VISCOCRACK_LAMMPS_VERSION_INT) {
    fprintf(stderr,
            "ERROR: viscocrack plugin was compiled for LAMMPS %d but is loaded into LAMMPS %d; "
            "its styles are not registered. Rebuild it against this LAMMPS "
            "(pip install --force-reinstall viscocrack, or cmake with -DLAMMPS_SOURCE_DIR).\n",
            VISCOCRACK_LAMMPS_VERSION_INT, running);
    fflush(stderr);
    return;
  }

  auto reg = (lammpsplugin_regfunc) regfunc;
  lammpsplugin_t p;
  p.version = VISCOCRACK_LAMMPS_VERSION_STR;
  p.author = "viscocrack developers";
  p.handle = handle;

  p.style = "bond";
  p.name = "kelvin/break";
  p.info = "viscocrack bond style kelvin/break (spring + dashpot, irreversible breaking)";
  p.creator.v1 = (lammpsplugin_factory1 *) &bond_creator<BondKelvinBreak>;
  reg(&p, lmp);

  p.style = "fix";
  p.name = "KELVIN/BREAK/ACCOUNTS";
  p.info = "viscocrack internal per-atom energy books of kelvin/break";
  p.creator.v2 = (lammpsplugin_factory2 *) &fix_creator<FixKelvinBreakAccounts>;
  reg(&p, lmp);

  p.name = "kelvin/break/events";
  p.info = "viscocrack broken-bond event file";
  p.creator.v2 = (lammpsplugin_factory2 *) &fix_creator<FixKelvinBreakEvents>;
  reg(&p, lmp);

  p.name = "kelvin/break/seed";
  p.info = "viscocrack seed crack cut at a fixed speed";
  p.creator.v2 = (lammpsplugin_factory2 *) &fix_creator<FixKelvinBreakSeed>;
  reg(&p, lmp);

  p.name = "kelvin/break/window";
  p.info = "viscocrack moving window: a conveyor of strip rows around the crack tip";
  p.creator.v2 = (lammpsplugin_factory2 *) &fix_creator<FixKelvinBreakWindow>;
  reg(&p, lmp);

  p.name = "heun";
  p.info = "viscocrack Heun (explicit trapezoid) integrator";
  p.creator.v2 = (lammpsplugin_factory2 *) &fix_creator<FixViscocrackHeun>;
  reg(&p, lmp);

  p.name = "kelvin/noise";
  p.info = "viscocrack random force per node (the paper's thermal noise)";
  p.creator.v2 = (lammpsplugin_factory2 *) &fix_creator<FixKelvinNoise>;
  reg(&p, lmp);

  p.name = "nve/2d";
  p.info = "viscocrack velocity Verlet on x, y only (fix nve + enforce2d in one pass)";
  p.creator.v2 = (lammpsplugin_factory2 *) &fix_creator<FixViscocrackNVE2D>;
  reg(&p, lmp);

  p.style = "compute";
  p.name = "kelvin/break";
  p.info = "viscocrack global energy books of kelvin/break";
  p.creator.v2 = (lammpsplugin_factory2 *) &compute_creator<ComputeKelvinBreak>;
  reg(&p, lmp);

  p.name = "kelvin/break/atom";
  p.info = "viscocrack per-atom heat, broken bonds and dashpot stress";
  p.creator.v2 = (lammpsplugin_factory2 *) &compute_creator<ComputeKelvinBreakAtom>;
  reg(&p, lmp);

  p.name = "kelvin/break/stretch";
  p.info = "viscocrack largest stretch of the intact bonds of each type";
  p.creator.v2 = (lammpsplugin_factory2 *) &compute_creator<ComputeKelvinBreakStretch>;
  reg(&p, lmp);
}
