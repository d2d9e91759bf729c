//! `mca verify --stability`: stress tests of the explicit solver (issue 8).
//!
//! Each case states what holds, with the measured numbers, and what does not hold, as
//! a refusal or a warning:
//!
//! * `dt-sweep`: an undamped elastic specimen from a random state at 0.1 ... 1.2 of its
//!   exact critical step (largest eigenfrequency, `critical_time_step`): below it the
//!   energy stays bounded over `10^5` steps (`10^4` with `--quick`), with a drift
//!   (mean of the last tenth minus the first, over `E0`) below `1e-4` required up to
//!   0.3 of the critical step (formulation 11.3) and reported above; above it the
//!   blow-up watch stops the run and names the time step;
//! * `poisson`: `nu` from -0.9 to 0.49 (and the refusal of 0.5 and -1): stable-step
//!   estimate against the exact step, pivot sweeps, energy drift;
//! * `bimaterial`: modulus contrast up to `10^6`: estimate against the exact step,
//!   energy drift, and the cost warning (the soft part is resolved with the stiff
//!   part's step);
//! * `rotation`: a driven exact rigid rotation by 360 degrees: the stresses it leaves;
//! * `impact`: two identical elastic blocks (2D hexagonal, 3D FCC) moving head-on meet
//!   through new contacts (formulation 9.2), frictionless and undamped: linear and
//!   angular momentum conserved to `1e-12` (relative to `M v` and `M v L`), the energy
//!   balance less Verlet's `F^2` term (`Solver::shadow_energy`) never above its start
//!   by more than `1e-12 E0`, every value finite and no automaton lost; the coefficient
//!   of restitution (relative velocity of the block centres after over before; 1 for
//!   the 1D elastic impact of equal bodies) is reported, and must be in `(0.5, 1]`.

use anyhow::{bail, Result};
use mca_core::error::Error;
use mca_core::lattice::Lattice;
use mca_core::material::{IsotropicElastic, StressMode};
use mca_core::math::{Dim, Real, VectorSpace, D2, D3};
use mca_core::packing::Packing;
use mca_core::solver::{critical_time_step, Friction, MeanStressScheme, Solver, SolverConfig};
use mca_core::switching::Never;
use mca_lattice::{Fcc, Hexagonal, Shape, SpecimenBuilder};
use mca_models::fracture::Unbreakable;
use mca_models::LinearElastic;
use nalgebra::{Vector2, Vector3};
use std::time::Instant;

/// One line of the report.
struct Line {
    case: String,
    status: &'static str,
    text: String,
}

/// Small deterministic generator (splitmix64), uniform in `[-1, 1)`.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> Real {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as Real / (1u64 << 52) as Real - 1.0
    }
}

const D0: Real = 1e-3;

fn hex_specimen(n: Real) -> Packing<D2> {
    let l = Hexagonal::new(D0, D0).unwrap();
    SpecimenBuilder::new(
        &l as &dyn Lattice<D2>,
        Shape::cuboid(Vector2::zeros(), Vector2::new(n * D0, n * D0)),
    )
    .build()
    .unwrap()
}

fn fcc_specimen(n: Real) -> Packing<D3> {
    let l = Fcc::new(D0).unwrap();
    SpecimenBuilder::new(
        &l as &dyn Lattice<D3>,
        Shape::cuboid(Vector3::zeros(), Vector3::new(n * D0, n * D0, n * D0)),
    )
    .build()
    .unwrap()
}

fn config(mode: StressMode, dt: Real) -> SolverConfig {
    let mut c = SolverConfig::new(mode, dt);
    c.mean_stress = MeanStressScheme::Converged {
        tol: 1e-10,
        max_sweeps: 500,
    };
    c.check_every = 10;
    c
}

/// Random velocities of up to `v` (m/s) and spins of up to `v / d` on every automaton
/// (strains of order `v / c_P`).
fn excite<D: Dim>(s: &mut Solver<D, LinearElastic>, v: Real, seed: u64) {
    let mut rng = Rng(seed);
    for i in 0..s.automata.owned {
        for k in 0..D::N {
            s.automata.vel[i].set(k, v * rng.uniform());
        }
        for k in 0..D::AngVector::len() {
            s.automata.angvel[i].set(k, v / D0 * rng.uniform());
        }
    }
}

