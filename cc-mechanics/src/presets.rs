//! Named robots: the dissertation's origami modules, the SoRoSim spring-steel rod and
//! tdcr-modeling's benchmark robot.
//!
//! | preset | constructor | source |
//! | --- | --- | --- |
//! | `origami-gen1` | [`ElasticRobot::origami_gen1`] | one first-generation module, Table 2.2, Fig. 2.7 |
//! | `origami-gen2` | [`ElasticRobot::origami_gen2`] | one second-generation module, Table 3.1 |
//! | `origami-arm` | [`ElasticRobot::origami_arm`] | three gen-2 modules (the default robot) |
//! | `spring-steel-rod` | [`ElasticRobot::spring_steel_rod`] | the passive rod of the SoRoSim data |
//! | `tdcr-benchmark` | [`ElasticRobot::tdcr_benchmark`] | Rao et al. 2021's two-segment robot |
//!
//! # Origami modules: what was measured and what is derived
//! The modules are modelled as uniform rods of their *uncompressed* length `L` (the tendons
//! compress them), with stiffnesses per unit length from the measured spring rates:
//!
//! | quantity | gen 1 (Table 2.2) | gen 2 (Table 3.1) | how |
//! | --- | --- | --- | --- |
//! | `L` | 0.065 m | 0.18 m | uncompressed length |
//! | axial rate `k_a` | 7.482 N/cm = 748.2 N/m | 261.25 N/m | Table; text of 3.2 says N/mm, see below |
//! | `EA = k_a L` | 48.63 N | 47.03 N | |
//! | torsional rate `k_t` | 7.311 N m/rad | 0.448 N m/deg = 25.67 N m/rad | Table |
//! | `GJ = k_t L` | 0.4752 N m² | 4.620 N m² | |
//! | `EI` | 0.1672 N m² | 0.2111 N m² | Fig. 2.7, below |
//! | `GA` | 34.6 N | 257 N | thin-tube relation, below |
//! | body mass, distributed | 39.1 g | 48.0 g | Table 3.1's "origami body"; gen 1 pro rata |
//! | lumped at the module base | 70.9 g | 87.0 g | motors, board, wires |
//!
//! * **Axial units.** Table 3.1 gives 261.25 N/m, the text N/mm. N/m is right: with it, the
//!   module's 10 cm stroke takes 26 N of tendon force in all, the same as gen 1's 3.5 cm
//!   stroke on 748.2 N/m (26 N) and what three 88 N mm motors on 3.5 mm spools deliver
//!   (25 N each); N/mm would need 26 kN.
//! * **Bending, gen 1 (Fig. 2.7(a)).** The passive module, cables locked, loaded as a
//!   horizontal cantilever, tilts its end plate by 0.0020, 0.0040 and 0.0065 deg/g at 4, 5
//!   and 6 cm. A cantilever with a tip force `P` tilts its end by `θ = P L² / (2 EI)`, so each
//!   slope gives `EI = L² / (2 θ/P)`: 0.225, 0.176 and 0.156 N m² (the module stiffens as it
//!   is compressed). The least-squares fit of `θ/P = L²/(2 EI)` to the three slopes gives
//!   [`ORIGAMI_GEN1_BENDING_STIFFNESS`] = 0.1672 N m² ([`bending_stiffness_from_fig_2_7`]).
//!   The text's "6.38° under 1 kg when fully extended" is the 6 cm slope (0.0065 deg/g ≈
//!   6.4°/kg), i.e. 0.159 N m², inside that spread.
//! * **Bending, gen 2.** Not measured. Same film and fold pattern, so the ratio
//!   `EI / (EA R²)` of gen 1 is kept (for a thin tube it is 1/2; the measured gen-1 ratio,
//!   2.8, includes the locked cables): `EI₂ = EI₁ (EA₂/EA₁) (R₂/R₁)²` with `R` = 4.0 and
//!   3.5 cm.
//! * **What Fig. 2.7 measured, and what it implies for a tension-driven model.** The cables
//!   were *locked*: the module was a truss of a compressible body and three fixed-length
//!   tendons, much stiffer in bending than the body alone. With that stiffness as the body's
//!   own `EI`, a module held by tensions can bend only `θ ≤ Στ L r / (2 EI)` before a tendon
//!   would have to push (`Στ = EA (1 − s/L)` is all the compression there is): 0.18 rad at
//!   14 cm and 0.27 rad at 12 cm for gen 2, where the kinematic presets allow 95.5°. Reaching
//!   Table 3.1's 95.5° at the `(l_max, l_min, l_min)` corner (two tendons pulling, s = 11.3 cm)
//!   takes `EI ≈ 0.038 N m²` (gen 1's 38.2°: 0.030 N m²). The presets keep the measured
//!   (locked-cable) values, as the issue asks; for tension-driven studies over the full
//!   workspace, set `stiffness.bending_x`/`bending_y` to the workspace value. The same
//!   stiffness makes an *upright* three-module arm under tension control buckle under
//!   `π² EI / 4L² ≈ 1.6 N` at its tip (0.16 kg): the `payload` example hangs the arm.
//! * **Shear.** Not measured. For a thin tube `J = 2I` and the shear area is about `A/2`, so
//!   `GA = (GJ / 2EI) · EA / 2` (the ratio `G/E` read off the measured torsion and bending).
//!   Shear hardly matters at these slendernesses; the value keeps the model honest.
//! * **Mass.** Table 3.1 splits gen 2's 135 g: 48 g origami body (distributed), 87 g motors,
//!   board and wires, lumped at the module's base (where the next module's board sits on
//!   the connector). Gen 1's 110 g is split in the same proportion.
//! * **Tendons** run along the body's edges at the body radius (4.0 / 3.5 cm, as in
//!   [`cc_kinematics::presets`]), at 90°, 210°, 330°, each ending at its own module's top
//!   plate: a continuous routing, see the crate docs for how this departs from the kinematic
//!   presets' straight chords.
//! * **Connector:** [`cc_kinematics::presets::MODULE_CONNECTOR_LENGTH`] (10 mm, assumed there).
//!
//! # The SoRoSim rod and the tdcr benchmark
//! Both from their sources' own numbers (see the constructors); the tdcr benchmark's disk
//! masses (0.2 g each, 10 per segment) are smeared into the mass per length, and its disk
//! radius, which the benchmark does not give, is taken as the 10 mm pitch radius (only the
//! "tendon outside the body" check uses it). tdcr-modeling runs it without gravity.

