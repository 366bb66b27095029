//! From a parsed scene to a [`World`]: reads the data file or generates the particles, resolves
//! each atom type's material and crystal orientations, the walls, the box and the parameters,
//! and checks everything against everything else before any step runs. Errors name the scene
//! key (`[run] dt`, `[[material]] type = 2`, …) or the data file's atom id; particles are
//! reordered spatially for speed, and [`BuiltScene::ids`] maps them back to the ids of the file.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use std::sync::Arc;

use aniso_elastic::Material;
use anyhow::{bail, Context, Result};
use contact_table::stick::ComplianceTable;
use contact_table::Law;
use dem_core::{
    DemError, Friction, MaterialModel, Params, Particles, SimBox, Sphere, Tangential, Wall,
    WallMotion, World,
};
use glam::{DQuat, DVec3};

use super::format::{ContactSpec, Orientations, Scene, TangentialSpec, TimeStep};
use super::generate::{self, TypeDraw};

/// A scene ready to run, with what the outputs need to name its particles as the input did.
pub struct BuiltScene {
    pub world: World,
    /// The atom id of each particle (data file ids, or 1, 2, … in generation order).
    pub ids: Vec<u64>,
    /// The atom type of each particle.
    pub types: Vec<u32>,
    /// The density of each particle (kg/m³), as given (not recomputed from the mass, so that
    /// `final.data` reads back to the same masses).
    pub density: Vec<f64>,
    /// The box as the scene gave it (lo, hi in m; periodic axes).
    pub lo: DVec3,
    pub hi: DVec3,
    pub periodic: [bool; 3],
    /// The engine's box.
    pub sim_box: SimBox,
    /// The step in use and the engine's stability estimate at the initial state (s).
    pub dt: f64,
    pub dt_estimate: f64,
    /// Where the particles came from, for messages ("pack.data" or "the generator").
    pub source: String,
}

/// Reads and parses a scene file (errors name the file, and the key, line and column).
pub fn load(path: &Path) -> Result<Scene> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("scene file {}: cannot read it", path.display()))?;
    toml::from_str(&text).with_context(|| format!("scene file {}", path.display()))
}

/// A built-in material, or a material TOML path relative to the scene's directory.
fn resolve_material(name: &str, dir: &Path) -> Result<Material> {
    if let Some(m) = Material::builtin(name) {
        return Ok(m);
    }
    let path = dir.join(name);
    Ok(Material::resolve(&path.to_string_lossy())?)
}

/// The particles as read or generated, in the input's order.
struct Raw {
    id: Vec<u64>,
    atom_type: Vec<u32>,
    diameter: Vec<f64>,
    density: Vec<f64>,
    position: Vec<DVec3>,
    velocity: Vec<DVec3>,
    lo: DVec3,
    hi: DVec3,
}

/// A quaternion [w, x, y, z], finite and non-zero; normalised where it is used
/// (`Particles::push`, the wall's rotation), once.
fn unit_quat(q: [f64; 4], key: &str) -> Result<DQuat> {
    let q = DQuat::from_xyzw(q[1], q[2], q[3], q[0]);
    if !(q.is_finite() && q.length() > 0.0) {
        bail!("{key}: quaternion [w, x, y, z] = {q:?} is not finite and non-zero");
    }
    Ok(q)
}

fn vec3(v: [f64; 3], key: &str) -> Result<DVec3> {
    let v = DVec3::from_array(v);
    if !v.is_finite() {
        bail!("{key} = {:?} is not finite", v.to_array());
    }
    Ok(v)
}

/// The friction of `[contact]` (None without `friction`): [`friction_of`] with its keys.
fn friction(c: &ContactSpec, materials: &[Material]) -> Result<Option<Friction>> {
    if let (None, Some(t)) = (c.friction, c.tangential) {
        bail!("[contact] tangential = {t:?} is given without friction = μ");
    }
    let tangential = c.tangential.unwrap_or_default();
    friction_of(
        (c.friction, c.gamma_t, c.rolling),
        tangential,
        materials,
        "[contact] ",
    )
}

