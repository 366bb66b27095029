// SPDX-License-Identifier: GPL-2.0-only
// pair_aniso_hertz.h: pair style aniso/hertz, the Hertz normal force of elastically
// anisotropic spheres (composite modulus from the two atoms' orientations and the contact
// normal, eq 40 and 62) with viscous normal damping as dem-core: f = max(0, f_e + gamma_n
// d(delta)/dt). GPL-2 because it includes LAMMPS headers (see docs/lammps.md).

#ifndef ANISO_DEM_PAIR_ANISO_HERTZ_H
#define ANISO_DEM_PAIR_ANISO_HERTZ_H

#include "pair.h"

#include <map>
#include <string>
#include <vector>

struct AnisoTable;

namespace LAMMPS_NS {

class PairAnisoHertz : public Pair {
 public:
  PairAnisoHertz(class LAMMPS *);
  ~PairAnisoHertz() override;

  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  double single(int, int, int, int, double, double, double, double &) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  double memory_usage() override;

 protected:
  double **gamma_n;                       // N s/m per type pair
  std::vector<const AnisoTable *> table;  // per type pair, (ntypes+1)^2, owned by `opened`
  std::vector<std::string> spec;          // the MATERIAL argument per type pair
  std::map<std::string, AnisoTable *> opened;
  std::vector<double> maxrad;             // largest radius per type (all ranks)

  void allocate();
  AnisoTable *open_table(const std::string &material);
  // Magnitude (N, >= 0) of the normal force between touching atoms i and j, with
  // del = x_i - x_j and r = |del| > 0.
  double normal_force(int i, int j, int itype, int jtype, const double del[3], double r);

  // compute()'s buffers, kept between steps: every atom's crystal-from-global matrix (9
  // doubles), and per touching pair of the current chunk the atoms, distance, unit normal,
  // type-pair key, composite modulus, composite radius, overlap and elastic force
  std::vector<double> rmat;
  std::vector<int> c_i, c_j, c_key;
  std::vector<double> c_r, c_normal, c_e, c_reff, c_delta, c_fe;
  void moduli(int key, int nall, size_t m, const int *i, const int *j, const double *normals,
              double *e);
  void flush(int nall);
  static constexpr size_t CHUNK = 4096;    // touching pairs per flush()
};

}    // namespace LAMMPS_NS

#endif
