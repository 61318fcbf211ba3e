//! Where and when `results` made its tables: the machine, the build and the date.

/// Where and when the tables were made.
pub struct Stamp {
    /// The CPU's model name and the core count.
    pub machine: String,
    /// The package version and `git describe` of the tree the binary was built from.
    pub build: String,
    /// Today, `YYYY-MM-DD` (UTC).
    pub date: String,
}

impl Stamp {
    /// This machine, this build, now.
    pub fn now() -> Self {
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|info| {
                info.lines()
                    .find(|l| l.starts_with("model name"))
                    .and_then(|l| l.split(':').nth(1))
                    .map(|m| m.trim().to_string())
            })
            .unwrap_or_else(|| std::env::consts::ARCH.to_string());
        let cores = std::thread::available_parallelism().map_or(1, usize::from);
        // Recorded by build.rs when the binary was built.
        let build = match env!("CASSIE_RL_BUILD") {
            "" => env!("CARGO_PKG_VERSION").to_string(),
            describe => format!("{} ({describe})", env!("CARGO_PKG_VERSION")),
        };
        let seconds = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        Self {
            machine: format!("{cpu}, {cores} cores"),
            build,
            date: utc_date(seconds),
        }
    }
}

/// `YYYY-MM-DD` (UTC) of a Unix time (Howard Hinnant's civil-from-days).
fn utc_date(unix_seconds: u64) -> String {
    let z = (unix_seconds / 86_400) as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02}")
}

#[cfg(test)]
mod tests {
    #[test]
    fn dates_are_utc_calendar_days() {
        assert_eq!(super::utc_date(0), "1970-01-01");
        assert_eq!(super::utc_date(951_782_400), "2000-02-29");
        assert_eq!(super::utc_date(1_797_465_600), "2026-12-17");
    }
}
