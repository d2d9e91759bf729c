//! Elastic-plastic verification (formulation 12.5): uniaxial tension with linear
//! isotropic hardening, then unloading. Aluminium: E = 70 GPa, nu = 0.3,
//! sigma_y0 = 200 MPa, H = 10 GPa, to 1 % strain; the seed paper's own test: E = 68.95
//! GPa, sigma_y0 = 2 MPa, E_h = 10 GPa in the seed code's convention, to ten times the
//! yield strain. Quantities come from the gauge section: yield stress (intersection of
//! the elastic and the post-yield fits), tangent modulus, unloading modulus and
//! residual strain at zero stress. In plane strain the post-yield slope has no closed
//! form; it is checked against a continuum material point driven along the same strain
//! path and fitted over the same window (`mca_models::plastic::point`).

use super::{CaseResult, Figure};
use crate::build::{build, Built, SceneDim};
use crate::registry::plastic_model;
use crate::runner::{self, RunOptions, RunReport};
use crate::scene::Scene;
use anyhow::Result;
use mca_core::material::IsotropicElastic;
use mca_core::math::{D2, D3};
use mca_core::switching::Never;
use mca_models::plastic::point::plane_strain_uniaxial_path;
use mca_models::plastic::LinearHardening;

pub use super::plastic_flow::Flow;

/// Poisson's ratio of the cases.
pub(super) const NU: f64 = 0.3;
const D: f64 = 1e-3;

/// A material with linear hardening and the peak strain of its test.
#[derive(Clone, Copy, Debug)]
pub struct Mat {
    /// Young's modulus, Pa.
    pub young: f64,
    /// Initial yield stress, Pa.
    pub yield_stress: f64,
    /// Hardening slope, Pa, of the kind `slope_kind`.
    pub slope: f64,
    /// `plastic`, `tangent` or `seed-eh` (the scene's names).
    pub slope_kind: &'static str,
    /// Peak strain of the loading, 1.
    pub peak: f64,
    /// The hardening curve: [`Flow::Linear`] uses `slope` and `slope_kind`.
    pub flow: Flow,
}

/// Formulation 12's aluminium.
const ALUMINIUM: Mat = Mat {
    young: 70e9,
    yield_stress: 200e6,
    slope: 10e9,
    slope_kind: "plastic",
    peak: 0.01,
    flow: Flow::Linear,
};

/// Formulation 12's aluminium driven in pure shear to three times the shear yield
/// strain (`eps_yy = gamma / 2`).
const SHEAR: Mat = Mat {
    // gamma_y = sigma_y / (sqrt 3 G) = 4.2889e-3 (12.6); eps_yy = 1.5 gamma_y.
    peak: 1.5 * 4.2889e-3,
    ..ALUMINIUM
};

/// Formulation 12's aluminium with Ludwik hardening `sigma_y0 + k eps_p^n` (k = 500
/// MPa, n = 0.4: 270 MPa at 1 % strain, an infinite slope at first yield).
pub(super) const LUDWIK: Mat = Mat {
    flow: Flow::Ludwik { k: 500e6, n: 0.4 },
    ..ALUMINIUM
};

/// Formulation 12's aluminium without hardening.
pub(super) const PERFECT: Mat = Mat {
    flow: Flow::Perfect,
    ..ALUMINIUM
};

/// The seed paper's test material (its `E_h` convention).
pub const SEED: Mat = Mat {
    young: 68.95e9,
    yield_stress: 2e6,
    slope: 10e9,
    slope_kind: "seed-eh",
    peak: 10.0 * 2e6 / 68.95e9,
    flow: Flow::Linear,
};

impl Mat {
    /// The plastic modulus `H` the slope means, Pa (formulation 12.5).
    pub fn plastic_modulus(&self) -> f64 {
        let (e, three_g) = (self.young, 3.0 * self.young / (2.0 * (1.0 + NU)));
        match self.slope_kind {
            "tangent" => e * self.slope / (e - self.slope),
            "seed-eh" => three_g * self.slope / (three_g - self.slope),
            _ => self.slope,
        }
    }

