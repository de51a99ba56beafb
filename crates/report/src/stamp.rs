//! What every provenance record says about the run that wrote it: the git commit of the
//! program (set once by the program at start, [`set_commit`]; `unknown` otherwise) and the
//! date, UTC, as RFC 3339 to the second ([`utc`]).
//!
//! The civil date of a Unix time is computed with the days-from-civil inverse of the
//! proleptic Gregorian calendar (H. Hinnant, "chrono-Compatible Low-Level Date Algorithms"):
//! days since 1970-01-01 are shifted to an era of 400 years (146 097 days) starting on
//! 0000-03-01, where the day of the era gives the year of the era and the day of the year
//! with March first, so that the leap day is the year's last.

use std::sync::OnceLock;
use std::time::{SystemTime, UNIX_EPOCH};

static COMMIT: OnceLock<&'static str> = OnceLock::new();

/// Records the git commit of the program (the first call wins).
pub fn set_commit(commit: &'static str) {
    let _ = COMMIT.set(commit);
}

/// The git commit recorded by [`set_commit`], or `unknown`.
pub fn commit() -> &'static str {
    COMMIT.get().copied().unwrap_or("unknown")
}

/// `t` as `YYYY-MM-DDTHH:MM:SSZ` (UTC); times before 1970 read as 1970-01-01T00:00:00Z.
pub fn utc(t: SystemTime) -> String {
    let secs = t.duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let (days, rem) = (secs / 86_400, secs % 86_400);
    let (y, m, d) = civil(days as i64);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// The current time as [`utc`] writes it.
pub fn now() -> String {
    utc(SystemTime::now())
}

/// Year, month (1-12) and day (1-31) of `days` since 1970-01-01.
fn civil(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let y = yoe + era * 400 + i64::from(m <= 2);
    (y, m, d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn known_dates() {
        let at = |s| utc(UNIX_EPOCH + Duration::from_secs(s));
        assert_eq!(at(0), "1970-01-01T00:00:00Z");
        // 2000-02-29 (a leap day of a century divisible by 400) 12:34:56.
        assert_eq!(at(951_827_696), "2000-02-29T12:34:56Z");
        // 2024-12-31T23:59:59Z and the second after it.
        assert_eq!(at(1_735_689_599), "2024-12-31T23:59:59Z");
        assert_eq!(at(1_735_689_600), "2025-01-01T00:00:00Z");
    }
}
