//! K-nearest-neighbour regression on a k-d tree ([`kiddo`]'s immutable tree, exact search).
//!
//! Defaults as the dissertation's best KNN (its Table 4.1): one neighbour, Euclidean
//! distance ([`KnnSettings::default`]). Features are standardized with
//! the training set's means and standard deviations by default
//! ([`KnnSettings::standardize`]): encoder counts (hundreds to thousands) and fields (mT)
//! would otherwise make the combined set an encoder-only search. The dissertation does
//! not say whether it standardized (MATLAB's `knnsearch` does not by default). With `k > 1`
//! the prediction is the mean of the neighbours' `(s, u, v)` targets ([`crate::model`]).
//!
//! The tree is rebuilt when a model is loaded; the file stores the standardized training
//! points and their targets.

use crate::dataset::{Dataset, FeatureSet};
use crate::error::SensingError;
use crate::model::{Scaler, ShapeEstimator, design};
use cc_kinematics::Real;
use kiddo::immutable::float::kdtree::ImmutableKdTree;
use kiddo::{Chebyshev, Manhattan, SquaredEuclidean};
use serde::{Deserialize, Serialize};
use std::num::NonZeroUsize;

/// Distance of the neighbour search.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Distance {
    /// `√Σ(xᵢ − yᵢ)²` (the default).
    #[default]
    Euclidean,
    /// `Σ|xᵢ − yᵢ|`.
    Manhattan,
    /// `max |xᵢ − yᵢ|`.
    Chebyshev,
}

/// KNN hyper-parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KnnSettings {
    /// Number of neighbours, `1 ≤ k ≤` the number of training samples (default: 1, the
    /// dissertation's choice).
    pub k: usize,
    /// Distance (default: Euclidean, the dissertation's choice).
    pub distance: Distance,
    /// Standardize features with the training statistics (default: true).
    pub standardize: bool,
}

impl Default for KnnSettings {
    fn default() -> Self {
        Self {
            k: 1,
            distance: Distance::Euclidean,
            standardize: true,
        }
    }
}

type Tree<const K: usize> = ImmutableKdTree<f64, u32, K, 32>;

#[derive(Clone, Debug)]
enum Index {
    D3(Box<Tree<3>>),
    D6(Box<Tree<6>>),
}

/// A trained KNN regressor. Serialised as its settings, scaler, points and targets.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(try_from = "KnnFile", into = "KnnFile")]
pub struct Knn {
    settings: KnnSettings,
    features: FeatureSet,
    scaler: Scaler,
    points: Vec<[Real; 6]>,
    targets: Vec<[Real; 3]>,
    index: Index,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct KnnFile {
    settings: KnnSettings,
    features: FeatureSet,
    scaler: Scaler,
    /// Standardized training points, `features.len()` values each.
    points: Vec<Vec<Real>>,
    /// Targets `(s, u, v)`.
    targets: Vec<[Real; 3]>,
}

impl From<Knn> for KnnFile {
    fn from(k: Knn) -> Self {
        let n = k.features.len();
        Self {
            settings: k.settings,
            features: k.features,
            scaler: k.scaler,
            points: k.points.iter().map(|p| p[..n].to_vec()).collect(),
            targets: k.targets,
        }
    }
}

impl TryFrom<KnnFile> for Knn {
    type Error = SensingError;
    fn try_from(f: KnnFile) -> Result<Self, SensingError> {
        let n = f.features.len();
        f.scaler.check(n)?;
        if f.points.len() != f.targets.len() {
            return Err(SensingError::DimensionMismatch {
                what: "KNN targets",
                expected: f.points.len(),
                got: f.targets.len(),
            });
        }
        let mut points = Vec::with_capacity(f.points.len());
        for p in &f.points {
            if p.len() != n {
                return Err(SensingError::DimensionMismatch {
                    what: "KNN point length",
                    expected: n,
                    got: p.len(),
                });
            }
            let mut q = [0.0; 6];
            q[..n].copy_from_slice(p);
            points.push(q);
        }
        Self::build(f.settings, f.features, f.scaler, points, f.targets)
    }
}

impl Knn {
    /// Builds the regressor from training samples.
    pub fn train(
        data: &Dataset,
        features: FeatureSet,
        settings: KnnSettings,
    ) -> Result<Self, SensingError> {
        let (mut x, y) = design(&data.samples, features);
        let n = features.len();
        let scaler = if settings.standardize {
            Scaler::fit(&x, n)
        } else {
            Scaler::identity(n)
        };
        for p in &mut x {
            scaler.apply(p);
        }
        Self::build(settings, features, scaler, x, y)
    }

