"""The engine from numpy: a scene's world against the scene runner's binary (to the bit), runs
with callbacks, closed-form mechanics (an elastic head-on impact, a sphere at rest on a floor),
walls, and errors."""

import json
import shutil
import subprocess

import numpy as np
import pytest

import aniso_dem as ad
from conftest import PROFILE, ROOT

SETTLE = ROOT / "crates" / "scenarios" / "scenes" / "settle.toml"
STEPS = 300


def read_data_file(path):
    """id -> (position, velocity) from a LAMMPS data file written by the scene runner."""
    lines = path.read_text().splitlines()
    a, v = lines.index("Atoms # sphere"), lines.index("Velocities")
    pos = {int(f[0]): [float(x) for x in f[4:7]] for f in (l.split() for l in lines[a + 1 : v]) if f}
    vel = {int(f[0]): [float(x) for x in f[1:4]] for f in (l.split() for l in lines[v + 1 :]) if f}
    return pos, vel


@pytest.fixture(scope="module")
def dem_binary_run(tmp_path_factory):
    """The settle scene run for STEPS steps by `cargo run -p scenarios --bin dem`."""
    out = tmp_path_factory.mktemp("dem")
    subprocess.run(
        ["cargo", "run", "-q", "--profile", PROFILE, "-p", "scenarios", "--bin", "dem", "--",
         str(SETTLE), "--out", str(out), "--steps", str(STEPS)],
        cwd=ROOT, check=True, capture_output=True,
    )
    return out


def test_a_scenes_world_steps_as_the_dem_binary_to_the_bit(dem_binary_run):
    pos, vel = read_data_file(dem_binary_run / "final.data")
    w = ad.World.from_scene(SETTLE)
    assert len(w) == len(pos) == 440
    w.step(STEPS)
    assert w.steps_taken == STEPS and w.time == pytest.approx(STEPS * 1e-6, rel=1e-12)
    ids = w.ids
    assert np.array_equal(w.positions, np.array([pos[i] for i in ids]))
    assert np.array_equal(w.velocities, np.array([vel[i] for i in ids]))


def test_run_scene_writes_the_binarys_outputs(dem_binary_run, tmp_path):
    summary = ad.run_scene(SETTLE, tmp_path / "out", steps=STEPS)
    assert summary["complete"] is True
    assert summary["final_step"] == STEPS and summary["particles"] == 440
    assert (tmp_path / "out" / "final.data").read_bytes() == (dem_binary_run / "final.data").read_bytes()
    assert json.loads((tmp_path / "out" / "summary.json").read_text()) == summary


def test_a_scene_run_with_a_callback_ends_where_it_says(tmp_path):
    seen = []

    def record(state):
        seen.append((state["step"], state["positions"].shape, state["ids"][:3]))
        return state["step"] >= 150

    summary = ad.run_scene(SETTLE, tmp_path / "cb", steps=STEPS, callback=record, every=50)
    assert [s for s, _, _ in seen] == [50, 100, 150]
    assert all(shape == (440, 3) for _, shape, _ in seen)
    assert summary["complete"] is True and summary["final_step"] == 150
    # The state at step 150 is the binary's at --steps 150.
    ref = tmp_path / "ref"
    subprocess.run(
        ["cargo", "run", "-q", "--profile", PROFILE, "-p", "scenarios", "--bin", "dem", "--",
         str(SETTLE), "--out", str(ref), "--steps", "150"],
        cwd=ROOT, check=True, capture_output=True,
    )
    assert read_data_file(tmp_path / "cb" / "final.data") == read_data_file(ref / "final.data")

    def fail(state):
        raise KeyError("from the callback")

    with pytest.raises(KeyError, match="from the callback"):
        ad.run_scene(SETTLE, tmp_path / "fail", steps=STEPS, callback=fail, every=100)


def test_callbacks_record_and_stop_a_run():
    w = ad.World.from_scene(SETTLE)
    seen = []

    def record(world):
        seen.append((world.steps_taken, world.kinetic_energy()))
        return world.steps_taken >= 120

    taken = w.run(1000, callback=record, every=40)
    assert taken == 120 and w.steps_taken == 120
    assert [s for s, _ in seen] == [40, 80, 120]
    # Steps in chunks with callbacks give the same state as one run.
    other = ad.World.from_scene(SETTLE)
    other.step(120)
    assert np.array_equal(other.positions, w.positions)
    with pytest.raises(ZeroDivisionError):
        w.run(10, callback=lambda world: 1 / 0, every=5)
    with pytest.raises(ValueError, match="every"):
        w.run(10, every=0)


def two_steel_spheres(d=0.01, v=0.1, **kw):
    x = np.array([[0.0, 0.0, 0.0], [1.001 * d, 0.0, 0.0]])
    u = np.array([[v, 0.0, 0.0], [-v, 0.0, 0.0]])
    return ad.World(
        x, [d / 2, d / 2], [7850.0, 7850.0], [ad.Material("steel")], velocities=u,
        box_lo=[-0.1] * 3, box_hi=[0.1] * 3, gravity=[0, 0, 0], **kw,
    )


