//! The calculator's `"tangential": true` (docs/tangential.md): the tangential modulus tensor E_t
//! (`tangential_modulus_pa`, eq T5) and the coupling κ (`coupling`, eq T6) of a truncated-law
//! answer, against Mindlin's closed form for isotropic bodies, the symmetry of a cubic crystal
//! along [001], the rotation of the contact frame, the addition of compliances for two bodies,
//! and bad queries.

use contact_calc::{answer_line, answer_value, Tables};
use serde_json::{json, Value};

fn ask(q: Value) -> Value {
    answer_value(q.clone(), &mut Tables::new()).unwrap_or_else(|e| panic!("{q}: {e:#}"))
}

fn error(q: Value) -> String {
    match answer_value(q.clone(), &mut Tables::new()) {
        Ok(a) => panic!("{q} was answered: {a}"),
        Err(e) => format!("{e:#}"),
    }
}

/// `tangential_modulus_pa` as [[xx, xy], [yx, yy]] (Pa).
fn modulus(a: &Value) -> [[f64; 2]; 2] {
    let m = &a["tangential_modulus_pa"];
    let at = |i: usize, j: usize| m[i][j].as_f64().unwrap_or_else(|| panic!("{a}"));
    [[at(0, 0), at(0, 1)], [at(1, 0), at(1, 1)]]
}

fn coupling(a: &Value) -> f64 {
    a["coupling"].as_f64().unwrap_or_else(|| panic!("{a}"))
}

fn inverse(m: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    [
        [m[1][1] / det, -m[0][1] / det],
        [-m[1][0] / det, m[0][0] / det],
    ]
}

fn largest(m: [[f64; 2]; 2]) -> f64 {
    m.iter().flatten().fold(0.0_f64, |a, x| a.max(x.abs()))
}

/// max |a − b| / max |b| over the entries.
fn relative(a: [[f64; 2]; 2], b: [[f64; 2]; 2]) -> f64 {
    let d = [
        [a[0][0] - b[0][0], a[0][1] - b[0][1]],
        [a[1][0] - b[1][0], a[1][1] - b[1][1]],
    ];
    largest(d) / largest(b)
}

