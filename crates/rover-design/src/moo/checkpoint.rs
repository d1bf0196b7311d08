//! The checkpoint format: the whole state of a run, as serde structs. Writing and reading
//! the file is rover-io's business (`rover_io::moo_files`).
//!
//! Floats are written as JSON numbers when finite (shortest round-trip form, parsed back
//! exactly) and as the strings `"inf"`, `"-inf"` and `"NaN"` otherwise: boundary points of a
//! front have an infinite crowding distance, and a failed evaluation leaves NaN objectives.

use super::algorithm::Nsga2State;
use serde::{Deserialize, Serialize};

/// Format tag of a checkpoint.
pub const CHECKPOINT_FORMAT: &str = "nsga-checkpoint/1";

/// A checkpoint: the format tag and the state of the run after a generation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Always [`CHECKPOINT_FORMAT`].
    pub format: String,
    /// The state to continue from.
    pub state: Nsga2State,
    /// What the run was of, for a design study's checkpoint: a resume of anything else is
    /// refused. Absent from the checkpoints of `rover-mdo moo`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub run: Option<RunStamp>,
}

/// The identity of a study run in its checkpoint.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunStamp {
    /// The run that wrote the checkpoint.
    pub run_id: String,
    /// The model version of the binary that wrote it.
    pub model_version: String,
    /// Fingerprint of the resolved settings and the model version (64-bit FNV-1a, hex).
    pub fingerprint: String,
    /// Every resolved setting of the study as `key = value` pairs, to name what changed.
    pub settings: Vec<(String, String)>,
}

impl Checkpoint {
    /// A checkpoint of `state`.
    pub fn new(state: Nsga2State) -> Self {
        Self {
            format: CHECKPOINT_FORMAT.to_string(),
            state,
            run: None,
        }
    }
}

/// Serde helpers for floats that may be non-finite.
pub mod float {
    use serde::de::{self, Visitor};
    use serde::{Deserializer, Serializer};
    use std::fmt;

    /// Serialize one float.
    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_f64(*v)
        } else if v.is_nan() {
            s.serialize_str("NaN")
        } else if *v > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_str("-inf")
        }
    }

    struct FloatVisitor;

    impl Visitor<'_> for FloatVisitor {
        type Value = f64;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("a number or one of \"inf\", \"-inf\", \"NaN\"")
        }
        fn visit_f64<E: de::Error>(self, v: f64) -> Result<f64, E> {
            Ok(v)
        }
        fn visit_i64<E: de::Error>(self, v: i64) -> Result<f64, E> {
            Ok(v as f64)
        }
        fn visit_u64<E: de::Error>(self, v: u64) -> Result<f64, E> {
            Ok(v as f64)
        }
        fn visit_str<E: de::Error>(self, v: &str) -> Result<f64, E> {
            match v {
                "inf" => Ok(f64::INFINITY),
                "-inf" => Ok(f64::NEG_INFINITY),
                "NaN" | "nan" => Ok(f64::NAN),
                _ => Err(E::invalid_value(de::Unexpected::Str(v), &self)),
            }
        }
    }

    /// Deserialize one float.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        d.deserialize_any(FloatVisitor)
    }

    /// Helpers for `Vec<f64>`.
    pub mod vec {
        use serde::ser::SerializeSeq;
        use serde::{Deserialize, Deserializer, Serializer};

        #[derive(serde::Deserialize)]
        struct F(#[serde(with = "super")] f64);

        /// Serialize a vector of floats.
        pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
            struct W(f64);
            impl serde::Serialize for W {
                fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                    super::serialize(&self.0, s)
                }
            }
            let mut seq = s.serialize_seq(Some(v.len()))?;
            for x in v {
                seq.serialize_element(&W(*x))?;
            }
            seq.end()
        }

        /// Deserialize a vector of floats.
        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
            Ok(Vec::<F>::deserialize(d)?.into_iter().map(|f| f.0).collect())
        }
    }
}