def test_an_elastic_head_on_impact_keeps_momentum_and_speed():
    w = two_steel_spheres(dt=1e-7)
    w.run(2000)  # 0.2 ms: touch after 50 µs, for about 60 µs
    assert np.linalg.norm(w.momentum()) < 1e-15
    v = w.velocities
    assert v[1, 0] == pytest.approx(0.1, rel=1e-3) and v[0, 0] == pytest.approx(-0.1, rel=1e-3)
    assert w.kinetic_energy() == pytest.approx(0.5 * 2 * w.masses[0] * 0.1**2, rel=2e-3)


def test_a_sphere_at_rest_on_a_floor_carries_its_weight():
    r, rho = 0.005, 5680.0
    t = ad.Material("zirconia").table()
    w = ad.World(
        [[0.05, 0.05, r]], [r], [rho], [t], quaternions=[[0.9, 0.1, -0.3, 0.2]],
        box_lo=[0, 0, 0], box_hi=[0.1, 0.1, 0.1], gamma_n=5.0, dt=1e-6,
    )
    w.add_wall([0, 0, 0], [0, 0, 1])
    w.run(50_000)  # 50 ms: about forty decay times of the damped contact
    weight = w.masses[0] * 9.81
    assert w.masses[0] == pytest.approx(rho * 4 / 3 * np.pi * r**3, rel=1e-14)
    assert w.wall_forces[0] == pytest.approx([0, 0, -weight], rel=1e-6, abs=1e-12 * weight)
    assert np.abs(w.forces[0]).max() < 1e-6 * weight
    q = w.orientations[0]
    assert q == pytest.approx(np.array([0.9, 0.1, -0.3, 0.2]) / np.linalg.norm([0.9, 0.1, -0.3, 0.2]))


def test_add_wall_keeps_the_state():
    w = two_steel_spheres(dt=1e-7)
    w.step(100)
    before = (w.positions, w.velocities, w.time)
    w.add_wall([0, 0, -0.05], [0, 0, 1])
    assert np.array_equal(w.positions, before[0]) and np.array_equal(w.velocities, before[1])
    assert w.time == before[2] and w.wall_forces.shape == (1, 3)


def test_engine_errors_are_python_exceptions():
    with pytest.raises(ValueError, match="overlap"):
        ad.World([[0, 0, 0], [0.001, 0, 0]], [0.005, 0.005], [7850, 7850], [200e9],
                 box_lo=[-1] * 3, box_hi=[1] * 3)
    with pytest.raises(ValueError, match=r"types\[1\] = 3"):
        ad.World([[0, 0, 0], [0.1, 0, 0]], [0.005] * 2, [7850] * 2, [200e9], types=[0, 3],
                 box_lo=[-1] * 3, box_hi=[1] * 3)
    with pytest.raises(ValueError, match="stability estimate"):
        two_steel_spheres(dt=1e-3)
    with pytest.raises(TypeError, match=r"materials\[0\]: expected a Material"):
        ad.World([[0, 0, 0]], [0.005], [7850], ["steel"], box_lo=[-1] * 3, box_hi=[1] * 3)
    with pytest.raises(ValueError, match=r"radii: 1 entries for 2 particles"):
        ad.World([[0, 0, 0], [0.1, 0, 0]], [0.005], [7850] * 2, [200e9], box_lo=[-1] * 3, box_hi=[1] * 3)
    # 100 m/s towards each other with a step far beyond the stability estimate: the overlap
    # of the first step is 2 mm, 40% of the radius.
    w = two_steel_spheres(v=100.0, dt=1e-5, allow_unstable_dt=True)
    with pytest.raises(ad.SimulationError, match=r"step 1: particle 0: overlap .* exceeds 0.2 of the radius"):
        w.step(10)
    with pytest.raises(ValueError, match="scene file"):
        ad.World.from_scene(SETTLE).add_wall([0, 0, 0], [0, 0, 1])
    with pytest.raises(ValueError, match="no/such/scene.toml"):
        ad.World.from_scene("no/such/scene.toml")


G = 9.81


def sphere_on_a_floor(material, rho, v0, r=0.005, **kw):
    """One sphere at rest on a rigid floor at its Hertz overlap (eq 20 with R = r against a rigid
    flat: m g = 4/3 E* r^(1/2) delta^(3/2)), launched along x at v0 without spin."""
    m = rho * 4 / 3 * np.pi * r**3
    e_star = material.e_star([[0, 0, -1]])[0]
    delta = (m * G / (4 / 3 * e_star * np.sqrt(r))) ** (2 / 3)
    w = ad.World(
        [[0, 0, r - delta]], [r], [rho], [material], velocities=[[v0, 0, 0]],
        box_lo=[-0.1, -0.1, -0.1], box_hi=[1.0, 0.1, 0.1], gravity=[0, 0, -G], dt=1e-6, **kw,
    )
    w.add_wall([0, 0, 0], [0, 0, 1])
    return w