    /// The tangent modulus of uniaxial stress after yield, Pa.
    pub fn tangent_modulus(&self) -> f64 {
        let h = self.plastic_modulus();
        self.young * h / (self.young + h)
    }

    /// The analytic uniaxial stress at the peak strain, Pa.
    pub fn peak_stress(&self) -> f64 {
        match self.flow {
            Flow::Linear => {
                self.yield_stress
                    + self.tangent_modulus() * (self.peak - self.yield_stress / self.young)
            }
            _ => self.uniaxial_stress(self.peak),
        }
    }

    /// The scene's `hardening` table.
    fn hardening_table(&self) -> String {
        self.flow.scene_table().unwrap_or_else(|| {
            format!(
                "{{ kind = \"linear\", slope = {:e}, slope_kind = \"{}\" }}",
                self.slope, self.slope_kind
            )
        })
    }
}

/// The strain path of a case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PathLoad {
    /// Uniaxial tension to the peak strain, then unloading into slight compression.
    Tension,
    /// Tension to the peak strain, then compression to minus the peak strain.
    Cycle,
    /// Pure shear (stretch along y, equal squeeze along x) to the peak strain along y.
    Shear,
}

/// One elastic-plastic case.
pub struct Case {
    /// Name.
    pub name: &'static str,
    /// 2 or 3.
    pub dim: u8,
    /// Lattice.
    pub lattice: &'static str,
    /// Size in automaton sizes.
    pub size: [usize; 3],
    /// Material and peak strain.
    pub mat: Mat,
    /// Strain path.
    pub load: PathLoad,
    /// `[specimen] surface_correction`.
    pub surface: bool,
    /// 2D in plane stress (else plane strain); the analytic uniaxial values are then
    /// those of 3D (formulation 12.5).
    pub plane_stress: bool,
}