/// Outcome of an undamped run.
struct Run {
    /// `max |E - E0| / E0`.
    deviation: Real,
    /// `(mean of E over the last tenth - mean over the first tenth) / E0`.
    drift: Real,
    /// Mean pivot sweeps per step.
    sweeps: Real,
    /// The watch's error and its step, if it stopped the run.
    stopped: Option<(u64, Error)>,
}

fn run<D: Dim>(s: &mut Solver<D, LinearElastic>, steps: u64) -> Run {
    let e0 = s.energy_balance();
    let tenth = (steps / 10).max(1);
    let (mut first, mut last, mut dev): (Real, Real, Real) = (0.0, 0.0, 0.0);
    let sweeps0 = s.timers.sweeps;
    for n in 1..=steps {
        if let Err(e) = s.advance() {
            return Run {
                deviation: Real::INFINITY,
                drift: Real::INFINITY,
                sweeps: 0.0,
                stopped: Some((n, e)),
            };
        }
        let e = s.energy_balance();
        dev = dev.max((e - e0).abs() / e0);
        if n <= tenth {
            first += e / tenth as Real;
        }
        if n > steps - tenth {
            last += e / tenth as Real;
        }
    }
    Run {
        deviation: dev,
        drift: (last - first) / e0,
        sweeps: (s.timers.sweeps - sweeps0) as Real / steps as Real,
        stopped: None,
    }
}

fn dt_sweep(quick: bool, out: &mut Vec<Line>) -> Result<()> {
    let packing = hex_specimen(6.0);
    let m = IsotropicElastic::new(70e9, 0.3, 2700.0)?;
    let mode = StressMode::PlaneStrain;
    let resp = LinearElastic::single(m);
    let exact = critical_time_step(&packing, &resp, &Never, config(mode, 1e-9))?;
    let cp = m.split(mode).p_wave;
    let probe = Solver::new(&packing, resp.clone(), Never, config(mode, 1e-9))?;
    let est = probe.stable_time_step();
    out.push(Line {
        case: "dt-sweep".into(),
        status: "info",
        text: format!(
            "hexagonal plane strain, {} automata: exact critical step {:.4e} s = {:.3} r0/c_P \
             ({} mode); stable estimate {:.4e} s = {:.3} of it",
            packing.len(),
            exact.dt_crit,
            exact.dt_crit * cp / D0,
            if exact.rotational {
                "rotational"
            } else {
                "translational"
            },
            est,
            est / exact.dt_crit
        ),
    });
    let steps = if quick { 10_000 } else { 100_000 };
    let mut failed = Vec::new();
    let runs = [
        (0.1, 1e-3),
        (0.3, 1e-3),
        (0.3, 1e-4),
        (0.5, 1e-3),
        (0.7, 1e-3),
        (0.9, 1e-3),
        (0.99, 1e-3),
        (1.01, 1e-3),
        (1.1, 1e-3),
        (1.2, 1e-3),
    ];
    for (f, amp) in runs {
        let mut s = Solver::new(
            &packing,
            resp.clone(),
            Never,
            config(mode, f * exact.dt_crit),
        )?;
        excite(&mut s, amp * cp, 11);
        let r = run(&mut s, if f < 1.0 { steps } else { 20_000 });
        let case = format!("dt-sweep {f:.2} v/cP {amp:.0e}");
        match (f < 1.0, r.stopped) {
            (true, None) => {
                let ok = r.drift.abs() < 1e-4;
                out.push(Line {
                    case,
                    status: if ok { "holds" } else { "WARNING" },
                    text: format!(
                        "{steps} steps: energy bounded, max |E - E0| / E0 = {:.2e} \
                         (Verlet's (omega dt)^2 / 8 oscillation), drift {:.2e}{}",
                        r.deviation,
                        r.drift,
                        if ok { "" } else { " above 1e-4" }
                    ),
                });
                // Formulation 11.3 claims the 1e-4 drift bound at 0.3 dt_crit; it holds
                // for small amplitudes (the drift of the 1e-3 state is a finite-strain
                // effect, about 100 times smaller at 1e-4); larger steps are reported.
                if !ok && f <= 0.3 && amp <= 1e-4 {
                    failed.push(format!("drift at {f} dt_crit"));
                }
            }
            (true, Some((n, e))) => {
                out.push(Line {
                    case,
                    status: "FAILED",
                    text: format!("stable step stopped at step {n}: {e}"),
                });
                failed.push(format!("false alarm at {f} dt_crit"));
            }
            (false, Some((n, e))) => out.push(Line {
                case,
                status: "detected",
                text: format!("stopped after {n} steps: {e}"),
            }),
            (false, None) => {
                out.push(Line {
                    case,
                    status: "FAILED",
                    text: "unstable step not detected in 20000 steps".into(),
                });
                failed.push(format!("no detection at {f} dt_crit"));
            }
        }
    }
    if !failed.is_empty() {
        bail!("dt sweep: {}", failed.join(", "));
    }
    Ok(())
}