use cc_kinematics::presets::MODULE_CONNECTOR_LENGTH;
use cc_kinematics::{DEFAULT_TENDON_ANGLES, Pose, Real, Vec3, math::z_offset};
use std::f64::consts::PI;

use crate::load::{LoadCase, PointWrench};
use crate::material::{CrossSection, Material, Stiffness};
use crate::robot::{ElasticRobot, ElasticRobotDescription, ElasticSection, TendonRoute};

/// Names accepted by [`ElasticRobot::preset`].
pub const PRESET_NAMES: [&str; 5] = [
    "origami-gen1",
    "origami-gen2",
    "origami-arm",
    "spring-steel-rod",
    "tdcr-benchmark",
];

/// Fig. 2.7(a): module length (m) and end-plate tilt per added mass (deg/g), passive module.
pub const FIG_2_7_SLOPES: [(Real, Real); 3] = [(0.04, 0.0020), (0.05, 0.0040), (0.06, 0.0065)];

/// Gravity the dissertation uses to turn grams into newtons, m/s².
const DISSERTATION_G: Real = 9.81;

/// Least-squares `EI` (N m²) of `θ/P = L²/(2 EI)` over [`FIG_2_7_SLOPES`]:
/// `1/(2 EI) = Σ L² y / Σ L⁴` with `y = θ/P` in rad/N.
pub fn bending_stiffness_from_fig_2_7() -> Real {
    let (mut num, mut den) = (0.0, 0.0);
    for (l, slope) in FIG_2_7_SLOPES {
        let y = slope.to_radians() / (1e-3 * DISSERTATION_G);
        num += l * l * y;
        den += l.powi(4);
    }
    den / (2.0 * num)
}

