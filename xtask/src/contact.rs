//! `cargo xtask contact`: the contact calculator.
//!
//! One JSON object per query in, one JSON object per query out, in order. Query fields (SI):
//!
//! - `material`: built-in name or path to a material TOML file;
//! - `normal`: `[x, y, z]` in body 1's crystal frame (normalised here), or `alpha`, `beta` (rad,
//!   eq 35a);
//! - `law`: `"truncated"` (default) or `"adhoc"`;
//! - `body2`: `"rigid"` (default) or `{"material": …, "normal": [x, y, z]}` with the same physical
//!   normal (from body 1 to body 2) in body 2's crystal frame (or `alpha`, `beta`).
//!
//! Output: `law`, `e_star_pa` (composite, eq 40), `e_star_body1_pa`, `e_star_body2_pa` (if
//! elastic), and for the ad hoc law `young_n_pa`, `poisson_n` (body 1). A bad query gets
//! `{"error": "..."}`; the exit code is 1 if any query failed.

use std::io::{BufRead, Write};

use aniso_elastic::{Body, Material, Quadrature};
use anyhow::{anyhow, bail, Context, Result};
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
    /// truncated | adhoc.
    #[arg(long, default_value = "truncated")]
    law: String,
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
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Body2 {
    material: String,
    normal: Option<[f64; 3]>,
    alpha: Option<f64>,
    beta: Option<f64>,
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

fn answer_line(line: &str) -> Result<Value> {
    let q: Query = serde_json::from_str(line).context("malformed query")?;
    let n1 = direction(q.normal, q.alpha, q.beta)?;
    let m1 = Material::resolve(&q.material)?;
    let body1 = Body::new(&m1.stiffness);
    let body2 = match &q.body2 {
        None => None,
        Some(Value::String(s)) if s == "rigid" => None,
        Some(v @ Value::Object(_)) => {
            let b: Body2 = serde_json::from_value(v.clone()).context("malformed body2")?;
            let n2 = direction(b.normal, b.alpha, b.beta)?;
            Some((Body::new(&Material::resolve(&b.material)?.stiffness), n2))
        }
        Some(other) => bail!("body2 must be \"rigid\" or an object, got {other}"),
    };
    let mut out = Map::new();
    let quad = Quadrature::DEFAULT;
    let (e1, e2) = match q.law.as_str() {
        "truncated" => (
            body1.truncated_modulus(n1, quad)?,
            body2
                .as_ref()
                .map(|(b, n)| b.truncated_modulus(*n, quad))
                .transpose()?,
        ),
        "adhoc" => {
            let a = body1.adhoc(n1)?;
            out.insert("young_n_pa".into(), json!(a.young_n));
            out.insert("poisson_n".into(), json!(a.poisson_n));
            (
                a.e_star,
                body2
                    .as_ref()
                    .map(|(b, n)| b.adhoc(*n).map(|a| a.e_star))
                    .transpose()?,
            )
        }
        other => bail!("unknown law {other:?} (expected \"truncated\" or \"adhoc\")"),
    };
    out.insert("law".into(), json!(q.law));
    out.insert(
        "e_star_pa".into(),
        json!(aniso_elastic::modulus::composite_modulus(e1, e2)),
    );
    out.insert("e_star_body1_pa".into(), json!(e1));
    if let Some(e2) = e2 {
        out.insert("e_star_body2_pa".into(), json!(e2));
    }
    Ok(Value::Object(out))
}
