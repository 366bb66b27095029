//! Materials: a named stiffness tensor with an optional density, read from the TOML material
//! format shared by the calculator, the tables and the tests, plus the built-in crystals of §5
//! (iron, quartz, zirconia) and a few well-known others.
//!
//! ```toml
//! name = "quartz"
//! symmetry = "trigonal"      # isotropic | cubic | hexagonal | trigonal | tetragonal | orthorhombic | monoclinic | triclinic
//! density_kg_m3 = 2650       # optional
//! [constants_gpa]            # Cij with i <= j, Voigt indices; for isotropic: E_gpa and nu instead
//! C11 = 87.2
//! C33 = 106.0
//! C44 = 57.2
//! C12 = 6.57
//! C13 = 12.0
//! C14 = -17.2
//! ```

use std::collections::BTreeMap;
use std::path::Path;

use crate::{error::ElasticError, stiffness::Stiffness, symmetry::Symmetry};

/// A named material.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    pub symmetry: Symmetry,
    /// Mass density (kg/m³), if the file gives one.
    pub density_kg_m3: Option<f64>,
    pub stiffness: Stiffness,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialFile {
    name: String,
    symmetry: String,
    density_kg_m3: Option<f64>,
    constants_gpa: BTreeMap<String, f64>,
}

/// The built-in materials, as (name, TOML text). Their files live in `crates/aniso-elastic/materials/`
/// and carry the source of each set of constants.
pub const BUILTIN: &[(&str, &str)] = &[
    ("iron", include_str!("../materials/iron.toml")),
    ("quartz", include_str!("../materials/quartz.toml")),
    ("zirconia", include_str!("../materials/zirconia.toml")),
    ("copper", include_str!("../materials/copper.toml")),
    ("aluminium", include_str!("../materials/aluminium.toml")),
    ("tungsten", include_str!("../materials/tungsten.toml")),
    ("sapphire", include_str!("../materials/sapphire.toml")),
    ("magnesium", include_str!("../materials/magnesium.toml")),
    ("steel", include_str!("../materials/steel.toml")),
];