/// [`bending_stiffness_from_fig_2_7`], N m² (rounded to 4 digits).
pub const ORIGAMI_GEN1_BENDING_STIFFNESS: Real = 0.1672;

/// Table 2.2 and Fig. 2.7, per unit length (see the module docs).
const GEN1: OrigamiModule = OrigamiModule {
    length: 0.065,
    radius: 0.035,
    axial_rate: 748.2,
    torsion_rate: 7.311,
    bending: ORIGAMI_GEN1_BENDING_STIFFNESS,
    mass: 0.110,
    body_mass_fraction: 48.0 / 135.0,
};

/// Table 3.1; bending scaled from gen 1.
const GEN2: OrigamiModule = OrigamiModule {
    length: 0.18,
    radius: 0.04,
    axial_rate: 261.25,
    torsion_rate: 0.448 * 180.0 / PI,
    bending: Real::NAN, // derived in `section()`
    mass: 0.135,
    body_mass_fraction: 48.0 / 135.0,
};

struct OrigamiModule {
    length: Real,
    radius: Real,
    /// N/m.
    axial_rate: Real,
    /// N m/rad.
    torsion_rate: Real,
    /// N m².
    bending: Real,
    /// kg.
    mass: Real,
    body_mass_fraction: Real,
}

impl OrigamiModule {
    fn axial(&self) -> Real {
        self.axial_rate * self.length
    }

    fn section(&self) -> ElasticSection {
        let ea = self.axial();
        let bending = if self.bending.is_nan() {
            ORIGAMI_GEN1_BENDING_STIFFNESS
                * (ea / GEN1.axial())
                * (self.radius / GEN1.radius).powi(2)
        } else {
            self.bending
        };
        let gj = self.torsion_rate * self.length;
        let ga = gj / (2.0 * bending) * ea * 0.5;
        ElasticSection {
            length: self.length,
            stiffness: Stiffness {
                shear_x: ga,
                shear_y: ga,
                axial: ea,
                bending_x: bending,
                bending_y: bending,
                torsion: gj,
            },
            mass_per_length: self.mass * self.body_mass_fraction / self.length,
            base_mass: self.mass * (1.0 - self.body_mass_fraction),
            precurvature: [0.0; 3],
            body_radius: self.radius,
            connector: z_offset(MODULE_CONNECTOR_LENGTH),
        }
    }
}

impl ElasticSection {
    /// A first-generation origami module (Table 2.2, Fig. 2.7; see [`crate::presets`]).
    pub fn origami_gen1() -> Self {
        GEN1.section()
    }

    /// A second-generation origami module (Table 3.1; see [`crate::presets`]).
    pub fn origami_gen2() -> Self {
        GEN2.section()
    }

    /// A uniform passive rod of `length` (m) from a material and cross-section, with
    /// `body_radius` (m) its outer radius and no connector.
    pub fn rod(
        length: Real,
        material: &Material,
        section: &CrossSection,
        body_radius: Real,
    ) -> Self {
        Self {
            length,
            stiffness: Stiffness::from_material(material, section),
            mass_per_length: material.density * section.area,
            base_mass: 0.0,
            precurvature: [0.0; 3],
            body_radius,
            connector: Pose::identity(),
        }
    }
}

fn build(name: &str, sections: Vec<ElasticSection>, tendons: Vec<TendonRoute>) -> ElasticRobot {
    ElasticRobot::new(ElasticRobotDescription {
        name: Some(name.to_owned()),
        base: Pose::identity(),
        sections,
        tendons,
    })
    // Presets are fixed data, validated by the test suite; a failure here is a bug in this file.
    .unwrap_or_else(|e| unreachable!("preset {name} is invalid: {e}"))
}

