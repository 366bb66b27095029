"""Materials, moduli, tables and the calculator's queries against independent Rust references:
the JSON calculator in a subprocess and contact-ffi's C ABI (to the bit), and the isotropic
closed form."""

import sys
import threading

import numpy as np
import pytest

import aniso_dem as ad
from conftest import ROOT
from helpers import directions, random_quaternions, unit

@pytest.mark.parametrize("name", ["zirconia", "quartz", "iron"])
@pytest.mark.parametrize("law", ["truncated", "adhoc"])
def test_e_star_equals_the_calculator_to_the_bit(calculator, name, law):
    n = directions(24)
    expected = [
        a["e_star_body1_pa"]
        for a in calculator([{"material": name, "normal": list(v), "law": law} for v in n])
    ]
    got = ad.Material(name).e_star(n, law=law)
    assert got.dtype == np.float64 and got.shape == (24,)
    assert np.array_equal(got, np.array(expected))


def test_stiffness_is_the_materials_voigt_matrix_in_pa():
    c = ad.Material("zirconia").stiffness
    assert c.shape == (6, 6)
    # crates/aniso-elastic/materials/zirconia.toml: C11 = 361 GPa, C12 = 142 GPa; symmetric.
    assert c[0, 0] == 361e9 and c[0, 1] == 142e9
    assert np.array_equal(c, c.T)


def test_material_from_toml_reads_the_material_format(tmp_path):
    p = tmp_path / "cubic.toml"
    p.write_text('name = "mine"\nsymmetry = "cubic"\n[constants_gpa]\nC11 = 200\nC12 = 100\nC44 = 80\n')
    m = ad.Material.from_toml(p)
    assert m.name == "mine" and m.symmetry == "cubic" and m.density is None
    assert m.stiffness[3, 3] == 80e9 and m.stiffness[1, 2] == 100e9 and m.stiffness[2, 2] == 200e9
    # The same file by path through the calculator gives the same moduli.
    assert np.array_equal(ad.Material(str(p)).e_star([[1, 2, 3]]), m.e_star([[1, 2, 3]]))


def test_isotropic_closed_form():
    e, nu = 200e9, 0.3  # crates/aniso-elastic/materials/steel.toml
    per_body = e / (1 - nu**2)
    steel = ad.Material("steel")
    for law in ["truncated", "adhoc"]:
        np.testing.assert_allclose(steel.e_star(directions(50), law=law), per_body, rtol=1e-12)
    # Eq 40 for two steel bodies: E/(2(1 − ν²)).
    two = ad.contact(material="steel", normal=[1, 2, 3], body2={"material": "steel", "normal": [0, 0, 1]})
    assert two["e_star_pa"] == pytest.approx(per_body / 2, rel=1e-12)
    t = steel.table()
    rng = np.random.default_rng(1)
    n = unit(directions(200))
    q1, q2 = random_quaternions(rng, len(n)), random_quaternions(rng, len(n))
    # A table's cell polynomials have single-precision coefficients (each within 6e-8,
    # crates/contact-table/src/grid/cells.rs): a constant comes back to that rounding.
    np.testing.assert_allclose(ad.composite_moduli(t, q1, n, t, q2), per_body / 2, rtol=1e-7)
    np.testing.assert_allclose(ad.composite_moduli(t, q1, n), per_body, rtol=1e-7)


@pytest.mark.parametrize("name", ["zirconia", "quartz"])
@pytest.mark.parametrize("law", ["truncated", "adhoc"])
def test_table_lookup_equals_the_calculators_table_to_the_bit(calculator, name, law):
    v = directions(200)
    expected = [
        a["e_star_body1_pa"]
        for a in calculator([{"material": name, "normal": list(x), "law": law, "table": True} for x in v])
    ]
    n = unit(v)
    committed = ad.Material(name).table(law)
    assert committed.law == law and committed.material_name == name
    loaded = ad.Table.load(ROOT / "tables" / f"{name}-{law}.bin")
    for t in [committed, loaded]:
        assert np.array_equal(t.lookup(n), np.array(expected))


def test_composite_moduli_equal_contact_ffi_to_the_bit(ffi):
    rng = np.random.default_rng(7)
    n = directions(3000)
    n /= np.linalg.norm(n, axis=1)[:, None]
    q1, q2 = random_quaternions(rng, len(n)), random_quaternions(rng, len(n))
    zr, qz = ROOT / "tables" / "zirconia-truncated.bin", ROOT / "tables" / "quartz-truncated.bin"
    h1, h2 = ffi.open(zr), ffi.open(qz)
    t1, t2 = ad.Table.load(zr), ad.Table.load(qz)
    assert np.array_equal(ad.composite_moduli(t1, q1, n, t2, q2), ffi.composite_moduli(h1, q1, n, h2, q2))
    assert np.array_equal(ad.composite_moduli(t1, q1, n), ffi.composite_moduli(h1, q1, n))
    # A rigid body 2 with the identity orientation is the lookup itself.
    ident = np.tile([1.0, 0, 0, 0], (len(n), 1))
    assert np.array_equal(t1.lookup(n), ffi.composite_moduli(h1, ident, n))


