//! Fracture verification (formulation 12.7): a homogeneous bar loaded quasi-statically
//! in uniaxial tension or compression until its pairs break. The peak of the specimen
//! stress (the end force over the cross-section, what a test machine records) is
//! compared with the criterion's analytic uniaxial strength (5 %); the gauge-section
//! stress at the first break inside the gauge is compared too. For the face
//! Mohr-Coulomb criterion the angle between the normals of the first broken faces and
//! the load axis is reported against `45 deg + phi / 2`.
//!
//! The end force is divided by the load-bearing section rather than the geometric one:
//! the section is calibrated on the intact bar, as the least-squares ratio of the gauge
//! stress to the end stress between a quarter and three quarters of the strength
//! (`section_factor`, reported). The free faces' compliant surface layer carries less
//! than the gauge at the same strain: the factor is 1.015 for the 2D bars and 1.13-1.14
//! for the 3D FCC ones (the elastic cases report the same layer), so the 3D end force
//! over the geometric section (`peak_end_stress`, reported) sits 8-12 % below the
//! strength.
//!
//! Why the end force and not the gauge average: once pairs break the load path
//! localises. In the 2D Mohr-Coulomb tensor bar, with every breakable pair broken, the
//! gauge (the middle half of the width) averaged 438 MPa while the end force over the
//! section was 255 MPa: the broken flanks shed their load onto the middle, so the gauge
//! average is no longer a stress the bar carries.
//!
//! The loading rate: the peak is the end force of a bar whose pairs are breaking, so it
//! carries the local damping's share of the unbalanced force while the bar fails. At
//! twice this end speed the Drucker-Prager hexagonal bar peaked 5.4 % above the strength,
//! at this speed 1.6 %, at half of it 0.02 %; the 3D maximum-normal-stress bar 4.8 % and
//! 0.4 %. The first breaks of the compression bars moved by at most 0.07 %.
//!
//! The bar's ends are cut a quarter automaton inside the box so that each end is a full
//! row of automata: the hexagonal lattice at 30 deg has its sites on the box edge
//! `y = 0`, which rounding keeps or drops one by one, and the single site kept there
//! carried a point load into the bar (first break 6.7 % below the strength at a corner
//! of the gauge's end instead of 1.1 %).
//!
//! Parameters of 12.7: Mohr-Coulomb `c = 100 MPa`, `phi = 30 deg`
//! (`sigma_c = 346.41 MPa`, `sigma_t = 115.47 MPa`); Drucker-Prager `alpha = 3`,
//! `sigma_c = 346.41 MPa`; maximum normal stress (tension cut-off) 50 MPa. The 2D cases
//! are plane stress, so the bar is in uniaxial stress (`sigma_zz = 0`).

use super::CaseResult;
use crate::build::{build, SceneDim};
use crate::registry::{breakable_mask, mc_plane};
use crate::runner;
use crate::scene::{CriterionConfig, Scene};
use anyhow::{anyhow, bail, Result};
use mca_core::math::{Real, SymTensor, D2, D3};
use mca_core::solver::pair_state;
use mca_core::switching::SwitchingCriterion;
use mca_models::fracture::{Breakable, DruckerPrager, MaxNormalStress, MohrCoulomb};
use mca_models::LinearElastic;

const E: f64 = 70e9;
const NU: f64 = 0.3;
const D: f64 = 1e-3;
const COHESION: f64 = 100e6;
const PHI: f64 = 30.0;
const CUTOFF: f64 = 50e6;
/// Depth of the unbreakable grips at each end, in automaton sizes.
const GRIP: f64 = 3.0;

/// The criterion of a case.
#[derive(Clone, Copy, Debug)]
pub enum Criterion {
    /// Maximum normal stress, 50 MPa.
    MaxNormal,
    /// Mohr-Coulomb on the faces.
    MohrCoulombFace,
    /// Mohr-Coulomb on the pair stress tensor.
    MohrCoulombTensor,
    /// Drucker-Prager, alpha = 3.
    DruckerPrager,
}

