// SPDX-License-Identifier: GPL-2.0-only
// pair_aniso_hertz.cpp: pair style aniso/hertz (see pair_aniso_hertz.h and docs/lammps.md).
//
//   pair_style aniso/hertz
//   pair_coeff I J MATERIAL GAMMA_N
//   pair_coeff I J MATERIAL_I MATERIAL_J GAMMA_N
//
// MATERIAL is a built-in material name (aniso_table_open_builtin: "zirconia", "quartz", ...)
// or, if it contains a '/' or ends in ".bin", the path of a table file (aniso_table_open).
// With one MATERIAL (I, J may be wildcards) both bodies of a contact between types I and J are
// of it; with two (I, J plain type numbers) the type-I body is of MATERIAL_I and the type-J
// body of MATERIAL_J. GAMMA_N >= 0 is the
// normal damping coefficient (N s/m). Units must be si (the tables are in Pa).

#include "pair_aniso_hertz.h"

#include "aniso_dem.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "fix.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "update.h"
#include "utils.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <mpi.h>

using namespace LAMMPS_NS;

PairAnisoHertz::PairAnisoHertz(LAMMPS *lmp) : Pair(lmp), gamma_n(nullptr)
{
  single_enable = 1;
  no_virial_fdotr_compute = 1;
  finitecutflag = 1;    // the cutoff is the sum of the two radii
  restartinfo = 1;      // the pair_coeff settings (tables are reopened by name or path)
  writedata = 0;
}

PairAnisoHertz::~PairAnisoHertz()
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    memory->destroy(gamma_n);
  }
  for (auto &kv : opened) aniso_table_close(kv.second);
}

void PairAnisoHertz::allocate()
{
  allocated = 1;
  const int n = atom->ntypes + 1;
  memory->create(setflag, n, n, "pair:setflag");
  memory->create(cutsq, n, n, "pair:cutsq");
  memory->create(gamma_n, n, n, "pair:gamma_n");
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) {
      setflag[i][j] = 0;
      cutsq[i][j] = 0.0;
      gamma_n[i][j] = 0.0;
    }
  table.assign((size_t) n * n, nullptr);
  spec.assign((size_t) n * n, std::string());
  maxrad.assign(n, 0.0);
}

void PairAnisoHertz::settings(int narg, char **arg)
{
  if (narg != 0)
    error->all(FLERR, "pair_style aniso/hertz takes no arguments, got {} (first: '{}')", narg,
               arg[0]);
}

AnisoTable *PairAnisoHertz::open_table(const std::string &material)
{
  auto found = opened.find(material);
  if (found != opened.end()) return found->second;
  const bool is_path = material.find('/') != std::string::npos ||
      (material.size() > 4 && material.compare(material.size() - 4, 4, ".bin") == 0);
  AnisoTable *t = nullptr;
  const int status = is_path ? aniso_table_open(material.c_str(), &t)
                             : aniso_table_open_builtin(material.c_str(), &t);
  if (status != ANISO_OK || t == nullptr)
    error->all(FLERR, "pair_coeff aniso/hertz: cannot open {} '{}' (status {}): {}",
               is_path ? "table file" : "built-in material", material, status,
               aniso_last_error());
  opened[material] = t;
  return t;
}