/// Three tendons at eq. 2.4's angles ending in `section`.
fn module_tendons(radius: Real, section: usize) -> Vec<TendonRoute> {
    DEFAULT_TENDON_ANGLES
        .iter()
        .map(|&a| TendonRoute::straight(radius, a, section, section))
        .collect()
}

impl ElasticRobot {
    /// One first-generation module (`origami-gen1`), three tendons.
    pub fn origami_gen1() -> Self {
        build(
            "origami-gen1",
            vec![ElasticSection::origami_gen1()],
            module_tendons(GEN1.radius, 0),
        )
    }

    /// One second-generation module (`origami-gen2`), three tendons.
    pub fn origami_gen2() -> Self {
        build(
            "origami-gen2",
            vec![ElasticSection::origami_gen2()],
            module_tendons(GEN2.radius, 0),
        )
    }

    /// Three second-generation modules in series (`origami-arm`, the default robot), nine
    /// tendons: three per module, module 1 first, each ending at its own top plate.
    pub fn origami_arm() -> Self {
        let tendons = (0..3)
            .flat_map(|k| module_tendons(GEN2.radius, k))
            .collect();
        build(
            "origami-arm",
            vec![ElasticSection::origami_gen2(); 3],
            tendons,
        )
    }

    /// The SoRoSim spring-steel rod (`spring-steel-rod`): 0.6 m, radius 0.8 mm, E = 200 GPa,
    /// ν = 0.33, ρ = 7870 kg/m³, clamped at the base frame, along `+z` unloaded (the SoRoSim
    /// file's frame has it along `+x`: see [`crate::sorosim`]).
    pub fn spring_steel_rod() -> Self {
        let r = 0.8e-3;
        build(
            "spring-steel-rod",
            vec![ElasticSection::rod(
                0.6,
                &Material::spring_steel(),
                &CrossSection::solid_circle(r),
                r,
            )],
            Vec::new(),
        )
    }

    /// A passive rod of `length` (m), clamped at the origin along `+z`: the `cctk statics`
    /// request's `"rod"`.
    ///
    /// # Errors
    /// [`crate::MechanicsError::Parameter`] for a bad length, radius or material.
    pub fn passive_rod(
        length: Real,
        radius: Real,
        material: &Material,
    ) -> Result<Self, crate::MechanicsError> {
        material.validate().map_err(|e| e.within("material"))?;
        Self::new(ElasticRobotDescription {
            name: None,
            base: Pose::identity(),
            sections: vec![ElasticSection::rod(
                length,
                material,
                &CrossSection::solid_circle(radius),
                radius,
            )],
            tendons: Vec::new(),
        })
    }

    /// tdcr-modeling's benchmark robot (`tdcr-benchmark`, Rao, Peyron, Lilge & Burgner-Kahrs,
    /// Frontiers in Robotics and AI 2021): two 0.2 m segments of a nitinol-like backbone
    /// (E = 54 GPa, ν = 0.3, radius 0.7 mm), 10 disks per segment, tendons at 10 mm pitch
    /// radius at 90°, −30°, 210° in both segments; tendons 0–2 end at 0.2 m, tendons 3–5 run
    /// from the base through segment 1 to the tip. Base at the origin, backbone along `+z`,
    /// hole angles from `+x` about `+z`. Mass: 0.0115 kg/m backbone plus the disks' 0.2 g
    /// each (0.010 kg/m), for runs with gravity; the benchmark runs without.
    pub fn tdcr_benchmark() -> Self {
        let material = Material::nitinol_like();
        let cs = CrossSection::solid_circle(0.7e-3);
        let pitch = 0.010;
        let mut sec = ElasticSection::rod(0.2, &material, &cs, pitch);
        sec.mass_per_length = 0.0115 + 10.0 * 0.2e-3 / 0.2;
        let angles = [PI / 2.0, -PI / 6.0, 7.0 * PI / 6.0];
        let mut tendons: Vec<TendonRoute> = angles
            .iter()
            .map(|&a| TendonRoute::straight(pitch, a, 0, 0))
            .collect();
        tendons.extend(
            angles
                .iter()
                .map(|&a| TendonRoute::straight(pitch, a, 0, 1)),
        );
        build("tdcr-benchmark", vec![sec.clone(), sec], tendons)
    }

