//! # contact-calc
//!
//! The contact calculator's query and answer: the core of `cargo xtask contact` (which adds the
//! command line and the JSON Lines loop) and of the Python package's `aniso_dem.contact`, so
//! that both answer the same query with the same fields, bits and error messages.
//!
//! One JSON object per query in ([`answer_line`], [`answer_value`]) or a [`Query`] with its
//! numbers read ([`answer`]); one JSON object out. Query fields (SI):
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
//!   `table` is `true`. A bad or mismatched table gives that query an `error`. Each table file is
//!   read once per run ([`Tables`]);
//! - `tangential`: `true` adds the stick moduli of docs/tangential.md to a truncated-law answer
//!   (default `false`). It needs the contact frame: `gap_x` (or `alpha`, `beta`) and, with two
//!   bodies, `body2.gap_x`; it is an error with the ad hoc or exact law and with `table`.
//!
//! Output: `law`, `e_star_pa` (composite, eq 40; not for the exact law), `e_star_body1_pa`,
//! `e_star_body2_pa` (if elastic), for the ad hoc law `young_n_pa`, `poisson_n` (body 1); with a
//! gap and overlap `force_n`, `eccentricity`, `phi_rad` (major axis from x towards y, in
//! [−π/2, π/2)), `a1_m`, `a2_m`, `p0_pa`, `stiffness_n_per_m`; for the exact law also `residual`
//! (largest relative residual of eqs 32a–d) and `phi_determined`; `from_table: true` when body
//! 1's modulus came from a table; with `tangential`, `tangential_modulus_pa` (the tangential
//! modulus tensor E_t = C_tt⁻¹ of eq T5, Pa, `[[xx, xy], [yx, yy]]` in the contact frame x =
//! gap_x, y = x × n; the no-slip stiffness of a circular contact of radius a is K_t = 2a E_t) and
//! `coupling` (κ of eq T6, dimensionless; 0 for isotropic bodies). Two bodies add compliances
//! (eq 40's rule for the whole tensor); one body on a rigid flat has its own. A bad query is an
//! error naming the field at fault; a number that is not finite is an error naming its field.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use aniso_elastic::modulus::polar_axes;
use aniso_elastic::{Body, ContactBasis, HalfSpace, Material, Quadrature, StickModuli};
use anyhow::{anyhow, bail, Context, Result};
use contact_exact::{elliptic_hertz, exact_law, ContactBody, ExactSettings, Gap};
use contact_table::{format as table_format, Law, ModulusTable, TableError, TableStore};
use glam::DVec3;
use serde::Deserialize;
use serde_json::{json, Map, Value};

/// A query as read from JSON: the number fields are kept as JSON values until [`RawQuery::parse`]
/// names the field that is not a finite number (a `null` or a string such as `"nan"` included).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawQuery {
    material: String,
    #[serde(default, deserialize_with = "present")]
    normal: Option<Value>,
    #[serde(default, deserialize_with = "present")]
    alpha: Option<Value>,
    #[serde(default, deserialize_with = "present")]
    beta: Option<Value>,
    #[serde(default = "default_law")]
    law: String,
    body2: Option<Value>,
    #[serde(default, deserialize_with = "present")]
    m: Option<Value>,
    #[serde(default, deserialize_with = "present")]
    n: Option<Value>,
    #[serde(default, deserialize_with = "present")]
    delta: Option<Value>,
    #[serde(default, deserialize_with = "present")]
    gap_x: Option<Value>,
    table: Option<Value>,
    #[serde(default, deserialize_with = "present")]
    tangential: Option<Value>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBody2 {
    material: String,
    #[serde(default, deserialize_with = "present")]
    normal: Option<Value>,
    #[serde(default, deserialize_with = "present")]
    alpha: Option<Value>,
    #[serde(default, deserialize_with = "present")]
    beta: Option<Value>,
    #[serde(default, deserialize_with = "present")]
    gap_x: Option<Value>,
    table: Option<Value>,
}

/// A field that is present is `Some`, even when it is `null` (which `Option` would make `None`).
fn present<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Option<Value>, D::Error> {
    Value::deserialize(d).map(Some)
}