/// The friction of Coulomb's coefficient `mu` (None: frictionless, and then `gamma_t` must be 0
/// and `rolling` None), the tangential damping `gamma_t` (N s/m), the rolling resistance
/// `rolling` (μ_r, None: none) and the tangential law, with one law per material
/// (`materials` by model index): the crystal's stick-compliance table (docs/tangential.md, eq
/// T5), generated here on the modulus tables' default grid, or Mindlin's with Voigt–Reuss–Hill
/// constants, compliance (2 − ν)/G; isotropic materials always take Mindlin's, which is then
/// exact. As scene files (`[contact] friction`, `gamma_t`, `rolling`, `tangential`) and the
/// Python package's `World` give them; errors name the key as `{prefix}friction`,
/// `{prefix}gamma_t`, `{prefix}rolling` with its value.
pub fn friction_of(
    (mu, gamma_t, rolling): (Option<f64>, f64, Option<f64>),
    tangential: TangentialSpec,
    materials: &[Material],
    prefix: &str,
) -> Result<Option<Friction>> {
    let Some(mu) = mu else {
        if gamma_t != 0.0 {
            bail!("{prefix}gamma_t = {gamma_t} is given without friction = μ");
        }
        if let Some(mu_r) = rolling {
            bail!("{prefix}rolling = {mu_r} is given without friction = μ");
        }
        return Ok(None);
    };
    if !(mu.is_finite() && mu >= 0.0) {
        bail!("{prefix}friction = {mu} must be a finite, non-negative coefficient μ");
    }
    if !(gamma_t.is_finite() && gamma_t >= 0.0) {
        bail!("{prefix}gamma_t = {gamma_t} N s/m must be finite and non-negative");
    }
    if let Some(mu_r) = rolling.filter(|r| !(r.is_finite() && *r >= 0.0)) {
        bail!("{prefix}rolling = {mu_r} must be a finite, non-negative coefficient μ_r");
    }
    let anisotropic = tangential == TangentialSpec::Anisotropic;
    let tangential = materials
        .iter()
        .map(|m| tangential_law(m, anisotropic))
        .collect::<Result<Vec<_>>>()?;
    Ok(Some(Friction {
        mu,
        gamma_t,
        tangential,
        rolling,
    }))
}

/// A material's no-slip tangential law: with `anisotropic`, the crystal's stick-compliance table
/// (generated here on the modulus tables' default grid); otherwise, and always for an isotropic
/// material (for which it is exact), Mindlin's with the Voigt–Reuss–Hill constants
/// ([`vrh_constants`]).
pub fn tangential_law(m: &Material, anisotropic: bool) -> Result<Tangential> {
    use aniso_elastic::symmetry::Symmetry;
    if anisotropic && m.symmetry != Symmetry::Isotropic {
        let table = ComplianceTable::generate(
            m,
            Law::Truncated.default_grid(),
            aniso_elastic::Quadrature::DEFAULT,
        )
        .with_context(|| format!("the stick-compliance table of {}", m.name))?;
        return Ok(Tangential::Anisotropic(Arc::new(table)));
    }
    let (shear, nu) = vrh_constants(m);
    Ok(Tangential::Mindlin {
        compliance: (2.0 - nu) / shear,
    })
}

/// A crystal's Voigt–Reuss–Hill shear modulus G (Pa) and Poisson's ratio ν (Hill 1952, from
/// `aniso_elastic::tangential::hill_moduli`); an isotropic material's own G and ν.
pub fn vrh_constants(m: &Material) -> (f64, f64) {
    use aniso_elastic::tangential::{hill_moduli, poisson_from_bulk_shear};
    let (bulk, shear) = hill_moduli(&m.stiffness);
    (shear, poisson_from_bulk_shear(bulk, shear))
}

