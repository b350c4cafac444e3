use vrsph::sim::kernel::{Kernel, KernelKind};
use vrsph::sim::refinement::split::{Pattern, SplitH, SplitRule};
fn main() {
    for p in [Pattern::HexCentre, Pattern::SquareCentre, Pattern::Square] {
        for eps in [0.3, 0.4, 0.5] {
            let t = std::time::Instant::now();
            let r = SplitRule::solve_for(&Kernel::new(KernelKind::WendlandC2), p, eps, 0.9, SplitH::Spacing);
            println!(
                "{p:?} eps {eps}: lambda {:?} E {:.3e} ({:.2} s)",
                r.lambda.iter().map(|l| format!("{l:.4}")).collect::<Vec<_>>(),
                r.error_rel,
                t.elapsed().as_secs_f64()
            );
        }
    }
}