/// A query with its numbers read (from flags or JSON), checked finite when it is answered
/// ([`answer`]): a NaN or an infinity is an error naming its field. The fields are the query
/// fields of the [crate documentation](crate); `body2` and `table` stay JSON values.
#[derive(Clone, Debug)]
pub struct Query {
    pub material: String,
    pub normal: Option<[f64; 3]>,
    pub alpha: Option<f64>,
    pub beta: Option<f64>,
    /// `"truncated"`, `"adhoc"` or `"exact"`.
    pub law: String,
    pub body2: Option<Value>,
    pub m: Option<f64>,
    pub n: Option<f64>,
    pub delta: Option<f64>,
    pub gap_x: Option<[f64; 3]>,
    pub table: Option<Value>,
    /// Add the stick moduli (`tangential_modulus_pa`, `coupling`) to a truncated-law answer.
    pub tangential: bool,
}

struct Body2 {
    material: String,
    normal: Option<[f64; 3]>,
    alpha: Option<f64>,
    beta: Option<f64>,
    gap_x: Option<[f64; 3]>,
    table: Option<Value>,
}

/// A JSON number field: a number, or an error naming the field and what it holds instead.
fn number(field: &str, v: &Value) -> Result<f64> {
    match v.as_f64() {
        Some(x) => Ok(x),
        None => bail!("{field}: expected a finite number, got {v}"),
    }
}

fn optional_number(field: &str, v: &Option<Value>) -> Result<Option<f64>> {
    v.as_ref().map(|v| number(field, v)).transpose()
}

/// A JSON `[x, y, z]` field.
fn optional_vec3(field: &str, v: &Option<Value>) -> Result<Option<[f64; 3]>> {
    let Some(v) = v else { return Ok(None) };
    let Value::Array(items) = v else {
        bail!("{field}: expected [x, y, z], got {v}");
    };
    if items.len() != 3 {
        bail!(
            "{field}: expected 3 components [x, y, z], got {}",
            items.len()
        );
    }
    let mut out = [0.0; 3];
    for (k, (o, item)) in out.iter_mut().zip(items).enumerate() {
        *o = item.as_f64().ok_or_else(|| {
            anyhow!(
                "{field}: component {} is {item}, expected a finite number",
                k + 1
            )
        })?;
    }
    Ok(Some(out))
}

/// A JSON `true`/`false` field (absent: false).
fn optional_bool(field: &str, v: &Option<Value>) -> Result<bool> {
    match v {
        None => Ok(false),
        Some(Value::Bool(b)) => Ok(*b),
        Some(other) => bail!("{field}: expected true or false, got {other}"),
    }
}

/// `field = value is not finite` for NaN and ±∞.
fn finite(field: &str, x: Option<f64>) -> Result<()> {
    match x {
        Some(x) if !x.is_finite() => bail!("{field} = {x} is not finite"),
        _ => Ok(()),
    }
}

/// `field: component k is NaN` for a vector with a NaN or ±∞ component (k from 1).
fn finite3(field: &str, v: Option<[f64; 3]>) -> Result<()> {
    if let Some(v) = v {
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            bail!("{field}: component {} is {}", k + 1, v[k]);
        }
    }
    Ok(())
}

impl RawQuery {
    fn parse(self) -> Result<Query> {
        Ok(Query {
            normal: optional_vec3("normal", &self.normal)?,
            alpha: optional_number("alpha", &self.alpha)?,
            beta: optional_number("beta", &self.beta)?,
            m: optional_number("m", &self.m)?,
            n: optional_number("n", &self.n)?,
            delta: optional_number("delta", &self.delta)?,
            gap_x: optional_vec3("gap_x", &self.gap_x)?,
            tangential: optional_bool("tangential", &self.tangential)?,
            material: self.material,
            law: self.law,
            body2: self.body2,
            table: self.table,
        })
    }
}

impl Query {
    /// Every number finite, else an error naming the field and the value.
    fn check(&self) -> Result<()> {
        finite3("normal", self.normal)?;
        finite("alpha", self.alpha)?;
        finite("beta", self.beta)?;
        finite("m", self.m)?;
        finite("n", self.n)?;
        finite("delta", self.delta)?;
        finite3("gap_x", self.gap_x)
    }
}

impl RawBody2 {
    /// The numbers read; JSON numbers are always finite (there is no NaN literal).
    fn parse(self) -> Result<Body2> {
        Ok(Body2 {
            normal: optional_vec3("body2.normal", &self.normal)?,
            alpha: optional_number("body2.alpha", &self.alpha)?,
            beta: optional_number("body2.beta", &self.beta)?,
            gap_x: optional_vec3("body2.gap_x", &self.gap_x)?,
            material: self.material,
            table: self.table,
        })
    }
}

fn default_law() -> String {
    "truncated".into()
}