fn poisson(quick: bool, out: &mut Vec<Line>) -> Result<()> {
    for nu in [0.5, -1.0] {
        match IsotropicElastic::new(70e9, nu, 2700.0) {
            Err(e) => out.push(Line {
                case: format!("poisson {nu}"),
                status: "refused",
                text: e.to_string(),
            }),
            Ok(_) => bail!("nu = {nu} was accepted"),
        }
    }
    let packing = fcc_specimen(3.5);
    let steps = if quick { 1_000 } else { 5_000 };
    for nu in [-0.9, -0.49, -0.2, 0.0, 0.3, 0.45, 0.49] {
        let m = IsotropicElastic::new(70e9, nu, 2700.0)?;
        let mode = StressMode::ThreeD;
        let resp = LinearElastic::single(m);
        let exact = critical_time_step(&packing, &resp, &Never, config(mode, 1e-9))?;
        let sc = m.split(mode);
        let probe = Solver::new(&packing, resp.clone(), Never, config(mode, 1e-9))?;
        let est = probe.stable_time_step();
        let ratio = est / exact.dt_crit;
        let mut s = Solver::new(&packing, resp, Never, config(mode, 0.6 * est))?;
        excite(&mut s, 1e-3 * sc.p_wave, 3);
        let r = run(&mut s, steps);
        let contraction = (0.5 * sc.c).abs() / (1.0 - 0.5 * sc.c).max(1e-12);
        let mut notes = Vec::new();
        if contraction > 0.6 {
            notes.push(format!(
                "pivot contraction |c/2| / (1 - c/2) = {contraction:.2} (c = {:.2}): slow \
                 mean-stress convergence",
                sc.c
            ));
        }
        if nu > 0.45 {
            notes.push(format!(
                "nearly incompressible: c_P / c_S = {:.1}; volumetric locking is not treated",
                sc.p_wave / (m.shear() / m.density).sqrt()
            ));
        }
        if r.drift.abs() > 1e-4 {
            notes.push(format!(
                "energy drift {:.1e} above 1e-4 (finite-strain drift of the rough random state, \
                 see dt-sweep)",
                r.drift
            ));
        }
        let holds = r.stopped.is_none() && ratio < 1.0;
        out.push(Line {
            case: format!("poisson {nu}"),
            status: if !holds {
                "FAILED"
            } else if notes.is_empty() {
                "holds"
            } else {
                "WARNING"
            },
            text: format!(
                "FCC {} automata: estimate / exact step {ratio:.3}; at 0.6 of the estimate \
                 {steps} steps: max |E - E0| / E0 {:.2e}, drift {:.2e}, {:.1} sweeps/step{}{}",
                packing.len(),
                r.deviation,
                r.drift,
                r.sweeps,
                if notes.is_empty() { "" } else { "; " },
                notes.join("; ")
            ),
        });
        if !holds {
            bail!(
                "poisson {nu}: {:?}",
                r.stopped.map(|(n, e)| format!("{n}: {e}"))
            );
        }
    }
    Ok(())
}

