"""Fig 4 of Mowlavi & Kamrin (2021): zirconia's contact modulus Ẽ* over the directions of its
crystal frame, as a polar map (α, β of eq 35a). Run: python polar_map.py [out.png]"""

import sys

import matplotlib.pyplot as plt
import numpy as np

import aniso_dem as ad

alpha, beta = np.meshgrid(np.linspace(0, 2 * np.pi, 181), np.linspace(0, np.pi / 2, 46))
n = np.stack([np.cos(alpha) * np.sin(beta), np.sin(alpha) * np.sin(beta), np.cos(beta)], axis=-1)
e_star = ad.Material("zirconia").e_star(n.reshape(-1, 3)).reshape(alpha.shape)
fig, ax = plt.subplots(subplot_kw={"projection": "polar"})
mesh = ax.pcolormesh(alpha, np.degrees(beta), e_star / 1e9, shading="gouraud", cmap="viridis")
fig.colorbar(mesh, label="Ẽ* (GPa), truncated law")
ax.set_title("zirconia: contact modulus, radius β (deg), angle α")
fig.savefig(sys.argv[1] if len(sys.argv) > 1 else "zirconia_polar_map.png", dpi=150)
