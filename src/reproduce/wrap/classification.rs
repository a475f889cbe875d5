//! The linear SVM trained on simulated wraps and tested on held-out objects and on the real
//! objects' sizes (Tables 5.1 and 5.2).

use super::{
    COMMAND, PrintedRow, TABLE_5_1, TABLE_5_2, arm, dimension, dissertation_objects, right,
};
use crate::reproduce::report::{Options, Result, Section, ensure, timing};
use cc_kinematics::{Real, Robot};
use cc_planning::classify::{
    Confusion, Perturbation, ShapeClassifier, SvmSettings, WrapDatasetSettings, simulate_dataset,
    trial,
};
use cc_planning::objects::ObjectFamilies;
use cc_planning::{ObjectClass, ObjectSpec, WrapMode, WrapObject};
use rand::SeedableRng;
use std::f64::consts::PI;
use std::time::{Duration, Instant};

/// How the classification study runs. [`Default`] is the configuration of `RESULTS.md`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ClassificationSettings {
    /// Training objects per draw: `train_scale` × (10 bottles, 10 boxes, 6 teapots), the
    /// dissertation's set for 1. Default 1.
    pub train_scale: usize,
    /// Held-out test objects per class and draw. Default 50.
    pub test_per_class: usize,
    /// Independent draws of training and test objects (draw `k` from seeds `1 + 10 k` and
    /// `2 + 10 k`): one draw's accuracy moves by several points with the seed. Default 3.
    pub draws: usize,
}

impl Default for ClassificationSettings {
    fn default() -> Self {
        Self {
            train_scale: 1,
            test_per_class: 50,
            draws: 3,
        }
    }
}

/// One configuration of the classification: wrap mode and object orientation.
#[derive(Clone, Debug)]
pub struct ClassifierRun {
    /// Planar (3-section arm, one wrap) or spatial (4-section arm, three wraps).
    pub mode: WrapMode,
    /// Whether the objects turn freely about their vertical axis (training and test), or
    /// stand in the default orientation.
    pub any_orientation: bool,
    /// Held-out accuracy of every draw.
    pub accuracies: Vec<Real>,
    /// The confusion matrix of the first draw.
    pub confusion: Confusion,
}

impl ClassifierRun {
    /// Mean held-out accuracy over the draws.
    pub fn mean(&self) -> Real {
        self.accuracies.iter().sum::<Real>() / self.accuracies.len().max(1) as Real
    }

    /// Lowest and highest held-out accuracy over the draws.
    pub fn range(&self) -> (Real, Real) {
        let a = self.accuracies.iter().copied();
        (
            a.clone().fold(Real::INFINITY, Real::min),
            a.fold(Real::NEG_INFINITY, Real::max),
        )
    }

    fn label(&self) -> String {
        format!(
            "{}, {}",
            match self.mode {
                WrapMode::Planar => "planar, 1 wrap, 3-section arm",
                WrapMode::Spatial => "spatial, 3 wraps, 4-section arm",
            },
            if self.any_orientation {
                "any orientation"
            } else {
                "default orientation"
            }
        )
    }
}

/// A real object classified by the first draw's model (default orientation).
#[derive(Clone, Debug)]
pub struct RealObject {
    /// Its name in [`dissertation_objects`].
    pub name: &'static str,
    /// Its shape and size.
    pub spec: ObjectSpec,
    /// Average configurations of its wraps.
    pub configurations: Real,
    /// The prediction.
    pub prediction: ObjectClass,
    /// Its probability.
    pub probability: Real,
}

impl RealObject {
    /// Whether the prediction is the object's class.
    pub fn right(&self) -> bool {
        self.spec.class() == self.prediction
    }
}

/// Tables 5.1 and 5.2: the SVM trained in simulation, tested on held-out objects and on the
/// real objects' sizes.
#[derive(Clone, Debug)]
pub struct Classification {
    /// The settings it ran with.
    pub settings: ClassificationSettings,
    /// Planar and spatial, default and any orientation, in that order.
    pub runs: Vec<ClassifierRun>,
    /// The real objects, one planar wrap each (Table 5.1's setting).
    pub planar_objects: Vec<RealObject>,
    /// The real objects, three spatial wraps each (Table 5.2's setting).
    pub spatial_objects: Vec<RealObject>,
    /// Wall-clock time of the whole study (machine-dependent).
    pub time: Duration,
}

/// Training disturbances: 5 mm and 0.1 rad of object pose noise, plus a uniform yaw of
/// `±spread`.
fn training_noise(spread: Real) -> Perturbation {
    Perturbation {
        position: 0.005,
        yaw: 0.1,
        yaw_spread: spread,
        ..Perturbation::none()
    }
}

