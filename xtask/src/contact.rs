//! `cargo xtask contact`: the contact calculator.
//!
//! One JSON object per query in, one JSON object per query out, in order. Query fields (SI):
//!
//! - `material`: built-in name or path to a material TOML file;
//! - `normal`: `[x, y, z]` in body 1's crystal frame (normalised here), or `alpha`, `beta` (rad,
//!   eq 35a);
//! - `law`: `"truncated"` (default), `"adhoc"` or `"exact"`;
//! - `m`, `n`: gap coefficients M ≤ N of eq 2 (1/m), and `delta`: the overlap (m) — with these the
//!   answer includes the force; the exact law needs them;
//! - `gap_x`: the gap's x axis (curvature M) `[x, y, z]` in body 1's crystal frame, projected on the
//!   tangent plane and normalised. Default with `alpha`/`beta`: e_α = (−sin α, cos α, 0), so that
//!   y = x × n = e_β = (cos α cos β, sin α cos β, −sin β). With `normal` and no `gap_x` the exact
//!   law needs M = N and a rigid body 2, and φ is then measured from an arbitrary tangent axis;
//! - `body2`: `"rigid"` (default) or `{"material": …, "normal": [x, y, z], "gap_x": [x, y, z]}`,
//!   the same physical directions (normal from body 1 to body 2) in body 2's crystal frame
//!   (`gap_x` is required there for the exact law);
//! - `table`: `true` (the table of a built-in material, from `$ANISO_DEM_TABLES` or else the
//!   committed `tables/`) or a path to a table file, to answer truncated/ad hoc queries from the table instead of the direct computation;
//!   body 2 may carry its own `table`, and otherwise uses the committed table of its material when
//!   `table` is `true`. A bad or mismatched table gives that query an `error`.
//!
//! Output: `law`, `e_star_pa` (composite, eq 40; not for the exact law), `e_star_body1_pa`,
//! `e_star_body2_pa` (if elastic), for the ad hoc law `young_n_pa`, `poisson_n` (body 1); with a
//! gap and overlap `force_n`, `eccentricity`, `phi_rad` (major axis from x towards y, in
//! [−π/2, π/2)), `a1_m`, `a2_m`, `p0_pa`, `stiffness_n_per_m`; for the exact law also `residual`
//! (largest relative residual of eqs 32a–d) and `phi_determined`. A bad query gets
//! `{"error": "..."}`; the exit code is 1 if any query failed.

use std::io::{BufRead, Write};

use aniso_elastic::modulus::polar_axes;
use aniso_elastic::{Body, ContactBasis, HalfSpace, Material, Quadrature};
use anyhow::{anyhow, bail, Context, Result};
use contact_exact::{elliptic_hertz, exact_law, ContactBody, ExactSettings, Gap};
use contact_table::{format as table_format, Law, ModulusTable, TableStore};
use glam::DVec3;
use serde::Deserialize;
use serde_json::{json, Map, Value};

