# The quaternion convention of atom_style bpm/sphere: one sphere set to a quarter turn about z,
# then spun about +z at 1000 rad/s for 0.5 ms (0.5 rad) by fix nve/bpm/sphere. If LAMMPS's
# quaternion rotates body axes to space axes (the C ABI's convention), it goes from
# (cos 45°, 0, 0, sin 45°) to (cos(45° + 0.25 rad), 0, 0, sin(45° + 0.25 rad)); the other
# convention would turn it the other way. Run by crates/contact-ffi/tests/lammps.rs.

variable plugin index aniso_hertz.so
variable dump index spin.dump

units si
atom_style bpm/sphere
boundary f f f
comm_modify vel yes
region box block -0.004 0.004 -0.004 0.004 -0.004 0.004
create_box 1 box
create_atoms 1 single 0 0 0 units box
set atom * diameter 0.002
set atom * density 6000
set atom 1 quat 0 0 1 90
set atom 1 omega 0 0 1000

plugin load ${plugin}
pair_style aniso/hertz
pair_coeff * * zirconia 0

fix 1 all nve/bpm/sphere
timestep 1e-6
compute q all property/atom quatw quati quatj quatk
dump spin all custom 500 ${dump} id c_q[1] c_q[2] c_q[3] c_q[4] omegax omegay omegaz
dump_modify spin format float %.17g
run 500