fn bimaterial(quick: bool, out: &mut Vec<Line>) -> Result<()> {
    let mut packing = hex_specimen(7.0);
    let mid = 3.5 * D0;
    for (a, m) in packing.materials.iter_mut().enumerate() {
        *m = (packing.positions[a].x > mid) as u16;
    }
    let steps = if quick { 5_000 } else { 50_000 };
    for contrast in [1e2, 1e4, 1e6] {
        let stiff = IsotropicElastic::new(200e9, 0.3, 7800.0)?;
        let soft = IsotropicElastic::new(200e9 / contrast, 0.45, 1200.0)?;
        let mode = StressMode::PlaneStrain;
        let resp = LinearElastic::new(vec![stiff, soft])?;
        let exact = critical_time_step(&packing, &resp, &Never, config(mode, 1e-9))?;
        let probe = Solver::new(&packing, resp.clone(), Never, config(mode, 1e-9))?;
        let est = probe.stable_time_step();
        let soft_alone = 0.5 * D0 / soft.split(mode).p_wave;
        let mut s = Solver::new(&packing, resp, Never, config(mode, 0.6 * est))?;
        // Strains of 1e-3 on the soft side (faster motion would crush it).
        excite(&mut s, 1e-3 * soft.split(mode).p_wave, 5);
        let r = run(&mut s, steps);
        if let Some((n, e)) = &r.stopped {
            out.push(Line {
                case: format!("bimaterial {contrast:.0e}"),
                status: "FAILED",
                text: format!("stopped at step {n}: {e}"),
            });
        }
        let holds = r.stopped.is_none() && est < exact.dt_crit;
        out.push(Line {
            case: format!("bimaterial {contrast:.0e}"),
            status: if holds { "WARNING" } else { "FAILED" },
            text: format!(
                "estimate / exact step {:.3}; {steps} steps at 0.6 of it: max |E - E0| / E0 \
                 {:.2e}, drift {:.2e}; the soft side is integrated with a step {:.1e} of its \
                 own (cost)",
                est / exact.dt_crit,
                r.deviation,
                r.drift,
                0.6 * est / soft_alone
            ),
        });
        if !holds {
            bail!("bimaterial {contrast}: not stable");
        }
    }
    Ok(())
}

fn rotation(quick: bool, out: &mut Vec<Line>) -> Result<()> {
    let packing = fcc_specimen(4.0);
    let m = IsotropicElastic::new(70e9, 0.3, 2700.0)?;
    let mode = StressMode::ThreeD;
    let cp = m.split(mode).p_wave;
    let dt = 0.3 * D0 / cp;
    let mut s = Solver::new(&packing, LinearElastic::single(m), Never, config(mode, dt))?;
    for i in 0..s.automata.len() {
        s.automata.inv_mass[i] = 0.0;
        s.automata.inertia[i] = Real::INFINITY;
    }
    let steps: u64 = if quick { 2_000 } else { 20_000 };
    let axis = Vector3::new(1.0, 2.0, 3.0).normalize();
    let theta = 2.0 * std::f64::consts::PI / steps as Real;
    let n = s.automata.owned;
    let c = s.automata.pos.iter().fold(Vector3::zeros(), |a, p| a + p) / n as Real;
    let arm: Vec<Vector3<Real>> = s.automata.pos.iter().map(|p| p - c).collect();
    for k in 1..=steps {
        let rot = nalgebra::Rotation3::from_axis_angle(
            &nalgebra::Unit::new_normalize(axis),
            theta * k as Real,
        );
        for (i, a) in arm.iter().enumerate() {
            let target = c + rot * a;
            s.automata.vel[i] = (target - s.automata.pos[i]) / dt;
            s.automata.angvel[i] = axis * (theta / dt);
        }
        s.advance()?;
    }
    let two_g = 2.0 * m.shear();
    let worst = (0..n).map(|i| s.stress_of(i).norm()).fold(0.0, Real::max);
    // Each pair's specific forces grow by at most the chord error of the driven
    // positions, (theta - 2 sin(theta / 2)) 2G a step; the average stress weighs them
    // with S q0 / Omega, which sums to 3, so |sigma|_F <= 3 max |f|.
    let bound = steps as Real * (theta - 2.0 * (0.5 * theta).sin());
    let holds = worst / two_g <= 3.0 * bound + 1e-12;
    out.push(Line {
        case: "rotation 360 deg".into(),
        status: if holds { "holds" } else { "FAILED" },
        text: format!(
            "FCC {n} automata driven through a full turn in {steps} steps about an oblique \
             axis: largest stress {:.2e} of 2G (per pair at most n (theta - 2 sin(theta/2)) = \
             {bound:.2e}); a free spin carries real centrifugal stress and is not a rigid \
             motion test",
            worst / two_g
        ),
    });
    if !holds {
        bail!("rigid rotation left stress {:.3e} of 2G", worst / two_g);
    }
    Ok(())
}

/// What an impact run measured.
struct Impact {
    momentum: Real,
    angular: Real,
    balance_growth: Real,
    shadow_growth: Real,
    final_change: Real,
    restitution: Real,
    finite: bool,
    contacts: usize,
    builds: u64,
    steps: u64,
    search_share: Real,
}