#[derive(clap::Args)]
pub struct Args {
    /// Read JSON Lines queries from standard input (one object per line).
    #[arg(long)]
    batch: bool,
    /// Material of body 1: built-in name or TOML path.
    #[arg(long)]
    material: Option<String>,
    /// Contact normal in body 1's crystal frame, "x,y,z".
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    normal: Option<[f64; 3]>,
    /// Polar angles of the normal (rad), instead of --normal.
    #[arg(long, allow_negative_numbers = true)]
    alpha: Option<f64>,
    #[arg(long, allow_negative_numbers = true)]
    beta: Option<f64>,
    /// truncated | adhoc | exact.
    #[arg(long, default_value = "truncated")]
    law: String,
    /// Gap coefficient M (1/m).
    #[arg(long)]
    m: Option<f64>,
    /// Gap coefficient N ≥ M (1/m).
    #[arg(long)]
    n: Option<f64>,
    /// Overlap δ (m).
    #[arg(long)]
    delta: Option<f64>,
    /// Gap x axis in body 1's crystal frame, "x,y,z".
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    gap_x: Option<[f64; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Query {
    material: String,
    normal: Option<[f64; 3]>,
    alpha: Option<f64>,
    beta: Option<f64>,
    #[serde(default = "default_law")]
    law: String,
    body2: Option<Value>,
    m: Option<f64>,
    n: Option<f64>,
    delta: Option<f64>,
    gap_x: Option<[f64; 3]>,
    table: Option<Value>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Body2 {
    material: String,
    normal: Option<[f64; 3]>,
    alpha: Option<f64>,
    beta: Option<f64>,
    gap_x: Option<[f64; 3]>,
    table: Option<Value>,
}

fn default_law() -> String {
    "truncated".into()
}

pub fn run(args: Args) -> Result<std::process::ExitCode> {
    let mut failed = 0usize;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.batch {
        for (i, line) in std::io::stdin().lock().lines().enumerate() {
            let line = line.context("reading standard input")?;
            if line.trim().is_empty() {
                continue;
            }
            let answer = match answer_line(&line) {
                Ok(v) => v,
                Err(e) => {
                    failed += 1;
                    json!({ "error": format!("line {}: {e:#}", i + 1) })
                }
            };
            writeln!(out, "{answer}")?;
        }
    } else {
        let material = args
            .material
            .ok_or_else(|| anyhow!("--material is required without --batch"))?;
        let mut q = json!({ "material": material, "law": args.law });
        if let Some(n) = args.normal {
            q["normal"] = json!(n);
        }
        if let Some(a) = args.alpha {
            q["alpha"] = json!(a);
        }
        if let Some(b) = args.beta {
            q["beta"] = json!(b);
        }
        for (k, v) in [("m", args.m), ("n", args.n), ("delta", args.delta)] {
            if let Some(v) = v {
                q[k] = json!(v);
            }
        }
        if let Some(x) = args.gap_x {
            q["gap_x"] = json!(x);
        }
        let answer = match answer_line(&q.to_string()) {
            Ok(v) => v,
            Err(e) => {
                failed += 1;
                json!({ "error": format!("{e:#}") })
            }
        };
        writeln!(out, "{answer}")?;
    }
    Ok(if failed == 0 {
        std::process::ExitCode::SUCCESS
    } else {
        std::process::ExitCode::FAILURE
    })
}

/// Parses "x,y,z" into three numbers.
pub fn parse_vec3(s: &str) -> std::result::Result<[f64; 3], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>().map_err(|e| format!("{t:?}: {e}")))
        .collect::<std::result::Result<_, _>>()?;
    <[f64; 3]>::try_from(v)
        .map_err(|v| format!("expected 3 comma-separated numbers, got {}", v.len()))
}

fn direction(normal: Option<[f64; 3]>, alpha: Option<f64>, beta: Option<f64>) -> Result<DVec3> {
    let n = match (normal, alpha, beta) {
        (Some(n), None, None) => DVec3::from_array(n),
        (None, Some(a), Some(b)) => aniso_elastic::modulus::normal_from_angles(a, b),
        (None, None, None) => bail!("give `normal` or `alpha` and `beta`"),
        _ => bail!("give either `normal` or both `alpha` and `beta`, not a mixture"),
    };
    Ok(aniso_elastic::green::unit(n)?)
}

/// The contact frame of one body: normal, and gap x axis (given, or e_α from the angles).
fn basis(
    n: DVec3,
    gap_x: Option<[f64; 3]>,
    alpha: Option<f64>,
    beta: Option<f64>,
) -> Result<Option<ContactBasis>> {
    Ok(match (gap_x, alpha, beta) {
        (Some(x), _, _) => Some(ContactBasis::new(n, DVec3::from_array(x))?),
        (None, Some(a), Some(b)) => Some(ContactBasis::new(n, polar_axes(a, b).0)?),
        _ => None,
    })
}

struct Side {
    material: Material,
    normal: DVec3,
    basis: Option<ContactBasis>,
    table: Option<Value>,
}

/// The table a query asks for: `true` is the table of a built-in material that
/// [`TableStore::new`] finds (`$ANISO_DEM_TABLES`, then the committed `tables/`; never generated
/// here), a string is a path. The table is checked against the material and law.
fn load_table(spec: &Value, material: &Material, law: Law) -> Result<ModulusTable> {
    let path = match spec {
        Value::Bool(true) => {
            if Material::builtin(&material.name).is_none() {
                bail!(
                    "`table: true` needs a built-in material; give a table path for {:?}",
                    material.name
                );
            }
            return Ok(TableStore::new().load_existing(material, law)?.0);
        }
        Value::String(p) => std::path::PathBuf::from(p),
        other => bail!("`table` must be true or a path, got {other}"),
    };
    let t = table_format::read(&path).with_context(|| format!("table {}", path.display()))?;
    t.check(material, law)
        .with_context(|| format!("table {}", path.display()))?;
    Ok(t)
}

fn answer_line(line: &str) -> Result<Value> {
    let q: Query = serde_json::from_str(line).context("malformed query")?;
    let n1 = direction(q.normal, q.alpha, q.beta)?;
    let side1 = Side {
        material: Material::resolve(&q.material)?,
        normal: n1,
        basis: basis(n1, q.gap_x, q.alpha, q.beta)?,
        table: q.table.clone().filter(|v| *v != Value::Bool(false)),
    };
    let side2 = match &q.body2 {
        None => None,
        Some(Value::String(s)) if s == "rigid" => None,
        Some(v @ Value::Object(_)) => {
            let b: Body2 = serde_json::from_value(v.clone()).context("malformed body2")?;
            let n2 = direction(b.normal, b.alpha, b.beta)?;
            let inherited = match (&b.table, &q.table) {
                (Some(t), _) => Some(t.clone()),
                (None, Some(Value::Bool(true))) => Some(Value::Bool(true)),
                _ => None,
            };
            Some(Side {
                material: Material::resolve(&b.material)?,
                normal: n2,
                basis: match b.gap_x {
                    Some(x) => Some(ContactBasis::new(n2, DVec3::from_array(x))?),
                    None => None,
                },
                table: inherited.filter(|v| *v != Value::Bool(false)),
            })
        }
        Some(other) => bail!("body2 must be \"rigid\" or an object, got {other}"),
    };
    let gap = match (q.m, q.n) {
        (Some(m), Some(n)) => Some(Gap::new(m, n)?),
        (None, None) => None,
        _ => bail!("give both gap coefficients `m` and `n` (1/m), or neither"),
    };
    if gap.is_some() != q.delta.is_some() {
        bail!("a force needs the gap (`m`, `n`) and the overlap `delta` together");
    }
    let mut out = Map::new();
    out.insert("law".into(), json!(q.law));
    if q.law == "exact"
        && (side1.table.is_some() || side2.as_ref().is_some_and(|s| s.table.is_some()))
    {
        bail!("tables hold the truncated and ad hoc moduli; the exact law is always computed directly");
    }
    if q.law == "exact" {
        let (gap, delta) = match (gap, q.delta) {
            (Some(g), Some(d)) => (g, d),
            _ => bail!("the exact law needs `m`, `n` (1/m) and `delta` (m)"),
        };
        let hs1 = HalfSpace::new(&side1.material.stiffness);
        let b1 = match side1.basis {
            Some(b) => b,
            None if gap.is_circular() && side2.is_none() => ContactBasis::from_normal(n1)?,
            None => bail!(
                "the exact law needs `gap_x` (or `alpha`/`beta`) for an elliptic gap or two bodies"
            ),
        };
        let hs2 = side2
            .as_ref()
            .map(|s| HalfSpace::new(&s.material.stiffness));
        let mut bodies = vec![ContactBody {
            half_space: &hs1,
            basis: b1,
        }];
        if let (Some(s2), Some(hs2)) = (&side2, &hs2) {
            let b2 = s2.basis.ok_or_else(|| anyhow!("the exact law needs body2.gap_x: body 1's gap x axis in body 2's crystal frame"))?;
            bodies.push(ContactBody {
                half_space: hs2,
                basis: b2,
            });
        }
        let ex = exact_law(&bodies, gap, delta, ExactSettings::default())?;
        contact_fields(&mut out, &ex.contact);
        out.insert("residual".into(), json!(ex.residual));
        out.insert("phi_determined".into(), json!(ex.phi_determined));
        return Ok(Value::Object(out));
    }
    let law = match q.law.as_str() {
        "truncated" => Law::Truncated,
        "adhoc" => Law::AdHoc,
        other => bail!("unknown law {other:?} (expected \"truncated\", \"adhoc\" or \"exact\")"),
    };
    let modulus = |side: &Side, out: Option<&mut Map<String, Value>>| -> Result<f64> {
        if let Some(spec) = &side.table {
            return Ok(load_table(spec, &side.material, law)?.lookup(side.normal));
        }
        let body = Body::new(&side.material.stiffness);
        Ok(match law {
            Law::Truncated => body.truncated_modulus(side.normal, Quadrature::DEFAULT)?,
            Law::AdHoc => {
                let a = body.adhoc(side.normal)?;
                if let Some(out) = out {
                    out.insert("young_n_pa".into(), json!(a.young_n));
                    out.insert("poisson_n".into(), json!(a.poisson_n));
                }
                a.e_star
            }
        })
    };
    let e1 = modulus(&side1, Some(&mut out))?;
    let e2 = side2.as_ref().map(|s| modulus(s, None)).transpose()?;
    if side1.table.is_some() {
        out.insert("from_table".into(), json!(true));
    }
    let e_star = aniso_elastic::modulus::composite_modulus(e1, e2);
    out.insert("e_star_pa".into(), json!(e_star));
    out.insert("e_star_body1_pa".into(), json!(e1));
    if let Some(e2) = e2 {
        out.insert("e_star_body2_pa".into(), json!(e2));
    }
    if let (Some(gap), Some(delta)) = (gap, q.delta) {
        contact_fields(&mut out, &elliptic_hertz(e_star, gap, delta)?);
    }
    Ok(Value::Object(out))
}

fn contact_fields(out: &mut Map<String, Value>, c: &contact_exact::EllipticContact) {
    out.insert("force_n".into(), json!(c.force));
    out.insert("eccentricity".into(), json!(c.e));
    out.insert("phi_rad".into(), json!(c.phi));
    out.insert("a1_m".into(), json!(c.a1));
    out.insert("a2_m".into(), json!(c.a2));
    out.insert("p0_pa".into(), json!(c.p0));
    out.insert("stiffness_n_per_m".into(), json!(c.stiffness));
}
