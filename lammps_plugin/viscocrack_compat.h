/* -*- c++ -*- ----------------------------------------------------------
   viscocrack - compatibility layer over the LAMMPS C++ API

   One plugin source builds against LAMMPS 29 Sep 2021 (Debian bookworm's
   20220106 package) up to 22 Jul 2025 (the current PyPI wheel).  The build
   defines VISCOCRACK_LAMMPS_VERSION_INT (YYYYMMDD of the LAMMPS it compiles
   against); every API that changed in that range is reached through the
   functions below, which compile to the plain member call on a new LAMMPS.

   Feature levels: the first LAMMPS feature release that has the API (PR):
     utils::logical()                             27 Oct 2021 (#2951)
     Modify::get_fix_by_id/_by_style/get_fix_list 27 Oct 2021 (#3001)
     Comm::forward_comm(Fix *)/reverse_comm(...)  24 Mar 2022 (Developer_updating)
     Bond::partial_flag (partial topology)         4 May 2022 (BPM, #2906)
     Bond::single_extra, Bond::svector             3 Nov 2022 (#3448)
   Checked on: 29 Sep 2021, 2 Aug 2023, 29 Aug 2024, 22 Jul 2025.  A
   VISCOCRACK_HAVE_* macro defined on the command line overrides the guess.
------------------------------------------------------------------------- */

#ifndef VISCOCRACK_COMPAT_H
#define VISCOCRACK_COMPAT_H

// compiled into LAMMPS as package VISCOCRACK: install_package.sh writes the version here
#if !defined(VISCOCRACK_LAMMPS_VERSION_INT) && defined(__has_include)
#if __has_include("viscocrack_version.h")
#include "viscocrack_version.h"
#endif
#endif
#ifndef VISCOCRACK_LAMMPS_VERSION_INT
#error "VISCOCRACK_LAMMPS_VERSION_INT (e.g. 20250722) must be defined by the build"
#endif

#define VISCOCRACK_LAMMPS_AT_LEAST(v) (VISCOCRACK_LAMMPS_VERSION_INT >= (v))

#ifndef VISCOCRACK_HAVE_UTILS_LOGICAL
#define VISCOCRACK_HAVE_UTILS_LOGICAL VISCOCRACK_LAMMPS_AT_LEAST(20211027)
#endif
#ifndef VISCOCRACK_HAVE_MODIFY_GET_FIX
#define VISCOCRACK_HAVE_MODIFY_GET_FIX VISCOCRACK_LAMMPS_AT_LEAST(20211027)
#endif
#ifndef VISCOCRACK_HAVE_COMM_OVERLOADS
#define VISCOCRACK_HAVE_COMM_OVERLOADS VISCOCRACK_LAMMPS_AT_LEAST(20220324)
#endif
#ifndef VISCOCRACK_HAVE_BOND_PARTIAL
#define VISCOCRACK_HAVE_BOND_PARTIAL VISCOCRACK_LAMMPS_AT_LEAST(20220504)
#endif
#ifndef VISCOCRACK_HAVE_BOND_SVECTOR
#define VISCOCRACK_HAVE_BOND_SVECTOR VISCOCRACK_LAMMPS_AT_LEAST(20221103)
#endif

#include "comm.h"
#include "compute.h"
#include "error.h"
#include "fix.h"
#include "lammps.h"
#include "modify.h"
#include "utils.h"
#if !VISCOCRACK_HAVE_BOND_PARTIAL
#include "neighbor.h"
#endif

#include <cstring>
#include <string>
#include <vector>

namespace LAMMPS_NS {
namespace vccompat {

  // ---- Modify: fixes by ID, by style (regex as utils::strmatch), all fixes ----
  inline Fix *get_fix_by_id(Modify *modify, const std::string &id)
  {
#if VISCOCRACK_HAVE_MODIFY_GET_FIX
    return modify->get_fix_by_id(id);
#else
    const int i = modify->find_fix(id);
    return (i < 0) ? nullptr : modify->fix[i];
#endif
  }