/// The cases.
pub fn cases(quick: bool) -> Vec<Case> {
    let mut v = vec![Case {
        name: "plastic-tension-hex-pe",
        dim: 2,
        lattice: "hex",
        size: if quick { [12, 24, 1] } else { [24, 48, 1] },
        mat: ALUMINIUM,
        load: PathLoad::Tension,
        surface: false,
        plane_stress: false,
    }];
    let small2 = if quick { [12, 24, 1] } else { [24, 48, 1] };
    v.push(Case {
        name: "plastic-shear-hex-pe",
        dim: 2,
        lattice: "hex",
        size: [small2[0], small2[0], 1],
        mat: SHEAR,
        load: PathLoad::Shear,
        surface: false,
        plane_stress: false,
    });
    v.push(Case {
        name: "plastic-cycle-hex-pe",
        dim: 2,
        lattice: "hex",
        size: small2,
        mat: ALUMINIUM,
        load: PathLoad::Cycle,
        surface: false,
        plane_stress: false,
    });
    // Plane stress (formulation 6.5): the plane-stress return keeps sigma_zz = 0, so
    // uniaxial tension, shear and the cycle have the 3D analytic values.
    // The square lattice's tension too: its faces have no oblique pairs.
    let plastic_ps = [
        (
            "plastic-tension-hex-ps",
            "hex",
            PathLoad::Tension,
            ALUMINIUM,
            small2,
        ),
        (
            "plastic-shear-hex-ps",
            "hex",
            PathLoad::Shear,
            SHEAR,
            [small2[0], small2[0], 1],
        ),
        (
            "plastic-cycle-hex-ps",
            "hex",
            PathLoad::Cycle,
            ALUMINIUM,
            small2,
        ),
        (
            "plastic-tension-square-ps",
            "square",
            PathLoad::Tension,
            ALUMINIUM,
            small2,
        ),
    ];
    for (name, lattice, load, mat, size) in plastic_ps {
        v.push(Case {
            name,
            dim: 2,
            lattice,
            size,
            mat,
            load,
            surface: false,
            plane_stress: true,
        });
    }
    // Plane strain on the square lattice, against the continuum material point.
    v.push(Case {
        name: "plastic-tension-square-pe",
        dim: 2,
        lattice: "square",
        size: small2,
        mat: ALUMINIUM,
        load: PathLoad::Tension,
        surface: false,
        plane_stress: false,
    });
    // Non-linear curves, checked point by point along the flow branch.
    for (name, mat) in [
        ("plastic-ludwik-hex-ps", LUDWIK),
        ("plastic-perfect-hex-ps", PERFECT),
    ] {
        v.push(Case {
            name,
            dim: 2,
            lattice: "hex",
            size: small2,
            mat,
            load: PathLoad::Tension,
            surface: false,
            plane_stress: true,
        });
    }
    // The 3D cases need 12 automata across to meet the 2 % tolerances (at 8x16x8 the
    // yield stress is 2.7-2.8 % high: the core is two automata from the free faces,
    // and the error falls with width); they run in the full suite.
    if !quick {
        v.push(Case {
            name: "plastic-tension-fcc",
            dim: 3,
            lattice: "fcc",
            size: [12, 24, 12],
            mat: ALUMINIUM,
            load: PathLoad::Tension,
            surface: false,
            plane_stress: false,
        });
        // The other 3D lattices, and a non-linear curve in 3D.
        for (name, lattice, mat) in [
            ("plastic-tension-hcp", "hcp", ALUMINIUM),
            ("plastic-tension-sc", "sc", ALUMINIUM),
            ("plastic-ludwik-fcc", "fcc", LUDWIK),
        ] {
            v.push(Case {
                name,
                dim: 3,
                lattice,
                size: [12, 24, 12],
                mat,
                load: PathLoad::Tension,
                surface: false,
                plane_stress: false,
            });
        }
        v.push(Case {
            name: "seed-plastic-fcc",
            dim: 3,
            lattice: "fcc",
            // At 8x16x8 the yield stress comes out 2.8 % high (the core is two
            // automata from the free faces); at 12x24x12 it is within 2 %.
            size: [12, 24, 12],
            mat: SEED,
            load: PathLoad::Tension,
            surface: false,
            plane_stress: false,
        });
        v.push(Case {
            name: "plastic-shear-fcc",
            dim: 3,
            lattice: "fcc",
            size: [12, 12, 12],
            mat: SHEAR,
            load: PathLoad::Shear,
            surface: false,
            plane_stress: false,
        });
        // With the surface correction (`docs/surface-correction.md`).
        v.push(Case {
            name: "plastic-tension-fcc-surface",
            dim: 3,
            lattice: "fcc",
            size: [12, 24, 12],
            mat: ALUMINIUM,
            load: PathLoad::Tension,
            surface: true,
            plane_stress: false,
        });
        v.push(Case {
            name: "plastic-cycle-fcc",
            dim: 3,
            lattice: "fcc",
            size: [12, 24, 12],
            mat: ALUMINIUM,
            load: PathLoad::Cycle,
            surface: false,
            plane_stress: false,
        });
    }
    v
}

/// Least-squares line `(slope, intercept)` through points.
pub(super) fn fit(points: &[(f64, f64)]) -> (f64, f64) {
    let n = points.len() as f64;
    let (sx, sy) = points
        .iter()
        .fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let (mx, my) = (sx / n, sy / n);
    let (mut sxx, mut sxy) = (0.0, 0.0);
    for p in points {
        sxx += (p.0 - mx) * (p.0 - mx);
        sxy += (p.0 - mx) * (p.1 - my);
    }
    let slope = sxy / sxx;
    (slope, my - slope * mx)
}