/// Builds the scene of `scene`, whose relative paths are relative to `dir`.
pub fn build(scene: &Scene, dir: &Path) -> Result<BuiltScene> {
    // Materials first: generated particles may take their density from them.
    let mut models: Vec<MaterialModel> = vec![];
    // The materials of `models`, by index, for the friction's tangential laws.
    let mut resolved: Vec<Material> = vec![];
    let mut model_of_name: HashMap<String, (u16, Option<f64>)> = HashMap::new();
    let mut by_type: HashMap<u32, usize> = HashMap::new();
    if scene.materials.is_empty() {
        bail!("no [[material]]: each atom type needs one (type = …, name = …)");
    }
    let mut model_index = |name: &str, key: &str| -> Result<(u16, Option<f64>)> {
        if let Some(&m) = model_of_name.get(name) {
            return Ok(m);
        }
        let m = resolve_material(name, dir).with_context(|| format!("{key}: name = {name:?}"))?;
        let model =
            crate::material_model(&m).with_context(|| format!("{key}: material {name:?}"))?;
        let k = (models.len() as u16, m.density_kg_m3);
        models.push(model);
        resolved.push(m);
        model_of_name.insert(name.to_string(), k);
        Ok(k)
    };
    let mut type_model = vec![];
    for (k, m) in scene.materials.iter().enumerate() {
        let key = format!("[[material]] type = {}", m.atom_type);
        if by_type.insert(m.atom_type, k).is_some() {
            bail!("{key} is given twice");
        }
        type_model.push(model_index(&m.name, &key)?);
    }
    let mut raw = read_particles(scene, dir, &by_type, &type_model)?;
    add_velocities(&scene.particles, &mut raw)?;
    let n = raw.id.len();
    if n == 0 {
        bail!("[particles]: the scene has no particles");
    }
    let periodic = scene.sim_box.periodic;
    let source = match &scene.particles.data {
        Some(p) => p.display().to_string(),
        None => "the generator".to_string(),
    };
    // Every atom inside the box and of a type with a material.
    for k in 0..n {
        let (x, id) = (raw.position[k], raw.id[k]);
        let inside = (0..3).all(|a| {
            x[a] >= raw.lo[a] && (x[a] < raw.hi[a] || (!periodic[a] && x[a] <= raw.hi[a]))
        });
        if !inside {
            bail!(
                "atom id {id} ({source}) at {:?} m is outside the box {:?}..{:?} m",
                x.to_array(),
                raw.lo.to_array(),
                raw.hi.to_array()
            );
        }
        if !by_type.contains_key(&raw.atom_type[k]) {
            bail!(
                "atom id {id} ({source}) has atom type {}, which no [[material]] names (add one \
                 with type = {})",
                raw.atom_type[k],
                raw.atom_type[k]
            );
        }
    }
    let orientations = orientations(scene, dir, &raw)?;
    // Spatial order (cells of the largest diameter, z slowest, x fastest), so that contact
    // partners are near in memory; ties keep the input's order.
    let d_max = raw.diameter.iter().cloned().fold(0.0, f64::max);
    let cell = |k: usize| {
        let c = ((raw.position[k] - raw.lo) / d_max).max(DVec3::ZERO);
        (c.z as u64, c.y as u64, c.x as u64)
    };
    let mut order: Vec<usize> = (0..n).collect();
    if scene.particles.sort {
        order.sort_by_key(|&k| cell(k));
    }
    let mut p = Particles::default();
    for &k in &order {
        let mut s = Sphere::new(raw.position[k], raw.diameter[k], raw.density[k]);
        s.velocity = raw.velocity[k];
        s.material = type_model[by_type[&raw.atom_type[k]]].0;
        s.orientation = orientations[k];
        p.push(s);
    }
    let ids: Vec<u64> = order.iter().map(|&k| raw.id[k]).collect();
    // Walls.
    let mut walls = vec![];
    for (k, w) in scene.walls.iter().enumerate() {
        let key = format!("[[wall]] {}", k + 1);
        let point = vec3(w.point, &format!("{key}: point"))?;
        let normal = vec3(w.normal, &format!("{key}: normal"))?;
        if normal.length() == 0.0 {
            bail!("{key}: normal = [0, 0, 0] has no direction");
        }
        let material = if w.material == "rigid" {
            if w.orientation.is_some() {
                bail!("{key}: a rigid wall has no orientation (give material = a name with it)");
            }
            None
        } else {
            let (m, _) = model_index(&w.material, &format!("{key}: material"))?;
            let q = match w.orientation {
                Some(q) => unit_quat(q, &format!("{key}: orientation"))?,
                None => DQuat::IDENTITY,
            };
            Some((m, q))
        };
        let motion = match (w.velocity, w.oscillate) {
            (Some(_), Some(_)) => bail!("{key}: give velocity or oscillate, not both"),
            (Some(v), None) => WallMotion::Velocity(vec3(v, &format!("{key}: velocity"))?),
            (None, Some(o)) => {
                if !(o.frequency.is_finite() && o.frequency >= 0.0) {
                    bail!(
                        "{key}: oscillate frequency = {} Hz must be finite and non-negative",
                        o.frequency
                    );
                }
                WallMotion::Oscillate {
                    amplitude: vec3(o.amplitude, &format!("{key}: oscillate amplitude"))?,
                    frequency_hz: o.frequency,
                }
            }
            (None, None) => WallMotion::Fixed,
        };
        let wall = Wall {
            point,
            normal: normal.normalize(),
            material,
            motion,
        };
        for (i, x) in p.position.iter().enumerate() {
            let dist = (*x - wall.point).dot(wall.normal);
            if dist < 0.0 {
                bail!(
                    "atom id {} ({source}) at {:?} m is behind {key} (its centre is {:e} m on \
                     the outer side of the plane)",
                    ids[i],
                    x.to_array(),
                    -dist
                );
            }
        }
        walls.push(wall);
    }
    let bx = SimBox {
        lo: raw.lo,
        hi: raw.hi,
        periodic,
    };
    let d_min = raw.diameter.iter().cloned().fold(f64::INFINITY, f64::min);
    let c = &scene.contact;
    let params = Params {
        dt: 1e-300, // replaced below, once the stability estimate is known
        gravity: vec3(scene.run.gravity, "[run] gravity")?,
        gamma_n: c.gamma_n,
        skin: c.skin.unwrap_or(0.1 * d_min),
        rotations: false,
        allow_unstable_dt: true,
        max_overlap_fraction: c.max_overlap_fraction,
        modulus_refresh_angle: c.modulus_refresh_angle,
        modulus_reuse_fallback: true,
        friction: friction(c, &resolved)?,
    };
    params
        .check()
        .map_err(|e| anyhow::anyhow!("[contact] or [run]: {e}"))?;
    let range = d_max + params.skin;
    for a in 0..3 {
        let l = raw.hi[a] - raw.lo[a];
        if periodic[a] && l < 2.0 * range {
            bail!(
                "[box] periodic = {periodic:?}: the box is {l:e} m along {}, less than twice the \
                 interaction range {range:e} m (largest diameter + [contact] skin) that a \
                 periodic axis needs",
                ["x", "y", "z"][a]
            );
        }
    }
    let mut world = World::new(p, models, walls, bx, params.clone()).map_err(|e| match e {
        DemError::InitialOverlap {
            a,
            b,
            wall,
            fraction,
            limit,
            count,
        } => {
            let what = match (b, wall) {
                (Some(b), _) => format!("atom ids {} and {}", ids[a], ids[b]),
                (None, w) => format!("atom id {} and [[wall]] {}", ids[a], w.unwrap_or(0) + 1),
            };
            let others = if count > 1 {
                format!(" (the worst of {count} such contacts)")
            } else {
                String::new()
            };
            anyhow::anyhow!(
                "{what} ({source}) overlap by {:.1}% of the {}, more than [contact] \
                 max_overlap_fraction = {limit}{others}: an initial packing needs no, or small, \
                 overlaps",
                100.0 * fraction,
                if b.is_some() {
                    "smaller radius"
                } else {
                    "radius"
                },
            )
        }
        e => anyhow::Error::from(e).context("building the scene's world"),
    })?;
    let estimate = world.stable_time_step();
    let dt = match &scene.run.dt {
        TimeStep::Seconds(dt) => {
            if !(dt.is_finite() && *dt > 0.0) {
                bail!("[run] dt = {dt} s must be positive and finite");
            }
            if *dt > estimate {
                bail!(
                    "[run] dt = {dt:e} s exceeds the engine's stable time step estimate \
                     {estimate:e} s for this scene (stiffest contact, lightest particle, γ_n); \
                     set [run] dt below it or dt = \"auto\""
                );
            }
            *dt
        }
        TimeStep::Word(w) if w == "auto" => {
            let s = scene.run.dt_safety;
            if !(s > 0.0 && s <= 1.0) {
                bail!("[run] dt_safety = {s} must be in (0, 1]");
            }
            s * estimate
        }
        TimeStep::Word(w) => bail!("[run] dt = {w:?}: a time step in seconds or \"auto\""),
    };
    world
        .set_params(Params {
            dt,
            allow_unstable_dt: false,
            ..params
        })
        .context("[run] dt")?;
    let types = order.iter().map(|&k| raw.atom_type[k]).collect();
    let density = order.iter().map(|&k| raw.density[k]).collect();
    Ok(BuiltScene {
        world,
        ids,
        types,
        density,
        lo: raw.lo,
        hi: raw.hi,
        periodic,
        sim_box: bx,
        dt,
        dt_estimate: estimate,
        source,
    })
}