    fn build(
        settings: KnnSettings,
        features: FeatureSet,
        scaler: Scaler,
        points: Vec<[Real; 6]>,
        targets: Vec<[Real; 3]>,
    ) -> Result<Self, SensingError> {
        if points.is_empty() {
            return Err(SensingError::Empty {
                what: "KNN training set",
            });
        }
        if settings.k == 0 || settings.k > points.len() {
            return Err(SensingError::Invalid {
                field: "knn.k",
                value: settings.k as Real,
                reason: "must be between 1 and the number of training samples",
            });
        }
        if u32::try_from(points.len()).is_err() {
            return Err(SensingError::Invalid {
                field: "KNN training set size",
                value: points.len() as Real,
                reason: "at most 2^32 - 1 samples",
            });
        }
        if points
            .iter()
            .flatten()
            .chain(targets.iter().flatten())
            .any(|v| !v.is_finite())
        {
            return Err(SensingError::Model(
                "KNN points and targets must be finite".into(),
            ));
        }
        let index = match features.len() {
            3 => {
                let p: Vec<[Real; 3]> = points.iter().map(|p| [p[0], p[1], p[2]]).collect();
                Index::D3(Box::new(Tree::<3>::new_from_slice(&p)))
            }
            _ => Index::D6(Box::new(Tree::<6>::new_from_slice(&points))),
        };
        Ok(Self {
            settings,
            features,
            scaler,
            points,
            targets,
            index,
        })
    }

    /// The settings it was trained with.
    pub fn settings(&self) -> &KnnSettings {
        &self.settings
    }

    /// Number of stored samples.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True when no samples are stored (never, for a built model).
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Calls `visit(item, distance)` for each of the `k` nearest training points of the
    /// scaled query `q` (the distance in the metric's own units: squared for Euclidean).
    #[inline]
    fn visit_neighbours<const K: usize>(
        &self,
        tree: &Tree<K>,
        q: &[Real; K],
        mut visit: impl FnMut(usize, Real),
    ) {
        let k = self.settings.k;
        if k == 1 {
            let nb = match self.settings.distance {
                Distance::Euclidean => tree.nearest_one::<SquaredEuclidean>(q),
                Distance::Manhattan => tree.nearest_one::<Manhattan>(q),
                Distance::Chebyshev => tree.nearest_one::<Chebyshev>(q),
            };
            visit(nb.item as usize, nb.distance);
            return;
        }
        let qty = NonZeroUsize::new(k).unwrap_or(NonZeroUsize::MIN);
        let found = match self.settings.distance {
            Distance::Euclidean => tree.nearest_n::<SquaredEuclidean>(q, qty),
            Distance::Manhattan => tree.nearest_n::<Manhattan>(q, qty),
            Distance::Chebyshev => tree.nearest_n::<Chebyshev>(q, qty),
        };
        for nb in &found {
            visit(nb.item as usize, nb.distance);
        }
    }

    /// Visits the neighbours of the raw (unscaled) feature vector `x`.
    #[inline]
    fn neighbours_of(&self, x: &[Real; 6], visit: impl FnMut(usize, Real)) {
        let mut q = *x;
        self.scaler.apply(&mut q);
        match &self.index {
            Index::D3(t) => self.visit_neighbours(t, &[q[0], q[1], q[2]], visit),
            Index::D6(t) => self.visit_neighbours(t, &q, visit),
        }
    }
}

impl ShapeEstimator for Knn {
    fn features(&self) -> FeatureSet {
        self.features
    }

