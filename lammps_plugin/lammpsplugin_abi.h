/* -*- c++ -*- ----------------------------------------------------------
   viscocrack: the LAMMPS plugin record, declared here because the PyPI
   `lammps` wheel ships no lammpsplugin.h.  The layout must match LAMMPS's
   own declaration exactly (five C strings, the creator union, the handle);
   it has been unchanged since 2021 and is what 22 Jul 2025 expects.
------------------------------------------------------------------------- */

#ifndef VISCOCRACK_LAMMPSPLUGIN_ABI_H
#define VISCOCRACK_LAMMPSPLUGIN_ABI_H

extern "C" {

typedef void *(lammpsplugin_factory1)(void *);
typedef void *(lammpsplugin_factory2)(void *, int, char **);

typedef struct {
  const char *version;
  const char *style;
  const char *name;
  const char *info;
  const char *author;
  union {
    lammpsplugin_factory1 *v1;
    lammpsplugin_factory2 *v2;
  } creator;
  void *handle;
} lammpsplugin_t;

typedef void (*lammpsplugin_regfunc)(lammpsplugin_t *, void *);

void lammpsplugin_init(void *lmp, void *handle, void *regfunc);
}

#endif