  inline std::vector<Fix *> get_fix_by_style(Modify *modify, const std::string &style)
  {
#if VISCOCRACK_HAVE_MODIFY_GET_FIX
    return modify->get_fix_by_style(style);
#else
    std::vector<Fix *> found;
    for (int i = 0; i < modify->nfix; i++)
      if (utils::strmatch(modify->fix[i]->style, style)) found.push_back(modify->fix[i]);
    return found;
#endif
  }

  inline std::vector<Fix *> get_fix_list(Modify *modify)
  {
#if VISCOCRACK_HAVE_MODIFY_GET_FIX
    const auto &all = modify->get_fix_list();
    return std::vector<Fix *>(all.begin(), all.end());
#else
    return std::vector<Fix *>(modify->fix, modify->fix + modify->nfix);
#endif
  }

  // ---- Comm: per-style forward/reverse communication -------------------------
  inline void forward_comm(Comm *comm, Fix *fix)
  {
#if VISCOCRACK_HAVE_COMM_OVERLOADS
    comm->forward_comm(fix);
#else
    comm->forward_comm_fix(fix);
#endif
  }

  inline void reverse_comm(Comm *comm, Fix *fix)
  {
#if VISCOCRACK_HAVE_COMM_OVERLOADS
    comm->reverse_comm(fix);
#else
    comm->reverse_comm_fix(fix);
#endif
  }

  inline void reverse_comm(Comm *comm, Compute *compute)
  {
#if VISCOCRACK_HAVE_COMM_OVERLOADS
    comm->reverse_comm(compute);
#else
    comm->reverse_comm_compute(compute);
#endif
  }

  // ---- utils::logical (yes/no, on/off, true/false, 1/0) -----------------------
  inline int logical(const char *file, int line, const char *str, bool do_abort, LAMMPS *lmp)
  {
#if VISCOCRACK_HAVE_UTILS_LOGICAL
    return utils::logical(file, line, str, do_abort, lmp);
#else
    const std::string s(str ? str : "");
    if (s == "yes" || s == "on" || s == "true" || s == "1") return 1;
    if (s == "no" || s == "off" || s == "false" || s == "0") return 0;
    const std::string msg = "Expected boolean parameter instead of '" + s + "' in input script";
    if (do_abort) lmp->error->one(file, line, msg);
    lmp->error->all(file, line, msg);
    return 0;
#endif
  }

  // ---- the partial bond topology (bonds of type 0 skipped) ----------------------------
  // LAMMPS before 4 May 2022 has no Bond::partial_flag: Neighbor::init_topology() picks
  // the builder that skips broken (type 0) bonds only for bond style quartic, fix shake,
  // or when a type-0 bond already exists at init.  Within the run in which bonds break,
  // the builder of all bonds then stops with "Bond atoms N M missing" once a broken
  // bond's atoms separate beyond the ghost cutoff.  The books call this (collectively,
  // in pre_neighbor) after the first break, so the next build skips broken bonds, as
  // newer LAMMPS does from the start; a missing atom of an intact bond stays an error.
  // init_topology() is protected: a member pointer taken through a derived class.
#if !VISCOCRACK_HAVE_BOND_PARTIAL
  struct NeighborTopology : Neighbor {
    static void reinit(Neighbor *neighbor) { (neighbor->*(&NeighborTopology::init_topology))(); }
  };
#endif
  inline void use_partial_bond_topology(LAMMPS *lmp)
  {
#if !VISCOCRACK_HAVE_BOND_PARTIAL
    NeighborTopology::reinit(lmp->neighbor);
#else
    (void) lmp;    // Bond::partial_flag = 1 (the bond's constructor) does it
#endif
  }

}    // namespace vccompat
}    // namespace LAMMPS_NS

#endif
