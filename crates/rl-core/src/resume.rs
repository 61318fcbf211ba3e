//! Resumable training state: what a run checkpoint keeps of each part of an agent, so that a
//! resumed run continues exactly where the interrupted one stood.
//!
//! A policy-gradient run is a pure function of its seed as long as every part carries its
//! state across iterations: the policy's parameters (and observation filter), the baseline's
//! fit (and, for a learned baseline, its optimizer's moments and minibatch shuffler), the
//! algorithm's optimizer and random generators, and the sampler's path counter. Each part
//! implements [`Resumable`]; an agent gathers their states into one checkpoint
//! (`rl_algos::TrainingState`), and restoring them into a freshly built agent with the same
//! configuration gives the same statistics, bit for bit, as the uninterrupted run.
//!
//! States are JSON values (numbers written so that they read back exactly:
//! `serde_json`'s `float_roundtrip`), with binary optimizer state as base64.

use base64::Engine;
use rand_chacha::ChaCha8Rng;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::{Result, RlError};

/// A part of a training run whose state can be saved and restored.
///
/// `restore` is called on a part built from the same configuration as the saved one (same
/// sizes, same settings); it replaces everything that training changes.
///
/// ```
/// use rl_core::resume::Resumable;
/// use rl_core::{Baseline, LinearFeatureBaseline};
/// let fitted = LinearFeatureBaseline::new(2);
/// let mut fresh = LinearFeatureBaseline::new(2);
/// fresh.restore(&fitted.state().unwrap()).unwrap();
/// assert_eq!(fresh.coefficients(), fitted.coefficients());
/// // A state of another shape is an error, not a silent mix.
/// assert!(LinearFeatureBaseline::new(3).restore(&fitted.state().unwrap()).is_err());
/// ```
pub trait Resumable {
    /// The state training has given this part.
    ///
    /// # Errors
    /// If the state cannot be serialised (e.g. an optimizer's record).
    fn state(&self) -> Result<Value>;

    /// Replaces this part's state by `state` (from [`state`](Resumable::state) of a part
    /// with the same configuration).
    ///
    /// # Errors
    /// [`RlError::State`] naming what does not fit; the part is then unchanged.
    fn restore(&mut self, state: &Value) -> Result<()>;
}

/// `state` read as a `T`, or an [`RlError::State`] naming `what`.
///
/// ```
/// let n: u64 = rl_core::resume::decode(&serde_json::json!(3), "a counter").unwrap();
/// assert_eq!(n, 3);
/// assert!(rl_core::resume::decode::<u64>(&serde_json::json!("x"), "a counter").is_err());
/// ```
///
/// # Errors
/// If `state` does not have `T`'s shape.
pub fn decode<T: DeserializeOwned>(state: &Value, what: &str) -> Result<T> {
    T::deserialize(state).map_err(|e| RlError::State(format!("{what}: {e}")))
}

/// `value` as JSON.
///
/// # Errors
/// If serialisation fails (a map with non-string keys, say).
pub fn encode<T: Serialize>(value: &T, what: &str) -> Result<Value> {
    serde_json::to_value(value).map_err(|e| RlError::State(format!("{what}: {e}")))
}

/// `Ok` if `ok`, else [`RlError::State`] with `message`.
///
/// # Errors
/// When `ok` is false.
pub fn ensure(ok: bool, message: impl FnOnce() -> String) -> Result<()> {
    if ok {
        Ok(())
    } else {
        Err(RlError::State(message()))
    }
}

/// The restore of a part that keeps nothing between iterations: `Ok` only for the null
/// state such a part saves (its `state` is `Ok(Value::Null)`).
///
/// ```
/// assert!(rl_core::resume::restore_stateless(&serde_json::Value::Null, "the zero baseline").is_ok());
/// assert!(rl_core::resume::restore_stateless(&serde_json::json!(1), "the zero baseline").is_err());
/// ```
///
/// # Errors
/// [`RlError::State`] naming `what` for any other state.
pub fn restore_stateless(state: &Value, what: &str) -> Result<()> {
    ensure(state.is_null(), || {
        format!("{what} has no state, the checkpoint holds {state}")
    })
}

/// The exact position of a [`ChaCha8Rng`]: seed, stream and word position, so that a
/// restored generator continues the very sequence of the saved one.
///
/// ```
/// use rand::{Rng, SeedableRng};
/// use rl_core::resume::RngState;
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
/// let _: u64 = rng.random();
/// let mut copy = RngState::of(&rng).generator();
/// assert_eq!(rng.random::<u64>(), copy.random::<u64>());
/// ```
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RngState {
    /// The 32-byte key, as hex.
    pub seed: String,
    /// The stream.
    pub stream: u64,
    /// The word position (a 68-bit number, as decimal text: JSON numbers stop at 64 bits).
    pub word_pos: String,
}

impl RngState {
    /// The state of `rng`.
    pub fn of(rng: &ChaCha8Rng) -> Self {
        Self {
            seed: rng.get_seed().iter().map(|b| format!("{b:02x}")).collect(),
            stream: rng.get_stream(),
            word_pos: rng.get_word_pos().to_string(),
        }
    }

    /// A generator at this state.
    ///
    /// # Panics
    /// Never for a state made by [`RngState::of`]; see [`try_generator`](Self::try_generator).
    pub fn generator(&self) -> ChaCha8Rng {
        self.try_generator().expect("a state made by RngState::of")
    }

    /// A generator at this state, or an error naming what is malformed.
    ///
    /// # Errors
    /// [`RlError::State`] if the seed is not 64 hex digits or the word position not a number.
    pub fn try_generator(&self) -> Result<ChaCha8Rng> {
        use rand::SeedableRng;
        let bad = || RlError::State(format!("malformed random generator state {self:?}"));
        if self.seed.len() != 64 || !self.seed.is_ascii() {
            return Err(bad());
        }
        let mut seed = [0u8; 32];
        for (i, byte) in seed.iter_mut().enumerate() {
            *byte = u8::from_str_radix(&self.seed[2 * i..2 * i + 2], 16).map_err(|_| bad())?;
        }
        let word_pos: u128 = self.word_pos.parse().map_err(|_| bad())?;
        let mut rng = ChaCha8Rng::from_seed(seed);
        rng.set_stream(self.stream);
        rng.set_word_pos(word_pos);
        Ok(rng)
    }
}

impl Resumable for ChaCha8Rng {
    fn state(&self) -> Result<Value> {
        encode(&RngState::of(self), "random generator")
    }

    fn restore(&mut self, state: &Value) -> Result<()> {
        *self = decode::<RngState>(state, "random generator")?.try_generator()?;
        Ok(())
    }
}

/// Bytes as base64 text (binary optimizer records inside a JSON checkpoint).
pub fn to_base64(bytes: &[u8]) -> String {
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// The bytes of base64 `text`.
///
/// # Errors
/// [`RlError::State`] naming `what` if `text` is not base64.
pub fn from_base64(text: &str, what: &str) -> Result<Vec<u8>> {
    base64::engine::general_purpose::STANDARD
        .decode(text)
        .map_err(|e| RlError::State(format!("{what}: not base64 ({e})")))
}