impl Case {
    /// The scene text of the case.
    pub fn scene(&self) -> String {
        let h = self.size[1] as f64 * D;
        let m = self.mat;
        // Quasi-static: the loading to the peak takes as long as 1 % strain at
        // v / c_P = 1.5e-4 (about 60 wave transits of the specimen height).
        let v = 6e-4 * 6000.0 / 4.0 * m.peak / 0.01;
        let t_load = m.peak * h / v;
        let ramp = 0.05 * t_load;
        // Strain-rate legs `(duration, sign)` of the y stretch, and whether x is
        // squeezed at the same rate (pure shear).
        let (legs, shear): (Vec<(f64, f64)>, bool) = match self.load {
            PathLoad::Tension => {
                let t_unload = 1.6 * m.peak_stress() / m.young * h / v;
                (vec![(t_load, 1.0), (t_unload, -1.0)], false)
            }
            PathLoad::Cycle => (vec![(t_load, 1.0), (2.0 * t_load, -1.0)], false),
            PathLoad::Shear => (vec![(t_load, 1.0)], true),
        };
        // Velocity table of one end: ramps of `ramp` between the legs.
        let table = |half: f64| {
            let mut pts = vec![(0.0, 0.0)];
            let mut t = 0.0;
            for (k, &(dur, sign)) in legs.iter().enumerate() {
                // The first leg includes its start-up ramp; later legs follow a
                // reversal of two ramps.
                let (r, len) = if k == 0 {
                    (ramp, dur)
                } else {
                    (2.0 * ramp, 2.0 * ramp + dur)
                };
                pts.push((t + r, sign * half * v));
                t += len;
                pts.push((t, sign * half * v));
            }
            pts.push((t + ramp, 0.0));
            let total = t + ramp;
            let text = pts
                .iter()
                .map(|(t, v)| format!("[{t:e}, {v:e}]"))
                .collect::<Vec<_>>()
                .join(", ");
            (format!("[{text}]"), total)
        };
        let (top, total) = table(0.5);
        let (bottom, _) = table(-0.5);
        let mut ends = vec![("bottom", "y-min", 1, bottom), ("top", "y-max", 1, top)];
        if shear {
            ends.push(("left", "x-min", 0, table(0.5).0));
            ends.push(("right", "x-max", 0, table(-0.5).0));
        }
        path_scene(self, &ends, total + 0.1 * t_load)
    }

