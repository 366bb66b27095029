/* SPDX-License-Identifier: GPL-2.0-only
 *
 * lammpsplugin.h: the plugin-registration interface of LAMMPS, declared here because the
 * pinned PyPI wheel (lammps 2025.7.22.4.0 = stable 22 Jul 2025 update 4) ships most LAMMPS
 * headers but not this one, nor version.h.
 *
 * Written for that pinned version only. The layout below is the one of LAMMPS's
 * src/lammpsplugin.h in the stable_22Jul2025 series (version, style, name, info, author, a
 * union of the two creator signatures, handle); the struct's layout has changed across LAMMPS
 * versions (the first plugin loader had neither author nor handle), and a mismatch is
 * undefined behaviour in the loader, so do not reuse this file with another LAMMPS: read that
 * version's src/lammpsplugin.h and update this one and ANISO_DEM_LAMMPS_VERSION together.
 */

#ifndef ANISO_DEM_LAMMPSPLUGIN_H
#define ANISO_DEM_LAMMPSPLUGIN_H

/* LAMMPS_VERSION of the pinned release (version.h, not shipped by the wheel). The loader
 * compares it with the running LAMMPS's version string and warns on a mismatch. */
#define ANISO_DEM_LAMMPS_VERSION "22 Jul 2025"

#ifdef __cplusplus
extern "C" {
#endif

/* Creators: pair, bond, angle, ... styles take the LAMMPS instance (v1); fix, compute and
 * region styles also take the style's arguments (v2). */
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
typedef void (*lammpsplugin_initfunc)(void *, void *, void *);

/* Called by `plugin load` with the LAMMPS instance, the dlopen handle and the register
 * function. */
void lammpsplugin_init(void *lmp, void *handle, void *regfunc);

#ifdef __cplusplus
}
#endif

#endif
