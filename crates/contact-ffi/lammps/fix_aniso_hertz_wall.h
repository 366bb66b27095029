// SPDX-License-Identifier: GPL-2.0-only
// fix_aniso_hertz_wall.h: fix aniso/hertz/wall, rigid plane walls for the anisotropic Hertz law
// (eq 40 with a rigid body 2, eq 41 with R* = R, dem-core's damping on the velocity relative to
// the wall). GPL-2 because it includes LAMMPS headers (see docs/lammps.md).

#ifndef ANISO_DEM_FIX_ANISO_HERTZ_WALL_H
#define ANISO_DEM_FIX_ANISO_HERTZ_WALL_H

#include "fix.h"

struct AnisoTable;

namespace LAMMPS_NS {

class FixAnisoHertzWall : public Fix {
 public:
  FixAnisoHertzWall(class LAMMPS *, int, char **);
  ~FixAnisoHertzWall() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_force(int) override;
  double compute_vector(int) override;
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  double memory_usage() override;

 protected:
  int axis;                // 0, 1, 2 for xplane, yplane, zplane
  int has_lo, has_hi;
  double lo, hi;           // wall positions (m)
  double gamma_n;          // N s/m
  AnisoTable *table;       // the group's material
  double local_force[2];   // this rank's force by the lo and hi walls along +axis (N)
  double total_force[2];
  int reduced;
  double *atom_force;      // per atom: the force (N) along +axis by this fix's walls
  int nmax;
};

}    // namespace LAMMPS_NS

#endif