@pytest.mark.parametrize("name, rho, tangential", [
    ("steel", 7850.0, None), ("zirconia", 5680.0, "anisotropic"), ("zirconia", 5680.0, "mindlin"),
])
def test_a_sphere_launched_sliding_rolls_at_five_sevenths_of_its_speed(name, rho, tangential):
    """Coulomb friction on a sphere sliding without spin (Routh): while it slides, v = v0 - mu g t,
    omega r = 5/2 mu g t (I = 2/5 m r^2) and the torque about y is mu m g r; it rolls from
    t* = 2 v0/(7 mu g) on at v = 5/7 v0 = omega r (the angular momentum about the contact point,
    m v r + I omega, is kept), whatever the tangential stiffness and damping. gamma_t damps the
    stick oscillation the spring starts at t* (slip velocity about 5e-4 of v undamped)."""
    mu, v0, r = 0.3, 0.5, 0.005
    kw = {} if tangential is None else {"tangential": tangential}
    w = sphere_on_a_floor(ad.Material(name), rho, v0, r=r, friction=mu, gamma_n=1.0, gamma_t=50.0, **kw)
    m = w.masses[0]
    t_roll = 2 * v0 / (7 * mu * G)  # 48.5 ms
    w.run(round(0.5 * t_roll / w.dt))
    t, v, om = w.time, w.velocities[0], w.angular_velocities[0]
    print(f"{name} {tangential}: sliding v {v[0] / (v0 - mu * G * t) - 1:.1e}, omega r "
          f"{om[1] * r / (2.5 * mu * G * t) - 1:.1e}, torque {w.torques[0][1] / (mu * m * G * r) - 1:.1e}")
    # Measured: 3e-13 (steel), 4e-7 (zirconia, whose normal force carries the table's
    # interpolation error in the rest overlap computed here).
    assert v[0] == pytest.approx(v0 - mu * G * t, rel=1e-5)
    assert om[1] * r == pytest.approx(2.5 * mu * G * t, rel=1e-5)
    assert w.torques[0] == pytest.approx([0, mu * m * G * r, 0], rel=1e-5, abs=1e-9 * mu * m * G * r)
    w.run(round(t_roll / w.dt))
    v, om = w.velocities[0], w.angular_velocities[0]
    print(f"  rolling v {v[0] / (5 / 7 * v0) - 1:.1e}, omega r - v {om[1] * r / v[0] - 1:.1e}")
    # Measured: 3e-13 or better.
    assert v[0] == pytest.approx(5 / 7 * v0, rel=1e-10)
    assert om[1] * r == pytest.approx(v[0], rel=1e-10)
    assert abs(v[1]) < 1e-9 * v0 and abs(om[0]) * r < 1e-9 * v0 and abs(om[2]) * r < 1e-9 * v0


def test_friction_arguments_are_checked_and_named():
    steel = ad.Material("steel")
    one = dict(box_lo=[-1] * 3, box_hi=[1] * 3)
    w = ad.World([[0, 0, 0]], [0.005], [7850], [steel], **one)
    assert np.array_equal(w.torques, np.zeros((1, 3))), "no friction: no torque"
    cases = [
        (dict(friction=-0.5), r"^friction = -0.5 must be a finite, non-negative coefficient"),
        (dict(friction=float("nan")), r"^friction = NaN must be"),
        (dict(gamma_t=2.0), r"^gamma_t = 2 is given without friction"),
        (dict(friction=0.3, gamma_t=-1.0), r"^gamma_t = -1 N s/m must be finite and non-negative"),
        (dict(friction=0.3, tangential="mindlyn"), r'^tangential = "mindlyn": .*"anisotropic" or "mindlin"'),
        (dict(tangential="mindlin"), r'^tangential = "mindlin" is given without friction'),
        (dict(rolling=0.1), r"^rolling = 0.1 is given without friction"),
        (dict(friction=0.3, rolling=-0.1), r"^rolling = -0.1 must be a finite, non-negative coefficient"),
    ]
    for kw, message in cases:
        with pytest.raises(ValueError, match=message):
            ad.World([[0, 0, 0]], [0.005], [7850], [steel], **kw, **one)
    with pytest.raises(ValueError, match=r"^materials\[1\]: friction needs a Material"):
        ad.World([[0, 0, 0]], [0.005], [7850], [steel, 200e9], friction=0.3, **one)
    with pytest.raises(ValueError, match=r"^materials\[0\]: friction needs a Material"):
        ad.World([[0, 0, 0]], [0.005], [7850], [steel.table()], friction=0.3, **one)