    #[inline]
    fn predict_target(&self, x: &[Real; 6]) -> [Real; 3] {
        let mut y = [0.0; 3];
        let mut m = 0usize;
        self.neighbours_of(x, |i, _| {
            for (acc, t) in y.iter_mut().zip(self.targets[i]) {
                *acc += t;
            }
            m += 1;
        });
        let m = m.max(1) as Real;
        y.map(|v| v / m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::{DatasetSettings, SpiralSweep};
    use crate::model::{ShapeModel, target};
    use proptest::prelude::*;

    fn data() -> Dataset {
        DatasetSettings {
            sweep: SpiralSweep {
                s_levels: 3,
                turns_per_level: 2,
                points_per_turn: 50,
                passes: 1,
                ..SpiralSweep::default()
            },
            ..DatasetSettings::default()
        }
        .generate()
        .unwrap()
    }

    /// The metric in its own units (squared for Euclidean), independent of the tree.
    fn metric(knn: &Knn, p: &[Real; 6], q: &[Real; 6]) -> Real {
        let d = (0..knn.features.len()).map(|j| (p[j] - q[j]).abs());
        match knn.settings.distance {
            Distance::Euclidean => d.map(|v| v * v).sum(),
            Distance::Manhattan => d.sum(),
            Distance::Chebyshev => d.fold(0.0, Real::max),
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        /// The tree finds `k` neighbours as near as brute force's `k` nearest. Quantized
        /// readings make exact ties common (two samples with the same magnetometer count
        /// in the deciding axis under Chebyshev), so the claim is about distances: which of
        /// several equidistant points is returned is free, and the prediction must be the
        /// mean over the points actually returned.
        #[test]
        fn tree_search_equals_brute_force(
            k in 1usize..6,
            d in 0usize..3,
            f in 0usize..3,
            q in prop::array::uniform6(-2.0..2.0f64),
        ) {
            let data = data();
            let distance = [Distance::Euclidean, Distance::Manhattan, Distance::Chebyshev][d];
            let features = FeatureSet::ALL[f];
            let settings = KnnSettings { k, distance, standardize: true };
            let knn = Knn::train(&data, features, settings).unwrap();
            // A query near the data: a training sample's features, perturbed in scaled units.
            let mut x = [0.0; 6];
            features.extract(&data.samples[(k * 37) % data.len()], &mut x);
            for j in 0..features.len() {
                x[j] += 0.3 * q[j] * knn.scaler.scale[j];
            }
            let mut scaled = x;
            knn.scaler.apply(&mut scaled);

            let mut brute: Vec<Real> =
                knn.points.iter().map(|p| metric(&knn, p, &scaled)).collect();
            brute.sort_by(Real::total_cmp);

            let mut found = Vec::new();
            knn.neighbours_of(&x, |i, dist| found.push((i, dist)));
            prop_assert_eq!(found.len(), k);
            let mut items: Vec<usize> = found.iter().map(|&(i, _)| i).collect();
            items.sort_unstable();
            items.dedup();
            prop_assert_eq!(items.len(), k, "a neighbour returned twice");
            // Distances are O(1) in scaled units; the tree and the test sum the same terms
            // in possibly different orders, so they agree to a few ulps.
            let tol = 1e-12;
            for &(i, dist) in &found {
                let exact = metric(&knn, &knn.points[i], &scaled);
                prop_assert!((dist - exact).abs() < tol, "reported {dist} vs {exact}");
            }
            let mut dists: Vec<Real> =
                found.iter().map(|&(i, _)| metric(&knn, &knn.points[i], &scaled)).collect();
            dists.sort_by(Real::total_cmp);
            for (got, want) in dists.iter().zip(&brute) {
                prop_assert!((got - want).abs() < tol, "{dists:?} vs {:?}", &brute[..k]);
            }

            let mut want = [0.0; 3];
            for &(i, _) in &found {
                for (acc, t) in want.iter_mut().zip(knn.targets[i]) {
                    *acc += t / k as Real;
                }
            }
            let got = knn.predict_target(&x);
            for j in 0..3 {
                prop_assert!((got[j] - want[j]).abs() < 1e-12, "{got:?} vs {want:?}");
            }
        }
    }

    #[test]
    fn recalls_training_labels_and_round_trips() {
        let data = data();
        let knn = Knn::train(&data, FeatureSet::Both, KnnSettings::default()).unwrap();
        for s in data.samples.iter().step_by(7) {
            let mut x = [0.0; 6];
            FeatureSet::Both.extract(s, &mut x);
            assert_eq!(knn.predict_target(&x), target(s));
        }
        let model = ShapeModel::Knn(knn.clone());
        let back = ShapeModel::from_json(&model.to_json().unwrap()).unwrap();
        for s in data.samples.iter().step_by(13) {
            assert_eq!(back.estimate(s), model.estimate(s));
        }
        let k0 = KnnSettings {
            k: 0,
            ..KnnSettings::default()
        };
        assert!(Knn::train(&data, FeatureSet::Both, k0).is_err());
        assert!(
            Knn::train(
                &Dataset::default(),
                FeatureSet::Both,
                KnnSettings::default()
            )
            .is_err()
        );
        let truncated = r#"{"model":"knn","settings":{},"features":"both"}"#;
        assert!(ShapeModel::from_json(truncated).is_err());
    }
}