/// The particles of the data file or the generator, checked.
fn read_particles(
    scene: &Scene,
    dir: &Path,
    by_type: &HashMap<u32, usize>,
    type_model: &[(u16, Option<f64>)],
) -> Result<Raw> {
    let ps = &scene.particles;
    let b = &scene.sim_box;
    match (&ps.data, ps.generate) {
        (Some(_), Some(_)) => bail!("[particles]: give either data or generate, not both"),
        (None, None) => {
            bail!("[particles]: give data = \"file.data\" or generate = \"lattice\" / \"random\"")
        }
        (Some(data), None) => {
            if b.lo.is_some() || b.hi.is_some() {
                bail!("[box] lo and hi: with [particles] data the box is the data file's; give only [box] periodic");
            }
            if !ps.types.is_empty() || ps.region.is_some() || ps.spacing.is_some() {
                bail!("[particles] type, region and spacing are for generated particles; with data the file gives the particles");
            }
            let path: PathBuf = dir.join(data);
            let text = std::fs::read_to_string(&path).with_context(|| {
                format!(
                    "[particles] data = {:?}: cannot read {}",
                    data,
                    path.display()
                )
            })?;
            let d = dem_core::lammps::parse(&text)
                .with_context(|| format!("[particles] data = {:?} ({})", data, path.display()))?;
            Ok(Raw {
                id: d.id,
                atom_type: d.atom_type,
                diameter: d.diameter,
                density: d.density,
                position: d.position,
                velocity: d.velocity,
                lo: d.lo,
                hi: d.hi,
            })
        }
        (None, Some(kind)) => {
            let (Some(lo), Some(hi)) = (b.lo, b.hi) else {
                bail!("[box] lo and hi are required with [particles] generate");
            };
            let (lo, hi) = (vec3(lo, "[box] lo")?, vec3(hi, "[box] hi")?);
            if !lo.cmplt(hi).all() {
                bail!(
                    "[box]: lo = {:?} must be below hi = {:?} on every axis",
                    lo.to_array(),
                    hi.to_array()
                );
            }
            let (rlo, rhi) = match ps.region {
                Some(r) => (
                    vec3(r.lo, "[particles] region lo")?,
                    vec3(r.hi, "[particles] region hi")?,
                ),
                None => (lo, hi),
            };
            if !(rlo.cmpge(lo).all() && rhi.cmple(hi).all() && rlo.cmplt(rhi).all()) {
                bail!("[particles] region {:?}..{:?} m must be a non-empty part of the box {:?}..{:?} m",
                    rlo.to_array(), rhi.to_array(), lo.to_array(), hi.to_array());
            }
            if ps.types.is_empty() {
                bail!("[particles] generate: give at least one [[particles.type]] (type, count, diameter)");
            }
            let mut draws = vec![];
            for t in &ps.types {
                let key = format!("[[particles.type]] type = {}", t.atom_type);
                let Some(&m) = by_type.get(&t.atom_type) else {
                    bail!("{key}: no [[material]] has type = {}", t.atom_type);
                };
                let ok = match t.diameter {
                    super::format::Diameter::Fixed(d) => d.is_finite() && d > 0.0,
                    super::format::Diameter::Uniform { min, max } => {
                        min.is_finite() && max.is_finite() && min > 0.0 && min <= max
                    }
                };
                if !ok {
                    bail!(
                        "{key}: diameter {:?} m must be positive (and min ≤ max)",
                        t.diameter
                    );
                }
                let density = t.density.or(type_model[m].1).with_context(|| {
                    format!(
                        "{key}: no density given, and material {:?} has none",
                        scene.materials[m].name
                    )
                })?;
                if !(density.is_finite() && density > 0.0) {
                    bail!("{key}: density {density} kg/m³ must be positive");
                }
                draws.push(TypeDraw {
                    atom_type: t.atom_type,
                    count: t.count,
                    diameter: t.diameter,
                    density,
                });
            }
            let spacing = ps.spacing.unwrap_or(1.05);
            if !(spacing.is_finite() && spacing >= 1.0) {
                bail!("[particles] spacing = {spacing} must be at least 1 (times the largest diameter)");
            }
            let g = generate::generate(kind, &draws, rlo, rhi, spacing, ps.seed)?;
            let n = g.position.len();
            let velocity = vec![DVec3::ZERO; n];
            Ok(Raw {
                id: (1..=n as u64).collect(),
                atom_type: g.atom_type,
                diameter: g.diameter,
                density: g.density,
                position: g.position,
                velocity,
                lo,
                hi,
            })
        }
    }
}

