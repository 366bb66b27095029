// SPDX-License-Identifier: GPL-2.0-only
// plugin.cpp: registers pair style aniso/hertz and fix aniso/hertz/wall with `plugin load` (LAMMPS PLUGIN package).

#include "lammpsplugin.h"
#include "fix_aniso_hertz_wall.h"
#include "pair_aniso_hertz.h"

using namespace LAMMPS_NS;

static Pair *aniso_hertz_creator(LAMMPS *lmp)
{
  return new PairAnisoHertz(lmp);
}

static Fix *aniso_hertz_wall_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixAnisoHertzWall(lmp, argc, argv);
}

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  lammpsplugin_t plugin;
  auto register_plugin = (lammpsplugin_regfunc) regfunc;

  plugin.version = ANISO_DEM_LAMMPS_VERSION;
  plugin.style = "pair";
  plugin.name = "aniso/hertz";
  plugin.info = "aniso-dem: Hertz normal contact of elastically anisotropic spheres "
                "(orientation-dependent modulus from contact tables) with viscous damping";
  plugin.author = "aniso-dem";
  plugin.creator.v1 = (lammpsplugin_factory1 *) &aniso_hertz_creator;
  plugin.handle = handle;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "aniso/hertz/wall";
  plugin.info = "aniso-dem: rigid plane walls for the anisotropic Hertz law with viscous damping";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &aniso_hertz_wall_creator;
  (*register_plugin)(&plugin, lmp);
}
