//! Crystal classes: which Voigt constants are independent and how the others follow (the
//! stiffness forms of Nye, *Physical Properties of Crystals*, ch. VIII, in the standard settings).
//!
//! - cubic: C11, C12, C44;
//! - hexagonal (transversely isotropic about X3): C11, C33, C44, C12, C13, with C66 = (C11 − C12)/2;
//! - trigonal, classes 32, 3m, 3̄m: the hexagonal set plus C14, with C24 = −C14, C56 = C14;
//! - tetragonal, classes 4mm, 422, 4̄2m, 4/mmm: C11, C33, C44, C66, C12, C13;
//! - orthorhombic: C11, C22, C33, C44, C55, C66, C12, C13, C23;
//! - monoclinic, unique axis X2: the orthorhombic set plus C15, C25, C35, C46;
//! - triclinic: all 21 (absent ones are zero).

use crate::{error::ElasticError, stiffness::Stiffness};

/// Crystal symmetry of a material, as named in material files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Symmetry {
    Isotropic,
    Cubic,
    Hexagonal,
    Trigonal,
    Tetragonal,
    Orthorhombic,
    Monoclinic,
    Triclinic,
}

/// How one upper-triangle Voigt entry (1-based a ≤ b) follows from the independent constants.
#[derive(Clone, Copy, Debug)]
enum Rule {
    Free,
    Zero,
    Same(usize, usize),
    Neg(usize, usize),
    /// (C_ab − C_cd)/2.
    HalfDiff((usize, usize), (usize, usize)),
}

/// Relative tolerance with which a given dependent constant must match its class value.
pub const CONTRADICTION_TOLERANCE: f64 = 1e-9;