void PairAnisoHertz::coeff(int narg, char **arg)
{
  if (narg != 4 && narg != 5)
    error->all(FLERR,
               "pair_coeff for aniso/hertz needs 4 or 5 arguments (I J MATERIAL GAMMA_N or "
               "I J MATERIAL_I MATERIAL_J GAMMA_N), got {}",
               narg);
  if (!allocated) allocate();

  const char *gamma_arg = arg[narg - 1];
  const double gamma = utils::numeric(FLERR, gamma_arg, false, lmp);
  if (!(gamma >= 0.0) || !std::isfinite(gamma))
    error->all(FLERR, "pair_coeff aniso/hertz: GAMMA_N must be finite and >= 0 (N s/m), got {}",
               gamma_arg);
  const int n = atom->ntypes + 1;
  auto set = [&](int i, int j, const std::string &mi, const std::string &mj) {
    gamma_n[i][j] = gamma;
    table[(size_t) i * n + j] = open_table(mi);
    table[(size_t) j * n + i] = open_table(mj);
    spec[(size_t) i * n + j] = mi;
    spec[(size_t) j * n + i] = mj;
    setflag[i][j] = 1;
  };

  if (narg == 5) {
    // two materials: one type pair, given by two plain type numbers
    const int i = utils::inumeric(FLERR, arg[0], false, lmp);
    const int j = utils::inumeric(FLERR, arg[1], false, lmp);
    if (i < 1 || i > atom->ntypes || j < 1 || j > atom->ntypes)
      error->all(FLERR, "pair_coeff aniso/hertz: types {} {} out of range 1..{}", arg[0],
                 arg[1], atom->ntypes);
    const std::string mi = arg[2], mj = arg[3];
    if (i == j && mi != mj)
      error->all(FLERR,
                 "pair_coeff aniso/hertz {} {}: one type has one material, got '{}' and '{}'",
                 i, j, mi, mj);
    if (i < j) set(i, j, mi, mj);
    else set(j, i, mj, mi);
    return;
  }

  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);
  const std::string material = arg[2];
  int count = 0;
  for (int i = ilo; i <= ihi; i++)
    for (int j = MAX(jlo, i); j <= jhi; j++) {
      set(i, j, material, material);
      count++;
    }
  if (count == 0) error->all(FLERR, "pair_coeff aniso/hertz: no type pair in '{} {}'", arg[0], arg[1]);
}

void PairAnisoHertz::init_style()
{
  if (!atom->quat_flag)
    error->all(FLERR,
               "Pair style aniso/hertz needs a quaternion per atom: use 'atom_style bpm/sphere'");
  if (!atom->radius_flag)
    error->all(FLERR, "Pair style aniso/hertz needs a radius per atom: use 'atom_style bpm/sphere'");
  if (comm->ghost_velocity == 0)
    error->all(FLERR,
               "Pair style aniso/hertz needs the velocities (and orientations) of ghost atoms: "
               "add 'comm_modify vel yes'");
  if (strcmp(update->unit_style, "si") != 0)
    error->all(FLERR,
               "Pair style aniso/hertz needs 'units si' (its tables are in Pa), got 'units {}'",
               update->unit_style);

  neighbor->add_request(this, NeighConst::REQ_SIZE);

  // the largest radius of each type, over all ranks: of the atoms present and of those that
  // fix pour and fix deposit will insert (as LAMMPS's granular pair styles do)
  const int ntypes = atom->ntypes;
  std::vector<double> local(ntypes + 1, 0.0);
  for (int i = 0; i < atom->nlocal; i++)
    local[atom->type[i]] = MAX(local[atom->type[i]], atom->radius[i]);
  for (const char *style : {"^pour", "^deposit"})
    for (Fix *fix : modify->get_fix_by_style(style))
      for (int t = 1; t <= ntypes; t++) {
        int itype = t;
        auto *r = (double *) fix->extract("radius", itype);
        if (r && *r > 0.0) local[t] = MAX(local[t], *r);
      }
  MPI_Allreduce(local.data(), maxrad.data(), ntypes + 1, MPI_DOUBLE, MPI_MAX, world);
}

double PairAnisoHertz::init_one(int i, int j)
{
  if (setflag[i][j] == 0)
    error->all(FLERR,
               "pair_coeff aniso/hertz for types {} {} is missing (no mixing: give a pair_coeff "
               "for every type pair)",
               i, j);
  gamma_n[j][i] = gamma_n[i][j];
  return maxrad[i] + maxrad[j];
}