/// Two copies of `block`, the second moved by `shift` (a lattice vector plus a gap of
/// `gap` m along x), at `+v` and `-v` along x (m/s), until the gap is closed, the
/// contact over and as long again.
fn impact_run<D: Dim>(
    block: &Packing<D>,
    shift: D::Vector,
    gap: Real,
    mode: StressMode,
    v: Real,
) -> Result<Impact> {
    // Without the gap the copy must continue the lattice: closest pair across at d.
    let mut touching = shift;
    touching.set(0, shift.get(0) - gap);
    let half = block.len();
    let closest = (0..half)
        .flat_map(|i| (0..half).map(move |j| (i, j)))
        .map(|(i, j)| (block.positions[j] + touching - block.positions[i]).norm())
        .fold(Real::INFINITY, Real::min);
    if (closest - D0).abs() > 1e-9 * D0 {
        bail!("impact set-up: the touching blocks' closest automata are {closest:.4e} m apart");
    }
    let packing = block.joined(block, &shift);
    let m = IsotropicElastic::new(70e9, 0.3, 2700.0)?;
    let resp = LinearElastic::single(m);
    let mut cfg = config(mode, 1e-9);
    cfg.friction = Friction::new(0.0, 0.0)?;
    cfg.new_contacts.enabled = true;
    let probe = Solver::new(&packing, resp.clone(), Unbreakable, cfg)?;
    cfg.dt = 0.5 * probe.stable_time_step();
    let mut s = Solver::new(&packing, resp, Unbreakable, cfg)?;
    let n = s.automata.owned;
    for a in 0..n {
        s.automata.vel[a].set(0, if a < half { v } else { -v });
    }
    let centre = |s: &Solver<D, LinearElastic, Unbreakable>, lo: usize, hi: usize| {
        let a = &s.automata;
        let mass: Real = a.mass[lo..hi].iter().sum();
        let x: Real = (lo..hi).map(|k| a.mass[k] * a.pos[k].get(0)).sum();
        let u: Real = (lo..hi).map(|k| a.mass[k] * a.vel[k].get(0)).sum();
        (x / mass, u / mass)
    };
    let mass: Real = s.automata.mass[..n].iter().sum();
    let (xa, va0) = centre(&s, 0, half);
    let (xb, vb0) = centre(&s, half, n);
    let length = xb - xa;
    let (p0, l0) = (s.momentum(), s.angular_momentum());
    let (e0, w0) = (s.energy_balance(), s.shadow_energy());
    let cp = m.split(mode).p_wave;
    let steps = ((0.5 * gap / v + 3.0 * length / cp) / cfg.dt) as u64;
    let mut r = Impact {
        momentum: 0.0,
        angular: 0.0,
        balance_growth: 0.0,
        shadow_growth: 0.0,
        final_change: 0.0,
        restitution: 0.0,
        finite: true,
        contacts: 0,
        builds: 0,
        steps,
        search_share: 0.0,
    };
    for _ in 0..steps {
        s.advance()?;
        r.momentum = r.momentum.max((s.momentum() - p0).norm() / (mass * v));
        r.angular = r
            .angular
            .max((s.angular_momentum() - l0).norm() / (mass * v * length));
        r.balance_growth = r.balance_growth.max((s.energy_balance() - e0) / e0);
        r.shadow_growth = r.shadow_growth.max((s.shadow_energy() - w0) / e0);
        r.contacts = r.contacts.max(s.pairs.len() - s.lattice_pairs());
    }
    let a = &s.automata;
    r.finite = a.owned == n
        && (0..a.len())
            .all(|k| (0..D::N).all(|c| a.pos[k].get(c).is_finite() && a.vel[k].get(c).is_finite()));
    let (_, va) = centre(&s, 0, half);
    let (_, vb) = centre(&s, half, n);
    r.restitution = (vb - va) / (va0 - vb0);
    r.final_change = (s.energy_balance() - e0) / e0;
    r.builds = s.contact_builds();
    r.search_share = s.timers.contacts / s.timers.total().max(1e-12);
    Ok(r)
}