/// One fracture case.
pub struct Case {
    /// Name.
    pub name: &'static str,
    /// 2 or 3.
    pub dim: u8,
    /// Lattice.
    pub lattice: &'static str,
    /// Lattice orientation, degrees.
    pub orientation: &'static [f64],
    /// Size in automaton sizes.
    pub size: [usize; 3],
    /// Criterion.
    pub criterion: Criterion,
    /// Load in compression (else tension).
    pub compression: bool,
}

fn sigma_c() -> f64 {
    let phi = PHI.to_radians();
    2.0 * COHESION * phi.cos() / (1.0 - phi.sin())
}

/// The cases.
pub fn cases(quick: bool) -> Vec<Case> {
    let hex = if quick { [12, 24, 1] } else { [24, 48, 1] };
    // Hex bonds at 30, 90 and 150 deg: face normals at 0 and +-60 deg from the load
    // axis y, so the lattice has faces on the Mohr-Coulomb plane (60 deg = 45 + phi/2).
    let mut v = vec![
        Case {
            name: "fracture-tension-maxnormal-hex-ps",
            dim: 2,
            lattice: "hex",
            orientation: &[30.0],
            size: hex,
            criterion: Criterion::MaxNormal,
            compression: false,
        },
        Case {
            name: "fracture-tension-dp-hex-ps",
            dim: 2,
            lattice: "hex",
            orientation: &[30.0],
            size: hex,
            criterion: Criterion::DruckerPrager,
            compression: false,
        },
    ];
    // Compression runs in the full suite only (about 15 s a case).
    if !quick {
        v.extend(compression_cases(hex));
        // Height three widths (the 2D bars have two): at 16 the gauge sat 4.3 MPa in
        // lateral compression at 90 % of the strength, at 24 3.0 MPa.
        v.push(Case {
            name: "fracture-compression-dp-fcc",
            dim: 3,
            lattice: "fcc",
            orientation: &[],
            size: [8, 24, 8],
            criterion: Criterion::DruckerPrager,
            compression: true,
        });
        for (name, criterion) in [
            (
                "fracture-compression-mctensor-fcc",
                Criterion::MohrCoulombTensor,
            ),
            (
                "fracture-compression-mcface-fcc",
                Criterion::MohrCoulombFace,
            ),
        ] {
            v.push(Case {
                name,
                dim: 3,
                lattice: "fcc",
                orientation: &[],
                size: [8, 24, 8],
                criterion,
                compression: true,
            });
        }
        v.push(Case {
            name: "fracture-tension-dp-fcc",
            dim: 3,
            lattice: "fcc",
            orientation: &[],
            size: [8, 16, 8],
            criterion: Criterion::DruckerPrager,
            compression: false,
        });
        v.push(Case {
            name: "fracture-tension-maxnormal-fcc",
            dim: 3,
            lattice: "fcc",
            orientation: &[],
            size: [8, 16, 8],
            criterion: Criterion::MaxNormal,
            compression: false,
        });
    }
    v
}

fn compression_cases(hex: [usize; 3]) -> Vec<Case> {
    vec![
        Case {
            name: "fracture-compression-mcface-hex-ps",
            dim: 2,
            lattice: "hex",
            orientation: &[30.0],
            size: hex,
            criterion: Criterion::MohrCoulombFace,
            compression: true,
        },
        Case {
            name: "fracture-compression-mctensor-hex-ps",
            dim: 2,
            lattice: "hex",
            orientation: &[30.0],
            size: hex,
            criterion: Criterion::MohrCoulombTensor,
            compression: true,
        },
        Case {
            name: "fracture-compression-dp-hex-ps",
            dim: 2,
            lattice: "hex",
            orientation: &[30.0],
            size: hex,
            criterion: Criterion::DruckerPrager,
            compression: true,
        },
    ]
}

impl Case {
    fn criterion_toml(&self) -> String {
        match self.criterion {
            Criterion::MaxNormal => {
                format!("{{ kind = \"max-normal-stress\", tensile_strength = {CUTOFF:e} }}")
            }
            Criterion::MohrCoulombFace | Criterion::MohrCoulombTensor => format!(
                "{{ kind = \"mohr-coulomb\", cohesion = {COHESION:e}, friction_angle = {PHI}, plane = \"{}\" }}",
                if matches!(self.criterion, Criterion::MohrCoulombFace) {
                    "face"
                } else {
                    "tensor"
                }
            ),
            Criterion::DruckerPrager => format!(
                "{{ kind = \"drucker-prager\", compressive_strength = {:e}, strength_ratio = 3.0 }}",
                sigma_c()
            ),
        }
    }