impl Material {
    /// Parses a material from TOML text; `source_name` (a path or a name) appears in errors.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Self, ElasticError> {
        let err = |message: String| ElasticError::Material {
            source_name: source_name.to_string(),
            message,
        };
        let file: MaterialFile = toml::from_str(text).map_err(|e| err(e.to_string()))?;
        let symmetry = Symmetry::parse(&file.symmetry).map_err(|e| err(e.to_string()))?;
        if let Some(rho) = file.density_kg_m3 {
            if !(rho.is_finite() && rho > 0.0) {
                return Err(err(format!("density_kg_m3 must be positive, got {rho}")));
            }
        }
        let stiffness = if symmetry == Symmetry::Isotropic {
            let mut e = None;
            let mut nu = None;
            for (k, &v) in &file.constants_gpa {
                match k.as_str() {
                    "E_gpa" | "E" => e = Some(v),
                    "nu" => nu = Some(v),
                    _ => {
                        return Err(err(format!(
                            "isotropic materials take E_gpa and nu in [constants_gpa], not {k:?}"
                        )))
                    }
                }
            }
            let (e, nu) = match (e, nu) {
                (Some(e), Some(nu)) => (e, nu),
                _ => return Err(err("isotropic materials need both E_gpa and nu".into())),
            };
            Stiffness::isotropic(e * 1e9, nu).map_err(|e| err(e.to_string()))?
        } else {
            let mut given = Vec::with_capacity(file.constants_gpa.len());
            for (k, &v) in &file.constants_gpa {
                let (a, b) = parse_constant_name(k).map_err(|e| err(e.to_string()))?;
                given.push((a, b, v));
            }
            symmetry
                .build(&given, 1e9)
                .map_err(|e| err(e.to_string()))?
        };
        Ok(Material {
            name: file.name,
            symmetry,
            density_kg_m3: file.density_kg_m3,
            stiffness,
        })
    }

    /// Reads a material TOML file.
    pub fn from_file(path: &Path) -> Result<Self, ElasticError> {
        let text = std::fs::read_to_string(path).map_err(|e| ElasticError::Material {
            source_name: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// A built-in material by name (case-insensitive).
    pub fn builtin(name: &str) -> Option<Self> {
        let lower = name.to_ascii_lowercase();
        BUILTIN.iter().find(|(n, _)| *n == lower).map(|(n, text)| {
            Self::from_toml_str(text, n).expect("built-in material files are valid")
        })
    }

    /// Names of the built-in materials.
    pub fn builtin_names() -> Vec<&'static str> {
        BUILTIN.iter().map(|(n, _)| *n).collect()
    }

    /// A built-in name, or else a path to a material TOML file.
    pub fn resolve(name_or_path: &str) -> Result<Self, ElasticError> {
        if let Some(m) = Self::builtin(name_or_path) {
            return Ok(m);
        }
        let path = Path::new(name_or_path);
        match std::fs::read_to_string(path) {
            Ok(text) => Self::from_toml_str(&text, name_or_path),
            Err(io) => Err(ElasticError::UnknownMaterial {
                name: name_or_path.to_string(),
                builtins: Self::builtin_names().join(", "),
                io: io.to_string(),
            }),
        }
    }
}

/// "C14" → (1, 4). Requires i ≤ j, both in 1..=6.
fn parse_constant_name(k: &str) -> Result<(usize, usize), ElasticError> {
    let b = k.as_bytes();
    let digit = |c: u8| (c as char).to_digit(10).map(|d| d as usize);
    if b.len() == 3 && (b[0] == b'C' || b[0] == b'c') {
        if let (Some(i), Some(j)) = (digit(b[1]), digit(b[2])) {
            if (1..=6).contains(&i) && (1..=6).contains(&j) && i <= j {
                return Ok((i, j));
            }
        }
    }
    Err(ElasticError::UnknownConstant(k.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_builtins_parse() {
        for name in Material::builtin_names() {
            let m = Material::builtin(name).unwrap();
            assert_eq!(m.name, name);
            assert!(m.density_kg_m3.unwrap() > 0.0);
        }
    }

    #[test]
    fn trigonal_dependent_constants_follow_the_class() {
        let q = Material::builtin("quartz").unwrap().stiffness;
        assert_eq!(q.c(2, 4), 17.18e9);
        assert_eq!(q.c(5, 6), -17.18e9);
        assert!((q.c(6, 6) - 0.5 * (87.26e9 - 6.57e9)).abs() < 1.0);
    }

    #[test]
    fn contradiction_and_missing_constants_are_errors() {
        let bad =
            "name='x'\nsymmetry='cubic'\n[constants_gpa]\nC11=200\nC12=100\nC44=80\nC22=210\n";
        let e = Material::from_toml_str(bad, "t").unwrap_err().to_string();
        assert!(e.contains("C22") && e.contains("contradicts"), "{e}");
        let ok = "name='x'\nsymmetry='cubic'\n[constants_gpa]\nC11=200\nC12=100\nC44=80\nC22=200\n";
        assert!(Material::from_toml_str(ok, "t").is_ok());
        let missing = "name='x'\nsymmetry='hexagonal'\n[constants_gpa]\nC11=200\nC12=100\nC44=80\n";
        let e = Material::from_toml_str(missing, "t")
            .unwrap_err()
            .to_string();
        assert!(e.contains("C13") && e.contains("missing"), "{e}");
        let lower = "name='x'\nsymmetry='cubic'\n[constants_gpa]\nC11=200\nC21=100\nC44=80\n";
        let e = Material::from_toml_str(lower, "t").unwrap_err().to_string();
        assert!(e.contains("C21"), "{e}");
        let unknown = "name='x'\nsymmetry='cubic'\ncolour='red'\n[constants_gpa]\nC11=2\n";
        assert!(Material::from_toml_str(unknown, "t").is_err());
        let nan = "name='x'\nsymmetry='cubic'\n[constants_gpa]\nC11=nan\nC12=100\nC44=80\n";
        let e = Material::from_toml_str(nan, "t").unwrap_err().to_string();
        assert!(e.contains("not finite"), "{e}");
    }

    #[test]
    fn triclinic_uses_listed_constants_and_zero_elsewhere() {
        let t = "name='t'\nsymmetry='triclinic'\n[constants_gpa]\nC11=200\nC22=200\nC33=200\nC44=50\nC55=50\nC66=50\nC12=80\nC13=80\nC23=80\nC16=3\n";
        let m = Material::from_toml_str(t, "t").unwrap();
        assert_eq!(m.stiffness.c(1, 6), 3e9);
        assert_eq!(m.stiffness.c(6, 1), 3e9);
        assert_eq!(m.stiffness.c(1, 5), 0.0);
    }

    #[test]
    fn unknown_material_lists_builtins() {
        let e = Material::resolve("unobtainium").unwrap_err().to_string();
        assert!(e.contains("zirconia") && e.contains("unobtainium"), "{e}");
    }
}