double PairAnisoHertz::normal_force(int i, int j, int itype, int jtype, const double del[3],
                                    double r)
{
  double **v = atom->v;
  double **quat = atom->quat;
  double *radius = atom->radius;
  // the materials of body i and body j in a contact of types itype, jtype
  const size_t n_types = atom->ntypes + 1;
  const AnisoTable *ti = table[(size_t) itype * n_types + jtype];
  const AnisoTable *tj = table[(size_t) jtype * n_types + itype];

  // the normal from i to j, as dem-core (the modulus is even in it)
  const double rinv = 1.0 / r;
  const double n[3] = {-del[0] * rinv, -del[1] * rinv, -del[2] * rinv};
  double e_star = 0.0;
  int status = aniso_composite_modulus(ti, quat[i], tj, quat[j], n, &e_star);
  if (status != ANISO_OK)
    error->one(FLERR, "pair aniso/hertz: atoms {} and {}: composite modulus failed (status {}): {}",
               atom->tag[i], atom->tag[j], status, aniso_last_error());

  const double radsum = radius[i] + radius[j];
  const double r_eff = radius[i] * radius[j] / radsum;
  const double delta = radsum - r;
  double fe = 0.0, stiffness = 0.0;
  status = aniso_sphere_force(e_star, r_eff, delta, &fe, &stiffness);
  if (status != ANISO_OK)
    error->one(FLERR, "pair aniso/hertz: atoms {} and {}: force failed (status {}): {}",
               atom->tag[i], atom->tag[j], status, aniso_last_error());

  // d(delta)/dt = (v_i - v_j) . n, positive while the spheres approach
  const double delta_dot =
      (v[i][0] - v[j][0]) * n[0] + (v[i][1] - v[j][1]) * n[1] + (v[i][2] - v[j][2]) * n[2];
  const double f = fe + gamma_n[itype][jtype] * delta_dot;
  return f > 0.0 ? f : 0.0;
}

/* compute() in passes, each contact's numbers the same bits as normal_force() gives:
   1. every local and ghost atom's crystal-from-global matrix, once per step
      (aniso_orientation_matrices); then, walking the neighbour list, the touching pairs, a
      chunk of CHUNK pairs at a time (so that the buffers stay in cache), each chunk through
   2. the composite moduli in batches, one per type pair (aniso_composite_moduli_indexed, AVX2
      where the CPU has it), and the elastic forces (aniso_sphere_forces);
   3. damping and the forces on the atoms, in neighbour-list order as before. */
void PairAnisoHertz::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);

  double **x = atom->x;
  double **quat = atom->quat;
  double *radius = atom->radius;
  int *type = atom->type;
  const int nall = atom->nlocal + atom->nghost;
  const int n_types = atom->ntypes + 1;

  const int inum = list->inum;
  int *ilist = list->ilist;
  int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;

  // 1. orientations, then the touching pairs
  rmat.resize((size_t) 9 * nall);
  if (nall > 0 && aniso_orientation_matrices(nall, quat[0], rmat.data()) != ANISO_OK) {
    double m[9];
    for (int k = 0; k < nall; k++)
      if (aniso_orientation_matrices(1, quat[k], m) != ANISO_OK)
        error->one(FLERR, "pair aniso/hertz: atom {}: {}", atom->tag[k], aniso_last_error());
    error->one(FLERR, "pair aniso/hertz: orientations refused: {}", aniso_last_error());
  }
  for (auto *b : {&c_i, &c_j, &c_key}) {
    b->clear();
    b->reserve(CHUNK);
  }
  c_r.clear();
  c_r.reserve(CHUNK);
  c_normal.clear();
  c_normal.reserve(3 * CHUNK);
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const int itype = type[i];
    int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double del[3] = {x[i][0] - x[j][0], x[i][1] - x[j][1], x[i][2] - x[j][2]};
      const double rsq = del[0] * del[0] + del[1] * del[1] + del[2] * del[2];
      const double radsum = radius[i] + radius[j];
      if (rsq >= radsum * radsum) continue;
      const double r = sqrt(rsq);
      // the normal from i to j, as dem-core (the modulus is even in it)
      const double rinv = 1.0 / r;
      c_i.push_back(i);
      c_j.push_back(j);
      c_r.push_back(r);
      c_normal.insert(c_normal.end(), {-del[0] * rinv, -del[1] * rinv, -del[2] * rinv});
      c_key.push_back(itype * n_types + type[j]);
      if (c_i.size() == CHUNK) flush(nall);
    }
  }
  flush(nall);
}