fn glass() -> String {
    format!(
        "{}/../../tests/data/isotropic-glass.toml",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// Shear modulus G = E/(2(1 + ν)) of an isotropic solid (Pa).
fn shear(e: f64, nu: f64) -> f64 {
    e / (2.0 * (1.0 + nu))
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let l = dot(a, a).sqrt();
    [a[0] / l, a[1] / l, a[2] / l]
}

/// `x` projected on the plane normal to the unit `n` and normalised.
fn tangent(n: [f64; 3], x: [f64; 3]) -> [f64; 3] {
    let d = dot(n, x);
    unit([x[0] - d * n[0], x[1] - d * n[1], x[2] - d * n[2]])
}

/// Isotropic bodies (steel E = 200 GPa, ν = 0.3; glass E = 70 GPa, ν = 0.22): Mindlin (1949),
/// K_t = 2a E_t = 8 G* a with 1/G* = (2 − ν₁)/G₁ + (2 − ν₂)/G₂ (rigid flat: body 1's term only),
/// so E_t = 4 G* I, to 1e-10 relative, and κ = 0 (to 1e-12), in any direction and frame.
#[test]
fn isotropic_bodies_give_mindlin() {
    let glass_g = shear(70e9, 0.22);
    let term_steel = (2.0 - 0.3) / shear(200e9, 0.3);
    let term_glass = (2.0 - 0.22) / glass_g;
    let a = 1e-4; // contact radius (m), for K_t
    let cases = [
        (
            "steel on a rigid flat, normal and gap_x",
            json!({"material": "steel", "normal": [1, 2, 3], "gap_x": [0, 1, 0], "tangential": true}),
            1.0 / term_steel,
        ),
        (
            "glass on a rigid flat, alpha and beta",
            json!({"material": glass(), "alpha": 0.7, "beta": 2.1, "tangential": true, "body2": "rigid"}),
            1.0 / term_glass,
        ),
        (
            "steel on glass",
            json!({"material": "steel", "alpha": -0.4, "beta": 1.1, "tangential": true,
                   "body2": {"material": glass(), "normal": [0.3, -0.2, 0.9], "gap_x": [1, 1, 0]}}),
            1.0 / (term_steel + term_glass),
        ),
    ];
    for (what, q, g_star) in cases {
        let ans = ask(q);
        let e = modulus(&ans);
        let e_t = 4.0 * g_star;
        let expect = [[e_t, 0.0], [0.0, e_t]];
        let err = relative(e, expect);
        println!(
            "{what}: E_t = {e:?}, Mindlin 4G* = {e_t:e}, error {err:.1e}, κ = {:.1e}",
            coupling(&ans)
        );
        assert!(err < 1e-10, "{what}: {e:?} against {e_t}");
        let k_t = 2.0 * a * e[0][0];
        assert!((k_t - 8.0 * g_star * a).abs() < 1e-10 * k_t, "{what}: K_t");
        assert!(
            coupling(&ans).abs() < 1e-12,
            "{what}: κ = {}",
            coupling(&ans)
        );
    }
}

/// A cubic crystal along [001] (a 4-fold axis) is isotropic in the contact plane whatever the
/// gap's x axis: E_t = λ I (xx = yy, xy = yx = 0 to 1e-12 of xx), κ = 0. Along [110] (a 2-fold
/// axis) iron is not: its eigenvalues differ by 18 % of the larger (205.2 and 168.3 GPa), so the
/// test would see a calculator that always answered a multiple of I.
#[test]
fn cubic_along_001_is_isotropic_in_the_plane() {
    for material in ["iron", "copper", "tungsten"] {
        for (normal, gap_x) in [
            ([0.0, 0.0, 1.0], [1.0, 0.3, 0.0]),
            ([0.0, 0.0, -2.0], [0.2, -1.0, 0.5]),
        ] {
            let ans = ask(
                json!({"material": material, "normal": normal, "gap_x": gap_x, "tangential": true}),
            );
            let e = modulus(&ans);
            let xx = e[0][0];
            println!("{material} {normal:?}: {e:?}, κ = {:.1e}", coupling(&ans));
            assert!(xx > 0.0);
            assert!((e[1][1] - xx).abs() < 1e-12 * xx, "{material}: {e:?}");
            assert!(
                e[0][1].abs() < 1e-12 * xx && e[1][0].abs() < 1e-12 * xx,
                "{material}: {e:?}"
            );
            assert!(coupling(&ans) < 1e-12, "{material}: κ = {}", coupling(&ans));
        }
    }
    let ans = ask(
        json!({"material": "iron", "normal": [1, 1, 0], "gap_x": [0, 0, 1], "tangential": true}),
    );
    let e = modulus(&ans);
    let spread = (e[0][0] - e[1][1]).abs() / e[0][0].max(e[1][1]);
    println!("iron [110]: {e:?}, in-plane anisotropy {spread:.3}");
    assert!(spread > 0.05, "{e:?}");
    // x = [001] and y = x × n lie in mirror planes of the cubic crystal: no xy term.
    assert!(e[0][1].abs() < 1e-12 * e[0][0], "{e:?}");
}

/// The frame is x = gap_x (projected, normalised), y = x × n: turning gap_x by φ turns the tensor
/// as a tensor, E' = Rᵀ E R with R's columns the new axes in the old ones (computed here from the
/// vectors, to 1e-12 of the largest entry); `alpha`, `beta` without `gap_x` is x = e_α =
/// (−sin α, cos α, 0) (to 1e-12). An anisotropic crystal in a general direction has a coupling
/// (zirconia: κ between 0 and its largest, 0.21, of docs/tangential.md).
#[test]
fn the_contact_frame_is_gap_x_and_x_cross_n() {
    let n = unit([0.41, -0.28, 0.87]);
    let x = tangent(n, [1.0, 0.2, 0.1]);
    let y = cross(x, n);
    let base = ask(json!({"material": "zirconia", "normal": n, "gap_x": x, "tangential": true}));
    let e = modulus(&base);
    let kappa = coupling(&base);
    println!("zirconia: E_t = {e:?}, κ = {kappa:.4}");
    assert!(
        e[0][1].abs() > 1e-3 * largest(e),
        "a general frame has an xy term: {e:?}"
    );
    assert!(kappa > 1e-3 && kappa < 0.2103 + 1e-4, "κ = {kappa}");
    for phi in [0.4_f64, 1.3, 2.9] {
        let (s, c) = phi.sin_cos();
        let x2 = [
            c * x[0] + s * y[0],
            c * x[1] + s * y[1],
            c * x[2] + s * y[2],
        ];
        let y2 = cross(x2, n);
        let r = [[dot(x2, x), dot(y2, x)], [dot(x2, y), dot(y2, y)]];
        let mut expect = [[0.0; 2]; 2];
        for (i, row) in expect.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                for k in 0..2 {
                    for l in 0..2 {
                        *v += r[k][i] * e[k][l] * r[l][j];
                    }
                }
            }
        }
        let turned =
            ask(json!({"material": "zirconia", "normal": n, "gap_x": x2, "tangential": true}));
        let err = relative(modulus(&turned), expect);
        println!(
            "φ = {phi}: error {err:.1e}, κ {:.1e} off",
            (coupling(&turned) - kappa).abs()
        );
        assert!(
            err < 1e-12,
            "φ = {phi}: {:?} against {expect:?}",
            modulus(&turned)
        );
        assert!((coupling(&turned) - kappa).abs() < 1e-12, "κ is invariant");
    }
    let (alpha, beta) = (0.3_f64, 0.4_f64);
    let from_angles =
        ask(json!({"material": "zirconia", "alpha": alpha, "beta": beta, "tangential": true}));
    let normal = [
        alpha.cos() * beta.sin(),
        alpha.sin() * beta.sin(),
        beta.cos(),
    ];
    let e_alpha = [-alpha.sin(), alpha.cos(), 0.0];
    let explicit = ask(
        json!({"material": "zirconia", "normal": normal, "gap_x": e_alpha, "tangential": true}),
    );
    let err = relative(modulus(&from_angles), modulus(&explicit));
    assert!(err < 1e-12, "{from_angles} against {explicit}");
}