    /// Runs the case and compares with 12.5.
    pub fn run(&self, figures: &mut Vec<Figure>) -> Result<Vec<CaseResult>> {
        let m = self.mat;
        let (e_mod, sy, peak_strain) = (m.young, m.yield_stress, m.peak);
        let scene = super::case_scene(self.name, &self.scene())?;
        let start = std::time::Instant::now();
        let shear = self.load == PathLoad::Shear;
        let (curve, automata, lateral) = match self.dim {
            2 => curve(&run_case::<D2>(&scene)?, shear),
            _ => curve(&run_case::<D3>(&scene)?, shear),
        };
        let wall = start.elapsed().as_secs_f64();
        if m.flow != Flow::Linear {
            return self.flow_results(&curve, lateral.as_ref(), automata, wall, figures);
        }
        match self.load {
            PathLoad::Tension => {}
            PathLoad::Shear => return self.shear_results(&curve, automata, wall, figures),
            PathLoad::Cycle => {
                return self.cycle_results(&curve, lateral.as_ref(), automata, wall, figures)
            }
        }
        // Split into loading (up to the peak strain) and unloading.
        let k_peak = curve
            .iter()
            .enumerate()
            .max_by(|a, b| a.1 .0.partial_cmp(&b.1 .0).unwrap())
            .map(|x| x.0)
            .unwrap_or(0);
        let (load, unload) = curve.split_at(k_peak + 1);
        let eps_y = sy / e_mod;
        let elastic: Vec<_> = load
            .iter()
            .cloned()
            .filter(|p| p.0 > 0.1 * eps_y && p.0 < 0.7 * eps_y)
            .collect();
        // The hardening window of every post-yield fit: half to 0.95 of the peak strain.
        let flowing = |p: &(f64, f64)| p.0 > 0.5 * peak_strain && p.0 < 0.95 * peak_strain;
        let hardening: Vec<_> = load.iter().copied().filter(flowing).collect();
        let peak = load[k_peak];
        let unl: Vec<_> = unload
            .iter()
            .cloned()
            .filter(|p| p.1 < 0.9 * peak.1 && p.1 > 0.1 * peak.1)
            .collect();
        if elastic.len() < 3 || hardening.len() < 3 || unl.len() < 3 {
            anyhow::bail!(
                "case {}: too few points on the stress-strain curve",
                self.name
            );
        }
        let (e1, b1) = fit(&elastic);
        let (e2, b2) = fit(&hardening);
        // The same window of the core's `sigma_yy - (sigma_xx + sigma_zz) / 2` (3D): the
        // von Mises stress of the core's stress state, whatever lateral stress the
        // specimen's free faces leave in it.
        let vm_slope = lateral.map(|lat| {
            let window: Vec<_> = lat[..=k_peak].iter().copied().filter(flowing).collect();
            fit(&window).0
        });
        let (e3, b3) = fit(&unl);
        let yield_measured = e1 * (b2 - b1) / (e1 - e2) + b1;
        let et = m.tangent_modulus();
        let sigma_peak = m.peak_stress();
        // Residual strain of the unloading line at zero stress, shifted to the
        // analytic peak strain (the gauge peak differs slightly from the nominal one).
        let residual = -b3 / e3 + (peak_strain - peak.0);
        let residual_expected = peak_strain - sigma_peak / e_mod;
        let dim = self.dimension_name();
        let uniaxial = self.uniaxial_stress();
        let (e_exp, et_exp, sy_exp) = if uniaxial {
            (e_mod, et, sy)
        } else {
            // Plane strain: first yield of the in-plane uniaxial state and its elastic
            // modulus E/(1-nu^2); the post-yield slope of a continuum material point on
            // the same strain path, fitted over the same window (no closed form).
            let el = IsotropicElastic::new(e_mod, NU, 2700.0)?;
            let h = LinearHardening::with_plastic_modulus(sy, m.plastic_modulus())?;
            let reference: Vec<_> = plane_strain_uniaxial_path(el, h, peak_strain, 4000)
                .into_iter()
                .map(|p| (p.strain, p.sigma))
                .filter(flowing)
                .collect();
            (
                e_mod / (1.0 - NU * NU),
                fit(&reference).0,
                sy / (1.0 - NU + NU * NU).sqrt(),
            )
        };
        // The figure's hardening line is the 3D one; plane strain's reference bends
        // after first yield, so its figure shows the elastic line only.
        let et_line = if uniaxial { et_exp } else { f64::NAN };
        figures.push(self.figure(&curve, e_exp, sy_exp, et_line, peak.0));
        let mut out = vec![
            CaseResult::new(
                self.name,
                dim,
                self.lattice,
                "yield_stress",
                sy_exp,
                yield_measured,
                Some(0.02),
                automata,
                wall,
            ),
            CaseResult::new(
                self.name,
                dim,
                self.lattice,
                "unloading_modulus",
                e_exp,
                e3,
                Some(0.02),
                automata,
                wall,
            ),
        ];
        if uniaxial {
            out.push(CaseResult::new(
                self.name,
                dim,
                self.lattice,
                "tangent_modulus",
                et_exp,
                e2,
                Some(0.03),
                automata,
                wall,
            ));
            if let Some(slope) = vm_slope {
                out.push(CaseResult::new(
                    self.name,
                    dim,
                    self.lattice,
                    "von_mises_tangent_modulus",
                    et_exp,
                    slope,
                    Some(0.03),
                    automata,
                    wall,
                ));
            }
            out.push(CaseResult::new(
                self.name,
                dim,
                self.lattice,
                "residual_strain",
                residual_expected,
                residual,
                Some(0.03),
                automata,
                wall,
            ));
        } else {
            out.push(CaseResult::new(
                self.name,
                dim,
                self.lattice,
                "tangent_modulus",
                et_exp,
                e2,
                Some(0.03),
                automata,
                wall,
            ));
        }
        Ok(out)
    }
}

