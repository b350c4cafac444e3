use vrsph::scene::SceneSource;
use vrsph::sim::particles::Kind;
fn main() {
    let kernel = std::env::args().nth(1).unwrap_or("cubic_spline".into());
    let file = std::env::args().nth(2).unwrap_or("cases/poiseuille_refined.toml".into());
    let mut src = SceneSource::load(std::path::Path::new(&file)).unwrap();
    src.apply_sets(&[format!("resolution.kernel={kernel}")]).unwrap();
    src.validate().unwrap();
    let an = src.scene.analytic().unwrap();
    let mut sim = src.scene.build(2);
    while sim.time < 0.225 {
        sim.step().unwrap();
    }
    let p = &sim.parts;
    let mut rows: std::collections::BTreeMap<i64, (f64, f64, f64, usize, f64)> = Default::default();
    for i in 0..p.len() {
        if p.kind[i] != Kind::Fluid {
            continue;
        }
        let ve = an.velocity(p.x[i], sim.time).unwrap();
        let key = (p.x[i].y * 1e6 / 6.25).floor() as i64;
        let e = rows.entry(key).or_default();
        e.0 += p.v[i].x;
        e.1 += ve.x;
        e.2 += p.v[i].y.abs();
        e.3 += 1;
        e.4 += p.h[i];
    }
    for (k, (v, ve, vy, n, h)) in rows {
        let n = n as f64;
        println!(
            "y {:6.2} um  n {:3}  v/ve-1 {:+.4}  |vy|/ve {:.1e} h {:.2e}",
            k as f64 * 6.25,
            n,
            v / ve - 1.0,
            vy / ve,
            h / n
        );
    }
}