/// Two bodies: the compliance C_tt = E_t⁻¹ of the pair is the sum of the two one-body answers'
/// (each body alone with its own crystal-frame normal and gap_x), to 1e-12 of the largest entry;
/// a body against a copy of itself in the same crystal orientation halves E_t.
#[test]
fn two_bodies_add_compliances() {
    let (n1, x1) = ([0.2, 0.5, 0.7], [1.0, 0.0, 0.0]);
    let (n2, x2) = ([-0.6, 0.1, 0.3], [0.0, 1.0, 1.0]);
    let pair = ask(
        json!({"material": "iron", "normal": n1, "gap_x": x1, "tangential": true,
                         "body2": {"material": "quartz", "normal": n2, "gap_x": x2}}),
    );
    let one = ask(json!({"material": "iron", "normal": n1, "gap_x": x1, "tangential": true}));
    let two = ask(json!({"material": "quartz", "normal": n2, "gap_x": x2, "tangential": true}));
    let (c1, c2) = (inverse(modulus(&one)), inverse(modulus(&two)));
    let sum = [
        [c1[0][0] + c2[0][0], c1[0][1] + c2[0][1]],
        [c1[1][0] + c2[1][0], c1[1][1] + c2[1][1]],
    ];
    let err = relative(inverse(modulus(&pair)), sum);
    println!("iron on quartz: compliance against the sum, {err:.1e}");
    assert!(err < 1e-12, "{pair}");
    assert!(coupling(&pair) < 1.0);

    let twin = ask(
        json!({"material": "zirconia", "normal": n1, "gap_x": x1, "tangential": true,
                         "body2": {"material": "zirconia", "normal": n1, "gap_x": x1}}),
    );
    let single =
        ask(json!({"material": "zirconia", "normal": n1, "gap_x": x1, "tangential": true}));
    let half = modulus(&single).map(|row| row.map(|v| 0.5 * v));
    assert!(
        relative(modulus(&twin), half) < 1e-12,
        "{twin} against {single}"
    );
    // Both halves of the coupling vector double and C_tt, C_nn double: κ is unchanged.
    assert!((coupling(&twin) - coupling(&single)).abs() < 1e-12);
}

