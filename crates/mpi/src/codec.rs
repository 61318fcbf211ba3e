//! A small binary encoding (little-endian) for the messages between ranks: paths travel as
//! raw `f32`/`f64` bits, so what rank 0 decodes is bit-identical to what a worker rolled out.

use rl_core::Path;

/// A message that could not be decoded (truncated, or not what its tag says).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DecodeError(pub String);

impl std::fmt::Display for DecodeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "malformed message: {}", self.0)
    }
}

/// Appends values to a byte buffer.
#[derive(Default)]
pub(crate) struct Writer(pub Vec<u8>);

impl Writer {
    pub fn u64(&mut self, v: u64) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }

    pub fn bool(&mut self, v: bool) -> &mut Self {
        self.0.push(u8::from(v));
        self
    }

    pub fn bytes(&mut self, v: &[u8]) -> &mut Self {
        self.u64(v.len() as u64);
        self.0.extend_from_slice(v);
        self
    }

    pub fn f32s(&mut self, v: &[f32]) -> &mut Self {
        self.u64(v.len() as u64);
        self.0.reserve(4 * v.len());
        for x in v {
            self.0.extend_from_slice(&x.to_bits().to_le_bytes());
        }
        self
    }

    pub fn f64s(&mut self, v: &[f64]) -> &mut Self {
        self.u64(v.len() as u64);
        self.0.reserve(8 * v.len());
        for x in v {
            self.0.extend_from_slice(&x.to_bits().to_le_bytes());
        }
        self
    }

    pub fn path(&mut self, p: &Path) -> &mut Self {
        self.f32s(&p.observations)
            .f32s(&p.actions)
            .f64s(&p.rewards)
            .f32s(&p.final_observation)
            .bool(p.terminated)
            .bool(p.truncated)
    }
}

/// Reads values back in the order a [`Writer`] wrote them.
pub(crate) struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Self { bytes, pos: 0 }
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], DecodeError> {
        let end = self
            .pos
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len())
            .ok_or_else(|| DecodeError(format!("truncated at byte {}", self.pos)))?;
        let slice = &self.bytes[self.pos..end];
        self.pos = end;
        Ok(slice)
    }

    pub fn u64(&mut self) -> Result<u64, DecodeError> {
        let b = self.take(8)?;
        Ok(u64::from_le_bytes(b.try_into().expect("8 bytes")))
    }

    pub fn bool(&mut self) -> Result<bool, DecodeError> {
        match self.take(1)?[0] {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(DecodeError(format!("{b} is not a boolean"))),
        }
    }

    fn len(&mut self, width: usize) -> Result<usize, DecodeError> {
        let n = self.u64()?;
        usize::try_from(n)
            .ok()
            .filter(|n| n.saturating_mul(width) <= self.bytes.len() - self.pos)
            .ok_or_else(|| DecodeError(format!("a length of {n} exceeds the message")))
    }

    pub fn bytes(&mut self) -> Result<Vec<u8>, DecodeError> {
        let n = self.len(1)?;
        Ok(self.take(n)?.to_vec())
    }

    pub fn f32s(&mut self) -> Result<Vec<f32>, DecodeError> {
        let n = self.len(4)?;
        Ok(self
            .take(4 * n)?
            .chunks_exact(4)
            .map(|c| f32::from_bits(u32::from_le_bytes(c.try_into().expect("4 bytes"))))
            .collect())
    }

    pub fn f64s(&mut self) -> Result<Vec<f64>, DecodeError> {
        let n = self.len(8)?;
        Ok(self
            .take(8 * n)?
            .chunks_exact(8)
            .map(|c| f64::from_bits(u64::from_le_bytes(c.try_into().expect("8 bytes"))))
            .collect())
    }

    pub fn path(&mut self) -> Result<Path, DecodeError> {
        Ok(Path {
            observations: self.f32s()?,
            actions: self.f32s()?,
            rewards: self.f64s()?,
            final_observation: self.f32s()?,
            terminated: self.bool()?,
            truncated: self.bool()?,
        })
    }

    /// Errors unless every byte was read.
    pub fn finish(self) -> Result<(), DecodeError> {
        if self.pos == self.bytes.len() {
            Ok(())
        } else {
            Err(DecodeError(format!(
                "{} bytes left over",
                self.bytes.len() - self.pos
            )))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn path() -> Path {
        Path {
            observations: vec![0.1, -0.0, f32::MIN_POSITIVE, 3.0e-41],
            actions: vec![1.0, f32::MAX],
            rewards: vec![-1.5, 1.0e-300],
            final_observation: vec![7.0, 8.0],
            terminated: false,
            truncated: true,
        }
    }

    #[test]
    fn a_path_round_trips_bit_for_bit() {
        let p = path();
        let mut w = Writer::default();
        w.u64(42).path(&p);
        let mut r = Reader::new(&w.0);
        assert_eq!(r.u64().unwrap(), 42);
        let q = r.path().unwrap();
        r.finish().unwrap();
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&q.observations), bits(&p.observations));
        assert_eq!(q, p);
    }

    #[test]
    fn truncated_or_padded_messages_are_errors_not_panics() {
        let mut w = Writer::default();
        w.path(&path());
        for cut in [0, 1, 8, 20, w.0.len() - 1] {
            assert!(Reader::new(&w.0[..cut]).path().is_err(), "cut at {cut}");
        }
        let mut long = w.0.clone();
        long.push(0);
        let mut r = Reader::new(&long);
        r.path().unwrap();
        assert!(r.finish().is_err());
        // A length prefix larger than the message.
        let mut w = Writer::default();
        w.u64(u64::MAX);
        assert!(Reader::new(&w.0).f32s().is_err());
    }
}