impl Case {
    /// The measured curve against the analytic one: elastic line to first yield, the
    /// hardening line to the measured peak strain (3D), the elastic unloading line
    /// (3D); plane strain has no closed form after yield and shows the elastic line.
    fn figure(&self, curve: &Curve, e: f64, sy: f64, et: f64, eps_peak: f64) -> Figure {
        let eps_y = sy / e;
        let eps_min = curve.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        let eps_end = curve.last().map_or(0.0, |p| p.0);
        let analytic = if et.is_finite() {
            let s_peak = sy + et * (eps_peak - eps_y);
            vec![
                (0.0, 0.0),
                (eps_y, sy),
                (eps_peak, s_peak),
                (eps_end.max(eps_min), s_peak - e * (eps_peak - eps_end)),
            ]
        } else {
            vec![(0.0, 0.0), (eps_y, sy)]
        };
        Figure {
            case: self.name.into(),
            x: "gauge strain eps_yy".into(),
            y: "core stress sigma_yy".into(),
            measured_label: format!("MCA, {} automata", self.lattice),
            measured: curve.clone(),
            analytic_label: "analytic (formulation 12.5)".into(),
            analytic,
        }
    }
}

/// A box of `case.size` automata of the case's material, end groups driven along their
/// axis by velocity tables `(name, side, axis, table)`, gauge planes at a quarter and
/// three quarters of each driven axis (measures `eps` along y, `epsx` along x), and the
/// core's average stress (`sig` = yy, `sigx` = xx).
fn path_scene(case: &Case, ends: &[(&str, &str, usize, String)], duration: f64) -> String {
    let dim = case.dim as usize;
    let m = case.mat;
    let ext: Vec<f64> = (0..dim).map(|k| case.size[k] as f64 * D).collect();
    let vec_s = |v: &[f64]| {
        v.iter()
            .map(|c| format!("{c:e}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let quarter: Vec<f64> = ext.iter().map(|e| 0.25 * e).collect();
    let three: Vec<f64> = ext.iter().map(|e| 0.75 * e).collect();
    // A plane of automata across the gauge region at `frac` of axis `ax`.
    let plane = |ax: usize, frac: f64| {
        let (mut lo, mut hi) = (quarter.clone(), three.clone());
        lo[ax] = frac * ext[ax] - 0.5 * D;
        hi[ax] = frac * ext[ax] + 0.5 * D;
        format!(
            "shape = {{ type = \"box\", lo = [{}], hi = [{}] }}",
            vec_s(&lo),
            vec_s(&hi)
        )
    };
    let mode = match (dim, case.plane_stress) {
        (2, true) => "mode = \"plane-stress\"\n",
        (2, false) => "mode = \"plane-strain\"\n",
        _ => "",
    };
    let mut t = format!(
        "[scene]\nname = \"{}\"\ndimension = {dim}\n{mode}\n\
         [[material]]\nname = \"al\"\nyoung = {:e}\npoisson = {NU}\ndensity = 2700.0\n\
         yield_stress = {:e}\n\
         hardening = {}\n\n\
         [lattice]\nkind = \"{}\"\nspacing = {D:e}\n\n\
         [specimen]\nshape = {{ type = \"box\", lo = [{}], hi = [{}] }}\n\
         surface_correction = {}\n\n\
         [[group]]\nname = \"core\"\nshape = {{ type = \"box\", lo = [{}], hi = [{}] }}\n\n",
        case.name,
        m.young,
        m.yield_stress,
        m.hardening_table(),
        case.lattice,
        vec!["0.0"; dim].join(", "),
        vec_s(&ext),
        case.surface,
        vec_s(&quarter),
        vec_s(&three),
    );
    let axes: Vec<usize> = {
        let mut a: Vec<usize> = ends.iter().map(|e| e.2).collect();
        a.dedup();
        a
    };
    for &ax in &axes {
        let n = ["x", "y", "z"][ax];
        t += &format!(
            "[[group]]\nname = \"g{n}lo\"\n{}\n\n[[group]]\nname = \"g{n}hi\"\n{}\n\n",
            plane(ax, 0.25),
            plane(ax, 0.75)
        );
        let (eps, sig, comp) = if ax == 1 {
            ("eps", "sig", "yy")
        } else {
            ("epsx", "sigx", "xx")
        };
        t += &format!(
            "[[measure]]\nkind = \"strain\"\nname = \"{eps}\"\ngroups = [\"g{n}lo\", \"g{n}hi\"]\n\
             axis = \"{n}\"\n\n[[measure]]\nkind = \"group-stress\"\nname = \"{sig}\"\n\
             group = \"core\"\ncomponent = \"{comp}\"\n\n"
        );
    }
    // Uniaxial paths in 3D: the core's lateral stresses (`latx`, `latz`), for the von
    // Mises stress of its stress state.
    if dim == 3 && case.load != PathLoad::Shear {
        for (name, comp) in [("latx", "xx"), ("latz", "zz")] {
            t += &format!(
                "[[measure]]\nkind = \"group-stress\"\nname = \"{name}\"\n\
                 group = \"core\"\ncomponent = \"{comp}\"\n\n"
            );
        }
    }
    for (name, side, ax, table) in ends {
        let comps: Vec<String> = (0..dim)
            .map(|k| {
                if k == *ax {
                    table.clone()
                } else {
                    "\"free\"".into()
                }
            })
            .collect();
        t += &format!(
            "[[group]]\nname = \"{name}\"\nside = \"{side}\"\n\n\
             [[boundary]]\ngroup = \"{name}\"\nvelocity = [{}]\n\n",
            comps.join(", ")
        );
    }
    t += &format!(
        "[run]\nduration = {duration:e}\ndamping = {{ local = 0.3 }}\n\n[output]\nevery = 20\n"
    );
    t
}

/// Strain (1) against stress (Pa).
pub(super) type Curve = Vec<(f64, f64)>;

/// The gauge curve: `(eps_yy, sigma_yy)`, or for pure shear the engineering shear
/// strain and the shear stress `(eps_yy - eps_xx, (sigma_yy - sigma_xx) / 2)`; the
/// automata; and, where the lateral stresses are measured (3D tension and cycle), the
/// curve of
/// `(eps_yy, sigma_yy - (sigma_xx + sigma_zz) / 2)`.
fn curve<Dm: mca_core::math::Dim>(
    (built, report): &(Built<Dm>, RunReport),
    shear: bool,
) -> (Curve, usize, Option<Curve>) {
    let s = &report.series;
    let col = |n: &str| s.column(n).unwrap_or(0);
    let (ke, ks, kex, ksx) = (col("eps"), col("sig"), col("epsx"), col("sigx"));
    let points = s.rows.iter().map(|r| {
        if shear {
            (r[ke] - r[kex], 0.5 * (r[ks] - r[ksx]))
        } else {
            (r[ke], r[ks])
        }
    });
    let lateral = s.column("latx").zip(s.column("latz")).map(|(kx, kz)| {
        s.rows
            .iter()
            .map(|r| (r[ke], r[ks] - 0.5 * (r[kx] + r[kz])))
            .collect()
    });
    (points.collect(), built.packing.len(), lateral)
}

fn run_case<Dm: SceneDim>(scene: &Scene) -> Result<(Built<Dm>, RunReport)> {
    let b = build::<Dm>(scene)?;
    let mut s = runner::solver(&b, plastic_model(&b)?, Never)?;
    let opts = RunOptions {
        out: None,
        quiet: true,
        log_every: None,
        ..Default::default()
    };
    let report = runner::run(&b, &mut s, scene.output.every, &opts)?;
    Ok((b, report))
}