/// `v` scaled by its largest component when its length would overflow (1e300, 1e300, 1e300) or
/// underflow; the direction is unchanged. Other vectors are left as given, to the bit.
fn scaled(v: [f64; 3]) -> DVec3 {
    let v = DVec3::from_array(v);
    let s = v.abs().max_element();
    if s > 0.0 && s.is_finite() && !(1e-150..=1e150).contains(&s) {
        v / s
    } else {
        v
    }
}

/// The unit normal of a query: `normal` (scaled first if its length would overflow or
/// underflow, then normalised) or the direction of the polar angles `alpha`, `beta` (eq 35a).
pub fn direction(normal: Option<[f64; 3]>, alpha: Option<f64>, beta: Option<f64>) -> Result<DVec3> {
    let n = match (normal, alpha, beta) {
        (Some(n), None, None) => scaled(n),
        (None, Some(a), Some(b)) => aniso_elastic::modulus::normal_from_angles(a, b),
        (None, None, None) => bail!("give `normal` or `alpha` and `beta`"),
        _ => bail!("give either `normal` or both `alpha` and `beta`, not a mixture"),
    };
    Ok(aniso_elastic::green::unit(n)?)
}

/// The basis with normal `n` and the gap x axis `x` (the field `field`).
fn gap_basis(field: &str, n: DVec3, x: [f64; 3]) -> Result<ContactBasis> {
    ContactBasis::new(n, scaled(x)).with_context(|| format!("{field} {x:?}"))
}