    /// The analytic uniaxial strength of the case, Pa.
    fn strength(&self) -> Result<f64> {
        Ok(match self.criterion {
            Criterion::MaxNormal => CUTOFF,
            Criterion::DruckerPrager => {
                let dp = DruckerPrager::new(sigma_c(), 3.0)?;
                if self.compression {
                    dp.compressive_strength()
                } else {
                    dp.tensile_strength()
                }
            }
            Criterion::MohrCoulombTensor => {
                let mc = MohrCoulomb::new(COHESION, PHI, None, mc_plane(Some("tensor"))?)?;
                if self.compression {
                    mc.compressive_strength()
                } else {
                    mc.tensile_strength()
                }
            }
            Criterion::MohrCoulombFace => {
                // The weakest face of the lattice: normals at 0 and +-60 deg from the
                // load axis (hexagonal at 30 deg), at 45 and 90 deg (FCC on its cube
                // axes: the <110> bonds).
                let mc = MohrCoulomb::new(COHESION, PHI, None, mc_plane(Some("face"))?)?;
                let faces: &[f64] = if self.dim == 3 {
                    &[45.0, 90.0]
                } else {
                    &[0.0, 60.0]
                };
                faces
                    .iter()
                    .map(|t: &f64| mc.face_strength(t.to_radians(), self.compression))
                    .fold(f64::INFINITY, f64::min)
            }
        })
    }