    /// A preset by name (see [`PRESET_NAMES`]).
    pub fn preset(name: &str) -> Option<Self> {
        match name {
            "origami-gen1" => Some(Self::origami_gen1()),
            "origami-gen2" => Some(Self::origami_gen2()),
            "origami-arm" => Some(Self::origami_arm()),
            "spring-steel-rod" => Some(Self::spring_steel_rod()),
            "tdcr-benchmark" => Some(Self::tdcr_benchmark()),
            _ => None,
        }
    }
}

/// Step `k` of a smooth tension trajectory for [`ElasticRobot::tdcr_benchmark`]: tensions
/// (N) on tendons 0, 1 and 3 following sines with a period of 1000 steps, 1.5 N on tendon 5,
/// and a constant tip force of (0.2, 0, −0.1) N in the base frame. The warm-start load of
/// the `mechanics/` benches, the warm-start study of `cc_toolkit::reproduce::mechanics` and
/// the warm-step tests: each step moves the tensions by at most 2π · 2.5 / 1000 ≈ 16 mN, a
/// slowly changing load as a control loop sees it.
pub fn benchmark_trajectory(k: usize) -> LoadCase {
    let t = std::f64::consts::TAU * (k % 1000) as Real / 1000.0;
    LoadCase::tensions(&[
        2.5 + 2.5 * t.sin(),
        2.5 + 2.5 * (t + 2.0).sin(),
        0.0,
        1.0 + t.cos(),
        0.0,
        1.5,
    ])
    .with_wrench(PointWrench::at_tip(
        Vec3::new(0.2, 0.0, -0.1),
        Vec3::zeros(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fig_2_7_fit_and_per_slope_values() {
        let ei = bending_stiffness_from_fig_2_7();
        assert!((ei - ORIGAMI_GEN1_BENDING_STIFFNESS).abs() < 5e-5, "{ei}");
        let per: Vec<Real> = FIG_2_7_SLOPES
            .iter()
            .map(|(l, k)| l * l / (2.0 * k.to_radians() / (1e-3 * DISSERTATION_G)))
            .collect();
        for (got, want) in per.iter().zip([0.2248, 0.1757, 0.1556]) {
            assert!((got - want).abs() < 1e-4, "{got} vs {want}");
        }
    }

    #[test]
    fn origami_stiffnesses_are_the_documented_ones() {
        let g1 = ElasticSection::origami_gen1();
        let g2 = ElasticSection::origami_gen2();
        let close = |a: Real, b: Real, tol: Real| assert!((a - b).abs() <= tol, "{a} vs {b}");
        close(g1.stiffness.axial, 48.633, 1e-3);
        close(g1.stiffness.torsion, 0.475215, 1e-6);
        close(g2.stiffness.axial, 47.025, 1e-3);
        close(g2.stiffness.torsion, 4.6203, 1e-3);
        close(g2.stiffness.bending_x, 0.2111, 1e-4);
        close(g2.stiffness.shear_x, 257.3, 0.5);
        close(g1.stiffness.shear_x, 34.6, 0.1);
        close(g2.mass_per_length * g2.length + g2.base_mass, 0.135, 1e-12);
        close(g2.base_mass, 0.087, 1e-12);
    }

    #[test]
    fn every_preset_builds_and_is_named() {
        for name in PRESET_NAMES {
            let r = ElasticRobot::preset(name).unwrap();
            assert_eq!(r.name(), Some(name));
        }
        assert!(ElasticRobot::preset("nope").is_none());
        assert_eq!(ElasticRobot::tdcr_benchmark().tendon_count(), 6);
        assert_eq!(ElasticRobot::origami_arm().tendon_count(), 9);
    }
}