/// Test disturbances: [`Perturbation::evaluation`] (5 mm / 5° on the object, 10 % missed
/// touches, 1 mm / 1° on the measured shape), plus a uniform yaw of `±spread`.
fn test_noise(spread: Real) -> Perturbation {
    Perturbation {
        yaw_spread: spread,
        ..Perturbation::evaluation()
    }
}

impl Classification {
    /// Runs the study with `settings`: for every mode and orientation and every draw, trains
    /// on simulated wraps and tests on held-out objects; the first draw's default-orientation
    /// models also classify the real objects (wrapped with the test disturbances, seed 3).
    ///
    /// # Errors
    /// Invalid settings (no training objects, tests or draws), or a failed trial or fit.
    pub fn run(settings: ClassificationSettings) -> Result<Self> {
        ensure(
            settings.train_scale > 0 && settings.test_per_class > 0 && settings.draws > 0,
            || format!("{settings:?}: every count must be at least 1"),
        )?;
        let start = Instant::now();
        let mut runs = Vec::new();
        let mut planar_objects = Vec::new();
        let mut spatial_objects = Vec::new();
        for mode in [WrapMode::Planar, WrapMode::Spatial] {
            let (robot, dataset) = arm(mode);
            for any_orientation in [false, true] {
                let mut accuracies = Vec::with_capacity(settings.draws);
                let mut first = None;
                for k in 0..settings.draws as u64 {
                    let (confusion, model) = draw(&settings, &robot, &dataset, any_orientation, k)?;
                    accuracies.push(confusion.accuracy());
                    first.get_or_insert((confusion, model));
                }
                let Some((confusion, model)) = first else {
                    return Err("no draw ran".into());
                };
                if !any_orientation {
                    let objects = classify_real_objects(&robot, &dataset, &model)?;
                    match mode {
                        WrapMode::Planar => planar_objects = objects,
                        WrapMode::Spatial => spatial_objects = objects,
                    }
                }
                runs.push(ClassifierRun {
                    mode,
                    any_orientation,
                    accuracies,
                    confusion,
                });
            }
        }
        Ok(Self {
            settings,
            runs,
            planar_objects,
            spatial_objects,
            time: start.elapsed(),
        })
    }

    /// The run of `mode` and orientation.
    pub fn run_of(&self, mode: WrapMode, any_orientation: bool) -> Option<&ClassifierRun> {
        self.runs
            .iter()
            .find(|r| r.mode == mode && r.any_orientation == any_orientation)
    }

    /// Checks the claims, renders the section: the accuracy table, the confusion matrices
    /// and the real objects beside Tables 5.1 and 5.2.
    ///
    /// # Errors
    /// A claim does not hold.
    pub fn section(&self) -> Result<Section> {
        let claims = self.check()?;
        let mut s = Section::new(
            "Shape classification from simulated wraps (Tables 5.1–5.2)",
            COMMAND,
        );
        self.summary(&mut s, &claims);
        self.confusions(&mut s);
        self.real_objects(&mut s, &claims);
        Ok(s)
    }

    /// Checks what the section claims, and returns the counts it prints.
    fn check(&self) -> Result<Claims> {
        let get = |mode, any| {
            self.run_of(mode, any)
                .ok_or_else(|| format!("no {mode:?} run (any orientation: {any})"))
        };
        let (planar, spatial) = (
            get(WrapMode::Planar, false)?,
            get(WrapMode::Spatial, false)?,
        );
        let (planar_any, spatial_any) =
            (get(WrapMode::Planar, true)?, get(WrapMode::Spatial, true)?);
        for r in &self.runs {
            // The dissertation's yardstick: more than twice a random guess (1/3).
            ensure(r.mean() > 2.0 / 3.0, || {
                format!(
                    "{}: mean accuracy {} is not twice chance",
                    r.label(),
                    r.mean()
                )
            })?;
        }
        ensure(planar.mean() >= 0.8 && spatial.mean() >= 0.9, || {
            format!(
                "default orientation: planar {} (claimed ≥ 0.8), spatial {} (claimed ≥ 0.9)",
                planar.mean(),
                spatial.mean()
            )
        })?;
        ensure(
            spatial.mean() > planar.mean() && spatial_any.mean() > planar_any.mean(),
            || "three spatial wraps do not beat one planar wrap".into(),
        )?;
        ensure(
            planar.mean() > planar_any.mean() && spatial.mean() > spatial_any.mean(),
            || "objects in any orientation are not harder than in the default one".into(),
        )?;
        let (bottle, teapot) = (ObjectClass::Bottle.index(), ObjectClass::Teapot.index());
        let c = &planar.confusion.counts;
        let confused = c[bottle][teapot] + c[teapot][bottle];
        let errors: usize = (0..3)
            .flat_map(|t| (0..3).filter(move |&p| p != t).map(move |p| (t, p)))
            .map(|(t, p)| c[t][p])
            .sum();
        ensure(2 * confused > errors, || {
            format!(
                "planar, default orientation: {confused} of {errors} errors are between \
                 bottles and teapots, not most"
            )
        })?;
        let planar_table: Vec<&RealObject> = self
            .planar_objects
            .iter()
            .filter(|o| TABLE_5_1.iter().any(|r| r.object == o.name))
            .collect();
        let planar_right = planar_table.iter().filter(|o| o.right()).count();
        let spatial_right = self.spatial_objects.iter().filter(|o| o.right()).count();
        ensure(
            planar_right >= right(&TABLE_5_1) && spatial_right >= right(&TABLE_5_2),
            || {
                format!(
                    "real objects right: planar {planar_right} of {} (dissertation {}), \
                     spatial {spatial_right} of {} (dissertation {})",
                    planar_table.len(),
                    right(&TABLE_5_1),
                    self.spatial_objects.len(),
                    right(&TABLE_5_2)
                )
            },
        )?;
        Ok(Claims {
            confused,
            errors,
            planar_listed: planar_table.len(),
            planar_right,
            spatial_right,
        })
    }