def test_strided_and_list_inputs_give_the_same_answers():
    t = ad.Material("zirconia").table()
    n = directions(500)
    n /= np.linalg.norm(n, axis=1)[:, None]
    wide = np.zeros((500, 6))
    wide[:, ::2] = n  # a non-contiguous view
    assert not wide[:, ::2].flags.c_contiguous
    assert np.array_equal(t.lookup(wide[:, ::2]), t.lookup(n))
    assert np.array_equal(t.lookup(n.tolist()), t.lookup(n))
    m = ad.Material("quartz")
    assert np.array_equal(m.e_star(np.asfortranarray(n[:20])), m.e_star(n[:20]))


QUERIES = [
    {"material": "zirconia", "normal": [1, 1, 1]},
    {"material": "quartz", "alpha": 0.5, "beta": 1.2, "law": "adhoc"},
    {"material": "iron", "normal": [0, 0, 1], "body2": {"material": "quartz", "normal": [1, 0, 0]}},
    {"material": "zirconia", "alpha": 0.3, "beta": 0.4, "law": "exact", "m": 1e6, "n": 2e6, "delta": 1e-7},
    {"material": "zirconia", "normal": [0.2, -0.4, 0.9], "m": 5e5, "n": 5e5, "delta": 2e-7, "table": True},
    {"material": "copper", "normal": [1, 2, 2], "law": "adhoc", "table": True,
     "body2": {"material": "iron", "normal": [0, 1, 0]}},
    {"material": "zirconia", "alpha": 0.3, "beta": 0.4, "tangential": True,
     "body2": {"material": "quartz", "normal": [0.2, 0.1, 0.9], "gap_x": [1, 0, 0]}},
]


@pytest.mark.parametrize("query", QUERIES)
def test_contact_equals_the_calculator(calculator, query):
    (expected,) = calculator([query])
    assert "error" not in expected
    assert ad.contact(**query) == expected


BAD_QUERIES = [
    {"material": "unobtainium", "normal": [0, 0, 1]},
    {"material": "zirconia"},
    {"material": "zirconia", "normal": [0, 0, 1], "law": "sideways"},
    {"material": "zirconia", "normal": [0, 0, 0]},
    {"material": "zirconia", "normal": [0, 0, 1], "alpha": 1.0},
    {"material": "zirconia", "normal": [0, 0, 1], "law": "exact"},
    {"material": "zirconia", "normal": [1, 2], "m": 1.0},
    {"material": "zirconia", "normal": [0, 0, 1], "m": 2e6, "n": 1e6, "delta": 1e-7},
    {"material": "zirconia", "normal": [0, 0, 1], "body2": 3},
    {"material": "zirconia", "normal": [0, 0, 1], "table": "no/such/table.bin"},
    {"material": "zirconia", "alpha": "nan", "beta": 1.0},
    {"material": "zirconia", "alpha": 0.3, "beta": 0.4, "tangential": "yes"},
    {"material": "zirconia", "alpha": 0.3, "beta": 0.4, "tangential": True, "law": "adhoc"},
]


def test_tangential_isotropic_is_mindlin():
    """contact(tangential=True) for isotropic bodies is Mindlin's no-slip law (1949): E_t = 4G* I,
    K_t = 2a E_t = 8G*a, with 1/G* = (2 - nu1)/G1 + (2 - nu2)/G2 (a rigid flat adds nothing) and
    G = E/(2(1 + nu)); to 1e-10 relative, and coupling 0 to 1e-12."""
    g = 200e9 / (2 * 1.3)  # steel: E = 200 GPa, nu = 0.3
    one = ad.contact(material="steel", normal=[1, 2, 3], gap_x=[0, 0, 1], tangential=True)
    two = ad.contact(material="steel", alpha=0.2, beta=1.0, tangential=True,
                     body2={"material": "steel", "normal": [0, 1, 0], "gap_x": [1, 0, 0]})
    for answer, g_star in [(one, g / 1.7), (two, 1 / (2 * 1.7 / g))]:
        e_t = np.array(answer["tangential_modulus_pa"])
        assert e_t.shape == (2, 2)
        np.testing.assert_allclose(e_t, 4 * g_star * np.eye(2), rtol=0, atol=1e-10 * 4 * g_star)
        assert abs(answer["coupling"]) < 1e-12
    assert "tangential_modulus_pa" not in ad.contact(material="steel", normal=[0, 0, 1])


@pytest.mark.parametrize("query", BAD_QUERIES)
def test_bad_queries_raise_the_calculators_message(calculator, query):
    (expected,) = calculator([query])
    message = expected["error"]
    assert message.startswith("line 1: ")
    with pytest.raises(ValueError) as e:
        ad.contact(**query)
    assert str(e.value) == message[len("line 1: "):]


