//! A stable fingerprint of files, to notice that a model file changed since a run began.

/// FNV-1a, 64 bit, as 16 hex digits: a stable fingerprint of a file (not a security hash).
///
/// ```
/// assert_eq!(rl_runner::fingerprint::fnv1a(b""), "cbf29ce484222325");
/// ```
pub fn fnv1a(bytes: &[u8]) -> String {
    let hash = bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    format!("{hash:016x}")
}
