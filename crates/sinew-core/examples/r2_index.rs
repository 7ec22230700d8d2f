//! Distributes a few torques on the Robonaut-2 index finger (eq. 12) with both methods.
//!
//! `cargo run --release -p sinew-core --example r2_index`

use sinew_core::fixtures::r2_index;
use sinew_core::units::{inch_lbf_to_newton_metres, lbf_to_newtons, newtons_to_lbf};
use sinew_core::{Method, TensionBounds, TensionDistributor};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let map = r2_index();
    let report = map.report();
    println!(
        "Robonaut-2 index finger: n = {}, {} tendons",
        map.joints(),
        map.tendons()
    );
    println!(
        "  balanced (eq. 11): {}  (max a / min a = {:.4})",
        report.balanced, report.imbalance
    );
    println!("  condition number of R: {:.3}", report.condition_number);
    println!(
        "  eq. 9: f_min = 2 lb needs f_max >= {:.4} lb",
        newtons_to_lbf(map.required_f_max(lbf_to_newtons(2.0)))
    );
    let bounds = TensionBounds::new(lbf_to_newtons(2.0), lbf_to_newtons(40.0))?;
    for method in [Method::Exact, Method::PAPER] {
        let dist = TensionDistributor::new(&map, bounds, method)?;
        println!("method {}:", method.name());
        for tau_inlb in [[0.0, 2.0, 1.0], [-10.0, 20.0, 5.0], [-50.0, 100.0, 100.0]] {
            let tau = tau_inlb.map(inch_lbf_to_newton_metres);
            let out = dist.distribute(&tau)?;
            let f_lb: Vec<String> = out
                .tensions()
                .iter()
                .map(|f| format!("{:6.2}", newtons_to_lbf(*f)))
                .collect();
            println!(
                "  tau = {tau_inlb:?} in·lb -> f = [{}] lb, alpha = {:.4}, scaled solutions = {}",
                f_lb.join(", "),
                out.alpha,
                out.scaled_solutions
            );
        }
    }
    Ok(())
}