/// E_t is symmetric (to 1e-12 of its largest entry) and positive definite, κ ∈ [0, 1), for every
/// built-in material in a spread of directions and frames.
#[test]
fn tangential_modulus_is_symmetric_positive_definite() {
    let materials = [
        "iron",
        "quartz",
        "zirconia",
        "copper",
        "aluminium",
        "tungsten",
        "sapphire",
        "magnesium",
        "steel",
    ];
    let mut worst: f64 = 0.0;
    for m in materials {
        for k in 0..7 {
            let t = k as f64;
            let normal = [(1.3 * t).cos(), (0.7 * t + 0.2).sin(), 0.4 + 0.3 * t.cos()];
            let gap_x = [0.3 - t, 1.0, 0.2 * t];
            let ans =
                ask(json!({"material": m, "normal": normal, "gap_x": gap_x, "tangential": true}));
            let e = modulus(&ans);
            let asym = (e[0][1] - e[1][0]).abs() / largest(e);
            worst = worst.max(asym);
            let det = e[0][0] * e[1][1] - e[0][1] * e[1][0];
            assert!(asym < 1e-12, "{m}: {e:?}");
            assert!(
                e[0][0] > 0.0 && det > 0.0,
                "{m} {normal:?}: {e:?} is not positive definite"
            );
            let kappa = coupling(&ans);
            assert!((0.0..1.0).contains(&kappa), "{m}: κ = {kappa}");
        }
    }
    println!("largest asymmetry {worst:.1e}");
}

/// Without `tangential` (or with `false`) the answer is as before; bad uses name the key.
#[test]
fn bad_tangential_queries_are_errors_naming_the_key() {
    let plain = ask(json!({"material": "iron", "normal": [0, 0, 1]}));
    let off = ask(json!({"material": "iron", "normal": [0, 0, 1], "tangential": false}));
    assert_eq!(plain, off);
    assert!(plain.get("tangential_modulus_pa").is_none() && plain.get("coupling").is_none());
    let with = ask(
        json!({"material": "iron", "normal": [0, 0, 1], "gap_x": [1, 0, 0], "tangential": true}),
    );
    assert_eq!(
        with["e_star_pa"], plain["e_star_pa"],
        "the normal answer is unchanged"
    );
    let adhoc_off =
        ask(json!({"material": "iron", "normal": [0, 0, 1], "law": "adhoc", "tangential": false}));
    assert!(adhoc_off.get("tangential_modulus_pa").is_none());

    let base = |extra: Value| {
        let mut q = json!({"material": "iron", "normal": [0, 0, 1], "gap_x": [1, 0, 0]});
        for (k, v) in extra.as_object().unwrap() {
            q[k] = v.clone();
        }
        q
    };
    let cases: [(Value, &[&str]); 8] = [
        (
            base(json!({"tangential": "yes"})),
            &["tangential", "expected true or false", "\"yes\""],
        ),
        (
            base(json!({"tangential": 1})),
            &["tangential", "expected true or false"],
        ),
        (base(json!({"tangential": null})), &["tangential", "null"]),
        (
            base(json!({"tangential": true, "law": "adhoc"})),
            &["tangential", "truncated", "\"adhoc\""],
        ),
        (
            base(json!({"tangential": true, "law": "exact", "m": 1e6, "n": 1e6, "delta": 1e-7})),
            &["tangential", "truncated", "\"exact\""],
        ),
        (
            base(json!({"tangential": true, "table": true})),
            &["tangential", "table"],
        ),
        (
            json!({"material": "iron", "normal": [0, 0, 1], "tangential": true}),
            &["tangential", "gap_x"],
        ),
        (
            base(json!({"tangential": true, "body2": {"material": "quartz", "normal": [0, 0, 1]}})),
            &["tangential", "body2.gap_x"],
        ),
    ];
    for (q, words) in cases {
        let message = error(q.clone());
        println!("{q}\n  -> {message}");
        for w in words {
            assert!(message.contains(w), "{q}: {message:?} lacks {w:?}");
        }
    }
    // From a line the message is the same.
    let line =
        r#"{"material": "iron", "normal": [0, 0, 1], "gap_x": [1, 0, 0], "tangential": "yes"}"#;
    let message = format!("{:#}", answer_line(line, &mut Tables::new()).unwrap_err());
    assert!(
        message.starts_with("tangential: expected true or false"),
        "{message}"
    );
    // A misspelt key is still an unknown field.
    let message = error(base(json!({"tangental": true})));
    assert!(message.contains("unknown field `tangental`"), "{message}");
}