/// The contact frame of one body: normal, and gap x axis (given, or e_α from the angles).
fn basis(
    n: DVec3,
    gap_x: Option<[f64; 3]>,
    alpha: Option<f64>,
    beta: Option<f64>,
) -> Result<Option<ContactBasis>> {
    Ok(match (gap_x, alpha, beta) {
        (Some(x), _, _) => Some(gap_basis("gap_x", n, x)?),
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

/// The tables of one run, each file read and checked for integrity once: a query that names a
/// table costs a look-up, not a file read. A file that fails to load keeps failing with the same
/// error for the rest of the run (it is not read again). Whether a table fits the query's
/// material and law ([`ModulusTable::check`], 36 comparisons) is checked for every query.
pub struct Tables {
    store: TableStore,
    /// `table: true`: (material name, law) → the file [`TableStore`] finds, or why none.
    found: HashMap<(String, Law), std::result::Result<PathBuf, String>>,
    /// A path as given → the file it resolves to (canonical when it exists).
    resolved: HashMap<PathBuf, PathBuf>,
    /// A resolved file → its table, or the error reading it gave.
    files: HashMap<PathBuf, std::result::Result<Arc<ModulusTable>, String>>,
}

impl Default for Tables {
    fn default() -> Self {
        Self::new()
    }
}

impl Tables {
    /// No table read yet; `table: true` searches where [`TableStore::new`] does.
    pub fn new() -> Self {
        Self {
            store: TableStore::new(),
            found: HashMap::new(),
            resolved: HashMap::new(),
            files: HashMap::new(),
        }
    }

    /// The table a query asks for: `true` is the table of a built-in material that
    /// [`TableStore::new`] finds (`$ANISO_DEM_TABLES`, then the committed `tables/`; never
    /// generated here), a string is a path. The table is checked against the material and law.
    fn get(&mut self, spec: &Value, material: &Material, law: Law) -> Result<Arc<ModulusTable>> {
        let path = match spec {
            Value::Bool(true) => {
                if Material::builtin(&material.name).is_none() {
                    bail!(
                        "`table: true` needs a built-in material; give a table path for {:?}",
                        material.name
                    );
                }
                let store = &self.store;
                self.found
                    .entry((material.name.clone(), law))
                    .or_insert_with(|| {
                        let candidates = store.candidates(&material.name, law);
                        candidates
                            .iter()
                            .find(|p| p.exists())
                            .cloned()
                            .ok_or_else(|| {
                                TableError::NotFound {
                                    file: table_format::file_name(&material.name, law),
                                    searched: candidates.clone(),
                                }
                                .to_string()
                            })
                    })
                    .clone()
                    .map_err(|e| anyhow!(e))?
            }
            Value::String(p) => PathBuf::from(p),
            other => bail!("`table` must be true or a path, got {other}"),
        };
        let file = self
            .resolved
            .entry(path.clone())
            .or_insert_with(|| std::fs::canonicalize(&path).unwrap_or(path))
            .clone();
        let table = self
            .files
            .entry(file.clone())
            .or_insert_with(|| match table_format::read(&file) {
                Ok(t) => Ok(Arc::new(t)),
                // An I/O error names the file already.
                Err(e @ TableError::Io { .. }) => Err(format!("table {e}")),
                Err(e) => Err(format!("table {}: {e}", file.display())),
            })
            .clone()
            .map_err(|e| anyhow!(e))?;
        table
            .check(material, law)
            .with_context(|| format!("table {}", file.display()))?;
        Ok(table)
    }
}

/// The answer to one query line of JSON (an object with the query fields): the output object,
/// or an error naming the field at fault.
pub fn answer_line(line: &str, tables: &mut Tables) -> Result<Value> {
    let q: RawQuery = serde_json::from_str(line).map_err(|e| malformed(line, &e))?;
    answer(q.parse()?, tables)
}

/// [`answer_line`] for a query already parsed as JSON (an object with the query fields): the
/// same answers and messages, except that a malformed value is reported by serde_json without
/// a column.
pub fn answer_value(query: Value, tables: &mut Tables) -> Result<Value> {
    let q: RawQuery = serde_json::from_value(query).map_err(|e| anyhow!("malformed query: {e}"))?;
    answer(q.parse()?, tables)
}

/// A JSON error of a query line, naming the field whose value it is in (`body2.delta`) and, for a
/// number beyond the f64 range, the number as written: serde_json reports only a column.
fn malformed(line: &str, e: &serde_json::Error) -> anyhow::Error {
    let col = e.column().min(line.len());
    let text = e.to_string();
    // serde_json's message ends "at line L column C"; the line is always 1 here.
    let what = text.split(" at line ").next().unwrap_or(&text);
    match field_at(&line[..col]) {
        Some(field) if what == "number out of range" => {
            // The number ends at the column; its text runs back to the last delimiter.
            let start = line[..col]
                .rfind(|c: char| !(c.is_ascii_digit() || "+-.eE".contains(c)))
                .map_or(0, |k| k + 1);
            anyhow!(
                "{field}: the number {} is beyond the range of f64 (±1.8e308)",
                &line[start..col]
            )
        }
        Some(field) => anyhow!("{field}: {what} (column {col})"),
        None => anyhow!("malformed query: {what} (column {col})"),
    }
}

/// The dotted path of object keys whose value the JSON text `prefix` ends inside (`"body2.normal"`
/// for `{"body2": {"normal": [0, `), or `None` where it ends outside a value (at a key, say). A
/// small scanner over strings, brackets, colons and commas; array positions are not named.
fn field_at(prefix: &str) -> Option<String> {
    enum Open {
        /// An object and the key whose value is being read in it, if any.
        Object(Option<String>),
        Array,
    }
    let mut open: Vec<Open> = Vec::new();
    let mut last_string: Option<String> = None;
    let mut chars = prefix.chars();
    while let Some(c) = chars.next() {
        match c {
            '"' => {
                let mut s = String::new();
                while let Some(c) = chars.next() {
                    match c {
                        '\\' => {
                            chars.next();
                        }
                        '"' => break,
                        c => s.push(c),
                    }
                }
                last_string = Some(s);
            }
            ':' => {
                if let Some(Open::Object(k)) = open.last_mut() {
                    *k = last_string.take();
                }
            }
            ',' => {
                if let Some(Open::Object(k)) = open.last_mut() {
                    *k = None;
                }
            }
            '{' => open.push(Open::Object(None)),
            '[' => open.push(Open::Array),
            '}' | ']' => {
                open.pop();
            }
            _ => {}
        }
    }
    let mut path = Vec::new();
    for o in &open {
        match o {
            Open::Object(Some(k)) => path.push(k.as_str()),
            Open::Object(None) => return None,
            Open::Array => {}
        }
    }
    (!path.is_empty()).then(|| path.join("."))
}

/// The answer to a query: the output object of the [crate documentation](crate), or an error
/// naming the field at fault (a number that is not finite included).
pub fn answer(q: Query, tables: &mut Tables) -> Result<Value> {
    q.check()?;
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
            let b: RawBody2 = serde_json::from_value(v.clone()).context("malformed body2")?;
            let b = b.parse()?;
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
                    Some(x) => Some(gap_basis("body2.gap_x", n2, x)?),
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
    if q.tangential {
        check_tangential(&q.law, &side1, side2.as_ref())?;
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
    let mut modulus = |side: &Side, out: Option<&mut Map<String, Value>>| -> Result<f64> {
        if let Some(spec) = &side.table {
            return Ok(tables.get(spec, &side.material, law)?.lookup(side.normal));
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
    if q.tangential {
        let stick = stick_moduli(&side1, side2.as_ref())?;
        out.insert(
            "tangential_modulus_pa".into(),
            json!(stick.tangential_modulus()),
        );
        out.insert("coupling".into(), json!(stick.coupling()));
    }
    Ok(Value::Object(out))
}

/// Errors, naming `tangential`, unless the query can have the stick moduli: the truncated law
/// (whose Ẽ* is their normal component, eq 37 = 1/C_nn of eq T5), computed directly (there are no
/// stick-compliance table files), and the contact frame's x axis in each elastic body's crystal
/// frame (`gap_x`, or body 1's `alpha`/`beta`; `body2.gap_x`).
fn check_tangential(law: &str, side1: &Side, side2: Option<&Side>) -> Result<()> {
    if matches!(law, "adhoc" | "exact") {
        bail!(
            "tangential: the stick moduli go with the truncated law (law = \"truncated\"), not \
             law = {law:?}"
        );
    }
    if side1.table.is_some() || side2.is_some_and(|s| s.table.is_some()) {
        bail!(
            "tangential: the stick moduli are always computed directly (there are no \
             stick-compliance table files); drop `table`"
        );
    }
    if side1.basis.is_none() {
        bail!(
            "tangential: the moduli are given in the contact frame (x = gap_x, y = x × n): give \
             `gap_x` (or `alpha` and `beta`, whose x is e_α)"
        );
    }
    if side2.is_some_and(|s| s.basis.is_none()) {
        bail!(
            "tangential: two bodies need body2.gap_x, body 1's gap x axis in body 2's crystal \
             frame"
        );
    }
    Ok(())
}

/// The stick moduli of the contact in its frame (x = gap_x, y = x × n, n from body 1 to body 2):
/// each body's compliance C of eq T5 in that frame (body 2's from its own crystal components of
/// the same physical axes), added for two bodies (eq 40's rule for the whole tensor,
/// [`StickModuli::composite`]); one body on a rigid flat is its own. Checked by
/// [`check_tangential`] first.
fn stick_moduli(side1: &Side, side2: Option<&Side>) -> Result<StickModuli> {
    let one = |side: &Side, field: &str| -> Result<StickModuli> {
        let basis = side
            .basis
            .ok_or_else(|| anyhow!("tangential: {field} is needed"))?;
        Ok(Body::new(&side.material.stiffness).stick_moduli(&basis, Quadrature::DEFAULT)?)
    };
    let m1 = one(side1, "gap_x")?;
    let m2 = side2.map(|s| one(s, "body2.gap_x")).transpose()?;
    Ok(m1.composite(m2.as_ref()))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A query answered from its JSON text and from its parsed value gives the same answer, or
    /// the same error, except that the text's malformed values also name a column.
    #[test]
    fn a_parsed_query_is_answered_as_its_line() {
        let lines = [
            r#"{"material": "zirconia", "normal": [1, 1, 1]}"#,
            r#"{"material": "quartz", "alpha": 0.5, "beta": 1.2, "law": "adhoc"}"#,
            r#"{"material": "iron", "normal": [0, 0, 1], "body2": {"material": "quartz", "normal": [1, 0, 0]}, "m": 1e6, "n": 2e6, "delta": 1e-7}"#,
            r#"{"material": "zirconia", "normal": [0, 0, 0]}"#,
            r#"{"material": "zirconia", "normal": [0, 0, 1], "law": "sideways"}"#,
            r#"{"material": "zirconia", "alpha": "nan", "beta": 1.0}"#,
            r#"{"material": "iron", "alpha": 0.3, "beta": 0.4, "tangential": true, "body2": {"material": "quartz", "normal": [1, 0, 0], "gap_x": [0, 1, 0]}}"#,
            r#"{"material": "iron", "alpha": 0.3, "beta": 0.4, "tangential": "yes"}"#,
        ];
        let mut tables = Tables::new();
        let mut errors = 0;
        for line in lines {
            let value: Value = serde_json::from_str(line).unwrap();
            match (
                answer_line(line, &mut tables),
                answer_value(value, &mut tables),
            ) {
                (Ok(a), Ok(b)) => assert_eq!(a, b, "{line}"),
                (Err(a), Err(b)) => {
                    assert_eq!(format!("{a:#}"), format!("{b:#}"), "{line}");
                    errors += 1;
                }
                (a, b) => panic!("{line}: {a:?} against {b:?}"),
            }
        }
        assert_eq!(errors, 4);
        let unknown = answer_value(json!({"material": "zirconia", "colour": 1}), &mut tables);
        let message = format!("{:#}", unknown.unwrap_err());
        assert!(
            message.starts_with("malformed query: unknown field `colour`"),
            "{message}"
        );
    }
}