impl Symmetry {
    /// The lowercase name used in material files.
    pub fn name(self) -> &'static str {
        match self {
            Symmetry::Isotropic => "isotropic",
            Symmetry::Cubic => "cubic",
            Symmetry::Hexagonal => "hexagonal",
            Symmetry::Trigonal => "trigonal",
            Symmetry::Tetragonal => "tetragonal",
            Symmetry::Orthorhombic => "orthorhombic",
            Symmetry::Monoclinic => "monoclinic",
            Symmetry::Triclinic => "triclinic",
        }
    }

    /// Parses a class name (case-insensitive; "transversely_isotropic" is an alias of hexagonal).
    pub fn parse(s: &str) -> Result<Self, ElasticError> {
        Ok(
            match s.to_ascii_lowercase().replace([' ', '-'], "_").as_str() {
                "isotropic" => Symmetry::Isotropic,
                "cubic" => Symmetry::Cubic,
                "hexagonal" | "transversely_isotropic" => Symmetry::Hexagonal,
                "trigonal" => Symmetry::Trigonal,
                "tetragonal" => Symmetry::Tetragonal,
                "orthorhombic" => Symmetry::Orthorhombic,
                "monoclinic" => Symmetry::Monoclinic,
                "triclinic" => Symmetry::Triclinic,
                _ => return Err(ElasticError::UnknownSymmetry(s.to_string())),
            },
        )
    }

    /// The independent constants of the class, as (a, b) 1-based Voigt pairs with a ≤ b.
    /// Isotropic materials are given by E and ν instead and return an empty list.
    pub fn independent(self) -> Vec<(usize, usize)> {
        upper_pairs()
            .filter(|&(a, b)| matches!(self.rule(a, b), Rule::Free))
            .collect()
    }

    fn rule(self, a: usize, b: usize) -> Rule {
        use Rule::*;
        match self {
            Symmetry::Isotropic => Zero,
            Symmetry::Triclinic => Free,
            Symmetry::Cubic => match (a, b) {
                (1, 1) | (1, 2) | (4, 4) => Free,
                (2, 2) | (3, 3) => Same(1, 1),
                (1, 3) | (2, 3) => Same(1, 2),
                (5, 5) | (6, 6) => Same(4, 4),
                _ => Zero,
            },
            Symmetry::Hexagonal | Symmetry::Trigonal => match (a, b) {
                (1, 1) | (3, 3) | (4, 4) | (1, 2) | (1, 3) => Free,
                (2, 2) => Same(1, 1),
                (2, 3) => Same(1, 3),
                (5, 5) => Same(4, 4),
                (6, 6) => HalfDiff((1, 1), (1, 2)),
                (1, 4) if self == Symmetry::Trigonal => Free,
                (2, 4) if self == Symmetry::Trigonal => Neg(1, 4),
                (5, 6) if self == Symmetry::Trigonal => Same(1, 4),
                _ => Zero,
            },
            Symmetry::Tetragonal => match (a, b) {
                (1, 1) | (3, 3) | (4, 4) | (6, 6) | (1, 2) | (1, 3) => Free,
                (2, 2) => Same(1, 1),
                (2, 3) => Same(1, 3),
                (5, 5) => Same(4, 4),
                _ => Zero,
            },
            Symmetry::Orthorhombic | Symmetry::Monoclinic => match (a, b) {
                (1, 1) | (2, 2) | (3, 3) | (4, 4) | (5, 5) | (6, 6) | (1, 2) | (1, 3) | (2, 3) => {
                    Free
                }
                (1, 5) | (2, 5) | (3, 5) | (4, 6) if self == Symmetry::Monoclinic => Free,
                _ => Zero,
            },
        }
    }

    /// Builds the stiffness of this class from the given constants `(a, b, value)` with 1-based
    /// Voigt indices (either order) and values in `unit_pa` pascals per unit (1e9 for GPa).
    ///
    /// Every independent constant must be given (triclinic: absent ones are zero); a dependent
    /// constant may be given only if it equals the value the class implies (to
    /// [`CONTRADICTION_TOLERANCE`] relative to the largest constant).
    pub fn build(
        self,
        given: &[(usize, usize, f64)],
        unit_pa: f64,
    ) -> Result<Stiffness, ElasticError> {
        if self == Symmetry::Isotropic {
            return Err(ElasticError::Material {
                source_name: "isotropic".into(),
                message: "isotropic materials take E and nu (use Stiffness::isotropic)".into(),
            });
        }
        let mut value = [[None::<f64>; 7]; 7];
        for &(a, b, v) in given {
            let (a, b) = (a.min(b), a.max(b));
            if !(1..=6).contains(&a) || !(1..=6).contains(&b) {
                return Err(ElasticError::UnknownConstant(format!("C{a}{b}")));
            }
            if !v.is_finite() {
                return Err(ElasticError::NonFinite {
                    entry: format!("C{a}{b}"),
                    value: v,
                });
            }
            if value[a][b].is_some() {
                return Err(ElasticError::Material {
                    source_name: self.name().into(),
                    message: format!("constant C{a}{b} is given twice"),
                });
            }
            value[a][b] = Some(v);
        }
        let scale = given.iter().fold(0.0_f64, |m, g| m.max(g.2.abs()));
        let free = |a: usize, b: usize| -> Result<f64, ElasticError> {
            match value[a][b] {
                Some(v) => Ok(v),
                None if self == Symmetry::Triclinic => Ok(0.0),
                None => Err(ElasticError::MissingConstant {
                    symmetry: self.name(),
                    name: format!("C{a}{b}"),
                }),
            }
        };
        let mut c = [[0.0; 6]; 6];
        for (a, b) in upper_pairs() {
            let implied = match self.rule(a, b) {
                Rule::Free => None,
                Rule::Zero => Some(0.0),
                Rule::Same(p, q) => Some(free(p, q)?),
                Rule::Neg(p, q) => Some(-free(p, q)?),
                Rule::HalfDiff((p, q), (r, s)) => Some(0.5 * (free(p, q)? - free(r, s)?)),
            };
            let v = match implied {
                None => free(a, b)?,
                Some(exp) => {
                    if let Some(g) = value[a][b] {
                        if (g - exp).abs() > CONTRADICTION_TOLERANCE * scale {
                            return Err(ElasticError::Contradiction {
                                symmetry: self.name(),
                                name: format!("C{a}{b}"),
                                given: g,
                                expected: exp,
                            });
                        }
                    }
                    exp
                }
            };
            c[a - 1][b - 1] = v * unit_pa;
            c[b - 1][a - 1] = v * unit_pa;
        }
        Stiffness::from_voigt(c)
    }
}

