use aprr_sim::*;
use aprr_types::*;
fn main() {
    let cfg = SimConfig::default();
    for k in 0..12 {
        let t = std::time::Instant::now();
        let h = generate_home(Split::Val, k, &cfg).unwrap();
        let nvp: usize = h.viewpoints.iter().filter(|v| !v.is_empty()).count();
        println!(
            "home {k}: {:.0} m2 rooms {} rec {} obj {} with vp {} solids {} in {:?}",
            h.area_m2(),
            h.plan.rooms.len(),
            h.receptacles.len(),
            h.objects.len(),
            nvp,
            h.scene.solids.len(),
            t.elapsed()
        );
    }
}