    /// The setting and the held-out accuracies.
    fn summary(&self, s: &mut Section, claims: &Claims) {
        let Claims {
            confused, errors, ..
        } = claims;
        let st = &self.settings;
        let counts = [10 * st.train_scale, 10 * st.train_scale, 6 * st.train_scale];
        s.line(format!(
            "A linear SVM (one-vs-rest, Platt probabilities; `cc_planning::classify`) trained on \
             the wraps of {} bottles, {} boxes and {} teapots drawn from \
             `ObjectFamilies::default()` with 5 mm / 0.1 rad of placement noise, as the \
             dissertation trained on 10, 10 and 6 simulated objects; tested on {} held-out \
             objects per class with 10 % missed touches, 5 mm / 5° of placement noise and \
             1 mm / 1° of shape-measurement noise. Each configuration is trained and tested on \
             {} independent draws of objects; \"any orientation\" turns every object (training \
             and test) by a uniform yaw. Run time {}.",
            counts[0],
            counts[1],
            counts[2],
            st.test_per_class,
            st.draws,
            timing(self.time)
        ));
        let pct = |a: Real| format!("{:.1} %", 100.0 * a);
        let rows: Vec<Vec<String>> = self
            .runs
            .iter()
            .map(|r| {
                let (lo, hi) = r.range();
                vec![
                    r.label(),
                    pct(r.mean()),
                    format!("{} – {}", pct(lo), pct(hi)),
                    pct(r.accuracies[0]),
                ]
            })
            .collect();
        s.table(
            &[
                "wraps, objects",
                "held-out accuracy (mean of draws)",
                "lowest – highest draw",
                "first draw",
            ],
            &rows,
        );
        s.line(format!(
            "In the default orientation the classifier is right on at least 80 % of held-out \
             objects with one planar wrap and at least 90 % with three spatial wraps; every \
             configuration is more than twice as good as a random guess (33 %), the \
             dissertation's yardstick for its real objects (section 5.2.5). Most errors of the \
             planar default-orientation model ({confused} of {errors} in the first draw) take \
             teapots for bottles or bottles for teapots: a wrap that misses the handle curls \
             like a wrap of a bottle, the confusion the dissertation reports (section 5.2.8). \
             Objects in any orientation are harder: a box met edge-on or a teapot with its \
             spout along the arm loses the contacts that tell it apart; three wraps in tilted \
             planes recover more of them than one planar wrap. One draw's accuracy moves by \
             several points with the seed, which is why the mean of {} draws is the headline.",
            st.draws
        ));
        s.line("");
    }

    /// The confusion matrices of the first draw.
    fn confusions(&self, s: &mut Section) {
        let mut rows = Vec::new();
        for r in &self.runs {
            for c in ObjectClass::ALL {
                let n = r.confusion.counts[c.index()];
                rows.push(vec![
                    r.label(),
                    c.name().into(),
                    n[0].to_string(),
                    n[1].to_string(),
                    n[2].to_string(),
                ]);
            }
        }
        s.line("Confusion matrices of the first draw (rows: true class).");
        s.table(
            &[
                "wraps, objects",
                "true class",
                "→ bottle",
                "→ box",
                "→ teapot",
            ],
            &rows,
        );
    }