/* Passes 2 and 3 for the buffered touching pairs, which it then forgets. */
void PairAnisoHertz::flush(int nall)
{
  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  double *radius = atom->radius;
  int *type = atom->type;
  const int nlocal = atom->nlocal;
  const int newton_pair = force->newton_pair;
  const size_t n_types = atom->ntypes + 1;
  const size_t nc = c_i.size();
  if (nc == 0) return;

  // 2. moduli by type pair, elastic forces
  c_e.resize(nc);
  bool one_key = true;
  for (size_t c = 1; c < nc && one_key; c++) one_key = c_key[c] == c_key[0];
  if (one_key) {
    moduli(c_key[0], nall, nc, c_i.data(), c_j.data(), c_normal.data(), c_e.data());
  } else {
    // group the contacts by type pair, compute each group, put the moduli back in place
    std::vector<size_t> start(n_types * n_types + 1, 0);
    for (const int key : c_key) start[key + 1]++;
    for (size_t k = 1; k < start.size(); k++) start[k] += start[k - 1];
    std::vector<size_t> order(nc), fill(start.begin(), start.end() - 1);
    for (size_t c = 0; c < nc; c++) order[fill[c_key[c]]++] = c;
    std::vector<int> gi(nc), gj(nc);
    std::vector<double> gn(3 * nc), ge(nc);
    for (size_t k = 0; k < nc; k++) {
      const size_t c = order[k];
      gi[k] = c_i[c];
      gj[k] = c_j[c];
      for (int d = 0; d < 3; d++) gn[3 * k + d] = c_normal[3 * c + d];
    }
    for (size_t key = 0; key + 1 < start.size(); key++) {
      const size_t a = start[key], m = start[key + 1] - a;
      if (m > 0) moduli((int) key, nall, m, &gi[a], &gj[a], &gn[3 * a], &ge[a]);
    }
    for (size_t k = 0; k < nc; k++) c_e[order[k]] = ge[k];
  }
  c_reff.resize(nc);
  c_delta.resize(nc);
  c_fe.resize(nc);
  for (size_t c = 0; c < nc; c++) {
    const int i = c_i[c], j = c_j[c];
    const double radsum = radius[i] + radius[j];
    c_reff[c] = radius[i] * radius[j] / radsum;
    c_delta[c] = radsum - c_r[c];
  }
  if (aniso_sphere_forces(nc, c_e.data(), c_reff.data(), c_delta.data(), c_fe.data(), nullptr) !=
      ANISO_OK)
    error->one(FLERR, "pair aniso/hertz: force failed: {}", aniso_last_error());

  // 3. damping, forces on the atoms
  for (size_t c = 0; c < nc; c++) {
    const int i = c_i[c], j = c_j[c];
    const double *n = &c_normal[3 * c];
    // d(delta)/dt = (v_i - v_j) . n, positive while the spheres approach
    const double delta_dot =
        (v[i][0] - v[j][0]) * n[0] + (v[i][1] - v[j][1]) * n[1] + (v[i][2] - v[j][2]) * n[2];
    const int itype = type[i], jtype = type[j];
    const double fn = c_fe[c] + gamma_n[itype][jtype] * delta_dot;
    const double fmag = fn > 0.0 ? fn : 0.0;
    const double del[3] = {x[i][0] - x[j][0], x[i][1] - x[j][1], x[i][2] - x[j][2]};
    const double r = c_r[c];
    // force on i along del = x_i - x_j (repulsive)
    const double fpair = fmag / r;
    f[i][0] += del[0] * fpair;
    f[i][1] += del[1] * fpair;
    f[i][2] += del[2] * fpair;
    if (newton_pair || j < nlocal) {
      f[j][0] -= del[0] * fpair;
      f[j][1] -= del[1] * fpair;
      f[j][2] -= del[2] * fpair;
    }
    if (evflag) ev_tally(i, j, nlocal, newton_pair, 0.0, 0.0, fpair, del[0], del[1], del[2]);
  }
  for (auto *b : {&c_i, &c_j, &c_key}) b->clear();
  c_r.clear();
  c_normal.clear();
}

/* Bytes of the per-type arrays and of compute()'s buffers (as LAMMPS's memory report counts
   them: what is allocated, not what is used). */
double PairAnisoHertz::memory_usage()
{
  double bytes = Pair::memory_usage();
  const double n = atom->ntypes + 1;
  bytes += 3.0 * n * n * sizeof(double);    // setflag, cutsq, gamma_n (at most)
  bytes += (double) rmat.capacity() * sizeof(double);
  for (const auto *v : {&c_i, &c_j, &c_key}) bytes += (double) v->capacity() * sizeof(int);
  for (const auto *v : {&c_r, &c_normal, &c_e, &c_reff, &c_delta, &c_fe})
    bytes += (double) v->capacity() * sizeof(double);
  return bytes;
}

