// SPDX-License-Identifier: GPL-2.0-only
// fix_aniso_hertz_wall.cpp: fix aniso/hertz/wall (see the header and docs/lammps.md).
//
//   fix ID group aniso/hertz/wall xplane|yplane|zplane LO HI MATERIAL GAMMA_N
//
// LO and HI are the positions (m) of a lower and an upper rigid plane wall normal to the axis,
// either one NULL for none. MATERIAL is the group's material (a built-in name, or a table path
// if it contains a '/' or ends in ".bin"), GAMMA_N >= 0 the normal damping (N s/m). A sphere
// touches the lower wall when x_axis - LO < radius. Global vector (2): the force (N) along +axis
// that the lower and the upper wall exert on the group, summed over all ranks. Per-atom vector:
// the force (N) along +axis that the walls exert on each atom (0 off the walls and outside the
// group), as of the last force computation.

#include "fix_aniso_hertz_wall.h"

#include "aniso_dem.h"

#include "atom.h"
#include "modify.h"
#include "error.h"
#include "memory.h"
#include "update.h"
#include "utils.h"

#include <cmath>
#include <cstring>
#include <mpi.h>
#include <string>

using namespace LAMMPS_NS;
using namespace FixConst;

FixAnisoHertzWall::FixAnisoHertzWall(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), axis(2), has_lo(0), has_hi(0), lo(0.0), hi(0.0), gamma_n(0.0),
    table(nullptr), reduced(0), atom_force(nullptr), nmax(0)
{
  if (narg != 8)
    error->all(FLERR,
               "fix aniso/hertz/wall needs 8 arguments (ID group aniso/hertz/wall "
               "xplane|yplane|zplane LO HI MATERIAL GAMMA_N), got {}",
               narg);
  if (strcmp(arg[3], "xplane") == 0) axis = 0;
  else if (strcmp(arg[3], "yplane") == 0) axis = 1;
  else if (strcmp(arg[3], "zplane") == 0) axis = 2;
  else
    error->all(FLERR, "fix aniso/hertz/wall: wall '{}' is not xplane, yplane or zplane", arg[3]);
  if (strcmp(arg[4], "NULL") != 0) {
    has_lo = 1;
    lo = utils::numeric(FLERR, arg[4], false, lmp);
  }
  if (strcmp(arg[5], "NULL") != 0) {
    has_hi = 1;
    hi = utils::numeric(FLERR, arg[5], false, lmp);
  }
  if (!has_lo && !has_hi) error->all(FLERR, "fix aniso/hertz/wall: LO and HI are both NULL");
  if (has_lo && has_hi && !(lo < hi))
    error->all(FLERR, "fix aniso/hertz/wall: LO {} must be below HI {}", lo, hi);
  gamma_n = utils::numeric(FLERR, arg[7], false, lmp);
  if (!(gamma_n >= 0.0) || !std::isfinite(gamma_n))
    error->all(FLERR, "fix aniso/hertz/wall: GAMMA_N must be finite and >= 0 (N s/m), got {}",
               arg[7]);

  const std::string material = arg[6];
  const bool is_path = material.find('/') != std::string::npos ||
      (material.size() > 4 && material.compare(material.size() - 4, 4, ".bin") == 0);
  const int status = is_path ? aniso_table_open(material.c_str(), &table)
                             : aniso_table_open_builtin(material.c_str(), &table);
  if (status != ANISO_OK || table == nullptr)
    error->all(FLERR, "fix aniso/hertz/wall: cannot open {} '{}' (status {}): {}",
               is_path ? "table file" : "built-in material", material, status,
               aniso_last_error());

  vector_flag = 1;
  size_vector = 2;
  global_freq = 1;
  extvector = 1;
  local_force[0] = local_force[1] = total_force[0] = total_force[1] = 0.0;

  peratom_flag = 1;
  size_peratom_cols = 0;
  peratom_freq = 1;
  FixAnisoHertzWall::grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  for (int i = 0; i < atom->nlocal; i++) atom_force[i] = 0.0;
}

FixAnisoHertzWall::~FixAnisoHertzWall()
{
  if (modify->get_fix_by_id(id)) atom->delete_callback(id, Atom::GROW);
  memory->destroy(atom_force);
  aniso_table_close(table);
}

void FixAnisoHertzWall::grow_arrays(int n)
{
  memory->grow(atom_force, n, "aniso/hertz/wall:atom_force");
  vector_atom = atom_force;
  nmax = n;
}

void FixAnisoHertzWall::copy_arrays(int i, int j, int /*delflag*/)
{
  atom_force[j] = atom_force[i];
}

double FixAnisoHertzWall::memory_usage()
{
  return static_cast<double>(nmax) * sizeof(double);
}

int FixAnisoHertzWall::setmask()
{
  return POST_FORCE;
}

void FixAnisoHertzWall::init()
{
  if (!atom->quat_flag)
    error->all(FLERR,
               "Fix aniso/hertz/wall needs a quaternion per atom: use 'atom_style bpm/sphere'");
  if (!atom->radius_flag)
    error->all(FLERR,
               "Fix aniso/hertz/wall needs a radius per atom: use 'atom_style bpm/sphere'");
  if (strcmp(update->unit_style, "si") != 0)
    error->all(FLERR,
               "Fix aniso/hertz/wall needs 'units si' (its tables are in Pa), got 'units {}'",
               update->unit_style);
}

void FixAnisoHertzWall::setup(int vflag)
{
  post_force(vflag);
}

void FixAnisoHertzWall::post_force(int /*vflag*/)
{
  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  double **quat = atom->quat;
  double *radius = atom->radius;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  local_force[0] = local_force[1] = 0.0;
  reduced = 0;

  for (int i = 0; i < nlocal; i++) {
    atom_force[i] = 0.0;
    if (!(mask[i] & groupbit)) continue;
    for (int side = 0; side < 2; side++) {
      if (side == 0 ? !has_lo : !has_hi) continue;
      const double gap = side == 0 ? x[i][axis] - lo : hi - x[i][axis];
      if (gap >= radius[i]) continue;
      // the normal from the sphere to the wall: -axis for the lower wall, +axis for the upper
      const double sign = side == 0 ? -1.0 : 1.0;
      double n[3] = {0.0, 0.0, 0.0};
      n[axis] = sign;
      double e_star = 0.0;
      int status = aniso_composite_modulus(table, quat[i], nullptr, nullptr, n, &e_star);
      if (status != ANISO_OK)
        error->one(FLERR, "fix aniso/hertz/wall: atom {}: composite modulus failed (status {}): {}",
                   atom->tag[i], status, aniso_last_error());
      const double delta = radius[i] - gap;
      double fe = 0.0, stiffness = 0.0;
      status = aniso_sphere_force(e_star, radius[i], delta, &fe, &stiffness);
      if (status != ANISO_OK)
        error->one(FLERR, "fix aniso/hertz/wall: atom {}: force failed (status {}): {}",
                   atom->tag[i], status, aniso_last_error());
      // d(delta)/dt = v . n (the wall is at rest)
      const double delta_dot = sign * v[i][axis];
      double fw = fe + gamma_n * delta_dot;
      if (fw < 0.0) fw = 0.0;
      // the wall pushes the sphere along -n
      f[i][axis] -= sign * fw;
      atom_force[i] -= sign * fw;
      local_force[side] -= sign * fw;
    }
  }
}

double FixAnisoHertzWall::compute_vector(int n)
{
  if (!reduced) {
    MPI_Allreduce(local_force, total_force, 2, MPI_DOUBLE, MPI_SUM, world);
    reduced = 1;
  }
  return total_force[n];
}