fn upper_pairs() -> impl Iterator<Item = (usize, usize)> {
    (1..=6).flat_map(|a| (a..=6).map(move |b| (a, b)))
}

/// Typed constructors, all in pascals.
impl Stiffness {
    /// Cubic crystal (Pa).
    pub fn cubic(c11: f64, c12: f64, c44: f64) -> Result<Self, ElasticError> {
        Symmetry::Cubic.build(&[(1, 1, c11), (1, 2, c12), (4, 4, c44)], 1.0)
    }

    /// Hexagonal / transversely isotropic about X3 (Pa); C66 = (C11 − C12)/2.
    pub fn hexagonal(
        c11: f64,
        c33: f64,
        c44: f64,
        c12: f64,
        c13: f64,
    ) -> Result<Self, ElasticError> {
        Symmetry::Hexagonal.build(
            &[
                (1, 1, c11),
                (3, 3, c33),
                (4, 4, c44),
                (1, 2, c12),
                (1, 3, c13),
            ],
            1.0,
        )
    }

    /// Trigonal class 32 (Pa): hexagonal plus C14, with C24 = −C14 and C56 = C14.
    pub fn trigonal(
        c11: f64,
        c33: f64,
        c44: f64,
        c12: f64,
        c13: f64,
        c14: f64,
    ) -> Result<Self, ElasticError> {
        Symmetry::Trigonal.build(
            &[
                (1, 1, c11),
                (3, 3, c33),
                (4, 4, c44),
                (1, 2, c12),
                (1, 3, c13),
                (1, 4, c14),
            ],
            1.0,
        )
    }

    /// Tetragonal (Pa).
    pub fn tetragonal(
        c11: f64,
        c33: f64,
        c44: f64,
        c66: f64,
        c12: f64,
        c13: f64,
    ) -> Result<Self, ElasticError> {
        Symmetry::Tetragonal.build(
            &[
                (1, 1, c11),
                (3, 3, c33),
                (4, 4, c44),
                (6, 6, c66),
                (1, 2, c12),
                (1, 3, c13),
            ],
            1.0,
        )
    }

    /// Orthorhombic (Pa): `[C11, C22, C33, C44, C55, C66, C12, C13, C23]`.
    pub fn orthorhombic(c: [f64; 9]) -> Result<Self, ElasticError> {
        let idx = [
            (1, 1),
            (2, 2),
            (3, 3),
            (4, 4),
            (5, 5),
            (6, 6),
            (1, 2),
            (1, 3),
            (2, 3),
        ];
        let given: Vec<_> = idx.iter().zip(c).map(|(&(a, b), v)| (a, b, v)).collect();
        Symmetry::Orthorhombic.build(&given, 1.0)
    }

    /// Monoclinic with unique axis X2 (Pa): the orthorhombic nine followed by
    /// `[C15, C25, C35, C46]`.
    pub fn monoclinic(ortho: [f64; 9], c15_c25_c35_c46: [f64; 4]) -> Result<Self, ElasticError> {
        let idx = [
            (1, 1),
            (2, 2),
            (3, 3),
            (4, 4),
            (5, 5),
            (6, 6),
            (1, 2),
            (1, 3),
            (2, 3),
        ];
        let mut given: Vec<_> = idx
            .iter()
            .zip(ortho)
            .map(|(&(a, b), v)| (a, b, v))
            .collect();
        for (&(a, b), v) in [(1, 5), (2, 5), (3, 5), (4, 6)].iter().zip(c15_c25_c35_c46) {
            given.push((a, b, v));
        }
        Symmetry::Monoclinic.build(&given, 1.0)
    }

    /// Triclinic from the full symmetric Voigt matrix (Pa).
    pub fn triclinic(c: [[f64; 6]; 6]) -> Result<Self, ElasticError> {
        Stiffness::from_voigt(c)
    }
}
