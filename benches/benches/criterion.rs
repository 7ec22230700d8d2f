//! Criterion benchmarks of the real-time paths (`cargo bench -p sinew-benches`).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use sinew_benches::{MatVec, paper_grid_sample, r2_distributor};
use sinew_core::fixtures::r2_index;
use sinew_core::{Distribution, MAX_TENDONS, Method};

fn distribution(c: &mut Criterion) {
    let grid = paper_grid_sample(4096);
    let mut group = c.benchmark_group("r2_index_grid_4096");
    let matvec = MatVec::new(&r2_index());
    group.bench_function("matvec_baseline", |b| {
        let mut out = [0.0; MAX_TENDONS];
        b.iter(|| {
            for tau in &grid {
                matvec.apply(black_box(tau), &mut out);
                black_box(&out);
            }
        })
    });
    group.bench_function("matvec_sized", |b| {
        let mut out = [0.0; MAX_TENDONS];
        b.iter(|| {
            for tau in &grid {
                matvec.apply_sized(black_box(tau), &mut out);
                black_box(&out);
            }
        })
    });
    // The same loop body as the products': into a buffer, then the buffer black-boxed.
    for (name, method) in [
        ("distribute_exact", Method::Exact),
        ("distribute_paper", Method::PAPER),
    ] {
        let d = r2_distributor(method);
        group.bench_function(name, |b| {
            let mut out = Distribution::zeroed(4);
            b.iter(|| {
                for tau in &grid {
                    let _ = d.distribute_into(black_box(tau), &mut out);
                    black_box(&out);
                }
            })
        });
    }
    group.finish();
}

/// Loading the planar example with 20 000 links that no joint connects, once one per line and
/// once all on one line (issue 25: columns were counted from the start of the line, so the
/// one-line file took quadratic time).
fn load_unconnected_links(c: &mut Criterion) {
    const HAND: &str = include_str!("../../hands/examples/planar_2dof.urdf");
    let mut group = c.benchmark_group("load_hand");
    group.sample_size(10);
    for (name, sep) in [
        ("unconnected_links_20k_lines", "\n"),
        ("unconnected_links_20k_one_line", ""),
    ] {
        let extra: String = (0..20_000)
            .map(|i| format!("<link name=\"u{i}\"/>{sep}"))
            .collect();
        let text = HAND.replacen("</robot>", &format!("{extra}</robot>"), 1);
        group.bench_function(name, |b| {
            b.iter(|| black_box(sinew_urdf::Hand::from_str(black_box(&text), "u.urdf").is_ok()))
        });
    }
    group.finish();
}

criterion_group!(benches, distribution, load_unconnected_links);
criterion_main!(benches);