/* The composite moduli of m contacts of type pair `key` (itype * (ntypes + 1) + jtype) between
   atoms i[k] and j[k] along normals[3k..3k+3], from the matrices of pass 1. */
void PairAnisoHertz::moduli(int key, int nall, size_t m, const int *i, const int *j,
                            const double *normals, double *e)
{
  const int n_types = atom->ntypes + 1;
  const int itype = key / n_types, jtype = key % n_types;
  const AnisoTable *ti = table[(size_t) itype * n_types + jtype];
  const AnisoTable *tj = table[(size_t) jtype * n_types + itype];
  const int status =
      aniso_composite_moduli_indexed(ti, tj, nall, rmat.data(), m, i, j, normals, e);
  if (status != ANISO_OK)
    error->one(FLERR, "pair aniso/hertz: composite moduli of types {} {} failed (status {}): {}",
               itype, jtype, status, aniso_last_error());
}

double PairAnisoHertz::single(int i, int j, int itype, int jtype, double rsq,
                              double /*factor_coul*/, double /*factor_lj*/, double &fforce)
{
  double **x = atom->x;
  double *radius = atom->radius;
  const double radsum = radius[i] + radius[j];
  if (rsq >= radsum * radsum) {
    fforce = 0.0;
    return 0.0;
  }
  const double del[3] = {x[i][0] - x[j][0], x[i][1] - x[j][1], x[i][2] - x[j][2]};
  const double r = sqrt(rsq);
  fforce = normal_force(i, j, itype, jtype, del, r) / r;
  return 0.0;    // no energy is tallied (the damping is not conservative)
}

/* The restart file keeps, per type pair I <= J, setflag and, if set, GAMMA_N and the materials
   of the type-I and the type-J body as given (material names or table paths, reopened on
   reading: a path must still be valid where the restart is read). */
void PairAnisoHertz::write_restart(FILE *fp)
{
  const int n = atom->ntypes + 1;
  for (int i = 1; i < n; i++)
    for (int j = i; j < n; j++) {
      fwrite(&setflag[i][j], sizeof(int), 1, fp);
      if (setflag[i][j]) {
        fwrite(&gamma_n[i][j], sizeof(double), 1, fp);
        for (const size_t k : {(size_t) i * n + j, (size_t) j * n + i}) {
          const std::string &m = spec[k];
          const int len = (int) m.size();
          fwrite(&len, sizeof(int), 1, fp);
          fwrite(m.data(), sizeof(char), len, fp);
        }
      }
    }
}

void PairAnisoHertz::read_restart(FILE *fp)
{
  allocate();
  const int n = atom->ntypes + 1;
  const int me = comm->me;
  for (int i = 1; i < n; i++)
    for (int j = i; j < n; j++) {
      if (me == 0) utils::sfread(FLERR, &setflag[i][j], sizeof(int), 1, fp, nullptr, error);
      MPI_Bcast(&setflag[i][j], 1, MPI_INT, 0, world);
      if (!setflag[i][j]) continue;
      if (me == 0) utils::sfread(FLERR, &gamma_n[i][j], sizeof(double), 1, fp, nullptr, error);
      MPI_Bcast(&gamma_n[i][j], 1, MPI_DOUBLE, 0, world);
      for (const size_t k : {(size_t) i * n + j, (size_t) j * n + i}) {
        int len = 0;
        if (me == 0) utils::sfread(FLERR, &len, sizeof(int), 1, fp, nullptr, error);
        MPI_Bcast(&len, 1, MPI_INT, 0, world);
        if (len <= 0 || len > 4096)
          error->all(FLERR, "pair aniso/hertz restart: damaged MATERIAL length {} for types {} {}",
                     len, i, j);
        std::string m(len, '\0');
        if (me == 0) utils::sfread(FLERR, &m[0], sizeof(char), len, fp, nullptr, error);
        MPI_Bcast(&m[0], len, MPI_CHAR, 0, world);
        spec[k] = m;
        table[k] = open_table(m);
      }
    }
}