    /// The scene text of the case.
    pub fn scene(&self) -> String {
        let dim = self.dim as usize;
        let ext: Vec<f64> = (0..dim).map(|k| self.size[k] as f64 * D).collect();
        let h = ext[1];
        // Quasi-static: end speed 0.225 m/s each (v / c_P about 5e-5), smooth start
        // (see the module note on the loading rate).
        let v = 0.45;
        let strain = 1.3 * self.strength().unwrap_or(sigma_c()) / E;
        let t_load = strain * h / v;
        let ramp = 0.1 * t_load;
        let sign = if self.compression { -1.0 } else { 1.0 };
        let table = |s: f64| {
            let hv = s * sign * 0.5 * v;
            format!(
                "[[0.0, 0.0], [{ramp:e}, {hv:e}], [{:e}, {hv:e}]]",
                2.0 * t_load
            )
        };
        let vec_s = |v: &[f64]| {
            v.iter()
                .map(|c| format!("{c:e}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let zeros = vec!["0.0"; dim].join(", ");
        let mode = if dim == 2 {
            "mode = \"plane-stress\"\n"
        } else {
            ""
        };
        let comps = |t: String| -> String {
            (0..dim)
                .map(|k| if k == 1 { t.clone() } else { "\"free\"".into() })
                .collect::<Vec<_>>()
                .join(", ")
        };
        let quarter: Vec<f64> = ext.iter().map(|e| 0.25 * e).collect();
        let three: Vec<f64> = ext.iter().map(|e| 0.75 * e).collect();
        // Grips: GRIP automaton sizes at each end do not break (the loaded ends of a
        // lattice cut by a plane concentrate stress).
        let mut grip_lo = vec![0.0; dim];
        grip_lo[1] = GRIP * D;
        let mut grip_hi = vec![0.0; dim];
        grip_hi[1] = h - GRIP * D;
        let mut down = vec![0.0; dim];
        down[1] = 1.0;
        let mut up = vec![0.0; dim];
        up[1] = -1.0;
        // The ends: a quarter automaton inside the box (see the module note).
        let mut cut_lo = vec![0.0; dim];
        cut_lo[1] = 0.25 * D;
        let mut cut_hi = vec![0.0; dim];
        cut_hi[1] = h - 0.25 * D;
        let specimen = format!(
            "{{ type = \"intersection\", shapes = [{{ type = \"box\", lo = [{zeros}], hi = [{}] }}, \
             {{ type = \"half-space\", point = [{}], normal = [{}] }}, \
             {{ type = \"half-space\", point = [{}], normal = [{}] }}] }}",
            vec_s(&ext),
            vec_s(&cut_lo),
            vec_s(&up),
            vec_s(&cut_hi),
            vec_s(&down),
        );
        let orientation = if self.orientation.is_empty() {
            String::new()
        } else {
            format!("orientation = [{}]\n", vec_s(self.orientation))
        };
        format!(
            "[scene]\nname = \"{}\"\ndimension = {dim}\n{mode}\n\
             [[material]]\nname = \"rock\"\nyoung = {E:e}\npoisson = {NU}\ndensity = 2700.0\n\n\
             [[material]]\nname = \"grip\"\nyoung = {E:e}\npoisson = {NU}\ndensity = 2700.0\n\n\
             [[region]]\nmaterial = \"grip\"\nshape = {{ type = \"union\", shapes = [{{ type = \"half-space\", point = [{}], normal = [{}] }}, {{ type = \"half-space\", point = [{}], normal = [{}] }}] }}\n\n\
             [lattice]\nkind = \"{}\"\nspacing = {D:e}\n{orientation}\n\
             [specimen]\nshape = {specimen}\n\n\
             [[group]]\nname = \"bottom\"\nside = \"y-min\"\nlayers = 0.75\n\n[[group]]\nname = \"top\"\nside = \"y-max\"\nlayers = 0.75\n\n\
             [[group]]\nname = \"core\"\nshape = {{ type = \"box\", lo = [{}], hi = [{}] }}\n\n\
             [[boundary]]\ngroup = \"bottom\"\nvelocity = [{}]\n\n[[boundary]]\ngroup = \"top\"\nvelocity = [{}]\n\n\
             [[measure]]\nkind = \"group-stress\"\nname = \"sig\"\ngroup = \"core\"\ncomponent = \"yy\"\n\n\
             [fracture]\ncriterion = {}\nmaterials = [\"rock\"]\n\n\
             [run]\nduration = {:e}\ndamping = {{ local = 0.3 }}\n\n[output]\nevery = 10\n",
            self.name,
            vec_s(&grip_lo),
            vec_s(&down),
            vec_s(&grip_hi),
            vec_s(&up),
            self.lattice,
            vec_s(&quarter),
            vec_s(&three),
            comps(table(-1.0)),
            comps(table(1.0)),
            self.criterion_toml(),
            2.0 * t_load
        )
    }

    /// Runs the case and compares with 12.7.
    pub fn run(&self) -> Result<Vec<CaseResult>> {
        let scene = super::case_scene(self.name, &self.scene())?;
        let Some(f) = &scene.fracture else {
            bail!("case {}: no [fracture]", self.name);
        };
        // The section is calibrated between a quarter and three quarters of the strength,
        // inside the elastic range.
        let half = [0.25 * self.strength()?, 0.75 * self.strength()?];
        let start = std::time::Instant::now();
        let out = match (&f.criterion, self.dim) {
            (CriterionConfig::MaxNormalStress { tensile_strength }, 2) => run_case::<D2, _>(
                &scene,
                MaxNormalStress::new(*tensile_strength)?,
                self.compression,
                half,
            ),
            (CriterionConfig::MaxNormalStress { tensile_strength }, _) => run_case::<D3, _>(
                &scene,
                MaxNormalStress::new(*tensile_strength)?,
                self.compression,
                half,
            ),
            (
                CriterionConfig::MohrCoulomb {
                    cohesion,
                    friction_angle,
                    tension_cutoff,
                    plane,
                },
                dim,
            ) => {
                let mc = MohrCoulomb::new(
                    *cohesion,
                    *friction_angle,
                    *tension_cutoff,
                    mc_plane(plane.as_deref())?,
                )?;
                if dim == 2 {
                    run_case::<D2, _>(&scene, mc, self.compression, half)
                } else {
                    run_case::<D3, _>(&scene, mc, self.compression, half)
                }
            }
            (
                CriterionConfig::DruckerPrager {
                    compressive_strength,
                    strength_ratio,
                },
                dim,
            ) => {
                let dp = DruckerPrager::new(*compressive_strength, *strength_ratio)?;
                if dim == 2 {
                    run_case::<D2, _>(&scene, dp, self.compression, half)
                } else {
                    run_case::<D3, _>(&scene, dp, self.compression, half)
                }
            }
            (CriterionConfig::None, _) => bail!("case {}: no criterion", self.name),
        }?;
        let wall = start.elapsed().as_secs_f64();
        let dim = if self.dim == 3 {
            "3d"
        } else {
            "2d-plane-stress"
        };
        if out.broken == 0 {
            bail!(
                "case {}: no pair broke (peak gauge stress {:.4e} Pa)",
                self.name,
                out.peak
            );
        }
        let strength = self.strength()?;
        let result = |quantity: &str, measured: f64, tol: Option<f64>| {
            CaseResult::new(
                self.name,
                dim,
                self.lattice,
                quantity,
                strength,
                measured,
                tol,
                out.automata,
                wall,
            )
        };
        // The face Mohr-Coulomb lattice cannot fail as a whole in uniaxial compression:
        // the faces normal to the load (the pairs along it) carry no shear and a
        // compressive normal stress, so `|tau| >= c - sigma tan phi` is never met on
        // them (`MohrCoulomb::face_strength(0, true)` is infinite). Once the inclined
        // faces have broken, the columns of pairs along the load stay linked and carry
        // it until they buckle: the peak is the columns', not the criterion's, and is
        // reported only. What the criterion decides is the gauge break.
        let peak_tol = if self.compression && matches!(self.criterion, Criterion::MohrCoulombFace) {
            None
        } else {
            Some(0.05)
        };
        // In tension the first crack, wherever it starts, runs across the bar: gauge
        // pairs that break after it break at its tip, below the gauge mean (2D maximum
        // normal stress: first break -3.7 %, first gauge break -7.8 %), so the gauge
        // break measures propagation and is reported only. In compression the first
        // breaks do not part the bar and the gauge breaks at its own stress.
        //
        // The face criterion on FCC breaks at its free faces first: interior pairs carry
        // the continuum tractions (at a gauge stress of 332.5 MPa the core's 45 deg
        // pairs had sigma_n = -167.8 MPa and |tau| = 165.2 MPa against -166.3 and
        // 166.3), so they would hold to 477 MPa, but the pairs of the outer layer, whose
        // automata miss neighbours, reach the criterion at 395 MPa (0.83 of it; 444 MPa
        // with `surface_correction`), and their cracks run into the gauge. Both breaks
        // measure that surface layer and are reported only.
        let surface_first = self.dim == 3 && matches!(self.criterion, Criterion::MohrCoulombFace);
        let first_tol = (!surface_first).then_some(0.05);
        let gauge_tol = if self.compression { first_tol } else { None };
        let mut res = vec![
            result("peak_stress", out.peak, peak_tol),
            result("peak_end_stress", out.peak_end, None),
            result("peak_gauge_stress", out.peak_gauge, None),
            result("first_break_stress", out.first_any, first_tol),
            result("gauge_break_stress", out.first_core, gauge_tol),
        ];
        // Reported: 1 on a uniform section.
        res.push(CaseResult::new(
            self.name,
            dim,
            self.lattice,
            "section_factor",
            1.0,
            out.section,
            None,
            out.automata,
            wall,
        ));
        if matches!(self.criterion, Criterion::MohrCoulombFace) {
            let expected = if self.compression {
                45.0 + 0.5 * PHI
            } else {
                45.0 - 0.5 * PHI
            };
            res.push(CaseResult::new(
                self.name,
                dim,
                self.lattice,
                "failure_normal_angle_deg",
                expected,
                out.first_angle,
                None,
                out.automata,
                wall,
            ));
        }
        Ok(res)
    }
}

struct Outcome {
    /// Gauge stress over end stress of the intact bar.
    section: Real,
    /// Largest end force over the load-bearing section, Pa: the end stress scaled by
    /// the gauge-to-end stress ratio of the intact bar at half the strength.
    peak: Real,
    /// Largest end force over the cross-section, Pa.
    peak_end: Real,
    /// Largest gauge-section stress magnitude (volume mean over the gauge), Pa.
    peak_gauge: Real,
    /// Gauge stress magnitude when the first pair broke, Pa.
    first_any: Real,
    /// Gauge stress magnitude when the first pair inside the gauge section broke, Pa.
    first_core: Real,
    /// Mean angle between the first broken pairs' normals and the load axis, degrees.
    first_angle: Real,
    broken: u64,
    automata: usize,
}

fn run_case<Dm: SceneDim, S: SwitchingCriterion<Dm>>(
    scene: &Scene,
    criterion: S,
    compression: bool,
    calibrate: [Real; 2],
) -> Result<Outcome> {
    let b = build::<Dm>(scene)?;
    let mask = match &scene.fracture {
        Some(f) => breakable_mask(f, &b.material_names)?,
        None => Vec::new(),
    };
    let criterion = Breakable::new(criterion, mask);
    let mut s = runner::solver(&b, LinearElastic::new(b.materials.clone())?, criterion)?;
    let core = b
        .groups
        .iter()
        .find(|g| g.name == "core")
        .ok_or_else(|| anyhow!("no core group"))?
        .members
        .clone();
    let sign = if compression { -1.0 } else { 1.0 };
    let mut in_core = vec![false; s.automata.len()];
    for &a in &core {
        in_core[a as usize] = true;
    }
    // The end groups' reactions (bottom, top) over the cross-section: the specimen
    // stress a test machine records.
    let ends: Vec<usize> = ["bottom", "top"]
        .iter()
        .map(|g| {
            s.velocity_bcs
                .iter()
                .position(|bc| bc.name == *g)
                .ok_or_else(|| anyhow!("no boundary on the {g} group"))
        })
        .collect::<Result<_>>()?;
    let area = crate::build::cross_section(&b.packing, 1);
    let mut peak: Real = 0.0;
    let mut peak_gauge: Real = 0.0;
    // Gauge stress over end stress of the intact bar (1 for a uniform section; above 1
    // where the free faces' compliant surface layer carries less): the least-squares
    // slope through the origin over the calibration window, sums `(sig end, end^2)`.
    let mut fit: (Real, Real) = (0.0, 0.0);
    let mut first_any = Real::NAN;
    let mut first_core = Real::NAN;
    let mut first_angle = Real::NAN;
    let mut prev: Real = 0.0;
    for _ in 0..b.steps {
        s.advance()?;
        let sig = sign * s.group_stress(&core).to_sym3().c[1];
        peak_gauge = peak_gauge.max(sig);
        let force =
            Dm::component(&s.reactions[ends[0]], 1) - Dm::component(&s.reactions[ends[1]], 1);
        let end = -sign * 0.5 * force / area;
        peak = peak.max(end);
        if sig >= calibrate[0] && sig <= calibrate[1] && s.broken_pairs() == 0 {
            fit.0 += sig * end;
            fit.1 += end * end;
        }
        let broken = s.broken_pairs();
        if broken > 0 && first_any.is_nan() {
            // The stress the first switch happened at: the gauge stress of the step
            // before its forces were released.
            first_any = prev;
            let mut sum = 0.0;
            let mut n = 0;
            for k in 0..s.pairs.len() {
                if s.pairs.state[k] != pair_state::LINKED {
                    let ny = Dm::component(&s.pairs.normal[k], 1).abs().min(1.0);
                    sum += ny.acos().to_degrees();
                    n += 1;
                }
            }
            first_angle = sum / n as Real;
        }
        if first_core.is_nan() && broken > 0 {
            let hit = (0..s.pairs.len()).any(|k| {
                let [i, j] = s.pairs.ij[k];
                s.pairs.state[k] != pair_state::LINKED && in_core[i as usize] && in_core[j as usize]
            });
            if hit {
                first_core = prev;
            }
        }
        prev = sig;
        if broken > 0 && end < 0.5 * peak && sig < 0.5 * peak_gauge {
            break;
        }
    }
    s.check_finite()?;
    if fit.1 == 0.0 {
        bail!("no step of the intact bar fell in the section calibration window");
    }
    let section = fit.0 / fit.1;
    Ok(Outcome {
        section,
        peak: peak * section,
        peak_end: peak,
        peak_gauge,
        first_any,
        first_core,
        first_angle,
        broken: s.broken_pairs(),
        automata: b.packing.len(),
    })
}
