use scenarios::compression::*;
fn main() {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    pool.install(|| {
        let m = aniso_elastic::Material::builtin("quartz").unwrap();
        let t = std::time::Instant::now();
        let laws = Laws::new(&m).unwrap();
        eprintln!("laws {:.1}s vrh G {:e} nu {} e* {:e}", t.elapsed().as_secs_f64(), laws.vrh_shear, laws.vrh_poisson, laws.vrh_e_star);
        let n: usize = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(2000);
        let model = if std::env::args().nth(2).as_deref() == Some("vrh") { Model::Vrh } else { Model::Anisotropic };
        let cfg = CompressionConfig { particles: n, ..Default::default() };
        let t = std::time::Instant::now();
        let last = std::cell::Cell::new(std::time::Instant::now());
        let out = run(&cfg, &laws, model, &|s, k| {
            if last.get().elapsed().as_secs_f64() > 5.0 {
                last.set(std::time::Instant::now());
                eprintln!("{:?} step {k} {:.1}s", s, t.elapsed().as_secs_f64());
            }
        }).unwrap();
        eprintln!("done {:.1}s steps {} dt {:e} href {} phi {} curve {}", t.elapsed().as_secs_f64(), out.steps, out.dt_s, out.reference_height_m, out.reference_packing_fraction, out.curve.len());
        for l in &out.levels {
            eprintln!("{:e}: top {:e} bot {:e} lw {:?} lwn {:e} eps {:.4} phi {:.4} Z {:.3} rat {:.3} cv {:.3} strong {:.3} sl {:.3} ke {:e} I {:e}", l.level_pa, l.stress_top_pa, l.stress_bottom_pa, l.love_weber_pa, l.love_weber_normal_zz_pa, l.strain, l.packing_fraction, l.coordination, l.rattler_fraction, l.force_cv, l.strong_fraction, l.sliding_fraction, l.kinetic_over_elastic, l.inertial_number);
        }
    });
}
