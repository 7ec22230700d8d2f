//! Criterion benchmarks of the real-time paths (`cargo bench -p sinew-benches`).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use sinew_benches::{MatVec, paper_grid_sample, r2_distributor};
use sinew_core::fixtures::r2_index;
use sinew_core::{MAX_TENDONS, Method};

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
    for (name, method) in [
        ("distribute_exact", Method::Exact),
        ("distribute_paper", Method::PAPER),
    ] {
        let d = r2_distributor(method);
        group.bench_function(name, |b| {
            b.iter(|| {
                for tau in &grid {
                    let _ = black_box(d.distribute(black_box(tau)));
                }
            })
        });
    }
    group.finish();
}

criterion_group!(benches, distribution);
criterion_main!(benches);