def test_non_finite_python_floats_are_refused_naming_the_field():
    with pytest.raises(ValueError, match=r"^beta: expected a finite number"):
        ad.contact(material="zirconia", alpha=0.1, beta=float("inf"))
    with pytest.raises(ValueError, match=r"^unknown field `colour`|malformed query: unknown field `colour`"):
        ad.contact(material="zirconia", normal=[0, 0, 1], colour="red")


def test_material_errors_carry_the_calculators_message(calculator, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "bad"\nsymmetry = "cubic"\n[constants_gpa]\nC11 = 100\nC12 = 150\nC44 = -1\n')
    for name in ["unobtainium", str(bad)]:
        (expected,) = calculator([{"material": name, "normal": [0, 0, 1]}])
        with pytest.raises(ValueError) as e:
            ad.Material(name)
        assert str(e.value) == expected["error"][len("line 1: "):]
    with pytest.raises(ValueError, match="bad.toml"):
        ad.Material.from_toml(bad)


def test_argument_errors_name_the_row():
    m, t = ad.Material("zirconia"), ad.Material("zirconia").table()
    with pytest.raises(ValueError, match=r"normals: expected an array of shape \(N, 3\), got shape \[4, 2\]"):
        m.e_star(np.ones((4, 2)))
    with pytest.raises(ValueError, match=r"normals\[2\]: .*zero"):
        m.e_star([[0, 0, 1], [1, 0, 0], [0, 0, 0]])
    with pytest.raises(ValueError, match=r"unknown law \"exact\""):
        m.e_star([[0, 0, 1]], law="exact")
    with pytest.raises(ValueError, match=r"normals\[1\]: .* has length 2, not 1"):
        t.lookup([[0, 0, 1], [0, 2, 0]])
    with pytest.raises(ValueError, match=r"normals\[0\]: .* is not finite"):
        t.lookup([[np.nan, 0, 1]])
    q = np.array([[1.0, 0, 0, 0], [2.0, 0, 0, 0]])
    with pytest.raises(ValueError, match=r"q1\[1\]: "):
        ad.composite_moduli(t, q, [[0, 0, 1], [0, 0, 1]], t, q[:1].repeat(2, axis=0))
    with pytest.raises(ValueError, match="one row per contact"):
        ad.composite_moduli(t, q[:1], [[0, 0, 1], [0, 0, 1]])
    with pytest.raises(ValueError, match="table2 needs q2"):
        ad.composite_moduli(t, q[:1], [[0, 0, 1]], t)


def test_lookup_into_a_preallocated_array():
    t = ad.Material("iron").table()
    n = unit(directions(300))
    out = np.full(300, np.nan)
    assert t.lookup(n, out=out) is out
    assert np.array_equal(out, t.lookup(n))
    with pytest.raises(ValueError, match="out: expected a contiguous float64 array of 300 entries"):
        t.lookup(n, out=np.empty(299))
    with pytest.raises(ValueError, match="out: expected a contiguous float64 array"):
        t.lookup(n, out=np.empty(600)[::2])
    with pytest.raises(ValueError, match=r"normals\[7\]: .* has length"):
        bad = n.copy()
        bad[7] *= 1.001
        t.lookup(bad, out=out)


def test_table_file_errors(tmp_path):
    with pytest.raises(ValueError, match="no/such.bin"):
        ad.Table.load("no/such.bin")
    good = (ROOT / "tables" / "zirconia-truncated.bin").read_bytes()
    damaged = tmp_path / "damaged.bin"
    damaged.write_bytes(good[:100] + bytes([good[100] ^ 0xFF]) + good[101:])
    with pytest.raises(ValueError, match="damaged.bin"):
        ad.Table.load(damaged)
    with pytest.raises(ValueError):
        ad.Table.load(ROOT / "tables" / "quartz-truncated.bin").check(ad.Material("zirconia"))
    ad.Table.load(ROOT / "tables" / "zirconia-adhoc.bin").check(ad.Material("zirconia"), "adhoc")


def test_the_gil_is_released_during_a_computation():
    m = ad.Material("zirconia")
    n = directions(3000)
    ticks, running = [0], [True]

    def count():
        while running[0]:
            ticks[0] += 1

    # With the GIL held through the call, the counting thread could run for one switch
    # interval at most (0.1 ms, a few thousand ticks); released, for the whole call.
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-4)
    th = threading.Thread(target=count)
    th.start()
    try:
        before = ticks[0]
        m.e_star(n)  # 3000 quadratures: tens of milliseconds
        during = ticks[0] - before
    finally:
        running[0] = False
        th.join()
        sys.setswitchinterval(interval)
    assert during > 20000, f"the counting thread ran {during} times during the call"


def test_a_rust_panic_becomes_a_runtime_error():
    from aniso_dem import _aniso_dem

    with pytest.raises(RuntimeError, match=r"^internal error in aniso_dem: boom at the boundary$"):
        _aniso_dem._panic("boom at the boundary")
    # The module still works afterwards.
    assert ad.Material("steel").e_star([[0, 0, 1]])[0] > 0