/// Adds `[particles] velocity` and the uniform random components of `velocity_jitter` to every
/// particle's velocity (the data file's, or zero), drawn in increasing atom id from `seed`.
fn add_velocities(ps: &super::format::ParticlesSpec, raw: &mut Raw) -> Result<()> {
    let v0 = vec3(ps.velocity, "[particles] velocity")?;
    let jitter = ps.velocity_jitter;
    if !(jitter.is_finite() && jitter >= 0.0) {
        bail!("[particles] velocity_jitter = {jitter} m/s must be finite and non-negative");
    }
    if v0 == DVec3::ZERO && jitter == 0.0 {
        return Ok(());
    }
    let mut by_id: Vec<usize> = (0..raw.id.len()).collect();
    by_id.sort_by_key(|&k| raw.id[k]);
    let mut rng = generate::rng(ps.seed.wrapping_add(0x5eed));
    for k in by_id {
        let r = DVec3::new(rng.symmetric(), rng.symmetric(), rng.symmetric());
        raw.velocity[k] += v0 + jitter * r;
    }
    Ok(())
}

/// Each particle's orientation (in the input's order), from its type's `orientations`:
/// `"random"` draws in increasing atom id within the type, so the draws do not depend on the
/// file's line order or on the spatial sort.
fn orientations(scene: &Scene, dir: &Path, raw: &Raw) -> Result<Vec<DQuat>> {
    let n = raw.id.len();
    let mut q = vec![DQuat::IDENTITY; n];
    let mut by_id: Vec<usize> = (0..n).collect();
    by_id.sort_by_key(|&k| raw.id[k]);
    for m in &scene.materials {
        let key = format!("[[material]] type = {}: orientations", m.atom_type);
        let mine = by_id
            .iter()
            .copied()
            .filter(|&k| raw.atom_type[k] == m.atom_type);
        match &m.orientations {
            Orientations::Quaternion(v) => {
                let v = unit_quat(*v, &key)?;
                mine.for_each(|k| q[k] = v);
            }
            Orientations::Word(w) if w == "identity" => {}
            Orientations::Word(w) if w == "random" => {
                let mut rng = generate::rng(m.seed);
                mine.for_each(|k| q[k] = rng.uniform_quaternion());
            }
            Orientations::Word(file) => {
                let path = dir.join(file);
                let text = std::fs::read_to_string(&path).with_context(|| {
                    format!(
                        "{key} = {file:?}: not \"random\", \"identity\" or [w, x, y, z], and no \
                         orientation file {} can be read",
                        path.display()
                    )
                })?;
                let table = read_orientations(&text)
                    .with_context(|| format!("{key} = {file:?} ({})", path.display()))?;
                for k in mine {
                    let v = table.get(&raw.id[k]).with_context(|| {
                        format!("{key} = {file:?}: no line for atom id {}", raw.id[k])
                    })?;
                    q[k] = *v;
                }
            }
        }
    }
    Ok(q)
}

/// An orientation file: `id w x y z` per line (`#` starts a comment), each quaternion finite and
/// non-zero (normalised when the particle is made).
pub fn read_orientations(text: &str) -> Result<HashMap<u64, DQuat>> {
    let mut out = HashMap::new();
    for (k, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let at = || format!("line {}", k + 1);
        let t: Vec<&str> = line.split_whitespace().collect();
        if t.len() != 5 {
            bail!("{}: expected `id w x y z`, got {line:?}", at());
        }
        let id: u64 = t[0]
            .parse()
            .with_context(|| format!("{}: atom id {:?}", at(), t[0]))?;
        let mut v = [0.0; 4];
        for c in 0..4 {
            v[c] = t[c + 1]
                .parse()
                .with_context(|| format!("{}: component {:?}", at(), t[c + 1]))?;
        }
        let q = unit_quat(v, &at())?;
        if out.insert(id, q).is_some() {
            bail!("{}: a second line for atom id {id}", at());
        }
    }
    Ok(out)
}