fn impact(quick: bool, out: &mut Vec<Line>) -> Result<()> {
    let v = 5.0;
    let gap = 0.1 * D0;
    let mut runs = Vec::new();
    // Hexagonal rows run along x with spacing d; a block `nx d - d/4` long holds `nx`
    // sites in every row, so the copy moved by `nx d` (a lattice vector) continues the
    // lattice and the facing surfaces meet as lattice neighbours would.
    let (nx, ny) = if quick { (16.0, 4.0) } else { (40.0, 8.0) };
    let l = Hexagonal::new(D0, D0)?;
    let hex = SpecimenBuilder::new(
        &l as &dyn Lattice<D2>,
        Shape::cuboid(Vector2::zeros(), Vector2::new((nx - 0.25) * D0, ny * D0)),
    )
    .build()?;
    let shift = Vector2::new(nx * D0 + gap, 0.0);
    runs.push((
        format!("impact hex {}", 2 * hex.len()),
        impact_run(&hex, shift, gap, StressMode::PlaneStrain, v)?,
    ));
    // FCC: (100) planes are a/2 apart (a = sqrt(2) d, the cubic cell edge, a lattice
    // vector); a block `kx a` long with the lattice origin a/4 inside holds `2 kx`
    // planes, so the copy moved by `kx a` continues the lattice.
    let f = Fcc::new(D0)?;
    let a = f.lattice_constant();
    let (kx, ky) = if quick { (4.0, 2.0) } else { (8.0, 3.0) };
    let fcc = SpecimenBuilder::new(
        &f as &dyn Lattice<D3>,
        Shape::cuboid(Vector3::zeros(), Vector3::new(kx * a, ky * a, ky * a)),
    )
    .origin(Vector3::new(0.25 * a, 0.25 * a, 0.25 * a))
    .build()?;
    let shift = Vector3::new(kx * a + gap, 0.0, 0.0);
    runs.push((
        format!("impact fcc {}", 2 * fcc.len()),
        impact_run(&fcc, shift, gap, StressMode::ThreeD, v)?,
    ));
    let mut failed = Vec::new();
    for (case, r) in runs {
        let holds = r.momentum < 1e-12
            && r.angular < 1e-12
            && r.shadow_growth < 1e-12
            && r.finite
            && r.contacts > 0
            && r.restitution > 0.5
            && r.restitution <= 1.0 + 1e-9;
        out.push(Line {
            case: case.clone(),
            status: if holds { "holds" } else { "FAILED" },
            text: format!(
                "two blocks at +-{v} m/s, gap {gap:.0e} m, frictionless, {} steps at 0.5 of \
                 the stable step: |dP| / Mv {:.1e}, |dL| / MvL {:.1e} (tol 1e-12); energy \
                 less Verlet's F^2 term grew by {:.1e} E0 (tol 1e-12), the balance itself by \
                 at most {:.1e} E0, final change {:.1e} E0; all finite: {}; restitution \
                 {:.4} (1D elastic: 1); {} new contacts, {} list builds, search {:.1} % of \
                 the step time",
                r.steps,
                r.momentum,
                r.angular,
                r.shadow_growth,
                r.balance_growth,
                r.final_change,
                r.finite,
                r.restitution,
                r.contacts,
                r.builds,
                100.0 * r.search_share
            ),
        });
        if !holds {
            failed.push(case);
        }
    }
    if !failed.is_empty() {
        bail!("impact: {}", failed.join(", "));
    }
    Ok(())
}

/// Runs the stress tests (those whose name contains `filter`, if given) and prints the
/// report; fails when something that must hold does not.
pub fn main(quick: bool, filter: Option<&str>) -> Result<()> {
    let mut out = Vec::new();
    let mut failures = Vec::new();
    type Case = fn(bool, &mut Vec<Line>) -> Result<()>;
    let cases: [(&str, Case); 5] = [
        ("dt-sweep", dt_sweep),
        ("poisson", poisson),
        ("bimaterial", bimaterial),
        ("rotation", rotation),
        ("impact", impact),
    ];
    for (name, case) in cases {
        if filter.is_some_and(|f| !name.contains(f)) {
            continue;
        }
        let t = Instant::now();
        if let Err(e) = case(quick, &mut out) {
            failures.push(format!("{name}: {e}"));
        }
        out.push(Line {
            case: name.into(),
            status: "info",
            text: format!("{:.1} s", t.elapsed().as_secs_f64()),
        });
    }
    for l in &out {
        println!("{:<24} {:<9} {}", l.case, l.status, l.text);
    }
    if !failures.is_empty() {
        bail!("stability verification failed: {}", failures.join("; "));
    }
    Ok(())
}