    /// The real objects beside Tables 5.1 and 5.2.
    fn real_objects(&self, s: &mut Section, claims: &Claims) {
        let Claims {
            planar_listed,
            planar_right,
            spatial_right,
            ..
        } = claims;
        s.line(format!(
            "The real objects' sizes, wrapped with the test disturbances and classified by the \
             first draw's default-orientation models. One planar wrap: {planar_right} of the \
             {} objects of Table 5.1 right (dissertation: {}); three spatial wraps: \
             {spatial_right} of {} right (Table 5.2: {}).",
            planar_listed,
            right(&TABLE_5_1),
            self.spatial_objects.len(),
            right(&TABLE_5_2)
        ));
        let printed = |table: &[PrintedRow], name: &str| {
            table.iter().find(|r| r.object == name).map_or_else(
                || ["—".to_string(), "—".into(), "—".into()],
                |r| {
                    [
                        format!("{:.0}", r.configurations),
                        r.prediction.name().into(),
                        format!("{:.2}", r.probability),
                    ]
                },
            )
        };
        let mut rows = Vec::new();
        for (label, objects, table) in [
            ("planar", &self.planar_objects, &TABLE_5_1[..]),
            ("spatial", &self.spatial_objects, &TABLE_5_2[..]),
        ] {
            for o in objects {
                let [c, p, q] = printed(table, o.name);
                rows.push(vec![
                    label.into(),
                    o.name.into(),
                    dimension(&o.spec),
                    format!("{:.0}", o.configurations),
                    o.prediction.name().into(),
                    format!("{:.2}", o.probability),
                    c,
                    p,
                    q,
                ]);
            }
        }
        s.table(
            &[
                "wraps",
                "object",
                "dimension (cm)",
                "avg. # config.",
                "prediction",
                "probability",
                "dissertation: # config.",
                "prediction",
                "probability",
            ],
            &rows,
        );
        s.line(
            "The dissertation classified real wraps measured by motion capture after a model \
             trained in simulation; here the test wraps are simulated too, with the \
             disturbances above standing in for the real ones.",
        );
    }
}

/// The counts behind the classification's claims.
struct Claims {
    /// Bottle/teapot confusions of the planar default-orientation model (first draw).
    confused: usize,
    /// All its errors.
    errors: usize,
    /// Real objects of Table 5.1 classified planar.
    planar_listed: usize,
    /// How many of them are right.
    planar_right: usize,
    /// Real objects right with spatial wraps.
    spatial_right: usize,
}

/// Draw `k` of one configuration: trains on simulated objects from seed `1 + 10 k` and tests
/// on held-out objects from seed `2 + 10 k`; the confusion matrix and the model.
fn draw(
    settings: &ClassificationSettings,
    robot: &Robot,
    dataset: &WrapDatasetSettings,
    any_orientation: bool,
    k: u64,
) -> Result<(Confusion, ShapeClassifier)> {
    let families = ObjectFamilies::default();
    let spread = if any_orientation { PI } else { 0.0 };
    let n = settings.train_scale;
    let train = simulate_dataset(
        robot,
        &families,
        [10 * n, 10 * n, 6 * n],
        dataset,
        &training_noise(spread),
        1 + 10 * k,
        |_, _| {},
    )?;
    let model = ShapeClassifier::train_on(
        &train,
        *dataset,
        Some(robot.description().clone()),
        SvmSettings::default(),
    )?;
    let test = simulate_dataset(
        robot,
        &families,
        [settings.test_per_class; 3],
        dataset,
        &test_noise(spread),
        2 + 10 * k,
        |_, _| {},
    )?;
    let mut confusion = Confusion::default();
    for t in &test {
        confusion.add(t.class, model.predict(&t.descriptor)?.class);
    }
    Ok((confusion, model))
}

/// Wraps every real object (the test disturbances, one seeded stream) and classifies it.
fn classify_real_objects(
    robot: &Robot,
    dataset: &WrapDatasetSettings,
    model: &ShapeClassifier,
) -> Result<Vec<RealObject>> {
    let mut rng = rand::rngs::StdRng::seed_from_u64(3);
    dissertation_objects()
        .into_iter()
        .map(|(name, spec)| {
            let t = trial(
                robot,
                &WrapObject::new(spec.clone()),
                dataset,
                &test_noise(0.0),
                &mut rng,
            )?;
            let p = model.predict(&t.descriptor)?;
            let configurations = t.wraps.iter().map(|w| w.steps.len()).sum::<usize>() as Real
                / t.wraps.len() as Real;
            Ok(RealObject {
                name,
                spec,
                configurations,
                prediction: p.class,
                probability: p.probabilities.get(p.class.name()).copied().unwrap_or(0.0),
            })
        })
        .collect()
}

/// Tables 5.1 and 5.2 at [`ClassificationSettings::default`]: [`Classification`].
///
/// # Errors
/// A trial or fit fails, or a claim does not hold.
pub fn classification(_opts: &Options) -> Result<Section> {
    Classification::run(ClassificationSettings::default())?.section()
}
