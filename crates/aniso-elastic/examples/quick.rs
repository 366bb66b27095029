//! Prints Ẽ* of the built-in materials along a few directions, truncated and ad hoc.
use aniso_elastic::{Body, Material, Quadrature};
use glam::DVec3;

fn main() {
    for name in ["steel", "iron", "quartz", "zirconia"] {
        let m = Material::builtin(name).unwrap();
        let b = Body::new(&m.stiffness);
        for n in [DVec3::X, DVec3::Z, DVec3::new(1.0, 1.0, 1.0)] {
            let t = b.truncated_modulus(n, Quadrature::DEFAULT).unwrap();
            let a = b.adhoc(n).unwrap();
            println!(
                "{name:9} n = {n:?}: truncated {:.4} GPa, ad hoc {:.4} GPa",
                t / 1e9,
                a.e_star / 1e9
            );
        }
    }
}
