//! The serializable summary of an identification, as the CLI prints it.

use crate::{Fit, IdentifyError, Uncertainty};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One parameter of a [`Summary`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParameterSummary {
    /// The fitted value.
    pub value: f64,
    /// Its standard deviation; `null` when it is not identifiable.
    pub std: Option<f64>,
    /// Whether it is identifiable.
    pub identifiable: bool,
}

/// The summary of an identification, serialized as
///
/// ```json
/// {"parameters": {"<key>": {"value": v, "std": s, "identifiable": true}},
///  "residual_rms": {"theta": r, "tip_deflection": r},
///  "iterations": n, "converged": true, "correlation": [[1.0, 0.1], [0.1, 1.0]]}
/// ```
///
/// `parameters` keeps the fit's order (row i of `correlation` is the i-th key); undefined
/// correlations (parameters in the null space) are `null`. `residual_rms` is left empty for
/// the caller, who knows the channels, to fill.
///
/// ```
/// use flexarm_identify::{FiniteDifferences, LevenbergMarquardt, Summary, UncertaintyOptions};
/// use nalgebra::DVector;
/// let mut p = FiniteDifferences::new(1, |p: &[f64]| Ok(DVector::from_vec(vec![p[0] - 2.0, p[0] - 2.2])));
/// let fit = LevenbergMarquardt::new().minimize(&mut p, &[0.0])?;
/// let u = UncertaintyOptions::new().analyze(&fit)?;
/// let mut summary = Summary::new(&["stiffness"], &fit, &u)?;
/// summary.residual_rms.insert("theta".into(), 0.1);
/// let json = serde_json::to_string(&summary).unwrap();
/// assert!(json.starts_with(r#"{"parameters":{"stiffness":{"value":"#), "{json}");
/// assert!(json.contains(r#""identifiable":true}},"residual_rms":{"theta":0.1},"#), "{json}");
/// let back: Summary = serde_json::from_str(&json).unwrap();
/// assert_eq!(back.parameters[0].0, "stiffness");
/// assert!((back.parameters[0].1.value - 2.1).abs() < 1e-12);
/// assert!((back.parameters[0].1.std.unwrap() - 0.1).abs() < 1e-12);
/// assert_eq!(back.correlation, [[Some(1.0)]]);
/// # Ok::<(), flexarm_identify::IdentifyError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// The parameters by name, in the fit's order.
    #[serde(with = "ordered")]
    pub parameters: Vec<(String, ParameterSummary)>,
    /// The RMS of the residuals of each measured channel, in its own unit (for the caller).
    pub residual_rms: BTreeMap<String, f64>,
    /// LM iterations.
    pub iterations: usize,
    /// Whether LM converged.
    pub converged: bool,
    /// The correlation matrix, rows and columns in the order of `parameters`.
    pub correlation: Vec<Vec<Option<f64>>>,
}

impl Summary {
    /// The summary of `fit` with parameter names `names` (in the fit's order) and the
    /// uncertainty `uncertainty` of that fit; `residual_rms` starts empty.
    ///
    /// # Errors
    /// [`IdentifyError::DimensionMismatch`] if `names` and the fit have different lengths.
    pub fn new(
        names: &[&str],
        fit: &Fit,
        uncertainty: &Uncertainty,
    ) -> Result<Summary, IdentifyError> {
        let p = fit.parameters.len();
        for (what, got) in [
            ("parameter names", names.len()),
            ("uncertainty std", uncertainty.std.len()),
            ("uncertainty identifiable", uncertainty.identifiable.len()),
            ("uncertainty correlation", uncertainty.correlation.nrows()),
        ] {
            if got != p {
                return Err(IdentifyError::DimensionMismatch {
                    what,
                    expected: p,
                    got,
                });
            }
        }
        let parameters = names
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let summary = ParameterSummary {
                    value: fit.parameters[i],
                    std: uncertainty.std[i].filter(|s| s.is_finite()),
                    identifiable: uncertainty.identifiable[i],
                };
                (name.to_string(), summary)
            })
            .collect();
        let correlation = uncertainty
            .correlation
            .row_iter()
            .map(|row| row.iter().map(|&c| c.is_finite().then_some(c)).collect())
            .collect();
        Ok(Summary {
            parameters,
            residual_rms: BTreeMap::new(),
            iterations: fit.iterations,
            converged: fit.converged,
            correlation,
        })
    }
}

/// A list of (key, value) pairs as a map that keeps its order (serde_json's own map sorts
/// unless its `preserve_order` feature is on, which would change the whole workspace's JSON).
mod ordered {
    use serde::de::{MapAccess, Visitor};
    use serde::ser::SerializeMap;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};
    use std::marker::PhantomData;

    pub fn serialize<S: Serializer, T: Serialize>(
        pairs: &[(String, T)],
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(pairs.len()))?;
        for (k, v) in pairs {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }

    pub fn deserialize<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
        deserializer: D,
    ) -> Result<Vec<(String, T)>, D::Error> {
        struct Pairs<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for Pairs<T> {
            type Value = Vec<(String, T)>;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a map of parameters")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut pairs = Vec::with_capacity(map.size_hint().unwrap_or(0));
                while let Some(pair) = map.next_entry()? {
                    pairs.push(pair);
                }
                Ok(pairs)
            }
        }
        deserializer.deserialize_map(Pairs(PhantomData))
    }
}
