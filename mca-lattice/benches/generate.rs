//! Benchmark: generate about 1,000,000 FCC automata with their nearest-neighbour pairs.

use criterion::{criterion_group, criterion_main, Criterion};
use mca_core::math::D3;
use mca_core::packing::{Packing, PairGeometry};
use mca_lattice::{Fcc, Shape, SpecimenBuilder};
use nalgebra::Vector3;
use std::hint::black_box;
use std::time::Duration;

/// Cube of 63 conventional FCC cells per edge (4 * 63^3 = 1,000,188 sites).
fn specimen() -> (Fcc, Shape<D3>) {
    let d = 1e-4;
    let fcc = Fcc::new(d).unwrap();
    let l = 63.0 * fcc.lattice_constant();
    (fcc, Shape::cuboid(Vector3::zeros(), Vector3::new(l, l, l)))
}

/// Heap bytes of positions, volumes, materials and pairs.
fn packing_bytes(p: &Packing<D3>) -> usize {
    p.positions.len() * size_of::<Vector3<f64>>()
        + p.volumes.len() * size_of::<f64>()
        + p.materials.len() * size_of::<u16>()
        + p.pairs.len() * size_of::<PairGeometry>()
}

fn bench_generate(c: &mut Criterion) {
    let (fcc, shape) = specimen();
    let p = SpecimenBuilder::new(&fcc, shape.clone()).build().unwrap();
    eprintln!(
        "fcc specimen: {} automata, {} pairs, {:.1} bytes/automaton ({:.1} MB)",
        p.len(),
        p.pairs.len(),
        packing_bytes(&p) as f64 / p.len() as f64,
        packing_bytes(&p) as f64 / 1e6
    );
    drop(p);
    c.bench_function("fcc_1e6_with_pairs", |b| {
        b.iter(|| {
            let p = SpecimenBuilder::new(&fcc, black_box(shape.clone()))
                .build()
                .unwrap();
            black_box(p.pairs.len())
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(8));
    targets = bench_generate
}
criterion_main!(benches);
